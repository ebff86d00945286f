"""Re-export of :mod:`rsbench.formulations._highs` (:func:`new_highs`, :func:`run_highs`) for the solvers."""

from __future__ import annotations

from ..formulations._highs import new_highs, run_highs

__all__ = ["new_highs", "run_highs"]
