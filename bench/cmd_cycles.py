"""``rsbench cycles``: enumerate every cycle of an instance and print statistics.

Examples::

    rsbench cycles paper-190.json --mode 1
    rsbench cycles paper-190.json --mode 2 --max-seconds 60 --progress
    rsbench cycles paper-190.json --json

Prints the number of cycles, their distribution by number of scheduled trips
and by start station, the enumeration seconds (``jit_seconds``, loading or
compiling the numba kernels first, apart) and the pool size in MB; ``--json``
prints the same as one JSON object on stdout.

Memory: the enumeration needs about :data:`BYTES_PER_CYCLE` bytes per cycle
at its peak (buffers that double as they fill, then the pool; measured
171-179 bytes per cycle in modes 1 and 2 on generated timetables of 60-5,000
trips). Without ``--max-cycles`` the budget is the number of cycles that fit
in ``--max-memory-gb`` (default: a quarter of the memory available now,
at most :data:`DEFAULT_MAX_GB` GiB), said on stderr; past it the command
stops with exit 1 instead of exhausting the machine. ``--progress`` (the
default when stderr is a terminal) shows a bar of the first legs done.

Exit status: 0 done; 1 a budget (``--max-cycles``, the memory budget,
``--max-seconds``) was exceeded (the message says how many cycles were
found by then); 2 bad input (unreadable or malformed instance file, bad
arguments).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

__all__ = ["register", "run_cycles", "pool_stats", "memory_budget", "BYTES_PER_CYCLE", "DEFAULT_MAX_GB"]

#: peak bytes per enumerated cycle (measured at most 179, with room for the buffers' doubling)
BYTES_PER_CYCLE = 256
#: largest default memory budget of the enumeration, GiB
DEFAULT_MAX_GB = 2.0


def _available_bytes() -> int | None:
    """``MemAvailable`` of /proc/meminfo (or free physical pages elsewhere), in bytes."""
    import os

    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def memory_budget(max_memory_gb: float | None = None) -> tuple[int, float]:
    """``(max_cycles, GiB)``: the cycles that fit in ``max_memory_gb`` GiB (default: see the module docstring)."""
    if max_memory_gb is None:
        avail = _available_bytes()
        max_memory_gb = DEFAULT_MAX_GB if avail is None else min(DEFAULT_MAX_GB, avail / 4 / 2**30)
    return max(1, int(max_memory_gb * 2**30) // BYTES_PER_CYCLE), max_memory_gb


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
    from .cli import flag_seconds, flag_whole
    from .formulations.enumerate import EnumerationBudgetError, enumerate_cycles, warm_up
    from .instances.io import load_instance

    flag_whole(args.max_cycles, "--max-cycles", 1)
    flag_seconds(args.max_seconds, "--max-seconds")
    flag_seconds(args.max_memory_gb, "--max-memory-gb")
    inst = load_instance(args.file)
    max_cycles, hint = args.max_cycles, ""
    if max_cycles is None or args.max_memory_gb is not None:
        by_memory, gb = memory_budget(args.max_memory_gb)
        if max_cycles is None or by_memory < max_cycles:
            max_cycles = by_memory
            hint = (f" (the memory budget: {gb:.3g} GiB at {BYTES_PER_CYCLE} bytes per cycle; "
                    "change it with --max-memory-gb or --max-cycles)")
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    jit_seconds = warm_up((inst.params.maintenance_rule,))
    t0 = time.perf_counter()
    try:
        pool = enumerate_cycles(
            inst.timetable,
            inst.params,
            args.mode,
            max_cycles=max_cycles,
            max_seconds=args.max_seconds,
            progress=progress,
        )
    except EnumerationBudgetError as exc:
        if args.json:
            print(json.dumps({"instance": inst.name, "mode": args.mode, "error": str(exc), "found": exc.found}))
        by_count = max_cycles is not None and exc.found > max_cycles  # not the seconds budget
        print(f"rsbench cycles: {exc}{hint if by_count else ''}", file=sys.stderr)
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
    p.add_argument("--max-cycles", type=int, default=None, metavar="N",
                   help="stop with exit 1 after more than N cycles (default: what fits in --max-memory-gb)")
    p.add_argument("--max-memory-gb", type=float, default=None, metavar="G",
                   help=f"memory budget in GiB (default: a quarter of the available memory, at most {DEFAULT_MAX_GB:g})")
    p.add_argument("--max-seconds", type=float, default=None, metavar="S", help="stop with exit 1 after S seconds")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bar on stderr (default: when stderr is a terminal)")
    p.set_defaults(func=run_cycles)
