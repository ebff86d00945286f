"""Sub-commands ``sweep``, ``report`` and ``appendix``.

``rsbench sweep CONFIG.toml --out RESULTS.jsonl [--workers N] [--scheduler ADDRESS]``
runs a sweep (see :mod:`rsbench.sweep`); ``rsbench report RESULTS.jsonl --out
reports/NAME/`` writes a report (see :mod:`rsbench.report`); ``rsbench
appendix`` checks the paper's appendix on the number of cycles (see
:mod:`rsbench.appendix`).
"""

from __future__ import annotations

import json
import shlex
import sys

from .cli import BadInput

__all__ = ["register"]


#: most local worker processes of ``rsbench sweep --workers``
MAX_WORKERS = 256


def _sweep(args) -> int:
    from .cli import check_outputs, flag_whole
    from .sweep import ConfigError, SweepLockedError, WorkerDiedError, load_config, run_sweep

    flag_whole(args.workers, "--workers", 1, MAX_WORKERS)
    check_outputs({"--out": args.out}, {"config": args.config})
    try:
        only = [n.strip() for n in args.only.split(",") if n.strip()] if args.only else None
        cfg = load_config(args.config, only=only)
    except ConfigError as exc:
        raise BadInput(str(exc)) from None
    check_outputs({"--out": args.out}, [("config", cfg.inputs[0])] + [("instance file", f) for f in cfg.inputs[1:]])
    if args.dry_run:
        for spec in cfg.runs:
            print(json.dumps(spec.to_dict(), sort_keys=True))
        print(f"{len(cfg.runs)} runs", file=sys.stderr)
        return 0
    try:
        s = run_sweep(cfg, args.out, workers=args.workers, scheduler=args.scheduler,
                      progress=not args.no_progress, retry_errors=args.retry_errors)
    except (SweepLockedError, ConfigError) as exc:
        raise BadInput(str(exc)) from None
    except WorkerDiedError as exc:
        print(f"rsbench sweep: {exc}", file=sys.stderr)
        return 1
    print(f"rsbench sweep: {s.total} runs: {s.skipped} already done, {s.ran} ran now ({s.errors} errors, "
          f"{s.unavailable} unavailable) in {s.seconds:.1f} s; {len(s.problems)} corrupt lines skipped; "
          f"results in {args.out}")
    return 0


def _report(args) -> int:
    from pathlib import Path

    from .report import build_report

    if not Path(args.results).exists():
        raise BadInput(f"{args.results}: no such results file")
    parts = ["rsbench", "report", args.results, "--out", args.out] + (["--title", args.title] if args.title else [])
    for n in args.note:
        parts += ["--note", n]
    command = " ".join(shlex.quote(a) for a in parts)
    try:
        readme = build_report(args.results, args.out, title=args.title, command=command, notes=args.note)
    except ValueError as exc:
        raise BadInput(str(exc)) from None
    print(f"rsbench report: wrote {readme}")
    return 0


#: ranges of the appendix flags: enumerated sizes, timetables per size, hours, trips per station of the
#: estimate (its exact binomial sum grows with the square of n/m)
MAX_APPENDIX_SIZE = 5000
MAX_APPENDIX_SEEDS = 100
HOURS_RANGE = (0.01, 1e5)
MAX_TRIPS_PER_STATION = 1000


def _sizes(text: str) -> list[int]:
    try:
        out = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise BadInput(f"--sizes: expected comma-separated whole numbers, got {text!r}") from None
    if any(not 2 <= n <= MAX_APPENDIX_SIZE for n in out):
        raise BadInput(f"--sizes: every size must be 2..{MAX_APPENDIX_SIZE}, got {text!r}")
    return out


