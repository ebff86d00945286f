"""The per-subgraph comparison of the sampling solvers, and the penalty ablation (README "QAOA levers").

``python -m rsbench.qaoa_table [--k 12,20,26] [--subgraphs 50] [--out DIR]``
writes ``DIR/qaoa-table.md`` (and the raw numbers of each ``k`` as
``qaoa-table-k{K}.json``; a ``k`` whose file exists is not run again unless
``--force``, so an interrupted run resumes by ``k``):
for every ``k``, ``--subgraphs`` distinct divide-and-conquer subgraphs of
paper-190 (:func:`rsbench.solvers.subgraph.dnc_subgraphs`: the subgraphs the
first, mode-1 round of Algorithm 1 hands to its solver with the "full-trips"
selection, tie seeds 0, 1, 2, ...), solved by every variant in
:data:`VARIANTS`, each with and without greedy completion. The columns, each
a mean over the subgraphs, with ``W*`` the exact MWIS weight (``exact-clique``):

- ``best / W*``: the heaviest final set of the solver's 10,000 shots;
- ``best of 100``: the expected best of 100 shots
  (:func:`rsbench.solvers.sampling.expected_best_of`);
- ``mean``: a shot's final weight / ``W*``;
- ``share optimal``: shots whose final set weighs ``W*``;
- ``seconds`` per subgraph (sampling, training included, and pruning).

A variant and its completed twin share one set of samples (completion does
not change what was sampled); each one's seconds count the whole sampling.

``python -m rsbench.qaoa_table --lambda-ablation [--k 12,20]`` writes
``DIR/lambda-ablation.md`` (from ``lambda-ablation-k{K}.json``, each computed
unless it exists or ``--force``): ``qaoa-p1`` and ``qaoa-p5`` with the edge penalty
``lambda = f max w`` for :data:`LAMBDA_FACTORS`, on 20 subgraphs per ``k``:
the exact probability of the optimum and the same ratios.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["VARIANTS", "LAMBDA_FACTORS", "run_table", "run_lambda_ablation", "main"]

#: name -> (subgraph solver, options); the completed twin of each is "<name> +greedy"
VARIANTS: dict[str, tuple[str, dict]] = {
    "random": ("random", {}),
    "sa": ("sa", {}),
    "qaoa-p1": ("qaoa-p1", {}),
    "qaoa-p5": ("qaoa-p5", {}),
    "qaoa-p1 cvar": ("qaoa-p1", {"objective": "cvar"}),
    "qaoa-p5 cvar": ("qaoa-p5", {"objective": "cvar"}),
    "qaoa-p1 best": ("qaoa-p1", {"objective": "best"}),
    "qaoa-p5 best": ("qaoa-p5", {"objective": "best"}),
}
#: multiples of max w for the penalty ablation (4 is the paper's lambda = max_i 4 w_i)
LAMBDA_FACTORS = (0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 4.0)


def _solver(name: str, options: dict, k: int, transfer_above: int | None = None):
    """The solver of a variant; a trained objective above ``transfer_above`` nodes uses transferred angles."""
    from rsbench.solvers.dnc import make_subgraph_solver
    from rsbench.solvers.qaoa import P1_DEFAULTS

    opts = dict(options)
    limit = P1_DEFAULTS.train_max_k if transfer_above is None else transfer_above
    if name.startswith("qaoa") and opts.get("objective", "energy") != "energy" and k > limit:
        opts["angles"] = "transfer"  # too large (or too costly here) to train on its own statevector
    return make_subgraph_solver(name, **opts), opts


def _stats(out, opt: int, seconds: float) -> dict:
    return {
        "best": out.best_weight / opt,
        "best_of_100": out.best_of(100) / opt,
        "mean": float(out.weights @ out.counts / out.shots) / opt,
        "share_optimal": out.share_at_least(opt),
        "seconds": seconds,
    }


def run_table(ks=(12, 20, 26), n_subgraphs: int = 50, variants=None, progress: bool = True,
              transfer_above: int | None = None) -> dict:
    """Every variant on ``n_subgraphs`` subgraphs per k; returns ``{k: {variant: [per-subgraph stats]}}``.

    Trained objectives (``cvar``, ``best``) train per subgraph up to
    ``transfer_above`` nodes (default the solvers' ``train_max_k``) and use
    transferred angles above.
    """
    from tqdm import tqdm

    from rsbench.solvers.registry import availability
    from rsbench.solvers.sampling import finish
    from rsbench.solvers.subgraph import dnc_subgraphs, exact_clique_mwis

    variants = variants or list(VARIANTS)
    table: dict = {"meta": {}, "rows": {}}
    for k in ks:
        subs = dnc_subgraphs(k, n_subgraphs)
        opts = [s.weight_of(exact_clique_mwis(s)) for s in subs]
        rows: dict[str, list] = {}
        for name in variants:
            solver_name, options = VARIANTS[name]
            if not availability(solver_name):
                continue
            solver, used = _solver(solver_name, options, k, transfer_above)
            solver(subs[0], np.random.default_rng(10**6))  # compile and train any transfer angles off the clock
            for i, (sub, opt) in enumerate(tqdm(list(zip(subs, opts)), desc=f"k={k} {name}", disable=not progress,
                                                file=sys.stderr, leave=False)):
                rng = np.random.default_rng(i)
                t0 = time.perf_counter()
                masks, info = solver.sample(sub, rng)
                t1 = time.perf_counter()
                plain = finish(sub, masks, complete="none", rng=rng, ties=solver.ties)
                t2 = time.perf_counter()
                done = finish(sub, masks, complete="greedy", rng=rng, ties=solver.ties)
                t3 = time.perf_counter()
                extra = {key: info[key] for key in ("p_optimum", "transfer_seconds", "transfer_set") if key in info}
                rows.setdefault(name, []).append({**_stats(plain, opt, t2 - t0), **extra})
                rows.setdefault(f"{name} +greedy", []).append({**_stats(done, opt, (t1 - t0) + (t3 - t2)), **extra})
            table["meta"][name] = {"solver": solver_name, "options": used}
        table["rows"][str(k)] = rows
    return table


def run_lambda_ablation(ks=(12, 20), n_subgraphs: int = 20, factors=LAMBDA_FACTORS, progress: bool = True) -> dict:
    """qaoa-p1 / qaoa-p5 with ``lambda = f max w``: ``{k: {solver: {f: [per-subgraph stats]}}}``."""
    from tqdm import tqdm

    from rsbench.solvers import qaoa
    from rsbench.solvers.subgraph import dnc_subgraphs, exact_clique_mwis

    out: dict = {}
    for k in ks:
        subs = dnc_subgraphs(k, n_subgraphs)
        opts = [s.weight_of(exact_clique_mwis(s)) for s in subs]
        for name, make in (("qaoa-p1", qaoa.make_qaoa_p1), ("qaoa-p5", qaoa.make_qaoa_p5)):
            for f in factors:
                solver = make(lam_factor=f, p_optimum_max_k=max(k, 20))
                rows = []
                for i, (sub, opt) in enumerate(tqdm(list(zip(subs, opts)), desc=f"k={k} {name} lambda={f}",
                                                    disable=not progress, file=sys.stderr, leave=False)):
                    t0 = time.perf_counter()
                    sol, o = solver.run(sub, np.random.default_rng(i))
                    rows.append({**_stats(o, opt, time.perf_counter() - t0), "p_optimum": sol.info["p_optimum"],
                                 "fraction_independent": sol.info["fraction_independent"]})
                out.setdefault(str(k), {}).setdefault(name, {})[str(f)] = rows
    return out


def _mean(rows, key):
    vals = [r[key] for r in rows if r.get(key) is not None]
    return float(np.mean(vals)) if vals else None


def _f(v, digits=3):
    return "-" if v is None else f"{v:.{digits}f}"


def table_markdown(table: dict, machine: str) -> str:
    lines = []
    for k, rows in table["rows"].items():
        n = len(next(iter(rows.values()))) if rows else 0
        lines += [f"### k = {k} ({n} subgraphs)", "",
                  "| variant | best / W* | best of 100 / W* | mean / W* | share optimal | P(optimum), exact | seconds |",
                  "|---|---|---|---|---|---|---|"]
        for name, rs in rows.items():
            worst = min(r["best"] for r in rs)
            tag = " [transferred angles]" if any(r.get("transfer_set") for r in rs) else ""
            lines.append(f"| {name}{tag} | {_f(_mean(rs, 'best'))} (worst {worst:.3f}) | {_f(_mean(rs, 'best_of_100'))} | "
                         f"{_f(_mean(rs, 'mean'))} | {_f(_mean(rs, 'share_optimal'))} | {_f(_mean(rs, 'p_optimum'), 4)} | "
                         f"{_f(_mean(rs, 'seconds'), 3)} |")
        lines += [""] + _verdict(rows) + [""]
    lines += [f"Machine: {machine}.", ""]
    transfer = {r.get("transfer_set") for rows in table["rows"].values() for rs in rows.values() for r in rs} - {None}
    secs = {round(r["transfer_seconds"], 2) for rows in table["rows"].values() for rs in rows.values() for r in rs
            if r.get("transfer_seconds") is not None}
    if transfer:
        lines += ["Transferred angles (k above `train_max_k`): trained once on " + "; ".join(sorted(transfer))
                  + f" in {', '.join(f'{s:g}' for s in sorted(secs))} s (not in the seconds column).", ""]
    return "\n".join(lines)


def _verdict(rows: dict) -> list[str]:
    """Which variant wins at this k, by the mean best of 100 shots (then the share of optimal shots)."""
    # best of 100 to 4 decimals (a tie there is a tie), then the share of optimal shots
    score = {n: (round(_mean(rs, "best_of_100"), 4), _mean(rs, "share_optimal")) for n, rs in rows.items()}
    if not score:
        return []
    win = max(score, key=lambda n: score[n])
    secs = {n: _mean(rs, "seconds") for n, rs in rows.items()}
    out = [f"Winner by the mean best of 100 shots (then the share of optimal shots): **{win}**, "
           f"{score[win][0]:.4f} and {score[win][1]:.3f}, in {secs[win]:.3g} s per subgraph."]
    qaoa = {n: v for n, v in score.items() if n.startswith("qaoa")}
    if qaoa:
        qw = max(qaoa, key=lambda n: qaoa[n])
        out.append(f"Best QAOA variant: **{qw}**, {qaoa[qw][0]:.4f} / {qaoa[qw][1]:.3f} in {secs[qw]:.3g} s.")
    for ref in ("random", "random +greedy", "sa", "sa +greedy", "qaoa-p1", "qaoa-p5"):
        if ref in score and qaoa:
            out.append(f"Against `{ref}` ({score[ref][0]:.4f} / {score[ref][1]:.3f} in {secs[ref]:.3g} s): {qw} "
                       f"{qaoa[qw][0] - score[ref][0]:+.4f} in the best of 100, {qaoa[qw][1] - score[ref][1]:+.3f} "
                       f"in the share of optimal shots.")
    return [" ".join(out)]


def lambda_markdown(res: dict, machine: str) -> str:
    lines = []
    for k, by in res.items():
        lines += [f"### k = {k}", "", "| solver | lambda / max w | P(optimum) | best / W* | best of 100 / W* | mean / W* | "
                  "raw samples independent |", "|---|---|---|---|---|---|---|"]
        for name, fs in by.items():
            for f, rs in fs.items():
                tag = " (paper)" if float(f) == 4.0 else ""
                lines.append(f"| {name} | {float(f):g}{tag} | {_f(_mean(rs, 'p_optimum'), 4)} | {_f(_mean(rs, 'best'))} | "
                             f"{_f(_mean(rs, 'best_of_100'))} | {_f(_mean(rs, 'mean'))} | "
                             f"{_f(_mean(rs, 'fraction_independent'))} |")
        lines.append("")
    return "\n".join(lines + [f"Machine: {machine}.", ""])


def _machine() -> str:
    from rsbench.records import machine_info

    m = machine_info()
    return (f"{m.get('cpu')}, {m.get('cores')} cores, {m.get('memory_gb')} GiB, load average "
            f"{os.getloadavg()[0]:.1f} at the end, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rsbench.qaoa_table", description=__doc__.split("\n")[0])
    ap.add_argument("--k", default=None, help="comma-separated subgraph sizes (default 12,20,26; ablation 12,20)")
    ap.add_argument("--subgraphs", type=int, default=None, help="subgraphs per k (default 50; ablation 20)")
    ap.add_argument("--variants", default=None, help=f"comma-separated, of: {', '.join(VARIANTS)}")
    ap.add_argument("--lambda-ablation", action="store_true", help="the penalty ablation instead of the table")
    ap.add_argument("--out", default="reports/qaoa-frontier", help="output folder")
    ap.add_argument("--transfer-above", type=int, default=None,
                    help="train cvar / best per subgraph only up to this k, transferred angles above "
                         "(default: the solvers' train_max_k, 22)")
    ap.add_argument("--force", action="store_true", help="recompute a k whose qaoa-table-k{K}.json exists")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    from rsbench.instances.io import atomic_write_text

    try:
        ks = [int(x) for x in a.k.split(",")] if a.k else ([12, 20] if a.lambda_ablation else [12, 20, 26])
    except ValueError:
        print(f"--k: expected comma-separated whole numbers, got {a.k!r}", file=sys.stderr)
        return 2
    variants = a.variants.split(",") if a.variants else None
    for v in variants or []:
        if v not in VARIANTS:
            print(f"--variants: unknown variant {v!r}; valid: {', '.join(VARIANTS)}", file=sys.stderr)
            return 2
    out = Path(a.out)
    cmd = "python -m rsbench.qaoa_table " + " ".join(sys.argv[1:] if argv is None else argv)
    if a.lambda_ablation:
        rows: dict = {}
        machines, commands = [], []
        for k in ks:
            path = out / f"lambda-ablation-k{k}.json"
            if a.force or not path.exists():
                res = run_lambda_ablation([k], a.subgraphs or 20, progress=not a.no_progress)
                atomic_write_text(path, json.dumps({"rows": res, "machine": _machine(), "command": cmd}, indent=1))
            res = json.loads(path.read_text())
            rows.update(res["rows"])
            machines.append(f"k = {k}: {res['machine']}")
            commands.append(res["command"])
        atomic_write_text(out / "lambda-ablation.md", "Made by " + ", ".join(f"`{c}`" for c in dict.fromkeys(commands))
                          + ".\n\n" + lambda_markdown(rows, "; ".join(machines)))
    else:
        merged: dict = {"meta": {}, "rows": {}}
        for k in ks:
            path = out / f"qaoa-table-k{k}.json"
            if a.force or not path.exists():
                res = run_table([k], a.subgraphs or 50, variants, progress=not a.no_progress,
                                transfer_above=a.transfer_above)
                res["machine"] = _machine()
                atomic_write_text(path, json.dumps(res, indent=1))
            res = json.loads(path.read_text())
            merged["meta"].update(res["meta"])
            merged["rows"].update(res["rows"])
            merged.setdefault("machines", []).append(f"k = {k}: {res.get('machine', '-')}")
        atomic_write_text(out / "qaoa-table.md", f"Assembled by `{cmd}` from `qaoa-table-k{{K}}.json` (a k whose file "
                          "existed was not run again; the subgraph count of each k is in its heading).\n\n"
                          + table_markdown(merged, "; ".join(merged["machines"])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
