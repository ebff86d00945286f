"""``rsbench pareto``: the fleet-size frontier, the least empty km for every number of trains.

Examples::

    rsbench pareto sized-24.json
    rsbench pareto sized-24.json --solver scip --time-limit 60 --out frontier.json
    rsbench pareto p.pool.json            # over a stored pool only (rsbench export --pool)

``SOURCE`` is an instance JSON file, whose full mode-2 pool is enumerated
(``--max-cycles``, ``--max-seconds``; every feasible cycle is in it, so
each proven point is the instance's optimum), or a pool file, whose cycles
are used as they are (the frontier is the pool's only: no point is marked
proven for the instance). For each fleet size m from the minimum fleet to
the fleet of the empty-km optimum, the partitioning ILP with the row
``sum_j x_j = m`` gives the least empty km (:mod:`rsbench.solvers.pareto`);
each point is proven optimal or shows its bound and gap, every plan is judged
by the validator, and the output says whether the frontier is monotone.
``--time-limit`` is per ILP solve. ``--out`` writes the frontier with every
point's plan as JSON (atomically; never over the source).

Exit status: 0 every point proven optimal for the instance and valid; 1 not
(a point at a limit, a pool file, a budget that stopped the enumeration, no
complete plan); 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys

__all__ = ["register", "run_pareto", "frontier_table"]


def frontier_table(frontier, instance) -> str:
    """The readable frontier the command prints."""
    tt = instance.timetable
    what = ("full mode-2 pool (every feasible cycle: the instance's frontier)" if frontier.scope == "instance"
            else "the given pool only (not proven for the instance)")
    lines = [f"instance   {instance.name} ({tt.n_trips} trips, {instance.network.n_stations} stations, "
             f"{tt.days} days)",
             f"pool       {frontier.pool_size} cycles, {what}",
             f"solver     {frontier.version}; row sum_j x_j = m (exactly m trains)"]
    ends = frontier.ends
    fleet, km = ends["min-fleet"], ends["min-km"]
    lines.append(f"ends       min fleet: {fleet['status']}"
                 + (f" {fleet['trains']} trains" if fleet["trains"] is not None else "")
                 + f"; min km: {km['status']}"
                 + (f" {km['empty_km']} km with {km['trains']} trains" if km["trains"] is not None else ""))
    if not frontier.points:
        infeasible = "infeasible" in (ends["min-fleet"]["status"], ends["min-km"]["status"])
        lines.append("no frontier: " + ("no complete plan exists over the pool" if infeasible
                                        else "an end found no plan within the limits"))
        return "\n".join(lines)
    lines.append(f"{'trains':>7} {'empty km':>9} {'bound':>9} {'gap':>8}  {'status':<10} {'proven':<6} "
                 f"{'pareto':<6} {'seconds':>8}")
    for p in frontier.points:
        km = "-" if p.empty_km is None else f"{p.empty_km}"
        bound = "-" if p.bound is None else f"{p.bound:g}"
        gap = "-" if p.gap is None else f"{p.gap:.2%}"
        pareto = "-" if p.empty_km is None else ("no" if p.dominated else "yes")
        lines.append(f"{p.trains:>7} {km:>9} {bound:>9} {gap:>8}  {p.status:<10} {'yes' if p.proven else 'no':<6} "
                     f"{pareto:<6} {p.seconds:>8.2f}")
    lines.append(frontier.monotone_text())
    lines.append("complete:  every point proven optimal" if frontier.complete else
                 "complete:  no (" + ("over the given pool only" if frontier.scope == "pool"
                                      else "some point not proven optimal") + ")")
    lines.append(f"time       {frontier.seconds:.2f} s")
    return "\n".join(lines)


def run_pareto(args: argparse.Namespace) -> int:
    from .cli import BadInput, check_outputs, flag_seconds, flag_whole
    from .cmd_export import _is_pool_file
    from .formulations.enumerate import EnumerationBudgetError
    from .formulations.pool_file import load_pool
    from .instances.files import atomic_write_text
    from .instances.io import load_instance
    from .solvers.pareto import ParetoOptions, fleet_frontier, mode2_pool
    from .sources import MAX_SEED

    flag_seconds(args.time_limit, "--time-limit")
    flag_whole(args.max_cycles, "--max-cycles", 1)
    flag_seconds(args.max_seconds, "--max-seconds")
    flag_whole(args.threads, "--threads", 1)
    flag_whole(args.seed, "--seed", 0, MAX_SEED)
    try:
        opts = ParetoOptions(solver=args.solver, time_limit=args.time_limit, threads=args.threads,
                             max_cycles=args.max_cycles, max_seconds=args.max_seconds, seed=args.seed)
    except ValueError as exc:
        raise BadInput(str(exc)) from None
    check_outputs({"--out": args.out}, {"source": args.source})
    if _is_pool_file(args.source):
        pf = load_pool(args.source)
        inst, pool, scope = pf.instance, pf.pool, "pool"
    else:
        inst = load_instance(args.source)
        try:
            pool = mode2_pool(inst, opts.max_cycles, opts.max_seconds)
        except EnumerationBudgetError as exc:
            print(f"rsbench pareto: the full mode-2 enumeration stopped: {exc}; no frontier (raise --max-cycles / "
                  f"--max-seconds, or give a pool file for a frontier over that pool only)", file=sys.stderr)
            return 1
        scope = "instance"
    frontier = fleet_frontier(inst, pool, scope=scope, options=opts)
    if args.out:
        obj = {"format": "rsbench-frontier", "version": 1, "instance": inst.name, "source": str(args.source),
               **frontier.to_dict(plans=True, name=inst.name)}
        atomic_write_text(args.out, json.dumps(obj, indent=1) + "\n")
    if args.json:
        json.dump(frontier.to_dict(plans=False), sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(frontier_table(frontier, inst))
        if args.out:
            print(f"wrote      {args.out}")
    return 0 if frontier.complete else 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "pareto",
        help="the fleet-size frontier: least empty km for every number of trains (proven, validated)",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n\n".join(__doc__.split("\n\n")[1:]),
    )
    p.add_argument("source", help="instance JSON file, or a pool file (rsbench-pool)")
    p.add_argument("--solver", default="highs", help="highs (default) | scip | cpsat")
    p.add_argument("--time-limit", dest="time_limit", type=float, help="seconds per ILP solve (default: none)")
    p.add_argument("--threads", type=int, help="solver threads (CP-SAT: one worker by default)")
    p.add_argument("--max-cycles", dest="max_cycles", type=int, default=2_000_000,
                   help="mode-2 enumeration budget in cycles (default 2,000,000)")
    p.add_argument("--max-seconds", dest="max_seconds", type=float, default=120.0,
                   help="mode-2 enumeration budget in seconds (default 120)")
    p.add_argument("--seed", type=int, default=0, help="the solvers' seed (default 0)")
    p.add_argument("--out", help="write the frontier and every point's plan here (JSON)")
    p.add_argument("--json", action="store_true", help="print the frontier as JSON (without plans)")
    p.set_defaults(func=run_pareto)
