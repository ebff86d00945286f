"""The QAOA-frontier report and the per-subgraph table: built from records / solver runs, numbers checked."""

import json

import numpy as np
import pytest

from rsbench import qaoa_frontier, qaoa_table
from rsbench.records import Record, RunSpec


def fake_records(rng):
    """random worse than exact-clique by 600 km at k = 8 and 10, equal at k = 4; 20 seeds a cell."""
    out = []
    for solver, shift in (("random", 0), ("exact-clique", -600)):
        for k in (4, 8, 10):
            for seed in range(20):
                spec = RunSpec(instance={"preset": "paper-190", "seed": 0}, method="dnc", seed=seed,
                               options={"subgraph_solver": solver, "k": k})
                y = 20000 - 50 * k + (shift if k > 4 else 0) + rng.normal(0, 150)
                out.append(Record(spec=spec, status="feasible", empty_km=float(y), trains=45, valid=True,
                                  complete=True, wall_seconds=1.0,
                                  extra={"total_iterations": 10, "total_subgraph_solve_seconds": 0.5}))
    spec = RunSpec(instance={"preset": "paper-190", "seed": 0}, method="dnc", seed=0,
                   options={"subgraph_solver": "qaoa-p5", "k": 26})
    out.append(Record(spec=spec, status="feasible", empty_km=19000.0, trains=45, valid=True, complete=True,
                      wall_seconds=100.0))
    return out


def test_frontier_report_fits_and_answers(tmp_path):
    res = tmp_path / "results.jsonl"
    res.write_text("".join(r.to_json() + "\n" for r in fake_records(np.random.default_rng(0))))
    (tmp_path / "qaoa-table.md").write_text("TABLE-MARKER")
    readme = qaoa_frontier.build_frontier_report(res, tmp_path)
    text = readme.read_text()
    assert (tmp_path / "fig3_by_solver.png").stat().st_size > 1000
    assert "better at every k from **k = 8** on" in text  # exact-clique beats random from k = 8
    assert "qaoa-p5 k=26" in text and "1 (incomplete)" in text  # a cell below 20 runs is listed, not fitted
    assert "TABLE-MARKER" in text and "iqm-scale.md" in text
    assert "| random | 4..10 (3 sizes) | 60 |" in text
    assert "0.050" in text  # seconds per subgraph = 0.5 s / 10 subgraphs


def test_from_which_k_needs_every_larger_k():
    assert qaoa_frontier.from_which_k({4: (-9, 0.01), 6: (-9, 0.2), 8: (-9, 0.01)}) == 8


def test_table_rows_are_consistent_on_tiny_subgraphs(tmp_path):
    table = qaoa_table.run_table([6], 2, ["random", "qaoa-p1"], progress=False)
    rows = table["rows"]["6"]
    assert set(rows) == {"random", "random +greedy", "qaoa-p1", "qaoa-p1 +greedy"}
    for name, rs in rows.items():
        assert len(rs) == 2
        for r in rs:
            assert 0 < r["mean"] <= r["best_of_100"] <= r["best"] <= 1 and 0 <= r["share_optimal"] <= 1
    for plain, done in zip(rows["qaoa-p1"], rows["qaoa-p1 +greedy"]):
        assert done["mean"] >= plain["mean"] and done["p_optimum"] == plain["p_optimum"]
    md = qaoa_table.table_markdown(table, "test machine")
    assert "| qaoa-p1 +greedy |" in md and "test machine" in md
    json.dumps(table)  # the raw numbers are JSON


def test_table_cli_refuses_unknown_variant(capsys):
    assert qaoa_table.main(["--variants", "qaoa-p9"]) == 2
    assert "valid: random" in capsys.readouterr().err


def test_solver_effect_recovers_a_known_offset():
    rng = np.random.default_rng(1)
    k = np.repeat([4, 8, 12, 16], 30)
    ya = 20000 - 40 * k - 300 + rng.normal(0, 100, k.size)
    yb = 20000 - 40 * k + rng.normal(0, 100, k.size)
    c, se, p = qaoa_frontier.solver_effect(k, ya, k, yb)
    assert abs(c + 300) < 4 * se and p < 1e-6
    c0, se0, p0 = qaoa_frontier.solver_effect(k, yb, k, yb + rng.normal(0, 100, k.size))
    assert abs(c0) < 4 * se0 and p0 > 1e-3
