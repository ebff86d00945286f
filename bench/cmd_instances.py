"""``rsbench generate``, ``validate`` and ``convert``: make instances, judge plans.

Examples::

    rsbench generate --preset paper-190 --seed 0 --out paper-190.json
    rsbench generate --trips 400 --stations 8 --seed 1 --days 2 --out sized.json
    rsbench generate --trips 800 --stations 5 --days 7 --maintenance-rule interval \\
        --maintenance-stations HAM,MUC --out week.json
    rsbench validate paper-190.json plan.json          # exit 0 valid, 1 invalid
    rsbench validate paper-190.json plan.json --json   # one JSON object
    rsbench convert paper-190.json --out trips.csv     # trips as CSV
    rsbench convert trips.csv --stations KOE,MUC,BER,FRA,HAM --days 2 --out inst.json

An instance FILE is JSON (the rsbench instance format) or, with a ``.csv``
suffix, a trips CSV on the built-in hubs given by ``--stations`` over
``--days`` days with paper-default parameters.

Exit status 2 on bad input (bad arguments, unreadable or malformed files, an
instance with a trip that no cycle can service, an output that is the input,
a folder that cannot be written); the message names the file, line or
field, and nothing is written (every output goes through a temporary file
and a rename, so an existing output file stays untouched).

Ranges of the flags: ``--trips`` 2..10,000,000, ``--stations`` 2..13,
``--days`` 1..3660 (ten years; :mod:`rsbench.sources`), ``--seed`` 0..2**63-1.

``validate`` compares the plan's ``instance`` field with the instance's
name and *warns* on stderr when they differ (``"instance_mismatch"`` in the
``--json`` output); the exit status stays that of the validator, since a
name is a label (a CSV instance is named after its file) and the validator
judges the plan against the trips themselves.
"""

from __future__ import annotations

import argparse
import json
import sys

from .sources import MAX_DAYS, MAX_SEED, MAX_TRIPS

__all__ = ["register", "add_csv_options", "run_generate", "run_validate", "run_convert", "load_checked_instance"]


def _load(path: str, stations: str | None, days: int | None, *, check: bool):
    from .cli import BadInput, flag_whole
    from .instances.io import load_instance_file

    flag_whole(days, "--days", 1, MAX_DAYS)
    if str(path).lower().endswith(".csv") and (not stations or days is None):
        raise BadInput(f"{path}: a trips CSV needs --stations CODES and --days D")
    if not str(path).lower().endswith(".csv") and (stations or days is not None):
        raise BadInput("--stations/--days: only for a trips CSV (a JSON instance carries its network and days)")
    return load_instance_file(path, stations, days, check=check)


def load_checked_instance(path: str, stations: str | None = None, days: int | None = None):
    """:func:`rsbench.instances.io.load_instance_file` with the command line's messages for bad flags."""
    return _load(path, stations, days, check=True)


def run_generate(args: argparse.Namespace) -> int:
    from .cli import BadInput, flag_whole
    from .instances.generator import PRESETS, generate, generate_sized
    from .instances.io import save_instance

    sized = args.trips is not None or args.stations is not None
    if args.preset and sized:
        raise BadInput("generate: give either --preset or --trips with --stations, not both")
    flag_whole(args.seed, "--seed", 0, MAX_SEED)
    if sized:
        if args.trips is None or args.stations is None:
            raise BadInput("generate: --trips and --stations go together; expected both")
        flag_whole(args.trips, "--trips", 2, MAX_TRIPS)
        flag_whole(args.stations, "--stations", 2, 13)
        days = 2 if args.days is None else flag_whole(args.days, "--days", 1, MAX_DAYS)
        from .instances.generator import sized_params
        from .params_flags import params_from_flags

        params = params_from_flags(args, sized_params(args.stations))
        inst = generate_sized(args.trips, args.stations, seed=args.seed, days=days, params=params)
    else:
        if any(getattr(args, f) is not None for f in PARAM_FLAGS):
            raise BadInput("--maintenance-*/--l-max-km: only with --trips/--stations (a preset fixes its parameters)")
        preset = args.preset or "paper-190"
        if preset not in PRESETS:
            raise BadInput(f"--preset: unknown preset {preset!r}; expected one of {', '.join(PRESETS)}")
        if args.days is not None:
            raise BadInput("--days: only with --trips/--stations (a preset fixes its days)")
        inst = generate(preset, seed=args.seed)
    save_instance(inst, args.out)
    if not args.quiet:
        g = inst.meta.get("generator", {})
        tt = inst.timetable
        print(
            f"wrote {args.out}: {inst.name}, {tt.n_trips} trips, {tt.network.n_stations} stations, "
            f"{tt.days} days, shortest trip {g.get('min_trip_hours')} h, mean {g.get('mean_trip_hours')} h",
            file=sys.stderr,
        )
    return 0


