"""The QAOA-frontier report: Fig. 3 of the paper with every subgraph solver, and the QAOA levers.

``python -m rsbench.qaoa_frontier RESULTS.jsonl --out DIR`` reads the sweep
records of ``reports/qaoa-frontier/sweep.toml`` (divide-and-conquer on
paper-190 over k, one cell per subgraph solver and k) and writes

- ``DIR/fig3_by_solver.png``: empty km against k per solver, each with its
  least-squares line and 95 % confidence band
  (:func:`rsbench.plots.plot_empty_km_vs_k_by_solver`);
- ``DIR/README.md``: the fit per solver (slope, p, R^2), the cells (runs,
  mean +- SEM of empty km and trains, seconds per subgraph), the answer to
  "does a stronger subgraph solver improve the whole plan, and from which
  k?" computed from the cells (Welch's t-test of each solver against
  ``random`` at every k), and the per-subgraph tables of
  :mod:`rsbench.qaoa_table` when ``DIR`` holds them, with a link to
  ``iqm-scale.md``. ``DIR/notes.md``, if present, is placed after the
  summary (hand-written discussion).

Only cells with at least ``--min-runs`` (20) runs with a plan enter the
fits; the others are listed as incomplete.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

__all__ = ["SOLVERS", "collect_cells", "from_which_k", "build_frontier_report", "main"]

#: the solvers of the figure, weakest (uniform samples) first
SOLVERS = ("random", "qaoa-p1", "qaoa-p5", "sa", "exact-clique")
BASELINE = "random"


def collect_cells(records) -> dict[tuple[str, int], list]:
    """Runs with a plan per (subgraph solver, k)."""
    cells: dict[tuple[str, int], list] = defaultdict(list)
    for r in records:
        if r.spec.method != "dnc" or r.spec.option("k") is None:
            continue
        if r.status in ("optimal", "feasible", "limit") and r.empty_km is not None and r.valid and r.complete:
            cells[(r.spec.option("subgraph_solver"), int(r.spec.option("k")))].append(r)
    return cells


def _per_subgraph_seconds(r) -> float | None:
    n = r.extra.get("total_iterations")
    s = r.extra.get("total_subgraph_solve_seconds")
    return float(s) / n if n and s is not None else None


def welch(a, b) -> tuple[float, float]:
    """Mean difference ``mean(a) - mean(b)`` and the two-sided p of Welch's t-test."""
    from scipy.stats import ttest_ind

    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    p = float(ttest_ind(a, b, equal_var=False).pvalue) if a.size > 1 and b.size > 1 else math.nan
    return float(a.mean() - b.mean()), p


def solver_effect(k_a, y_a, k_b, y_b) -> tuple[float, float, float]:
    """Least squares ``y = a + b k + c [run of a]`` over both sets of runs: ``(c, its standard error, p)``.

    The pooled difference between two solvers at equal k (ANCOVA with a
    common slope), two-sided t-test of ``c = 0``.
    """
    from scipy.stats import t as student_t

    k = np.concatenate([np.asarray(k_a, float), np.asarray(k_b, float)])
    y = np.concatenate([np.asarray(y_a, float), np.asarray(y_b, float)])
    ind = np.concatenate([np.ones(len(k_a)), np.zeros(len(k_b))])
    X = np.column_stack([np.ones_like(k), k, ind])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ coef
    dof = len(y) - 3
    s2 = float(resid @ resid) / dof
    se = math.sqrt(s2 * np.linalg.inv(X.T @ X)[2, 2])
    p = float(2 * student_t.sf(abs(coef[2]) / se, dof))
    return float(coef[2]), se, p


def from_which_k(diffs: dict[int, tuple[float, float]], alpha: float = 0.05) -> int | None:
    """The smallest k from which every larger k shows fewer empty km (difference < 0) with p < alpha.

    >>> from_which_k({4: (10, 0.5), 6: (-50, 0.01), 8: (-80, 0.001)})
    6
    >>> from_which_k({4: (-10, 0.01), 6: (5, 0.6)}) is None
    True
    """
    ks = sorted(diffs)
    best = None
    for k in reversed(ks):
        d, p = diffs[k]
        if d < 0 and p < alpha:
            best = k
        else:
            break
    return best


def _ms(values, digits=0) -> str:
    from .plots import mean_sem

    v = [x for x in values if x is not None]
    if not v:
        return "-"
    m, s = mean_sem(v)
    return f"{m:,.{digits}f}" + ("" if math.isnan(s) else f" +- {s:,.{digits}f}")


