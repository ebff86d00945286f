"""Every exact cover of a small pool, and the objectives and fleet frontier by brute force.

:func:`all_partitions` lists every set of cycles that covers each trip
exactly once, by plain recursion (take the first uncovered trip, try every
cycle through it that overlaps nothing chosen). It shares nothing with the
ILP models: the keys below are computed from the cycles' empty km and the
number of cycles directly. Fine for mode-2 pools of a few hundred cycles
over about 14 trips.
"""

from __future__ import annotations

__all__ = ["all_partitions", "brute_best", "brute_frontier"]


def all_partitions(pool, limit: int = 200_000):
    """Every exact cover of ``pool``'s trips as a sorted tuple of cycle indices (raises past ``limit``)."""
    n = pool.n_trips
    masks = [sum(1 << int(t) for t in pool.trips_of(j)) for j in range(len(pool))]
    through = [[j for j in range(len(pool)) if masks[j] >> t & 1] for t in range(n)]
    full = (1 << n) - 1
    out: list[tuple[int, ...]] = []

    def rec(covered: int, chosen: list):
        if covered == full:
            out.append(tuple(sorted(chosen)))
            if len(out) > limit:
                raise ValueError(f"more than {limit} exact covers")
            return
        t = (~covered & (covered + 1)).bit_length() - 1  # the lowest uncovered trip
        for j in through[t]:
            if not masks[j] & covered:
                chosen.append(j)
                rec(covered | masks[j], chosen)
                chosen.pop()

    rec(0, [])
    return out


def _figures(pool, cover) -> tuple[int, int]:
    return len(cover), int(sum(int(pool.empty_km[j]) for j in cover))


def brute_best(pool, objective: str, train_cost: float = 0.0, km_cost: float = 0.0):
    """``(key, covers)``: the least key over all exact covers and every cover that has it; None if none.

    Keys: ``empty-km`` (empty km, trains); ``trains`` (trains, empty km);
    ``cost`` (train_cost * trains + km_cost * empty km, trains).
    """
    best, arg = None, []
    for cover in all_partitions(pool):
        t, e = _figures(pool, cover)
        key = {"empty-km": (e, t), "trains": (t, e), "cost": (train_cost * t + km_cost * e, t)}[objective]
        if best is None or key < best:
            best, arg = key, [cover]
        elif key == best:
            arg.append(cover)
    return None if best is None else (best, arg)


def brute_frontier(pool) -> dict[int, int]:
    """``{m: least empty km over covers with exactly m cycles}`` for m from the fewest cycles to the
    fleet of the least-empty-km cover with the fewest cycles."""
    least: dict[int, int] = {}
    for cover in all_partitions(pool):
        t, e = _figures(pool, cover)
        least[t] = min(e, least.get(t, e))
    if not least:
        return {}
    e_star = min(least.values())
    m_hi = min(t for t, e in least.items() if e == e_star)
    return {t: e for t, e in sorted(least.items()) if t <= m_hi}
