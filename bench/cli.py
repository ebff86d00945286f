"""The ``rsbench`` command line.

Each sub-command lives in a module of this package that defines
``register(subparsers)``; the parser it adds sets ``func(args) -> int``.
Exit status: 0 success, 1 a negative answer (for example an invalid plan),
2 bad input (the message names the file, line or field; nothing is written).
A file that cannot be read or written (a read-only or immutable folder, a
full disk) is bad input too: one line naming the file, exit 2. An output
that is one of the inputs (the same file by resolved path or inode, so
through a symlink or a hardlink too) is refused before anything runs
(:func:`check_outputs`).
"""

from __future__ import annotations

import argparse
import importlib
import sys

__all__ = ["main", "BadInput", "check_outputs", "flag_whole", "flag_seconds"]

#: modules that register sub-commands, in help order
COMMAND_MODULES = ("cmd_instances", "cmd_solve", "cmd_sweep", "cmd_gtfs", "cmd_cycles", "cmd_export", "cmd_pareto",
                   "cmd_library")


class BadInput(Exception):
    """Raised by a command for bad arguments; the CLI prints it and exits 2."""


def flag_whole(value, flag: str, lo: int = 0, hi: int | None = None) -> int | None:
    """A whole-number flag in ``[lo, hi]`` (None: not given), else :class:`BadInput` naming it."""
    from .instances.args import MAX_WHOLE, whole

    return None if value is None else whole(value, flag, lo, MAX_WHOLE if hi is None else hi, error=BadInput)


def flag_seconds(value, flag: str) -> float | None:
    """A seconds flag: finite and > 0 (None: not given), else :class:`BadInput` naming it."""
    from .instances.args import seconds

    return None if value is None else seconds(value, flag, error=BadInput)


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line, like every other error of the command line (exit 2)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def check_outputs(outputs, inputs) -> None:
    """Refuse an output that is one of the inputs or another output (:func:`~rsbench.instances.files.same_file`).

    ``outputs`` and ``inputs`` map a label (``"--out"``, ``"instance"``) to a
    path (None: not given), as dicts or lists of pairs. Raises
    :class:`BadInput` naming both.
    """
    from .instances.files import same_file

    def pairs(x):
        return [(k, v) for k, v in (x.items() if isinstance(x, dict) else x) if v is not None]

    outs, ins = pairs(outputs), pairs(inputs)
    for i, (olabel, out) in enumerate(outs):
        for ilabel, inp in ins:
            if same_file(out, inp):
                raise BadInput(f"{olabel} {out}: is the {ilabel} {inp}; expected a different file "
                               "(writing it would destroy the input)")
        for olabel2, out2 in outs[i + 1:]:
            if same_file(out, out2):
                raise BadInput(f"{olabel} {out} and {olabel2} {out2}: the same file; expected two different files")


def _os_message(exc: OSError) -> str:
    where = exc.filename if exc.filename is not None else ""
    why = exc.strerror or str(exc)
    return f"{where}: {why}" if where else why


def _bad_input_types() -> tuple[type, ...]:
    from .formulations.plan import PlanFormatError
    from .instances.errors import InstanceError
    from .solvers.registry import UnknownNameError

    return (BadInput, InstanceError, PlanFormatError, UnknownNameError)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="rsbench", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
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
    except BrokenPipeError:  # stdout closed early (`| head`): stop quietly, as other tools do
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as exc:  # a file that cannot be read or written: read-only folder, full disk, ...
        print(f"rsbench {args.command}: error: {_os_message(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"rsbench {args.command}: interrupted", file=sys.stderr)
        return 130
    except ImportError as exc:  # an optional extra that is not installed
        from .solvers.registry import missing_extra_message

        msg = missing_extra_message(exc)
        if msg is None:
            raise
        print(f"rsbench {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
