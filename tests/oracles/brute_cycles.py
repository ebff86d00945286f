"""Brute-force mode-2 cycles of tiny timetables, straight from the README rules.

An independent reading of README "Problem semantics", used to check the
column-generation pricing and the plan validator: :func:`feasible` judges
one ``(start, legs, stops)`` under either maintenance rule and with any
number of maintenance stations, :func:`all_cycles` tries every leg sequence
(exponential; a handful of trips). Legs use the pool codes: a trip index
``t >= 0`` or ``-1 - (a * K + b)`` for the empty leg ``a -> b``.
"""

from __future__ import annotations

import itertools

__all__ = ["feasible", "all_cycles"]


def _empty(code: int, k: int) -> tuple[int, int]:
    v = -1 - code
    return v // k, v % k


def feasible(instance, start: int, legs, m) -> bool:
    """Whether ``(start, legs)`` with the maintenance stop(s) ``m`` (an int or a sequence) is a cycle."""
    tt, p = instance.timetable, instance.params
    net = tt.network
    k = net.n_stations
    depots = set(instance.maintenance_indices)
    big_m, turn = p.maintenance_minutes, p.min_turnaround
    stops = [m] if isinstance(m, int) else list(m)
    legs = list(legs)
    n_legs = len(legs)
    if not any(c >= 0 for c in legs) or not stops or stops != sorted(set(stops)):
        return False
    if not all(0 <= x <= n_legs for x in stops):
        return False
    if p.maintenance_rule == "once" and len(stops) != 1:
        return False
    chosen = set(stops)
    km_of = []
    here, clock, empties_in_row = start, 0, 0  # clock: when the current stop began
    for i, c in enumerate(legs):
        maintained = i in chosen
        if maintained and here not in depots:
            return False
        if c >= 0:
            if tt.origin[c] != here:
                return False
            wait = int(tt.departure[c]) - clock
            if wait < 0 or (1 <= i and wait < turn) or (maintained and wait < big_m):
                return False
            clock, here, empties_in_row = int(tt.arrival[c]), int(tt.destination[c]), 0
            km_of.append(int(tt.km[c]))
        else:
            a, b = _empty(c, k)
            if a != here or a == b or empties_in_row == 2:
                return False
            if maintained:
                leave = clock + big_m
            elif i >= 1 and empties_in_row == 0:  # right after a scheduled trip
                leave = clock
            else:  # at stop 0, or after an empty leg: only through a maintenance stop
                return False
            clock, here, empties_in_row = leave + int(net.minutes[a, b]), b, empties_in_row + 1
            km_of.append(int(net.km[a, b]))
    if here != start or clock > tt.period:
        return False
    if n_legs in chosen and not (here in depots and tt.period - clock >= big_m):
        return False
    if p.maintenance_rule == "once":
        return sum(km_of) <= p.l_max_km
    # interval: each stretch between consecutive stops, and the one around the period's end
    bounds = stops + [stops[0] + n_legs]
    doubled = km_of + km_of
    return all(sum(doubled[x:y]) <= p.l_max_km for x, y in zip(bounds, bounds[1:]))


def all_cycles(instance) -> dict[tuple, object]:
    """Every feasible mode-2 cycle: ``{(start, legs): canonical stops}``.

    The smallest feasible stop (an int) under ``"once"``; under
    ``"interval"`` the feasible tuple of stops with the fewest entries,
    then the lexicographically smallest.
    """
    tt = instance.timetable
    k = tt.network.n_stations
    n = tt.n_trips
    depots = set(instance.maintenance_indices)
    interval = instance.params.maintenance_rule == "interval"
    out: dict[tuple, object] = {}

    def emit(start, legs):
        sizes = range(1, len(legs) + 2) if interval else (1,)
        for r in sizes:
            for stops in itertools.combinations(range(len(legs) + 1), r):
                if feasible(instance, start, legs, list(stops)):
                    out[(start, tuple(legs))] = stops if interval else stops[0]
                    return

    def grow(start, here, earliest, legs, used, empties_in_row):
        if legs and here == start:
            emit(start, legs)
        for t in range(n):
            if t not in used and tt.origin[t] == here and tt.departure[t] >= earliest:
                grow(start, int(tt.destination[t]), int(tt.arrival[t]), legs + [t], used | {t}, 0)
        if empties_in_row < 2 and (legs or here in depots):
            for b in range(k):
                if b != here:
                    code = -1 - (here * k + b)
                    grow(start, b, earliest + int(tt.network.minutes[here, b]), legs + [code], used,
                         empties_in_row + 1)

    for s in range(k):
        grow(s, s, 0, [], frozenset(), 0)
    return out
