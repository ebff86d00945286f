"""``rsbench solve``: plan an instance with one method, validate, write plan and record.

Examples::

    rsbench solve paper-190.json --method greedy --out plan.json
    rsbench solve paper-190.json --method dnc --k 20 --subgraph-solver exact-clique --seed 1
    rsbench solve paper-190.json --method ilp-highs --time-limit 60 --json
    rsbench solve paper-190.json --method dnc --subgraph-solver qaoa-p1 --solver-option shots=2000
    rsbench solve paper-190.json --method dnc --subgraph-solver qaoa-iqm --solver-option backend=iqm
    rsbench solve paper-190.json --method colgen --option gap=0 --option max_columns=500

``--time-limit`` is the wall-clock limit of the whole run for every method.
``--option KEY=VALUE`` sets any option of the method and
``--solver-option KEY=VALUE`` one of the divide-and-conquer subgraph solver
(both repeatable; the value is typed from the option's declared type, and an
unknown key is refused with the valid ones listed).

The plan goes to ``--out`` (atomic write) and the run record next to it
(``plan.json`` -> ``plan.record.json``): the Result summary with the
validator's figures, the options, the instance name, the round log, package
versions, machine and commit. Without ``--out`` nothing is written.

Exit status: 0 a complete, valid plan; 1 the method returned no valid
complete plan (error, limit without plan, unavailable); 2 bad input
(unknown method or solver names list the valid ones; an option the method
does not take; k < 1, a negative threshold, ...; a malformed instance or
one with trips no cycle can service, named).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["register", "run_solve", "record_path"]

#: CLI flag -> method option
_FLAG_OPTIONS = {
    "subgraph_solver": "subgraph_solver",
    "select": "select",
    "k": "k",
    "threshold": "threshold",
    "time_limit": "time_limit",
    "max_cycles": "max_cycles",
}


def record_path(plan_path: str | Path) -> Path:
    """``plan.json`` -> ``plan.record.json`` (any other suffix: appended)."""
    p = Path(plan_path)
    stem = p.name[: -len(".json")] if p.name.endswith(".json") else p.name
    return p.with_name(stem + ".record.json")


def _typed(cls, items: list[str], flag: str, what: str) -> dict:
    from .cli import BadInput
    from .solvers.options import parse_assignment

    out = {}
    for item in items or []:
        try:
            key, value = parse_assignment(cls, item)
        except ValueError as exc:
            raise BadInput(f"{flag} {item}: {what}: {exc}") from None
        out[key] = value
    return out


def _options(args, method: str) -> dict:
    from .cli import BadInput
    from .solvers.api import method_options
    from .solvers.registry import get_method, get_subgraph_solver

    valid = method_options(method)
    opts = {}
    for flag, name in _FLAG_OPTIONS.items():
        value = getattr(args, flag)
        if value is None:
            continue
        if name not in valid:
            raise BadInput(
                f"--{flag.replace('_', '-')}: method {method!r} takes no such option "
                f"(its options: {', '.join(v for v in valid if v != 'enumerate_fn')})"
            )
        opts[name] = value
    spec = get_method(method)
    cls = spec.options_class() or spec.load()
    for key, value in _typed(cls, args.option, "--option", f"method {method!r}").items():
        if key in opts:
            raise BadInput(f"--option {key}: also given by its own flag --{key.replace('_', '-')}")
        opts[key] = value
    if args.solver_option:
        if "subgraph_solver" not in valid:
            raise BadInput(f"--solver-option: method {method!r} has no subgraph solver")
        name = opts.get("subgraph_solver") or getattr(cls, "subgraph_solver", None)
        sub = get_subgraph_solver(name)
        typed = _typed(sub.options_class() or sub.load(), args.solver_option, "--solver-option",
                       f"subgraph solver {name!r}")
        opts["solver_options"] = {**(opts.get("solver_options") or {}), **typed}
    return opts


def build_record(res, inst, args, options: dict) -> dict:
    """The run record written next to the plan."""
    from .records import git_commit, machine_info, package_versions
    from .solvers.result import jsonable

    rounds = []
    for r in res.raw.get("rounds", []):
        r = dict(r)
        subs = r.pop("subgraphs", None)
        if subs is not None:
            r["subgraphs"] = subs  # per-subgraph log of divide-and-conquer
        rounds.append(r)
    return jsonable(
        {
            "kind": "rsbench.solve",
            "instance": {"name": inst.name, "file": str(args.file), "n_trips": inst.timetable.n_trips},
            "method": args.method,
            "seed": args.seed,
            "options": options,
            "result": res.summary(),
            "violations": res.metrics.get("violations", []),
            "rounds": rounds,
            "raw": {k: v for k, v in res.raw.items() if k not in ("rounds", "selected")},
            "versions": package_versions(),
            "machine": machine_info(),
            "commit": git_commit(),
        }
    )


def run_solve(args: argparse.Namespace) -> int:
    from .cli import BadInput
    from .cmd_instances import load_checked_instance
    from .solvers.api import solve
    from .solvers.registry import get_method

    get_method(args.method)  # unknown names -> exit 2 listing the valid ones
    if args.seed < 0:
        raise BadInput(f"--seed: expected a whole number >= 0, got {args.seed}")
    opts = _options(args, args.method)
    inst = load_checked_instance(args.file)
    try:
        res = solve(inst, args.method, seed=args.seed, **opts)
    except ValueError as exc:  # option values (k < 1, negative threshold, ...)
        raise BadInput(str(exc)) from None
    ok = res.status.has_solution and res.metrics.get("complete", False) and res.metrics.get("valid", False)
    record = build_record(res, inst, args, opts)
    if args.out:
        from .formulations.plan import write_json_atomic

        if res.plan is not None:
            res.plan.save(args.out, inst.name)
        write_json_atomic(record_path(args.out), record)
    if args.json:
        out = {k: record[k] for k in ("instance", "method", "seed", "options", "result")}
        out["rounds"] = [{k: v for k, v in r.items() if k != "subgraphs"} for r in record["rounds"]]
        if args.out:
            out["plan_file"] = str(args.out)
            out["record_file"] = str(record_path(args.out))
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(res.table(inst))
        if args.out:
            print(f"wrote      {args.out} and {record_path(args.out)}")
    return 0 if ok else 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "solve",
        help="plan an instance with one method (greedy, dnc, ILP, colgen), validate, write plan and record",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n\n".join(__doc__.split("\n\n")[1:]),
    )
    p.add_argument("file", help="instance JSON file")
    p.add_argument("--method", required=True, help="greedy | dnc | ilp-highs | ilp-scip | colgen")
    p.add_argument("--subgraph-solver", dest="subgraph_solver", help="dnc: exact-clique (default), exact-ilp, random, qaoa-p1, ...")
    p.add_argument("--select", help="dnc: full-trips (default), random, top-weight, weight-degree")
    p.add_argument("--k", type=int, help="dnc: subgraph size (default 20)")
    p.add_argument("--threshold", type=int, help="mode-switch threshold T (default: the instance's, 40)")
    p.add_argument("--time-limit", dest="time_limit", type=float, help="wall seconds for the whole run (every method)")
    p.add_argument("--max-cycles", dest="max_cycles", type=int, help="enumeration budget per round")
    p.add_argument("--option", action="append", metavar="KEY=VALUE", help="any option of the method (repeatable)")
    p.add_argument("--solver-option", dest="solver_option", action="append", metavar="KEY=VALUE",
                   help="an option of the dnc subgraph solver, e.g. backend=iqm for qaoa-iqm (repeatable)")
    p.add_argument("--seed", type=int, default=0, help="seed of every random choice (default 0)")
    p.add_argument("--out", help="write the plan here and the run record next to it")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the summary")
    p.set_defaults(func=run_solve)
