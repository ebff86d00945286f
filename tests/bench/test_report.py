"""Reports from a fixture of records, and the fit statistics against scipy and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats as sps

from rsbench.plots import linear_fit, mean_sem
from rsbench.records import Record, RunSpec
from rsbench.report import build_report, load_report_data

PRESET = {"preset": "paper-190", "seed": 0}


def _rec(method, seed, empty, trains, *, solver=None, k=None, status="feasible", bound=None, wall=1.0,
         instance=PRESET, message="", cycles=None, info=None):
    options = {n: v for n, v in (("subgraph_solver", solver), ("k", k)) if v is not None}
    spec = RunSpec(instance=instance, method=method, seed=seed, options=options)
    return Record(spec=spec, status=status, wall_seconds=wall, empty_km=empty, trains=trains, bound=bound,
                  message=message, cycles=cycles, instance_info=info or {"name": "paper-190", "trips": 190},
                  started_at="2026-12-14T03:00:00Z").provenance()


def fixture_records() -> list[Record]:
    """Fig. 2 methods at k=20 with 5 seeds, an exact k sweep, colgen, HiGHS/SCIP, failures and counts."""
    rng = np.random.default_rng(0)
    out = []
    for s in range(5):
        out.append(_rec("greedy", s, 900 + 10 * s, 30 + s % 2))
        for solver, base in (("exact-clique", 700), ("random", 1000), ("qaoa-p1", 800)):
            out.append(_rec("dnc", s, base + 7 * s, 29 + s % 3, solver=solver, k=20))
        out.append(_rec("dnc", s, 850 + s, 30, solver="qaoa-iqm", k=8))
    for k in (5, 10, 15, 20, 25):
        for s in range(4):
            out.append(_rec("dnc", 100 + s, 900 - 6 * k + float(rng.normal(0, 20)), 30, solver="exact-clique", k=k))
    out.append(_rec("colgen", 0, 610, 28, status="optimal", bound=600.0, wall=12.0))
    out.append(_rec("ilp-highs", 0, 640, 28, wall=2.0))
    out.append(_rec("ilp-scip", 0, 640, 28, wall=6.0))
    out.append(_rec("dnc", 0, None, None, solver="qaoa-p5", k=20, status="error", message="RuntimeError: boom"))
    out.append(_rec("dnc", 0, None, None, solver="qaoa-iqm", k=20, status="unavailable",
                    message="qaoa-iqm: no IQM credentials"))
    for n, c, st in ((20, 4, "optimal"), (40, 90, "optimal"), (80, 1100, "optimal"), (160, 70000, "optimal"),
                     (320, 3_000_000, "limit")):
        inst = {"trips": n, "stations": 5, "seed": 0, "days": 2}
        out.append(_rec("enumerate", 0, None, None, status=st, cycles=c, instance=inst,
                        info={"name": f"n{n}", "trips": n, "stations": 5}))
    return out


def test_report_builds_from_fixture(tmp_path):
    res = tmp_path / "r.jsonl"
    recs = fixture_records()
    lines = [r.to_json() for r in recs]
    lines.insert(3, "{broken")
    res.write_text("\n".join(lines) + "\n")
    readme = build_report(res, tmp_path / "rep", command="rsbench report r.jsonl --out rep",
                          notes=["Made by `rsbench sweep x.toml`."])
    text = readme.read_text()
    assert text.index("Made by `rsbench sweep x.toml`.") < text.index("## Fig. 2")
    for png in ("fig2_empty_km_vs_trains.png", "fig3_empty_km_vs_k.png", "cycle_scaling.png"):
        assert (tmp_path / "rep" / png).stat().st_size > 5000, png
        assert f"]({png})" in text
    assert "line 4: not JSON" in text
    assert "dnc/qaoa-iqm (k=8)" in text  # shown at its largest k, labelled
    assert "qaoa-iqm: no IQM credentials" in text and "RuntimeError: boom" in text
    assert "| paper-190/s0 | 600.0 | colgen |" in text
    # greedy mean 920 -> gap (920-600)/920 on average; HiGHS vs SCIP ratio 3
    assert "| paper-190/s0 | 2.00 | 6.00 | 3.00 |" in text
    assert "Enumeration stops at n = 320" in text
    assert "rsbench report r.jsonl --out rep" in text and "numpy" in text and "cores" in text
    # the Fig. 3 numbers are the scipy fit of the exact-clique runs
    ex = [r for r in recs if r.spec.option("subgraph_solver") == "exact-clique"]
    ref = sps.linregress([r.spec.option("k") for r in ex], [r.empty_km for r in ex])
    assert f"p = **{ref.pvalue:.2g}**" in text and f"R^2 = **{ref.rvalue**2:.3f}**" in text
    assert ref.slope < 0


def test_last_record_of_a_key_wins(tmp_path):
    a = _rec("greedy", 0, None, None, status="error", message="first")
    b = _rec("greedy", 0, 900, 30)
    res = tmp_path / "r.jsonl"
    res.write_text(a.to_json() + "\n" + b.to_json() + "\n")
    data = load_report_data(res)
    assert len(data.records) == 1 and data.records[0].empty_km == 900


def test_empty_results_are_refused(tmp_path):
    res = tmp_path / "r.jsonl"
    res.write_text("garbage\n")
    with pytest.raises(ValueError, match="no readable records .1 corrupt"):
        build_report(res, tmp_path / "rep")


def test_mean_sem_matches_closed_form_and_scipy():
    x = [3.0, 5.0, 10.0, 2.0]
    m, s = mean_sem(x)
    assert m == 5.0
    assert s == pytest.approx(math.sqrt(sum((v - 5) ** 2 for v in x) / 3) / 2)
    assert s == pytest.approx(sps.sem(x))
    assert math.isnan(mean_sem([4.0])[1])


def test_linear_fit_on_known_data():
    # y = 1 + 2x + e with residuals e = (1, -1, -1, 1) orthogonal to 1 and x: slope and intercept exact
    x = np.array([0.0, 1.0, 2.0, 3.0])
    e = np.array([1.0, -1.0, -1.0, 1.0])
    fit = linear_fit(x, 1 + 2 * x + e)
    assert fit.slope == pytest.approx(2.0) and fit.intercept == pytest.approx(1.0)
    sxx, sse = 5.0, 4.0  # sum (x - 1.5)^2, sum e^2
    assert fit.r2 == pytest.approx(1 - sse / (sse + 4 * sxx))
    se = math.sqrt(sse / 2 / sxx)
    assert fit.stderr == pytest.approx(se)
    assert fit.p_value == pytest.approx(2 * sps.t.sf(2.0 / se, df=2))
    rng = np.random.default_rng(1)
    xs = rng.uniform(5, 30, 200)
    ys = 800 - 3 * xs + rng.normal(0, 40, 200)
    ref = sps.linregress(xs, ys)
    got = linear_fit(xs, ys)
    assert (got.slope, got.p_value, got.r2) == pytest.approx((ref.slope, ref.pvalue, ref.rvalue**2))
    with pytest.raises(ValueError, match="two distinct x"):
        linear_fit([1, 1], [2, 3])


def test_best_bound_prefers_colgen_even_without_a_plan(tmp_path):
    res = tmp_path / "r.jsonl"
    recs = [_rec("ilp-highs", 0, 700, 30, bound=500.0), _rec("greedy", 0, 900, 31),
            _rec("colgen", 0, None, None, status="error", bound=450.0)]
    recs[2].termination = "status limit without a plan"
    res.write_text("".join(r.to_json() + "\n" for r in recs))
    data = load_report_data(res)
    bound, src = data.best_bounds()["paper-190/s0"]
    assert bound == 450.0 and src == "colgen (error: status limit without a plan)"
    recs[2].status = "unavailable"
    res.write_text("".join(r.to_json() + "\n" for r in recs))
    assert load_report_data(res).best_bounds()["paper-190/s0"] == (500.0, "ilp-highs")


def _frontier(points, **extra):
    return {"format": "rsbench-frontier", "version": 1, "instance": "paper-190", "method": "colgen",
            "complete": all(p[2] for p in points), "monotone": True, "seconds": 12.0,
            "command": "rsbench pareto p.json --method colgen --out frontier.json",
            "points": [{"trains": t, "empty_km": e, "bound": e if ok else e - 50, "gap": 0.0 if ok else 50 / e,
                        "status": "optimal" if ok else "limit", "proven": ok, "dominated": False, "seconds": 1.0}
                       for t, e, ok in points], **extra}


def test_fig2_draws_the_frontier_file_beside_the_report(tmp_path):
    import json

    res = tmp_path / "r.jsonl"
    res.write_text("\n".join(r.to_json() for r in fixture_records()) + "\n")
    rep = tmp_path / "rep"
    build_report(res, rep, command="x")
    plain = (rep / "fig2_empty_km_vs_trains.png").read_bytes()
    assert "fleet-size frontier" not in (rep / "README.md").read_text()
    (rep / "frontier.json").write_text(json.dumps(_frontier([(27, 640, True), (28, 610, True), (29, 605, False)])))
    text = build_report(res, rep, command="x").read_text()  # found in the report folder
    assert "### The fleet-size frontier" in text and "2 of 3 points proven optimal" in text
    assert "made by `rsbench pareto p.json --method colgen --out frontier.json`" in text
    assert "| 29 | 605 | 555 | 8.26 | limit | no | yes | 1.0 |" in text
    assert (rep / "fig2_empty_km_vs_trains.png").read_bytes() != plain  # the line is drawn
    # the axes hold the frontier as a line under the runs
    from matplotlib.figure import Figure

    from rsbench.plots import plot_empty_km_vs_trains

    ax = Figure().add_subplot(1, 1, 1)
    plot_empty_km_vs_trains({"greedy": ([30], [900])}, frontier=[(28, 610, True), (27, 640, True)], ax=ax)
    line = [ln for ln in ax.get_lines() if ln.get_label() == "proven frontier"][0]
    assert list(line.get_xdata()) == [27, 28] and list(line.get_ydata()) == [640, 610]


def test_a_bad_frontier_file_is_named(tmp_path):
    res = tmp_path / "r.jsonl"
    res.write_text("\n".join(r.to_json() for r in fixture_records()) + "\n")
    bad = tmp_path / "f.json"
    bad.write_text('{"format": "other"}')
    with pytest.raises(ValueError, match="f.json: format: expected 'rsbench-frontier'"):
        build_report(res, tmp_path / "rep", frontier=bad)
    bad.write_text('{"format": "rsbench-frontier", "points": [{"trains": "7"}]}')
    with pytest.raises(ValueError, match=r"f.json: points\[0\].trains: expected a whole number"):
        build_report(res, tmp_path / "rep", frontier=bad)


def test_a_frontier_point_without_a_plan_is_neither_pareto_nor_dominated(tmp_path):
    import json

    res = tmp_path / "r.jsonl"
    res.write_text("\n".join(r.to_json() for r in fixture_records()) + "\n")
    fr = _frontier([(27, 640, False), (28, 610, True)])
    fr["points"].insert(1, {"trains": 28, "empty_km": None, "bound": 600.0, "gap": None, "status": "limit",
                            "proven": False, "dominated": False, "seconds": 3.0})
    fr["points"][2]["trains"] = 29
    (tmp_path / "f.json").write_text(json.dumps(fr))
    text = build_report(res, tmp_path / "rep", command="x", frontier=tmp_path / "f.json").read_text()
    assert "| 28 | - | 600 | - | limit | no | - | 3.0 |" in text
    assert "not monotone" not in text and "monotone over the plans found" in text
