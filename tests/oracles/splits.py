"""Every way to split a chain of trips into consecutive cycles, by brute force.

The slow, obvious reference of :func:`rsbench.solvers.construct.split_chain`:
each of the ``2^(L-1)`` subsets of the ``L - 1`` gaps between consecutive
trips is a split; a split is priced by pricing each of its segments alone
with the given segment function and summing ``(N+1) E + 1`` per cycle. It
shares no code with the DP (which prunes by km and by infeasible
connections and visits segments from their ends).
"""

from __future__ import annotations

import itertools
import math

__all__ = ["brute_split"]


def brute_split(chain, segment, scale: int) -> float:
    """Least ``sum (scale * E_c + 1)`` over every split of ``chain`` (``inf`` if every split has a segment with no cycle).

    ``segment(trips)`` returns ``(empty km, ...)`` of the cheapest cycle over
    exactly those trips in order, or None.
    """
    L = len(chain)
    best = math.inf
    for cuts in itertools.product((False, True), repeat=max(0, L - 1)):
        total, start = 0.0, 0
        for q in range(L):
            if q == L - 1 or cuts[q]:
                got = segment(list(chain[start : q + 1]))
                if got is None:
                    total = math.inf
                    break
                total += scale * got[0] + 1
                start = q + 1
        best = min(best, total)
    return best