def run_validate(args: argparse.Namespace) -> int:
    from .formulations.plan import Plan
    from .formulations.validate import validate

    inst = load_checked_instance(args.instance, args.stations, args.days)
    plan = Plan.load(args.plan)
    rep = validate(plan, inst.timetable, inst.params)
    made_for = plan.meta.get("instance")
    mismatch = bool(made_for) and made_for != inst.name
    if mismatch:
        print(f"rsbench validate: warning: {args.plan} was made for instance {made_for!r}, "
              f"{args.instance} is {inst.name!r}", file=sys.stderr)
    if args.json:
        obj = {"instance": args.instance, "plan": args.plan, "n_trips": inst.timetable.n_trips,
               "instance_mismatch": {"plan": made_for, "instance": inst.name} if mismatch else None}
        obj.update(rep.to_json())
        print(json.dumps(obj))
    else:
        status = "valid" if rep.valid else "INVALID"
        if rep.complete:
            cover = "complete"
        elif rep.missing_trips:
            cover = f"{len(rep.missing_trips)} of {inst.timetable.n_trips} trip(s) not covered"
        else:
            cover = "every trip covered"
        print(
            f"{status} ({cover}): trains {rep.trains}, full km {rep.full_km}, empty km {rep.empty_km}, "
            f"weight {rep.weight}"
        )
        for v in rep.violations:
            print(f"  {v}")
    return 0 if rep.valid else 1


def run_convert(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .cli import check_outputs
    from .instances.io import save_instance, write_trips_csv

    check_outputs({"--out": args.out}, {"input": args.input})
    inst = load_checked_instance(args.input, args.stations, args.days)
    if Path(args.out).suffix.lower() == ".csv":
        write_trips_csv(inst.timetable, args.out)
    else:
        save_instance(inst, args.out)
    return 0


def add_csv_options(p) -> None:
    p.add_argument("--stations", metavar="CODES", help="for a trips CSV: comma-separated built-in hub codes")
    p.add_argument("--days", type=int, metavar="D", help="for a trips CSV: planning period in days")


#: the parameter flags of ``generate`` (argparse destinations)
PARAM_FLAGS = ("maintenance_station", "maintenance_stations", "maintenance_rule", "l_max_km", "maintenance_minutes")


def register(subparsers) -> None:
    from .params_flags import add_params_flags

    p = subparsers.add_parser(
        "generate",
        help="generate a seeded instance (a preset or a size)",
        description="Generate a seeded instance: --preset NAME, or --trips N --stations K [--days D].",
    )
    p.add_argument("--preset", help="named preset (default paper-190 when no size is given)")
    p.add_argument("--trips", type=int, metavar="N", help="number of trips (>= 2)")
    p.add_argument("--stations", type=int, metavar="K", help="number of hubs, 2..13 (the first K of the 13 hubs)")
    p.add_argument("--days", type=int, metavar="D", help="planning period in days for a sized instance (default 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    p.add_argument("--out", required=True, metavar="FILE", help="instance JSON to write (atomically)")
    p.add_argument("--quiet", action="store_true", help="print nothing on success")
    add_params_flags(p, "HAM, or KOE below 5 stations")
    p.set_defaults(func=run_generate)

    v = subparsers.add_parser(
        "validate",
        help="check a plan against an instance (exit 0 valid, 1 invalid, 2 bad input)",
        description="Check every cycle rule and the coverage of a plan; print the metrics or every violation.",
    )
    v.add_argument("instance", metavar="FILE", help="instance JSON")
    v.add_argument("plan", metavar="PLAN", help="plan JSON (rsbench-plan)")
    v.add_argument("--json", action="store_true", help="print one JSON object")
    add_csv_options(v)
    v.set_defaults(func=run_validate)

    c = subparsers.add_parser(
        "convert",
        help="convert an instance between JSON and trips CSV (checked; exit 2 on bad input)",
        description="Read an instance (JSON, or trips CSV with --stations/--days), check it, write JSON or CSV by suffix.",
    )
    c.add_argument("input", metavar="FILE", help="instance JSON or trips CSV")
    c.add_argument("--out", required=True, metavar="FILE", help="output, .json or .csv (written atomically)")
    add_csv_options(c)
    c.set_defaults(func=run_convert)
