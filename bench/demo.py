"""``make demo`` / ``python -m rsbench.demo [--out DIR]``: the main job on the built-in default instance.

It prints the paper-190 instance and its mode-1 cycle statistics, greedy
beside divide-and-conquer, then runs the demo sweep (:data:`DEMO_SWEEP`)
afresh and writes its report. Everything goes to ``--out`` (default: the
folder ``rsbench-demo`` in the current directory): ``sweep.toml`` (the
config, so the folder says how it was made), ``results.jsonl`` and the
report. ``make demo`` writes the committed ``reports/demo/``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

#: the demo sweep: a few minutes on 2 cores
DEMO_SWEEP = """\
# The demo sweep, written by `python -m rsbench.demo --out DIR` (`make demo`: DIR = reports/demo).
# Rebuild by hand:  rsbench sweep DIR/sweep.toml --out DIR/results.jsonl --workers 2
#                   rsbench report DIR/results.jsonl --out DIR
name = "demo"
description = "paper-190: greedy and divide-and-conquer (exact-clique, qaoa-p1) at k = 20, a few seeds, against the colgen bound; cycle counts of small generated timetables"

[[runs]]
name = "fig2"
instances = [{preset = "paper-190", seed = 0}]
methods = ["greedy", "dnc"]
subgraph_solvers = ["exact-clique", "qaoa-p1"]
k = [20]
seeds = {start = 0, count = 3}

[[runs]]
name = "fig3"
instances = [{preset = "paper-190", seed = 0}]
methods = ["dnc"]
subgraph_solvers = ["exact-clique"]
k = [10]
seeds = {start = 0, count = 3}

[[runs]]
name = "bound"
instances = [{preset = "paper-190", seed = 0}]
methods = ["colgen"]

[[runs]]
name = "cycle-counts"
instances = [{trips = [20, 40, 80, 130, 190, 250], stations = 5, seed = 0}]
methods = ["enumerate"]
options = {mode = 1, max_seconds = 30, max_cycles = 2000000}
"""


#: the committed fleet-size frontier of paper-190 seed 0 (the demo's instance), drawn in the demo's Fig. 2
DEMO_FRONTIER = Path(__file__).resolve().parents[1] / "reports" / "paper-190" / "frontier.json"


def sweep_and_report(out: str | Path = "rsbench-demo", workers: int = 2) -> int:
    """The demo sweep run afresh into ``out``, then its report there."""
    from .instances.io import atomic_write_text
    from .report import build_report
    from .sweep import load_config, run_sweep

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    config = out / "sweep.toml"
    atomic_write_text(config, DEMO_SWEEP)
    results = out / "results.jsonl"
    results.unlink(missing_ok=True)  # a demo shows this code's numbers, not a resumed old run
    cfg = load_config(config)
    print(f"rsbench demo: sweep of {len(cfg.runs)} runs ({workers} workers) -> {results}", flush=True)
    s = run_sweep(cfg, results, workers=workers)
    # the demo's instance is paper-190 seed 0: Fig. 2 reads its committed frontier (32 s of branch-and-price,
    # made by `rsbench pareto --method colgen`; see reports/paper-190/README.md) instead of computing it
    frontier = out / "frontier.json"
    if not frontier.is_file() and DEMO_FRONTIER.is_file():
        frontier = DEMO_FRONTIER
    readme = build_report(results, out, title="rsbench demo report",
                          command=f"python -m rsbench.demo --out {out} (rsbench sweep {config} --out {results} "
                                  f"--workers {workers} && rsbench report {results} --out {out})",
                          frontier=frontier if frontier.is_file() else None)
    print(f"rsbench demo: {s.ran} runs in {s.seconds:.0f} s ({s.errors} errors, {s.unavailable} unavailable); "
          f"report in {readme}")
    return 0


def side_by_side(preset: str = "paper-190", seed: int = 0) -> int:
    """Solve ``preset`` with greedy and with divide-and-conquer (k = 20,
    exact-clique) and print both validated results side by side."""
    from .instances.generator import generate
    from .solvers.api import solve

    inst = generate(preset, seed=seed)
    runs = [
        ("greedy", {}),
        ("dnc k=20 exact-clique", {"k": 20, "subgraph_solver": "exact-clique", "select": "full-trips"}),
    ]
    results = []
    for label, opts in runs:
        method = label.split()[0]
        results.append((label, solve(inst, method, seed=seed, **opts)))
    rows = [
        ("status", lambda r: r.status.value),
        ("empty km", lambda r: r.metrics.get("empty_km")),
        ("trains", lambda r: r.metrics.get("trains")),
        ("full km", lambda r: r.metrics.get("full_km")),
        ("weight", lambda r: r.metrics.get("weight")),
        ("valid, complete", lambda r: f"{r.metrics.get('valid')}, {r.metrics.get('complete')}"),
        ("rounds", lambda r: len(r.raw.get("rounds", []))),
        ("seconds", lambda r: f"{r.seconds:.1f}"),
    ]
    width = max(len(label) for label, _ in results) + 2
    print(f"rsbench demo: {inst.name} ({inst.timetable.n_trips} trips), greedy vs divide-and-conquer, seed {seed}")
    print(f"  {'':16}" + "".join(f"{label:>{width}}" for label, _ in results))
    for name, get in rows:
        print(f"  {name:16}" + "".join(f"{str(get(r)):>{width}}" for _, r in results))
    return 0 if all(r.status.has_solution for _, r in results) else 1


def instance_and_cycles(preset: str = "paper-190", seed: int = 0) -> int:
    """Generate ``preset``, check it, enumerate its mode-1 cycles and print the statistics."""
    import time

    import numpy as np

    from .formulations.enumerate import enumerate_cycles
    from .instances.checks import unserviceable_trips
    from .instances.generator import generate

    inst = generate(preset, seed=seed)
    tt, g = inst.timetable, inst.meta["generator"]
    bad = unserviceable_trips(inst)
    print(
        f"rsbench demo: {inst.name} seed {seed}: {tt.n_trips} trips, {tt.network.n_stations} stations "
        f"({', '.join(tt.network.codes)}), {tt.days} days; shortest trip {g['min_trip_hours']} h, "
        f"mean {g['mean_trip_hours']} h; unserviceable trips: {len(bad)}"
    )
    t0 = time.perf_counter()
    pool = enumerate_cycles(tt, inst.params, mode=1)
    secs = time.perf_counter() - t0
    n_full = np.asarray(pool.n_full)
    lengths = np.bincount(n_full)
    starts = np.bincount(np.asarray(pool.start), minlength=tt.network.n_stations)
    covered = np.unique(np.asarray(pool.trip_idx)).size
    print(f"  mode-1 cycles: {pool.n_cycles} in {secs:.2f} s ({pool.nbytes / 1e6:.1f} MB); "
          f"trips in some cycle: {covered} of {tt.n_trips}")
    print("  by trips per cycle: " + ", ".join(f"{k}: {int(c)}" for k, c in enumerate(lengths) if c))
    print("  by start station:   " + ", ".join(f"{code}: {int(c)}" for code, c in zip(tt.network.codes, starts)))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rsbench.demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="rsbench-demo", help="folder for the sweep, its records and the report "
                                                              "(default: ./rsbench-demo)")
    parser.add_argument("--workers", type=int, default=2, help="processes for the sweep (default 2)")
    args = parser.parse_args(argv)
    instance_and_cycles()
    side_by_side()
    sweep_and_report(args.out, workers=args.workers)
    return 0


if __name__ == "__main__":
    sys.exit(main())
