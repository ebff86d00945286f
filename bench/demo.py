"""``make demo``: the main job on the built-in default instance (grown by later issues)."""

from __future__ import annotations

import sys


def sweep_and_report(root=None, workers: int = 2) -> int:
    """The demo sweep (``reports/demo/sweep.toml``) run afresh, then its report in ``reports/demo/``."""
    from pathlib import Path

    from .report import build_report
    from .sweep import load_config, run_sweep

    root = Path(root) if root else Path(__file__).resolve().parent.parent
    out = root / "reports" / "demo"
    results = out / "results.jsonl"
    results.unlink(missing_ok=True)  # a demo shows this code's numbers, not a resumed old run
    cfg = load_config(out / "sweep.toml")
    print(f"rsbench demo: sweep of {len(cfg.runs)} runs ({workers} workers) -> {results}", flush=True)
    s = run_sweep(cfg, results, workers=workers)
    readme = build_report(results, out, title="rsbench demo report",
                          command=f"rsbench sweep reports/demo/sweep.toml --out {results.relative_to(root)} "
                                  f"--workers {workers} && rsbench report {results.relative_to(root)} "
                                  f"--out reports/demo/")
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


def main() -> int:
    instance_and_cycles()
    side_by_side()
    sweep_and_report()
    return 0


if __name__ == "__main__":
    sys.exit(main())