def _table(header, rows) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"] + [
        "| " + " | ".join(map(str, r)) + " |" for r in rows] + [""]


def build_frontier_report(results, out, *, min_runs: int = 20, command: str = "") -> Path:
    """Write ``out/README.md`` and ``out/fig3_by_solver.png`` from the sweep records; returns the README path."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    from .instances.io import atomic_write_text
    from .plots import plot_empty_km_vs_k_by_solver
    from .records import git_commit
    from .report import load_report_data

    out = Path(out)
    data = load_report_data(results)
    cells = collect_cells(data.records)
    full = {c: rs for c, rs in cells.items() if len(rs) >= min_runs}
    solvers = [s for s in SOLVERS if any(c[0] == s for c in cells)] + sorted(
        {c[0] for c in cells} - set(SOLVERS))
    runs = {s: ([c[1] for c, rs in sorted(full.items()) if c[0] == s for _ in rs],
                [r.empty_km for c, rs in sorted(full.items()) if c[0] == s for r in rs]) for s in solvers}
    runs = {s: v for s, v in runs.items() if v[0]}
    fig = Figure(figsize=(8.5, 6), dpi=110)
    ax = fig.add_subplot(1, 1, 1)
    _, fits = plot_empty_km_vs_k_by_solver(runs, title="Empty km against subgraph size k, paper-190, mode-1 "
                                           "pipeline (dnc, full-trips)", ax=ax)
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "fig3_by_solver.png", bbox_inches="tight")

    ks_all = sorted({c[1] for c in cells})
    status = defaultdict(int)
    for r in data.records:
        status[r.status] += 1
    lines = ["# QAOA at the frontier: Fig. 3 with every subgraph solver", "",
             f"{len(data.records)} runs in `{Path(results).name}`: " + ", ".join(f"{n} {s}" for s, n in
                                                                               sorted(status.items())) + ".", ""]
    # ------------------------------------------------------------------ the answer
    verdict = ["## The answer", ""]
    base = {k: [r.empty_km for r in full.get((BASELINE, k), [])] for k in ks_all}
    cmp_rows = []
    for s in solvers:
        if s == BASELINE:
            continue
        diffs = {}
        for k in ks_all:
            if (s, k) in full and base.get(k):
                diffs[k] = welch([r.empty_km for r in full[(s, k)]], base[k])
        if not diffs:
            continue
        k0 = from_which_k(diffs)
        sig = [k for k, (d, p) in diffs.items() if p < 0.05]
        better = [k for k, (d, p) in diffs.items() if d < 0 and p < 0.05]
        worse = [k for k, (d, p) in diffs.items() if d > 0 and p < 0.05]
        mean_d = float(np.mean([d for d, _ in diffs.values()]))
        ka = [k for k in diffs for _ in full[(s, k)]]
        kb = [k for k in diffs for _ in full[(BASELINE, k)]]
        c, se, pc = solver_effect(ka, [r.empty_km for k in diffs for r in full[(s, k)]], kb,
                                  [r.empty_km for k in diffs for r in full[(BASELINE, k)]])
        cmp_rows.append([s, ", ".join(map(str, sorted(diffs))), f"{mean_d:+,.0f}", f"{c:+,.0f} +- {se:,.0f} (p = {pc:.2g})",
                         ", ".join(map(str, sorted(better))) or "none", ", ".join(map(str, sorted(worse))) or "none",
                         "-" if k0 is None else str(k0)])
        verdict.append(
            f"- **{s}** against `{BASELINE}` (Welch's t-test per k, >= {min_runs} runs a side): mean difference "
            f"{mean_d:+,.0f} empty km over k = {min(diffs)}..{max(diffs)} (pooled over k with a common slope: "
            f"{c:+,.0f} +- {se:,.0f} km, p = {pc:.2g}); fewer empty km with p < 0.05 at "
            f"k = {', '.join(map(str, sorted(better))) or 'none'}, more at k = {', '.join(map(str, sorted(worse))) or 'none'}"
            f" ({len(sig)} of {len(diffs)} sizes significant); "
            + (f"better at every k from **k = {k0}** on." if k0 is not None else "no k from which it is better at every larger k."))
    verdict.append("")
    if fits:
        exact = fits.get("exact-clique")
        rnd = fits.get(BASELINE)
        if exact and rnd:
            verdict += [f"Slopes: exact-clique {exact.slope:+.1f} km per unit of k (p = {exact.p_value:.2g}), "
                        f"random {rnd.slope:+.1f} (p = {rnd.p_value:.2g}).", ""]
    lines += verdict
    notes = out / "notes.md"
    if notes.exists():
        lines += [notes.read_text().strip(), ""]
    # ------------------------------------------------------------------ figure and fits
    lines += ["## Fig. 3 by solver", "", "![Fig. 3 by solver](fig3_by_solver.png)", "",
              f"Each solver's runs (dots, shifted a little in k to separate the solvers), its mean per k, its "
              f"least-squares line and the line's pointwise 95 % confidence band. Only cells with >= {min_runs} runs "
              f"enter. The paper (exact solver only): a negative slope, p = 1.0e-9, R^2 = 0.122.", ""]
    fit_rows = []
    for s in solvers:
        f = fits.get(s)
        ks = sorted(c[1] for c in full if c[0] == s)
        if f:
            fit_rows.append([s, f"{min(ks)}..{max(ks)} ({len(ks)} sizes)", f.n, f"{f.slope:+.2f} +- {f.stderr:.2f}",
                             f"{f.p_value:.2g}", f"{f.r2:.3f}"])
    lines += _table(["solver", "k", "runs", "slope (km per unit of k)", "p-value", "R^2"], fit_rows)
    # ------------------------------------------------------------------ cells
    lines += ["## Cells", "", "Mean +- SEM over the seeds. Seconds per subgraph: the subgraph solver's own time "
              "(sampling, angle training, pruning), total over the run divided by the subgraphs solved.", ""]
    rows = []
    for s in solvers:
        for k in ks_all:
            rs = cells.get((s, k), [])
            if not rs:
                continue
            rows.append([s, k, len(rs) if len(rs) >= min_runs else f"{len(rs)} (incomplete)",
                         _ms([r.empty_km for r in rs]), _ms([r.trains for r in rs], 1),
                         _ms([_per_subgraph_seconds(r) for r in rs], 3), _ms([r.wall_seconds for r in rs], 1)])
    lines += _table(["solver", "k", "runs", "empty km", "trains", "seconds per subgraph", "seconds per run"], rows)
    missing = [f"{s} k={k}" for s in solvers for k in ks_all if len(cells.get((s, k), [])) < min_runs]
    if missing:
        lines += ["Cells with fewer than 20 runs (not in the fits): " + ", ".join(missing) + ".", ""]
    if cmp_rows:
        lines += ["### Each solver against random", ""] + _table(
            ["solver", "k compared", "mean difference, km", "pooled effect (common slope), km", "fewer km (p < 0.05) at k",
             "more km (p < 0.05) at k",
             "better at every k from"], cmp_rows)
    # ------------------------------------------------------------------ the levers
    for name, title in (("qaoa-table.md", "## Per-subgraph comparison of the sampling solvers"),
                        ("lambda-ablation.md", "## The penalty weight lambda")):
        path = out / name
        if path.exists():
            lines += [title, "", path.read_text().strip(), ""]
    lines += ["## IQM", "", "The IQM transpile and noise table is in [iqm-scale.md](iqm-scale.md) (another "
              "developer's).", ""]
    commits = sorted({r.commit for r in data.records if r.commit})
    machines = sorted({json.dumps(r.machine, sort_keys=True) for r in data.records if r.machine})
    lines += ["## Provenance", "", f"- Report: `{command or 'python -m rsbench.qaoa_frontier'}` at commit `{git_commit()}`",
              "- Sweep: `nice -n 10 rsbench sweep reports/qaoa-frontier/sweep.toml --out "
              "reports/qaoa-frontier/results.jsonl --workers 2` (resumable), commits " + ", ".join(f"`{c}`" for c in commits)]
    for m in machines:
        d = json.loads(m)
        lines.append(f"- Machine: {d.get('cpu')}, {d.get('cores')} cores, {d.get('memory_gb')} GiB, {d.get('os', '')}")
    readme = out / "README.md"
    atomic_write_text(readme, "\n".join(lines) + "\n")
    return readme


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rsbench.qaoa_frontier", description=__doc__.split("\n")[0])
    ap.add_argument("results", help="the sweep's results.jsonl")
    ap.add_argument("--out", default=None, help="output folder (default: the results file's folder)")
    ap.add_argument("--min-runs", type=int, default=20)
    a = ap.parse_args(argv)
    if not Path(a.results).is_file():
        print(f"{a.results}: no such file", file=sys.stderr)
        return 2
    cmd = "python -m rsbench.qaoa_frontier " + " ".join(sys.argv[1:] if argv is None else argv)
    print(build_frontier_report(a.results, a.out or Path(a.results).parent, min_runs=a.min_runs, command=cmd))
    return 0


if __name__ == "__main__":
    sys.exit(main())
