"""``rsbench import-gtfs``: build an instance from the hub legs of a GTFS feed.

Example::

    rsbench import-gtfs ../shared/data/gtfs/db-fv-2019 --hubs KOE,MUC,BER,FRA,HAM \\
        --dates 2019-05-14,2019-05-15 --out db-2019.json
    rsbench import-gtfs ../shared/data/gtfs/db-fv-2019 --hubs KOE,MUC,BER,FRA,HAM \\
        --dates 2019-05-14..2019-05-20 --maintenance-rule interval \\
        --maintenance-stations HAM,MUC --out db-2019-7d.json

The import report (stops mapped, legs per service date, drops by reason) is
printed to stderr, or written as JSON with ``--report FILE``. On bad input the
command exits 2 and writes nothing.
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["register", "run"]


def _stop_map(items: list[str]) -> dict[str, str]:
    from .cli import BadInput

    out = {}
    for item in items or ():
        sid, sep, code = item.partition("=")
        if not sep or not sid.strip():
            raise BadInput(f"--stop-map: expected STOP_ID=HUB (or STOP_ID= to exclude a stop), got {item!r}")
        out[sid.strip()] = code.strip().upper()
    return out


def _feed_files(feed: str) -> list[tuple[str, str]]:
    from pathlib import Path

    folder = Path(feed)
    return [("feed file", str(p)) for p in sorted(folder.iterdir())] if folder.is_dir() else []


def run(args: argparse.Namespace) -> int:
    from .cli import check_outputs
    from .instances.gtfs import import_gtfs
    from .instances.io import atomic_write_text, save_instance
    from .instances.model import Params
    from .params_flags import params_from_flags

    check_outputs({"--out": args.out, "--report": args.report}, _feed_files(args.feed))
    params = params_from_flags(args, Params())
    inst, report = import_gtfs(
        args.feed,
        args.hubs,
        args.dates,
        params=params,
        name=args.name,
        stop_map=_stop_map(args.stop_map),
        use_eva=not args.no_eva,
        use_names=not args.no_names,
        include_previous_day=not args.no_previous_day,
    )
    save_instance(inst, args.out)
    if args.report:
        atomic_write_text(args.report, json.dumps(report.to_dict(), indent=1) + "\n")
    if not args.quiet:
        print(report.summary(), file=sys.stderr)
        print(f"wrote {args.out}: {inst.timetable.n_trips} trips, {inst.timetable.days} days", file=sys.stderr)
    return 0


def register(subparsers) -> None:
    from .params_flags import add_params_flags

    p = subparsers.add_parser(
        "import-gtfs",
        help="build an instance from the legs between hub calls of a GTFS feed",
        description=__doc__.splitlines()[0],
    )
    p.add_argument("feed", metavar="FEED_DIR", help="folder with the GTFS .txt files")
    p.add_argument("--hubs", default="KOE,MUC,BER,FRA,HAM", help="hub codes of the built-in matrix (default: %(default)s)")
    p.add_argument(
        "--dates",
        required=True,
        help="consecutive service dates, YYYY-MM-DD or YYYYMMDD, comma-separated, or a range FIRST..LAST",
    )
    p.add_argument("--out", required=True, metavar="FILE", help="instance JSON to write")
    p.add_argument("--name", help="instance name (default gtfs-<feed>-<first date>-<N>d)")
    p.add_argument("--report", metavar="FILE", help="also write the import report as JSON")
    p.add_argument(
        "--stop-map",
        action="append",
        metavar="STOP_ID=HUB",
        help="map a stop to a hub (repeatable); STOP_ID= excludes a stop",
    )
    p.add_argument("--no-eva", action="store_true", help="do not map stops by the built-in EVA numbers")
    p.add_argument("--no-names", action="store_true", help="do not map stops by the name rule")
    p.add_argument(
        "--no-previous-day",
        action="store_true",
        help="ignore the after-midnight legs of trips of the day before the first date",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="do not print the report")
    add_params_flags(p, "HAM")
    p.set_defaults(func=run)