def _appendix(args) -> int:
    from .appendix import appendix_report
    from .cli import flag_seconds, flag_whole
    from .sources import MAX_SEED

    flag_whole(args.stations, "--stations", 1, 13)
    flag_whole(args.trips, "--trips", 1, MAX_TRIPS_PER_STATION * args.stations)
    flag_whole(args.seed, "--seed", 0, MAX_SEED)
    flag_whole(args.seeds, "--seeds", 1, MAX_APPENDIX_SEEDS)
    flag_whole(args.max_cycles, "--max-cycles", 1)
    flag_seconds(args.max_seconds, "--max-seconds")
    lo, hi = HOURS_RANGE
    for flag in ("active_hours", "trip_hours", "horizon_hours", "min_trip_hours"):
        v = getattr(args, flag)
        if not lo <= v <= hi:  # also refuses nan
            raise BadInput(f"--{flag.replace('_', '-')}: expected hours in {lo:g}..{hi:g}, got {v!r}")
    sizes = [] if args.no_enumerate else _sizes(args.sizes)
    try:
        rep = appendix_report(args.trips, args.stations, args.active_hours, args.trip_hours, args.horizon_hours,
                              args.min_trip_hours, sizes=sizes, seed=args.seed, n_seeds=args.seeds, mode=args.mode,
                              max_seconds=args.max_seconds, max_cycles=args.max_cycles)
    except ValueError as exc:
        raise BadInput(str(exc)) from None
    print(json.dumps(rep.to_dict(), indent=2) if args.json else rep.to_text())
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="run a sweep of methods over instances; append one record per run")
    p.add_argument("config", help="TOML sweep config")
    p.add_argument("--out", required=True, help="results file (JSONL); resumed if it exists")
    p.add_argument("--workers", type=int, default=1, help="local worker processes (default 1)")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address, e.g. tcp://host:8786")
    p.add_argument("--only", default=None, help="comma-separated block names: run only those [[runs]] blocks")
    p.add_argument("--retry-errors", action="store_true", help="run again the runs recorded as errors")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--dry-run", action="store_true", help="print the expanded runs and exit")
    p.set_defaults(func=_sweep)

    p = subparsers.add_parser("report", help="write a README.md with figures and tables from sweep results")
    p.add_argument("results", help="results file (JSONL) from rsbench sweep")
    p.add_argument("--out", required=True, help="output folder, e.g. reports/NAME/")
    p.add_argument("--title", default=None)
    p.add_argument("--note", action="append", default=[], metavar="TEXT",
                   help="a paragraph under the title (repeatable), e.g. how the records were made")
    p.set_defaults(func=_report)

    p = subparsers.add_parser("appendix", help="the paper's appendix: cycle-count estimate, bound, enumerated growth")
    p.add_argument("--trips", type=int, default=190, help="n (default 190)")
    p.add_argument("--stations", type=int, default=5, help="m (default 5)")
    p.add_argument("--active-hours", type=float, default=30.0, help="T', active hours (default 30)")
    p.add_argument("--trip-hours", type=float, default=3.0, help="t', mean trip hours (default 3)")
    p.add_argument("--horizon-hours", type=float, default=48.0, help="T, horizon hours of the bound (default 48)")
    p.add_argument("--min-trip-hours", type=float, default=1.1, help="t, shortest trip hours of the bound (default 1.1)")
    p.add_argument("--sizes", default="10,20,30,40,60,80,100,130,160,190,250,320,400,500",
                   help="trip counts to enumerate on generate_sized timetables (comma-separated)")
    p.add_argument("--seed", type=int, default=0, help="first generator seed (default 0)")
    p.add_argument("--seeds", type=int, default=1, help="timetables per size: seeds seed..seed+N-1 (default 1)")
    p.add_argument("--mode", type=int, default=1, choices=(1, 2), help="enumeration mode (default 1)")
    p.add_argument("--max-seconds", type=float, default=30.0, help="enumeration budget per size (default 30)")
    p.add_argument("--max-cycles", type=int, default=5_000_000, help="enumeration budget per size (default 5e6)")
    p.add_argument("--no-enumerate", action="store_true", help="only the estimate and the bound")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_appendix)
