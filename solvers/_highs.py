"""One way to make a ``highspy.Highs`` for the whole package: :func:`new_highs`."""

from __future__ import annotations

import contextlib
import os

__all__ = ["new_highs"]


_BANNER_DONE = False  # the first Highs of this process has been made (and its banner printed)


def new_highs():
    """A ``highspy.Highs`` with ``output_flag`` off.

    HiGHS prints its banner ("Running HiGHS ...") to stdout when the first
    instance in a process is constructed, before any option can be set
    (HiGHS issues #1702, #1932). That first construction runs with the
    process's stdout pointed at stderr, so the banner stays visible but
    stdout carries only our own output (a plan, a table, JSON for a pipe).
    """
    global _BANNER_DONE
    import highspy

    if _BANNER_DONE:
        h = highspy.Highs()
    else:
        with _stdout_to_stderr():
            h = highspy.Highs()
        _BANNER_DONE = True
    h.setOptionValue("output_flag", False)
    return h


@contextlib.contextmanager
def _stdout_to_stderr():
    """File descriptor 1 points at 2 inside the block (C-level writes included)."""
    import ctypes
    import sys

    try:
        fflush = ctypes.CDLL(None).fflush  # C stdio buffers, flushed on both sides of the switch
    except (OSError, AttributeError):  # pragma: no cover - no C library by that name (Windows)
        fflush = None
    sys.stdout.flush()
    if fflush:
        fflush(None)
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        if fflush:
            fflush(None)
        os.dup2(saved, 1)
        os.close(saved)
