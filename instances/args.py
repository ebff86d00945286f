"""Argument checks shared by every layer: one wording for every message.

Each check returns the value (normalised) or raises ``error`` (ValueError by
default) with a message that names the field and says what was expected::

    >>> whole(3, "k", lo=1)
    3
    >>> whole(0, "k", lo=1)
    Traceback (most recent call last):
    ...
    ValueError: k: expected a whole number >= 1, got 0
    >>> seconds(float("inf"), "time_limit")
    Traceback (most recent call last):
    ...
    ValueError: time_limit: expected finite seconds > 0, got inf
    >>> one_of("x", "select", ("full-trips", "random"))
    Traceback (most recent call last):
    ...
    ValueError: select: expected one of full-trips, random, got 'x'

Booleans are not numbers here (``True`` is refused where a count is
expected), and numpy integer and float scalars are accepted and returned as
Python ``int`` / ``float``.
"""

from __future__ import annotations

import math
import numbers
from typing import Iterable

__all__ = ["whole", "optional_whole", "seconds", "optional_seconds", "fraction", "one_of", "MAX_WHOLE"]

#: largest whole number any option takes (fits an int64 with room for sums)
MAX_WHOLE = 2**53


def _hint(hint: str) -> str:
    return f" ({hint})" if hint else ""


def whole(v, name: str, lo: int = 0, hi: int = MAX_WHOLE, *, hint: str = "", error: type[Exception] = ValueError) -> int:
    """``v`` as an ``int`` in ``[lo, hi]``; ``error`` naming ``name`` otherwise."""
    ok = isinstance(v, numbers.Integral) and not isinstance(v, bool) and lo <= v <= hi
    if not ok:
        upper = f" and <= {hi}" if hi != MAX_WHOLE else ""
        raise error(f"{name}: expected a whole number >= {lo}{upper}{_hint(hint)}, got {v!r}")
    return int(v)


def optional_whole(v, name: str, lo: int = 0, hi: int = MAX_WHOLE, *, hint: str = "",
                   error: type[Exception] = ValueError) -> int | None:
    """``None``, or :func:`whole`."""
    if v is None:
        return None
    try:
        return whole(v, name, lo, hi, hint=hint, error=error)
    except error as exc:
        raise error(str(exc).replace("expected a whole number", "expected None or a whole number", 1)) from None


def seconds(v, name: str, *, hint: str = "", error: type[Exception] = ValueError) -> float:
    """``v`` as a finite ``float`` > 0."""
    ok = isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v) and v > 0
    if not ok:
        raise error(f"{name}: expected finite seconds > 0{_hint(hint)}, got {v!r}")
    return float(v)


def optional_seconds(v, name: str, *, hint: str = "", error: type[Exception] = ValueError) -> float | None:
    """``None`` (no limit), or :func:`seconds`."""
    if v is None:
        return None
    try:
        return seconds(v, name, hint=hint, error=error)
    except error:
        raise error(f"{name}: expected None or finite seconds > 0{_hint(hint)}, got {v!r}") from None


def fraction(v, name: str, lo: float = 0.0, hi: float = 1.0, *, lo_open: bool = False, hi_open: bool = True,
             error: type[Exception] = ValueError) -> float:
    """``v`` as a ``float`` in the interval from ``lo`` to ``hi`` (open ends as flagged)."""
    ok = isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v)
    ok = ok and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        left, right = "<" if lo_open else "<=", "<" if hi_open else "<="
        raise error(f"{name}: expected {lo:g} {left} value {right} {hi:g}, got {v!r}")
    return float(v)


def one_of(v, name: str, valid: Iterable[str], *, error: type[Exception] = ValueError) -> str:
    """``v`` if it is one of ``valid``; the message lists them."""
    valid = tuple(valid)
    if not isinstance(v, str) or v not in valid:
        raise error(f"{name}: expected one of {', '.join(valid)}, got {v!r}")
    return v
