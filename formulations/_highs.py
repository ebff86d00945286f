"""One way to make and run a ``highspy.Highs`` for the whole package: :func:`new_highs`, :func:`run_highs`.

It lives in ``formulations`` (the lowest layer that solves anything) so that the formulations' own LPs
(the time-space bound) and every solver share one banner guard and one scheduler reset;
:mod:`rsbench.solvers._highs` re-exports it.
"""

from __future__ import annotations

import contextlib
import os

__all__ = ["new_highs", "run_highs"]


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


def run_highs(h) -> None:
    """``h.run()`` with ``h``'s own ``threads`` option honoured.

    HiGHS keeps one task scheduler per process, sized at its first run; a
    run whose ``threads`` differs from it fails ("Not Set") unless the
    scheduler is reset first (as :mod:`rsbench.solvers.ilp` does). It is
    reset again after the run, so that the next HiGHS of the process (for
    example column generation's master, with default threads) starts its own.
    """
    import highspy

    highspy.Highs.resetGlobalScheduler(True)
    try:
        h.run()
    finally:
        highspy.Highs.resetGlobalScheduler(True)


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
