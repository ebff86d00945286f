"""Brute-force mode-2 cycles of tiny timetables, straight from the README rules.

An independent reading of README "Problem semantics", used to check the
column-generation pricing: :func:`feasible` judges one ``(start, legs, m)``,
:func:`all_cycles` tries every leg sequence (exponential; a handful of trips).
Legs use the pool codes: a trip index ``t >= 0`` or ``-1 - (a * K + b)`` for
the empty leg ``a -> b``.
"""

from __future__ import annotations

__all__ = ["feasible", "all_cycles"]


def _empty(code: int, k: int) -> tuple[int, int]:
    v = -1 - code
    return v // k, v % k


def feasible(instance, start: int, legs, m: int) -> bool:
    tt, p = instance.timetable, instance.params
    net = tt.network
    k, h = net.n_stations, instance.maintenance_index
    big_m, turn = p.maintenance_minutes, p.min_turnaround
    legs = list(legs)
    n_legs = len(legs)
    if not any(c >= 0 for c in legs) or not 0 <= m <= n_legs:
        return False
    km = 0
    here, clock, last_was_trip = start, 0, None  # clock: when the current stop began
    for i, c in enumerate(legs):
        if c >= 0:
            if tt.origin[c] != here:
                return False
            wait = int(tt.departure[c]) - clock
            if wait < 0 or (1 <= i and wait < turn):
                return False
            if m == i and not (here == h and wait >= big_m):
                return False
            clock, here, last_was_trip = int(tt.arrival[c]), int(tt.destination[c]), True
            km += int(tt.km[c])
        else:
            a, b = _empty(c, k)
            if a != here or a == b:
                return False
            if i == 0:
                if not (m == 0 and here == h):
                    return False
                leave = big_m
            elif last_was_trip:
                if m == i:
                    if here != h:
                        return False
                    leave = clock + big_m
                else:
                    leave = clock
            else:  # after an empty leg: only through the maintenance stop
                if not (m == i and here == h):
                    return False
                leave = clock + big_m
            clock, here, last_was_trip = leave + int(net.minutes[a, b]), b, False
            km += int(net.km[a, b])
    if here != start or clock > tt.period:
        return False
    if m == n_legs and not (here == h and tt.period - clock >= big_m):
        return False
    return km <= p.l_max_km


def all_cycles(instance) -> dict[tuple, int]:
    """Every feasible mode-2 cycle: ``{(start, legs): smallest m}``."""
    tt = instance.timetable
    k = tt.network.n_stations
    n = tt.n_trips
    out: dict[tuple, int] = {}

    def emit(start, legs):
        for m in range(len(legs) + 1):
            if feasible(instance, start, legs, m):
                out[(start, tuple(legs))] = m
                return

    def grow(start, here, earliest, legs, used, empties_in_row):
        if legs and here == start:
            emit(start, legs)
        for t in range(n):
            if t not in used and tt.origin[t] == here and tt.departure[t] >= earliest:
                grow(start, int(tt.destination[t]), int(tt.arrival[t]), legs + [t], used | {t}, 0)
        if empties_in_row < 2 and (legs or here == instance.maintenance_index):
            for b in range(k):
                if b != here:
                    code = -1 - (here * k + b)
                    grow(start, b, earliest + int(tt.network.minutes[here, b]), legs + [code], used,
                         empties_in_row + 1)

    for s in range(k):
        grow(s, s, 0, [], frozenset(), 0)
    return out
