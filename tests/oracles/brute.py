"""Brute-force cycle enumeration over tiny timetables, judged by a literal checker.

:func:`check_cycle` transcribes README "Problem semantics" rule by rule for
one candidate ``(start, legs, m)`` and returns the broken rules. It shares
nothing with the enumerator or the DFS reference.

:func:`brute_enumerate` generates candidates without any feasibility logic:
every start station, every ordering of every non-empty subset of the trips,
and (mode 2) every insertion of empty legs into the gaps (before the first
trip, between trips, after the last), then every maintenance stop, keeping
the smallest ``m`` the checker accepts. In a gap it inserts up to
``max_empty_per_gap`` empty legs whose stations chain from the previous leg's
destination to the next leg's origin (the last gap ends at the start
station), with every choice of intermediate stations; a gap with three or
more empty legs would need two maintenance stops, which the checker would
reject. Cost grows factorially: keep to about 6 trips in mode 1 and 3-4
trips on 3 stations in mode 2.
"""

from __future__ import annotations

import itertools

from rsbench.formulations.pool import decode_empty, encode_empty

__all__ = ["check_cycle", "brute_enumerate"]


def check_cycle(timetable, params, start: int, legs, m: int) -> list[str]:
    """Violated README rules of the cycle ``(start, legs, m)``; empty if feasible.

    ``legs`` are pool leg codes (trip index ``>= 0`` or an encoded empty leg).
    """
    net = timetable.network
    K = net.n_stations
    H = net.index(params.maintenance_station)
    M = params.maintenance_minutes
    P = timetable.period
    bad: list[str] = []
    L = len(legs)
    if L < 1:
        return ["no legs"]
    sched = [c >= 0 for c in legs]
    if not any(sched):
        bad.append("no scheduled trip")
    if not 0 <= m <= L:
        return bad + [f"m={m} outside 0..{L}"]
    # stations and times of every leg
    o, d, dep, arr, km = [], [], [], [], 0
    for k, c in enumerate(legs):
        if c >= 0:
            o.append(int(timetable.origin[c]))
            d.append(int(timetable.destination[c]))
            km += int(timetable.km[c])
        else:
            a, b = decode_empty(c, K)
            o.append(a)
            d.append(b)
            km += int(net.km[a, b])
            if a == b:
                bad.append(f"leg {k}: empty leg from a station to itself")
    # chaining
    if o[0] != start:
        bad.append("first leg does not depart from the start")
    for k in range(1, L):
        if o[k] != d[k - 1]:
            bad.append(f"leg {k} does not depart where leg {k - 1} arrived")
    if d[-1] != start:
        bad.append("last leg does not arrive at the start")
    # station of each stop
    stop_station = [start] + d
    if stop_station[m] != H:
        bad.append(f"maintenance stop {m} is not at the maintenance station")
    # times, stop by stop: stop k begins at begin[k]
    begin = 0
    for k, c in enumerate(legs):
        if c >= 0:
            dep_k = int(timetable.departure[c])
            arr_k = int(timetable.arrival[c])
        else:
            if k == 0:
                if m != 0:
                    bad.append("empty leg at stop 0 without maintenance there")
                dep_k = begin + M
            elif m == k:
                dep_k = begin + M
            elif not sched[k - 1]:
                bad.append(f"empty leg {k} follows an empty leg without maintenance between")
                dep_k = begin
            else:
                dep_k = begin
            arr_k = dep_k + int(net.minutes[o[k], d[k]])
        duration = dep_k - begin
        if duration < 0:
            bad.append(f"stop {k} has negative duration {duration}")
        if c >= 0 and 1 <= k <= L - 1 and duration < params.min_turnaround:
            bad.append(f"stop {k} shorter than the turnaround")
        if m == k and duration < M:
            bad.append(f"maintenance stop {k} shorter than M")
        begin = arr_k
    if begin > P:
        bad.append("last arrival after the end of the period")
    if m == L and P - begin < M:
        bad.append("final maintenance stop shorter than M")
    if km > params.l_max_km:
        bad.append(f"{km} km over l_max")
    return bad


def _gap_fillings(frm: int, to: int, K: int, max_empty: int):
    """Lists of empty-leg codes going from ``frm`` to ``to`` (0..max_empty legs)."""
    if frm == to:
        yield []
    for n in range(1, max_empty + 1):
        for vias in itertools.product(range(K), repeat=n - 1):
            stations = (frm, *vias, to)
            yield [encode_empty(stations[i], stations[i + 1], K) for i in range(n)]


def brute_enumerate(timetable, params, mode: int = 1, *, max_empty_per_gap: int = 2):
    """All cycles as ``{(start, legs): smallest feasible m}``, by brute force."""
    if mode not in (1, 2):
        raise ValueError(f"mode: expected 1 or 2, got {mode!r}")
    K = timetable.network.n_stations
    n = timetable.n_trips
    found: dict[tuple[int, tuple[int, ...]], int] = {}

    def consider(s, legs):
        for m in range(len(legs) + 1):
            if not check_cycle(timetable, params, s, legs, m):
                found[(s, tuple(legs))] = m
                return

    for s in range(K):
        for r in range(1, n + 1):
            for perm in itertools.permutations(range(n), r):
                if mode == 1:
                    consider(s, list(perm))
                    continue
                # stations the gaps must connect: s -> origin(perm[0]), ...
                ends = [s]
                for t in perm:
                    ends.append(int(timetable.origin[t]))
                    ends.append(int(timetable.destination[t]))
                ends.append(s)
                gaps = [
                    list(_gap_fillings(ends[2 * g], ends[2 * g + 1], K, max_empty_per_gap))
                    for g in range(r + 1)
                ]
                # a gap whose endpoints differ and cannot be bridged: nothing to try
                if any(not opts for opts in gaps):
                    continue
                for choice in itertools.product(*gaps):
                    legs = list(choice[0])
                    for t, fill in zip(perm, choice[1:]):
                        legs.append(t)
                        legs.extend(fill)
                    consider(s, legs)
    return found
