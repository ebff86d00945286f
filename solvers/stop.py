"""Stopping criteria: small callables that say when a run must stop (PyVRP style).

A criterion is called with no arguments and returns True once the run must
stop; :meth:`remaining` says how many seconds are left (None: no limit).
Criteria compose with :class:`MultipleCriteria` (stop when any stops).

>>> never = NoLimit()
>>> never(), never.remaining() is None
(False, True)
>>> both = MultipleCriteria([NoLimit(), MaxRuntime(3600)])
>>> both(), 3599 < both.remaining() <= 3600
(False, True)
"""

from __future__ import annotations

import time
from typing import Iterable, Protocol

from ..instances.args import seconds

__all__ = ["StoppingCriterion", "NoLimit", "MaxRuntime", "MultipleCriteria", "from_time_limit"]


class StoppingCriterion(Protocol):
    def __call__(self) -> bool: ...

    def remaining(self) -> float | None: ...


class NoLimit:
    """Never stops."""

    def __call__(self) -> bool:
        return False

    def remaining(self) -> float | None:
        return None


class MaxRuntime:
    """Stops ``max_runtime`` wall seconds after it was made."""

    def __init__(self, max_runtime: float):
        self.max_runtime = seconds(max_runtime, "max_runtime")
        self.start = time.perf_counter()

    def remaining(self) -> float:
        return self.max_runtime - (time.perf_counter() - self.start)

    def __call__(self) -> bool:
        return self.remaining() <= 0


class MultipleCriteria:
    """Stops as soon as any of its criteria stops."""

    def __init__(self, criteria: Iterable[StoppingCriterion]):
        self.criteria = tuple(criteria)

    def __call__(self) -> bool:
        return any(c() for c in self.criteria)

    def remaining(self) -> float | None:
        left = [r for r in (c.remaining() for c in self.criteria) if r is not None]
        return min(left) if left else None


def from_time_limit(time_limit: float | None) -> StoppingCriterion:
    """:class:`MaxRuntime` for a limit in seconds, :class:`NoLimit` for None."""
    return NoLimit() if time_limit is None else MaxRuntime(time_limit)
