"""``rsbench library``: the instance library's checker, builder and table.

Examples::

    rsbench library check                          # every entry
    rsbench library check --instance paper-190-s0 --resolve --time-limit 120
    rsbench library build sized-800x5-s0           # a generated instance, sha256 checked
    rsbench library build --all
    rsbench library table                          # the README's MIPLIB-style table

``check`` re-judges every entry of ``instances/library/index.json``
(:mod:`rsbench.library`): the instance file's sha256 (a generated instance
that is not built is generated into a temporary folder), its size, the
best known plan by the validator (valid, complete, its empty km and trains
as recorded), ``bound <= best known``, the status (``optimal`` exactly when
bound and best known are equal), and the mode-1 cycle count (re-counted up
to ``--max-recount`` cycles). ``--resolve`` also re-runs each entry's
``command`` with ``--time-limit`` seconds (default 600) and requires the
bound it proves to reach the recorded one without exceeding the best known
plan. An entry whose data (``../shared/data``, or ``--data DIR``) is absent
is skipped with the reason.

``build NAME`` runs the entry's recorded ``source`` command into the
library folder, through a temporary file renamed only when its sha256 is
the recorded one; for an entry from real data it then runs the entry's
``command`` to make the plan and its record (not committed: they carry the
data's trip ids), which ``check`` otherwise reports as not built.

Exit status: 0 every check passed (skipped entries say why) or every file
was built; 1 a check failed, or a build's sha256 differed or its data is
absent (each failure names the entry, the file and the field); 2 bad usage (an unknown
instance name, a malformed manifest: the message names the file and the
field).
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["register", "run_check", "run_build", "run_table"]


def _library(args):
    from .cli import BadInput
    from .library import LibraryError, load_library

    try:
        lib = load_library(args.library)
        for name in getattr(args, "instance", None) or getattr(args, "names", None) or []:
            lib.get(name)
    except LibraryError as exc:
        raise BadInput(str(exc)) from None
    return lib


def run_check(args: argparse.Namespace) -> int:
    from .cli import flag_seconds, flag_whole
    from .library import check_library

    flag_seconds(args.time_limit, "--time-limit")
    flag_whole(args.max_recount, "--max-recount", 0)
    lib = _library(args)
    outcomes = []
    for name in args.instance or [e.name for e in lib.entries]:
        (o,) = check_library(lib, [name], data_dir=args.data, max_recount=args.max_recount,
                             resolve=args.resolve, time_limit=args.time_limit)
        print(o.line(), flush=True)
        outcomes.append(o)
    counts = {s: sum(o.status == s for o in outcomes) for s in ("ok", "fail", "skip")}
    print(f"{lib.path}: {counts['ok']} ok, {counts['fail']} failed, {counts['skip']} skipped")
    return 1 if counts["fail"] else 0


def run_build(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .cli import BadInput
    from .library import LibraryError, build_entry, build_plan, default_data_dir

    if bool(args.names) == bool(args.all):
        raise BadInput("build: expected instance names or --all, not both")
    lib = _library(args)
    names = [e.name for e in lib.entries] if args.all else args.names
    data = Path(args.data) if args.data else default_data_dir(lib)
    failed = 0
    for name in names:
        e = lib.get(name)
        try:
            sha = build_entry(e, lib.root / e.file, data)
        except (LibraryError, FileNotFoundError) as exc:
            print(f"FAIL {exc}", file=sys.stderr)
            failed += 1
            continue
        print(f"built {lib.root / e.file}: sha256 {sha} as recorded")
        if e.plan_generated:  # its plan is the data's too: made by the entry's command
            try:
                print(f"built {build_plan(e, lib)} by: {e.command}")
            except LibraryError as exc:
                print(f"FAIL {exc}", file=sys.stderr)
                failed += 1
    return 1 if failed else 0


def run_table(args: argparse.Namespace) -> int:
    from .library import library_table

    sys.stdout.write(library_table(_library(args)))
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "library",
        help="the instance library: check every stored plan and bound, build generated instances, print the table",
        description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="\n\n".join(__doc__.split("\n\n")[1:]),
    )
    sub = p.add_subparsers(dest="library_command", metavar="ACTION")
    sub.required = True

    def common(q):
        q.add_argument("--library", metavar="DIR", help="library folder or its index.json "
                                                        "(default: instances/library of this checkout)")

    c = sub.add_parser("check", help="re-validate every plan, bound, status and sha256")
    common(c)
    c.add_argument("--instance", action="append", metavar="NAME", help="check only this entry (repeatable)")
    c.add_argument("--data", metavar="DIR", help="the shared data folder (default ../shared/data of the checkout)")
    c.add_argument("--resolve", action="store_true", help="re-run each entry's command to re-prove its bound")
    c.add_argument("--time-limit", dest="time_limit", type=float, default=600.0,
                   help="--resolve: seconds per entry (default 600)")
    c.add_argument("--max-recount", dest="max_recount", type=int, default=1_000_000, metavar="N",
                   help="re-count recorded mode-1 cycle counts up to N (default 1,000,000; 0: none)")
    c.set_defaults(func=run_check)

    b = sub.add_parser("build", help="generate instances by their recorded command, checking the sha256")
    common(b)
    b.add_argument("names", nargs="*", metavar="NAME", help="entries to build")
    b.add_argument("--all", action="store_true", help="build every entry")
    b.add_argument("--data", metavar="DIR", help="the shared data folder (default ../shared/data of the checkout)")
    b.set_defaults(func=run_build)

    t = sub.add_parser("table", help="print the MIPLIB-style table of the library (Markdown)")
    common(t)
    t.set_defaults(func=run_table)
