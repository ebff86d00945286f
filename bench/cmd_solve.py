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

The plan goes to ``--out`` and the run record next to it (``plan.json`` ->
``plan.record.json``): the Result summary with the validator's figures, the
options, the instance name and file, the plan file's sha256, the round log,
package versions, machine and commit. The two are written together or not
at all (both complete in temporary files before either is renamed into
place), so they always describe one run; a run without a plan writes
neither and leaves an earlier pair as it was. Without ``--out`` nothing is
written. ``--out`` must not be the instance file (nor reach it through a
link) and must name a file, not a device.

A trips CSV takes ``--stations`` and ``--days`` as in ``rsbench convert``.
``--progress`` shows the rounds and an enumeration bar on stderr (default:
when stderr is a terminal). A ``--k`` above the subgraph solver's practical
size (:data:`rsbench.solvers.dnc.PRACTICAL_K`) gets a warning; each round
caps k at its pool size.

Exit status: 0 a complete, valid plan; 1 the method returned no valid
complete plan (error, limit without plan, unavailable, an enumeration
budget too small for a single trip); 2 bad input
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


def build_record(res, inst, args, options: dict, plan_sha256: str | None = None) -> dict:
    """The run record written next to the plan (``plan_sha256``: of the plan file's bytes)."""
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
            "plan_sha256": plan_sha256,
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


def _check_out(out: str | None, instance_file: str) -> None:
    """``--out`` and its record must be files other than the instance, and not devices."""
    import os
    import stat

    from .cli import BadInput, check_outputs

    if out is None:
        return
    check_outputs({"--out": out, "the run record": str(record_path(out))}, {"instance": instance_file})
    try:
        st = os.stat(out)
    except OSError:
        return
    if not stat.S_ISREG(st.st_mode):
        from .instances.files import file_kind

        raise BadInput(f"--out {out}: it is {file_kind(st.st_mode)}; expected a file (the run record goes "
                       f"next to it, {record_path(out)})")


def _warn_k(opts: dict, method: str) -> None:
    if method != "dnc" or opts.get("k") is None:
        return
    from .solvers.dnc import PRACTICAL_K, DncOptions

    solver = opts.get("subgraph_solver", DncOptions.subgraph_solver)
    limit = PRACTICAL_K.get(solver)
    if limit is not None and opts["k"] > limit:
        print(f"rsbench solve: warning: --k {opts['k']} is above the practical subgraph size of {solver} "
              f"(about {limit} nodes); each round caps k at its pool size, and large subgraphs may not finish",
              file=sys.stderr)


def _write_pair(out: str, plan_text: str, record: dict) -> None:
    """The plan and its record, both or neither (:func:`~rsbench.instances.files.atomic_write_files`)."""
    from .instances.files import atomic_write_files

    atomic_write_files([(out, plan_text), (record_path(out), json.dumps(record, indent=1) + "\n")])


def run_solve(args: argparse.Namespace) -> int:
    import hashlib

    from .cli import BadInput, flag_seconds, flag_whole
    from .cmd_instances import load_checked_instance
    from .formulations.enumerate import EnumerationBudgetError
    from .solvers.api import solve
    from .solvers.registry import get_method
    from .sources import MAX_SEED
    from .sweep_config import check_run_options

    get_method(args.method)  # unknown names -> exit 2 listing the valid ones
    flag_whole(args.seed, "--seed", 0, MAX_SEED)
    flag_whole(args.k, "--k", 1)
    flag_whole(args.threshold, "--threshold", 0)
    flag_whole(args.max_cycles, "--max-cycles", 1)
    flag_seconds(args.time_limit, "--time-limit")
    opts = _options(args, args.method)
    try:
        check_run_options(args.method, opts, "options")  # every value, before the instance is read
    except ValueError as exc:
        raise BadInput(str(exc)) from None
    _check_out(args.out, args.file)
    inst = load_checked_instance(args.file, args.stations, args.days)
    _warn_k(opts, args.method)
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    if progress and "progress" in _valid_options(args.method):
        opts["progress"] = True
    try:
        res = solve(inst, args.method, seed=args.seed, **opts)
    except EnumerationBudgetError as exc:  # a budget too small for even one trip
        print(f"rsbench solve: {exc}; nothing written", file=sys.stderr)
        return 1
    except ValueError as exc:  # option values (k < 1, negative threshold, ...)
        raise BadInput(str(exc)) from None
    opts.pop("progress", None)
    ok = res.status.has_solution and res.metrics.get("complete", False) and res.metrics.get("valid", False)
    plan_text = None
    if res.plan is not None:
        plan_text = json.dumps(res.plan.to_json(inst.name), indent=1) + "\n"
    sha = hashlib.sha256(plan_text.encode()).hexdigest() if plan_text is not None else None
    record = build_record(res, inst, args, opts, sha)
    wrote = False
    if args.out and plan_text is not None:
        _write_pair(args.out, plan_text, record)
        wrote = True
    if args.json:
        out = {k: record[k] for k in ("instance", "method", "seed", "options", "result")}
        out["rounds"] = [{k: v for k, v in r.items() if k != "subgraphs"} for r in record["rounds"]]
        if wrote:
            out["plan_file"] = str(args.out)
            out["record_file"] = str(record_path(args.out))
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(res.table(inst))
        if wrote:
            print(f"wrote      {args.out} and {record_path(args.out)}")
    if args.out and not wrote:
        print(f"rsbench solve: no plan: nothing written to {args.out} or {record_path(args.out)}", file=sys.stderr)
    return 0 if ok else 1


def _valid_options(method: str) -> list[str]:
    from .solvers.api import method_options

    return method_options(method)


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "solve",
        help="plan an instance with one method (greedy, dnc, ILP, colgen), validate, write plan and record",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n\n".join(__doc__.split("\n\n")[1:]),
    )
    p.add_argument("file", help="instance JSON file, or a trips CSV with --stations and --days")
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
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="rounds and an enumeration bar on stderr (default: when stderr is a terminal)")
    from .cmd_instances import add_csv_options

    add_csv_options(p)
    p.set_defaults(func=run_solve)
