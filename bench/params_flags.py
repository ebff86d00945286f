"""Command-line flags for the planning parameters, shared by ``import-gtfs`` and ``generate``.

``--maintenance-rule once|interval``, ``--maintenance-stations A,B`` (the
first is ``maintenance_station``), ``--maintenance-station A`` (one
station), ``--l-max-km N`` and ``--maintenance-minutes N``; what is not
given keeps the command's default (README "Problem semantics").
"""

from __future__ import annotations

import argparse

__all__ = ["add_params_flags", "params_from_flags"]


def add_params_flags(p: argparse.ArgumentParser, default_station: str) -> None:
    """Add the parameter flags to a sub-command's parser."""
    from .instances.model import MAINTENANCE_RULES

    g = p.add_argument_group("planning parameters (README: Problem semantics)")
    g.add_argument("--maintenance-station", metavar="CODE", help=f"the one maintenance station (default {default_station})")
    g.add_argument(
        "--maintenance-stations",
        metavar="CODES",
        help="comma-separated maintenance stations; maintenance may happen at any of them",
    )
    g.add_argument(
        "--maintenance-rule",
        choices=MAINTENANCE_RULES,
        help="once: one maintenance stop and l_max km per cycle (default); "
        "interval: at most l_max km between consecutive maintenance stops",
    )
    g.add_argument("--l-max-km", type=int, metavar="KM", help="distance limit in km (default 4000)")
    g.add_argument("--maintenance-minutes", type=int, metavar="MIN", help="minimum maintenance stop (default 120)")


def params_from_flags(args: argparse.Namespace, base):
    """``base`` (a Params) with the flags that were given; ``BadInput`` naming the flag."""
    from .cli import BadInput
    from .instances.errors import InstanceError

    changes = {}
    if args.maintenance_stations is not None:
        codes = tuple(c.strip().upper() for c in args.maintenance_stations.split(",") if c.strip())
        if not codes:
            raise BadInput("--maintenance-stations: expected comma-separated station codes")
        if args.maintenance_station is not None and args.maintenance_station.strip().upper() != codes[0]:
            raise BadInput(
                f"--maintenance-station {args.maintenance_station} differs from the first of --maintenance-stations "
                f"({codes[0]}); give one of the two"
            )
        changes["maintenance_stations"] = codes
    elif args.maintenance_station is not None:
        changes["maintenance_station"] = args.maintenance_station.strip().upper()
    for flag, name in (("maintenance_rule", "maintenance_rule"), ("l_max_km", "l_max_km"),
                       ("maintenance_minutes", "maintenance_minutes")):
        value = getattr(args, flag)
        if value is not None:
            changes[name] = value
    try:
        return base.replace(**changes)
    except InstanceError as exc:
        flag = str(exc).split(":", 1)[0].replace("params.", "--").replace("_", "-")
        raise BadInput(f"{flag}: {str(exc).split(':', 1)[1].strip()}") from None
