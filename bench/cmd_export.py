"""``rsbench export`` and ``rsbench import-solution``: rsbench's models in the formats other solvers read.

Examples::

    rsbench export paper-190.json --model packing --format mps --out p190-packing.mps
    rsbench export sized-40.json --mode 2 --model partitioning --format lp --out part.lp
    rsbench export paper-190.json --graph subgraph --k 20 --seed 1 --format metis --out sub.graph
    rsbench export small.json --graph mwis --format dimacs --out small.dimacs
    rsbench export paper-190.json --qubo --k 20 --format sparse --out sub.qubo
    rsbench export paper-190.json --pool --out p190.pool.json       # a stored pool
    rsbench export p190.pool.json --model partitioning --format fixed-mps --out p.mps
    rsbench import-solution p190-packing.mps.pool.json answer.sol --out plan.json

``SOURCE`` is an instance JSON file, whose cycle pool is enumerated
(``--mode``, ``--max-cycles``, ``--max-seconds``), or a pool file
(``rsbench-pool``, written by ``--pool`` or as a sidecar), whose cycles are
used as they are. Exactly one of ``--model``, ``--graph``, ``--qubo``,
``--pool`` says what to write; ``--format`` picks among that one's formats
(``--model``: mps, fixed-mps, lp; ``--graph``: metis, dimacs; ``--qubo``:
sparse, lp). ``--graph subgraph`` and ``--qubo`` take the first subgraph that
divide-and-conquer would select on the pool (``--k``, ``--select``,
``--seed``, as ``rsbench solve --method dnc``). Beside every exported file a
sidecar pool file ``OUT.pool.json`` (``--sidecar`` to name it) maps its
columns, nodes or variables to cycles; ``rsbench import-solution SIDECAR
SOLUTION`` turns an outside solver's answer into an rsbench plan and judges
it with the validator. Files are written atomically.

Exit status: 0 written (import-solution: a valid plan, complete where the
model was partitioning); 1 a budget stopped the enumeration (export), or an
invalid / incomplete plan (import-solution); 2 bad input (a flag that does
not fit, named; a malformed file; a graph above ``--max-edges``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

__all__ = ["register", "run_export", "run_import_solution", "first_subgraph", "sidecar_path"]

_FORMATS = {
    "model": ("mps", "fixed-mps", "lp"),
    "graph": ("metis", "dimacs"),
    "qubo": ("sparse", "lp"),
    "pool": (),
}
_DEFAULT_FORMAT = {"model": "mps", "graph": "metis", "qubo": "sparse"}


def sidecar_path(out: str | Path) -> Path:
    """``x.mps`` -> ``x.mps.pool.json``."""
    p = Path(out)
    return p.with_name(p.name + ".pool.json")


def first_subgraph(pool, k: int, select: str, seed: int):
    """The first subgraph divide-and-conquer selects on ``pool`` with this ``seed`` (its tie rank and RNG)."""
    import numpy as np

    from .formulations.conflict import ConflictGraph
    from .solvers.dnc import select_subgraph
    from .solvers.greedy import tie_rank

    graph = ConflictGraph(pool)
    rank = tie_rank(graph.n_nodes, seed)
    select_rng = np.random.default_rng(np.random.SeedSequence(int(seed)).spawn(1)[0])  # as dnc_mwis draws it
    return graph.subgraph(select_subgraph(graph, k, select, rank, select_rng))


def _what(args) -> str:
    from .cli import BadInput

    chosen = [w for w, v in (("model", args.model), ("graph", args.graph), ("qubo", args.qubo),
                             ("pool", args.pool)) if v]
    if len(chosen) != 1:
        raise BadInput("expected exactly one of --model, --graph, --qubo, --pool"
                       + (f"; got {', '.join('--' + w for w in chosen)}" if chosen else ""))
    return chosen[0]


def _check_flags(args, what: str, source_is_pool: bool) -> str:
    """The format, after refusing every flag that does not fit ``what`` (exit 2, flag named)."""
    from .cli import BadInput

    fmt = args.format
    if what == "pool":
        if fmt is not None:
            raise BadInput("--format: --pool writes the pool file (JSON); no format to choose")
    elif fmt is None:
        fmt = _DEFAULT_FORMAT[what]
    elif fmt not in _FORMATS[what]:
        raise BadInput(f"--format: {fmt!r} is not a format of --{what}; expected one of {', '.join(_FORMATS[what])}")
    sub = what == "qubo" or (what == "graph" and args.graph == "subgraph")
    for flag, value in (("--k", args.k), ("--select", args.select), ("--seed", args.seed)):
        if value is not None and not sub:
            raise BadInput(f"{flag}: only with --graph subgraph or --qubo (the divide-and-conquer subgraph)")
    if args.k is not None and args.k < 1:
        raise BadInput(f"--k: expected a whole number >= 1, got {args.k}")
    if args.max_edges is not None and not (what == "graph" and args.graph == "mwis"):
        raise BadInput("--max-edges: only with --graph mwis (the whole conflict graph)")
    if args.max_edges is not None and args.max_edges < 0:
        raise BadInput(f"--max-edges: expected a whole number >= 0, got {args.max_edges}")
    if args.lam is not None and what != "qubo":
        raise BadInput("--lam: only with --qubo")
    if args.lam is not None and not args.lam > 0:
        raise BadInput(f"--lam: expected a positive penalty, got {args.lam}")
    if args.sidecar is not None and what == "pool":
        raise BadInput("--sidecar: --pool writes the pool file itself (its path is --out)")
    if source_is_pool:
        for flag, value in (("--mode", args.mode), ("--max-cycles", args.max_cycles),
                            ("--max-seconds", args.max_seconds)):
            if value is not None:
                raise BadInput(f"{flag}: the source is a pool file, whose cycles are used as they are")
    if args.max_cycles is not None and args.max_cycles < 1:
        raise BadInput(f"--max-cycles: expected a whole number >= 1, got {args.max_cycles}")
    if args.max_seconds is not None and not args.max_seconds > 0:
        raise BadInput(f"--max-seconds: expected a positive number, got {args.max_seconds}")
    if Path(args.out).resolve() == Path(args.source).resolve():
        raise BadInput("--out: would overwrite the source file")
    return fmt


def _is_pool_file(path: str) -> bool:
    from .instances.errors import InstanceError

    try:
        with open(path, "rb") as fh:
            head = fh.read(4096).decode("utf-8", "replace")
    except OSError as exc:
        raise InstanceError(f"{path}: cannot read: {exc.strerror}") from None
    return '"rsbench-pool"' in head


def _sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def run_export(args: argparse.Namespace) -> int:
    from .cli import BadInput
    from .formulations.enumerate import EnumerationBudgetError, enumerate_cycles
    from .formulations.pool_file import load_pool, save_pool
    from .instances.io import atomic_write_text, load_instance

    what = _what(args)
    source_is_pool = _is_pool_file(args.source)
    fmt = _check_flags(args, what, source_is_pool)
    source = {"file": Path(args.source).name, "sha256": _sha256(args.source)}
    if source_is_pool:
        pf = load_pool(args.source)
        inst, pool = pf.instance, pf.pool
        source.update(kind="pool", mode=pool.mode, derived_from=pf.source)
    else:
        inst = load_instance(args.source)
        mode = args.mode or 1
        try:
            pool = enumerate_cycles(inst.timetable, inst.params, mode, max_cycles=args.max_cycles,
                                    max_seconds=args.max_seconds)
        except EnumerationBudgetError as exc:
            print(f"rsbench export: {exc}; nothing written (raise --max-cycles / --max-seconds)", file=sys.stderr)
            return 1
        source.update(kind="instance", mode=mode, max_cycles=args.max_cycles, max_seconds=args.max_seconds)
    source["cycles_in_source"] = len(pool)
    out = Path(args.out)
    if what == "pool":
        save_pool(out, inst, pool, source=source)
        print(f"rsbench export: wrote {out} (pool of {len(pool)} mode-{pool.mode} cycles over "
              f"{inst.timetable.n_trips} trips)")
        return 0
    sidecar = Path(args.sidecar) if args.sidecar else sidecar_path(out)
    export = {"what": what, "format": fmt, "file": out.name}
    indices = None
    try:
        if what == "model":
            from .formulations.export import write_model

            info = write_model(out, pool, args.model, fmt)
            export.update(model=args.model, objective=info.objective,
                          names="column c<j> is cycle j; row t<i> is trip i of the instance")
            summary = f"{args.model} model, {fmt}: {info.n_cols} columns, {info.n_rows} rows, {info.nnz} nonzeros"
            kept = pool
        else:
            from .formulations.export_graph import (
                dimacs_text, metis_text, pool_graph, positive_part, qubo_lp_text, qubo_text)
            from .formulations.export_graph import DEFAULT_MAX_EDGES

            if what == "graph" and args.graph == "mwis":
                sub = pool_graph(pool, max_edges=DEFAULT_MAX_EDGES if args.max_edges is None else args.max_edges)
                export.update(graph="mwis")
            else:
                k, select, seed = args.k or 20, args.select or "full-trips", args.seed or 0
                sub = first_subgraph(pool, k, select, seed)
                export.update(k=k, select=select, seed=seed)
                if what == "graph":
                    export.update(graph="subgraph")
            if what == "graph":
                n_all = sub.k
                sub = positive_part(sub)
                note = (f"rsbench {export['graph']} conflict graph: node q = cycle q-1 of {sidecar.name}; "
                        f"{n_all - sub.k} nodes with weight <= 0 left out")
                text = metis_text(sub, (note,)) if fmt == "metis" else dimacs_text(sub, (note,))
                export.update(names="node q (1-based) is cycle q-1", dropped_nonpositive=n_all - sub.k)
                summary = f"{export['graph']} graph, {fmt}: {sub.k} nodes, {len(sub.edges)} edges"
            else:
                note = f"rsbench divide-and-conquer subgraph QUBO: variable i = cycle i of {sidecar.name}"
                if fmt == "sparse":
                    text = qubo_text(sub, args.lam, (note,))
                    export.update(names="variable i (0-based) is cycle i; x_i = 1 selects it")
                else:
                    text = qubo_lp_text(sub, args.lam)
                    export.update(names="variable b<i> is cycle i; b_i = 0 selects it (measured bits)")
                from .formulations.qubo import default_lambda

                export.update(lam=float(args.lam) if args.lam is not None else float(default_lambda(sub.weights)))
                summary = f"QUBO of a {sub.k}-node subgraph, {fmt}: {len(sub.edges)} edges"
            atomic_write_text(out, text)
            indices = [int(i) for i in sub.nodes]
            kept = pool.select(sub.nodes)
    except ValueError as exc:  # an infeasible model, an empty pool, a graph above the cap: bad input
        raise BadInput(str(exc)) from None
    source["indices"] = indices
    save_pool(sidecar, inst, kept, source=source, export=export)
    print(f"rsbench export: wrote {out} ({summary}) and its sidecar {sidecar}")
    return 0


def run_import_solution(args: argparse.Namespace) -> int:
    from .formulations.plan import write_json_atomic
    from .formulations.pool_file import load_pool, read_solution, solution_to_plan
    from .formulations.validate import validate

    pf = load_pool(args.pool_file)
    values = read_solution(args.solution, args.solution_format)
    plan, chosen = solution_to_plan(pf, values, where=args.solution)
    rep = validate(plan, pf.instance.timetable, pf.instance.params)
    need_complete = pf.export.get("model") == "partitioning"
    ok = rep.valid and (rep.complete or not need_complete)
    out = {
        "instance": pf.instance.name,
        "export": pf.export,
        "cycles_chosen": int(len(chosen)),
        "valid": rep.valid,
        "complete": rep.complete,
        "empty_km": rep.empty_km,
        "trains": rep.trains,
        "weight": rep.weight,
        "violations": rep.violations[:20],
    }
    if args.out and rep.valid:
        write_json_atomic(args.out, plan.to_json(pf.instance.name))
        out["plan"] = args.out
    if args.json:
        print(json.dumps(out))
    else:
        print(f"{pf.instance.name}: {len(chosen)} cycles chosen; valid={rep.valid} complete={rep.complete} "
              f"empty_km={rep.empty_km} trains={rep.trains} weight={rep.weight}")
        for v in rep.violations[:20]:
            print(f"  {v}")
        if need_complete and rep.valid and not rep.complete:
            print("  the partitioning model needs every trip covered: the plan is incomplete")
        if args.out and not rep.valid:
            print(f"  {args.out} not written: the plan is invalid", file=sys.stderr)
    return 0 if ok else 1


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "export",
        help="write a pool's ILP (MPS/LP), conflict graph (METIS/DIMACS) or subgraph QUBO for other solvers",
        description=__doc__.split("\n\n")[0],
    )
    p.add_argument("source", metavar="SOURCE", help="instance JSON file, or a pool file (rsbench-pool)")
    what = p.add_argument_group("what to write (exactly one)")
    what.add_argument("--model", choices=("packing", "partitioning"), help="the set packing / partitioning ILP")
    what.add_argument("--graph", choices=("mwis", "subgraph"),
                      help="the whole conflict graph, or the first divide-and-conquer subgraph")
    what.add_argument("--qubo", action="store_true", help="the first divide-and-conquer subgraph's QUBO")
    what.add_argument("--pool", action="store_true", help="the pool itself as a pool file (a stored pool)")
    p.add_argument("--format", help="--model: mps (default), fixed-mps, lp; --graph: metis (default), dimacs; "
                                    "--qubo: sparse (default), lp")
    p.add_argument("--out", required=True, metavar="FILE", help="the file to write (atomically)")
    p.add_argument("--sidecar", metavar="FILE", help="the sidecar pool file (default: OUT.pool.json)")
    p.add_argument("--mode", type=int, choices=(1, 2), help="instance source: cycles of mode 1 (default) or 2")
    p.add_argument("--max-cycles", dest="max_cycles", type=int, metavar="N", help="enumeration budget (exit 1 above)")
    p.add_argument("--max-seconds", dest="max_seconds", type=float, metavar="S", help="enumeration time budget")
    p.add_argument("--k", type=int, help="subgraph size (default 20)")
    p.add_argument("--select", choices=("full-trips", "random", "top-weight", "weight-degree"),
                   help="subgraph selection (default full-trips, the paper's)")
    p.add_argument("--seed", type=int, help="seed of the selection's tie-breaks (default 0)")
    p.add_argument("--max-edges", dest="max_edges", type=int, metavar="N",
                   help="--graph mwis: refuse a conflict graph with more edges (default 10,000,000)")
    p.add_argument("--lam", type=float, help="--qubo: penalty lambda (default 4 max |w|)")
    p.set_defaults(func=run_export)

    q = subparsers.add_parser(
        "import-solution",
        help="turn an outside solver's answer to an exported file into a plan and validate it",
        description="Read a solution (HiGHS, SCIP, Gurobi, CPLEX, KaMIS, a 0/1 vector) through the sidecar "
                    "pool file of the exported model, graph or QUBO, and judge the plan.",
    )
    q.add_argument("pool_file", metavar="SIDECAR", help="the pool file written beside the exported file")
    q.add_argument("solution", metavar="SOLUTION", help="the solver's solution file")
    q.add_argument("--solution-format", dest="solution_format", default="auto",
                   choices=("auto", "values", "highs", "cplex", "vector"), help="default: detected from the content")
    q.add_argument("--out", metavar="FILE", help="write the plan (rsbench-plan JSON) when it is valid")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    q.set_defaults(func=run_import_solution)
