"""``rsbench cycles``: enumerate every cycle of an instance and print statistics.

Examples::

    rsbench cycles paper-190.json --mode 1
    rsbench cycles paper-190.json --mode 2 --max-seconds 60 --progress
    rsbench cycles paper-190.json --json

Prints the number of cycles, their distribution by number of scheduled trips
and by start station, the enumeration seconds (``jit_seconds``, loading or
compiling the numba kernels first, apart) and the pool size in MB; ``--json``
prints the same as one JSON object on stdout.

Exit status: 0 done; 1 a budget (``--max-cycles``, ``--max-seconds``) was
exceeded (the message says how many cycles were found by then); 2 bad input
(unreadable or malformed instance file, bad arguments).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

__all__ = ["register", "run_cycles", "pool_stats"]


def pool_stats(pool) -> dict:
    """Counts of a pool by number of scheduled trips and by start station."""
    import numpy as np

    codes = pool.timetable.network.codes
    by_trips = np.bincount(pool.n_full, minlength=1) if len(pool) else np.zeros(1, dtype=np.int64)
    by_start = np.bincount(pool.start.astype(np.int64), minlength=len(codes))
    n_empty = np.diff(pool.leg_ptr) - pool.n_full
    return {
        "cycles": int(len(pool)),
        "by_trips": {str(k): int(v) for k, v in enumerate(by_trips) if v},
        "by_start": {codes[k]: int(v) for k, v in enumerate(by_start)},
        "with_empty_legs": int(np.count_nonzero(n_empty)),
        "pool_mb": round(pool.nbytes / 1e6, 3),
    }


def run_cycles(args: argparse.Namespace) -> int:
    from .cli import BadInput
    from .formulations.enumerate import EnumerationBudgetError, enumerate_cycles, warm_up
    from .instances.io import load_instance

    if args.max_cycles is not None and args.max_cycles < 1:
        raise BadInput(f"--max-cycles: expected a whole number >= 1, got {args.max_cycles}")
    if args.max_seconds is not None and not args.max_seconds > 0:
        raise BadInput(f"--max-seconds: expected a positive number, got {args.max_seconds}")
    inst = load_instance(args.file)
    jit_seconds = warm_up((inst.params.maintenance_rule,))
    t0 = time.perf_counter()
    try:
        pool = enumerate_cycles(
            inst.timetable,
            inst.params,
            args.mode,
            max_cycles=args.max_cycles,
            max_seconds=args.max_seconds,
            progress=args.progress,
        )
    except EnumerationBudgetError as exc:
        if args.json:
            print(json.dumps({"instance": inst.name, "mode": args.mode, "error": str(exc), "found": exc.found}))
        print(f"rsbench cycles: {exc}", file=sys.stderr)
        return 1
    seconds = time.perf_counter() - t0
    out = {"instance": inst.name, "mode": args.mode, "trips": inst.timetable.n_trips}
    out.update(pool_stats(pool))
    out["seconds"] = round(seconds, 4)
    out["jit_seconds"] = round(jit_seconds, 4)
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"{inst.name}: {out['cycles']} cycles in mode {args.mode} ({out['trips']} trips)")
    print("  by number of trips: " + ", ".join(f"{k}: {v}" for k, v in out["by_trips"].items()))
    print("  by start station:   " + ", ".join(f"{k}: {v}" for k, v in out["by_start"].items()))
    if args.mode == 2:
        print(f"  with empty legs:    {out['with_empty_legs']}")
    print(f"  {seconds:.3f} s (plus {jit_seconds:.2f} s loading the compiled code), pool {out['pool_mb']:.1f} MB")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "cycles",
        help="enumerate every cycle of an instance and print statistics",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("file", metavar="FILE", help="instance JSON file")
    p.add_argument("--mode", type=int, choices=(1, 2), default=1, help="1: trips only; 2: with empty legs (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--max-cycles", type=int, default=None, metavar="N", help="stop with exit 1 after more than N cycles")
    p.add_argument("--max-seconds", type=float, default=None, metavar="S", help="stop with exit 1 after S seconds")
    p.add_argument("--progress", action="store_true", help="progress bar on stderr")
    p.set_defaults(func=run_cycles)
