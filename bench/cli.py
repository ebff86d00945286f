"""The ``rsbench`` command line.

Each sub-command lives in a module of this package that defines
``register(subparsers)``; the parser it adds sets ``func(args) -> int``.
Exit status: 0 success, 1 a negative answer (for example an invalid plan),
2 bad input (the message names the file, line or field; nothing is written).
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["main", "BadInput"]

#: modules that register sub-commands, in help order
COMMAND_MODULES = ("cmd_instances", "cmd_solve", "cmd_sweep", "cmd_gtfs", "cmd_cycles", "cmd_export")


class BadInput(Exception):
    """Raised by a command for bad arguments; the CLI prints it and exits 2."""


def _bad_input_types() -> tuple[type, ...]:
    from .formulations.plan import PlanFormatError
    from .instances.errors import InstanceError
    from .solvers.registry import UnknownNameError

    return (BadInput, InstanceError, PlanFormatError, UnknownNameError)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rsbench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(f"{__package__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except _bad_input_types() as exc:
        print(f"rsbench {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:  # an optional extra that is not installed
        from .solvers.registry import missing_extra_message

        msg = missing_extra_message(exc)
        if msg is None:
            raise
        print(f"rsbench {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
