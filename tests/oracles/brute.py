"""Brute-force cycle enumeration over tiny timetables, judged by a literal checker.

:func:`check_cycle` transcribes README "Problem semantics" rule by rule for
one candidate ``(start, legs, stops)`` and returns the broken rules, under
either maintenance rule and with any number of maintenance stations. It
shares nothing with the enumerator or the DFS reference.

:func:`brute_enumerate` generates candidates without any feasibility logic:
every start station, every ordering of every non-empty subset of the trips,
and (mode 2) every insertion of empty legs into the gaps (before the first
trip, between trips, after the last), then every set of maintenance stops
in the canonical order (fewest stops first, then lexicographically; under
``"once"`` the single stops ``0 .. L``), keeping the first one the checker
accepts. In a gap it inserts up to ``max_empty_per_gap`` empty legs whose
stations chain from the previous leg's destination to the next leg's
origin (the last gap ends at the start station), with every choice of
intermediate stations; a gap with three or more empty legs breaks the rule
"at most two empty legs in a row", which the checker rejects. Cost grows
factorially: keep to about 6 trips in mode 1 and 3-4 trips on 3 stations in
mode 2.

Results are ``{(start, legs): m}`` with ``m`` the stop index under
``"once"`` and the ascending tuple of stops under ``"interval"``.
"""

from __future__ import annotations

import itertools

import numpy as np

from rsbench.formulations.pool import decode_empty, encode_empty
from rsbench.instances.model import Network, Params, Timetable

__all__ = ["check_cycle", "brute_enumerate", "random_timetable", "random_case", "canonical_stop_sets"]


class _Data:
    """Plain Python lists of one timetable and its parameters (fast scalar access)."""

    def __init__(self, timetable, params):
        net = timetable.network
        self.K = net.n_stations
        self.maint = {net.index(c) for c in params.maintenance_stations}
        self.interval = params.maintenance_rule == "interval"
        self.M = params.maintenance_minutes
        self.turn = params.min_turnaround
        self.lmax = params.l_max_km
        self.P = timetable.period
        self.origin = [int(x) for x in timetable.origin]
        self.dest = [int(x) for x in timetable.destination]
        self.dep = [int(x) for x in timetable.departure]
        self.arr = [int(x) for x in timetable.arrival]
        self.tkm = [int(x) for x in timetable.km]
        self.ekm = [[int(x) for x in row] for row in net.km]
        self.emin = [[int(x) for x in row] for row in net.minutes]


def check_cycle(timetable, params, start: int, legs, m) -> list[str]:
    """Violated README rules of the cycle ``(start, legs, m)``; empty if feasible.

    ``legs`` are pool leg codes (trip index ``>= 0`` or an encoded empty leg);
    ``m`` is one maintenance stop index or a sequence of them.
    """
    stops = tuple(int(x) for x in m) if np.ndim(m) else (int(m),)
    return list(_violations(_Data(timetable, params), start, legs, stops))


def _violations(D: _Data, start: int, legs, stops: tuple[int, ...]):
    """Yield every broken rule, cheap checks first (so the first one comes fast)."""
    K, M, P = D.K, D.M, D.P
    L = len(legs)
    if L < 1:
        yield "no legs"
        return
    if not stops:
        yield "no maintenance stop"
        return
    if not D.interval and len(stops) != 1:
        yield f"{len(stops)} maintenance stops; the rule 'once' has exactly one"
        return
    if any(not 0 <= x <= L for x in stops):
        yield f"a maintenance stop outside 0..{L}"
        return
    if list(stops) != sorted(set(stops)):
        yield "maintenance stops not ascending"
        return
    S = set(stops)
    sched = [c >= 0 for c in legs]
    if not any(sched):
        yield "no scheduled trip"
    # stations and km of every leg
    o, d, leg_km = [], [], []
    for c in legs:
        if c >= 0:
            o.append(D.origin[c])
            d.append(D.dest[c])
            leg_km.append(D.tkm[c])
        else:
            a, b = decode_empty(c, K)
            o.append(a)
            d.append(b)
            leg_km.append(D.ekm[a][b])
    # station of each stop (stop 0 at the start, stop k where leg k-1 arrived)
    stop_station = [start] + d
    for x in stops:
        if stop_station[x] not in D.maint:
            yield f"maintenance stop {x} is not at a maintenance station"
    # an empty leg departs right after a scheduled trip, or from a maintenance stop
    for k in range(L):
        if not sched[k] and k not in S:
            if k == 0:
                yield "empty leg at stop 0 without maintenance there"
            elif not sched[k - 1]:
                yield f"empty leg {k} follows an empty leg without maintenance between"
    if D.interval:
        # km between consecutive stops; the last one to the end plus the start to the first
        for x, y in zip(stops, stops[1:]):
            if sum(leg_km[x:y]) > D.lmax:
                yield f"{sum(leg_km[x:y])} km between maintenance stops {x} and {y}, over l_max"
        wrap = sum(leg_km[stops[-1]:]) + sum(leg_km[: stops[0]])
        if wrap > D.lmax:
            yield f"{wrap} km from maintenance stop {stops[-1]} around to stop {stops[0]}, over l_max"
    elif sum(leg_km) > D.lmax:
        yield f"{sum(leg_km)} km over l_max"
    for k in range(L):
        if not sched[k] and o[k] == d[k]:
            yield f"leg {k}: empty leg from a station to itself"
    for k in range(2, L):
        if not (sched[k] or sched[k - 1] or sched[k - 2]):
            yield f"legs {k - 2}..{k}: three empty legs in a row"
    # chaining
    if o[0] != start:
        yield "first leg does not depart from the start"
    for k in range(1, L):
        if o[k] != d[k - 1]:
            yield f"leg {k} does not depart where leg {k - 1} arrived"
    if d[-1] != start:
        yield "last leg does not arrive at the start"
    # times, stop by stop: stop k begins at `begin`
    begin = 0
    for k, c in enumerate(legs):
        if c >= 0:
            dep_k, arr_k = D.dep[c], D.arr[c]
        else:
            dep_k = begin + M if k in S else begin  # (where an empty leg may depart: checked above)
            arr_k = dep_k + D.emin[o[k]][d[k]]
        duration = dep_k - begin
        if duration < 0:
            yield f"stop {k} has negative duration {duration}"
        if c >= 0 and 1 <= k <= L - 1 and duration < D.turn:
            yield f"stop {k} shorter than the turnaround"
        if k in S and duration < M:
            yield f"maintenance stop {k} shorter than M"
        begin = arr_k
    if begin > P:
        yield "last arrival after the end of the period"
    if L in S and P - begin < M:
        yield "final maintenance stop shorter than M"


def _times_can_work(D: _Data, legs) -> bool:
    """False when the legs miss a departure even without any maintenance delay.

    Maintenance only delays (an empty leg leaves ``M`` later at a maintenance
    stop), so such legs fail the checker for every set of stops.
    """
    begin = 0
    for k, c in enumerate(legs):
        if c >= 0:
            wait = D.dep[c] - begin
            if wait < 0 or (1 <= k <= len(legs) - 1 and wait < D.turn):
                return False
            begin = D.arr[c]
        else:
            a, b = decode_empty(c, D.K)
            begin += D.emin[a][b]
    return begin <= D.P


def canonical_stop_sets(stops, interval: bool):
    """Every candidate set of maintenance stops drawn from ``stops`` (ascending), in the canonical order.

    ``"once"``: the single stops; ``"interval"``: all non-empty subsets,
    fewest stops first, then lexicographically.
    """
    stops = sorted(stops)
    sizes = range(1, len(stops) + 1) if interval else (1,)
    for r in sizes:
        yield from itertools.combinations(stops, r)


def _gap_fillings(frm: int, to: int, K: int, max_empty: int):
    """Lists of empty-leg codes going from ``frm`` to ``to`` (0..max_empty legs)."""
    if frm == to:
        yield []
    for n in range(1, max_empty + 1):
        for vias in itertools.product(range(K), repeat=n - 1):
            stations = (frm, *vias, to)
            yield [encode_empty(stations[i], stations[i + 1], K) for i in range(n)]


def brute_enumerate(timetable, params, mode: int = 1, *, max_empty_per_gap: int = 2):
    """All cycles as ``{(start, legs): canonical stops}``, by brute force.

    The value is the smallest feasible stop under ``"once"`` and the first
    feasible set of :func:`canonical_stop_sets` (a tuple) under
    ``"interval"``.
    """
    if mode not in (1, 2):
        raise ValueError(f"mode: expected 1 or 2, got {mode!r}")
    data = _Data(timetable, params)
    K = data.K
    n = timetable.n_trips
    found: dict[tuple[int, tuple[int, ...]], object] = {}

    def consider(s, legs):
        # legs that do not chain from s back to s are no cycle with any stops (the checker would say so)
        stations = [s]
        for c in legs:
            a, b = (data.origin[c], data.dest[c]) if c >= 0 else decode_empty(c, K)
            if a != stations[-1]:
                return
            stations.append(b)
        if stations[-1] != s:
            return
        if not _times_can_work(data, legs):
            return
        # stops at other stations the checker would reject anyway
        at_maint = [k for k, x in enumerate([s] + [_dest(c) for c in legs]) if x in data.maint]
        for stops in canonical_stop_sets(at_maint, data.interval):
            if next(_violations(data, s, legs, stops), None) is None:
                found[(s, tuple(legs))] = stops if data.interval else stops[0]
                return

    def _dest(c):
        return data.dest[c] if c >= 0 else decode_empty(c, K)[1]

    for s in range(K):
        for r in range(1, n + 1):
            for perm in itertools.permutations(range(n), r):
                if mode == 1:
                    consider(s, list(perm))
                    continue
                # stations the gaps must connect: s -> origin(perm[0]), ...
                ends = [s]
                for t in perm:
                    ends.append(data.origin[t])
                    ends.append(data.dest[t])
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


def random_timetable(seed: int, n_trips: int, n_stations: int, *, days: int = 1) -> tuple[Timetable, Params]:
    """A small random timetable with parameters that make cycles likely but not certain.

    About two thirds of the trips come from random walks of a train that
    starts somewhere, waits 0-180 min between trips and mostly comes home
    again, so that real cycles exist; the rest are random trips. The network has random
    (asymmetric) km 50-400 and minutes 30-240. Parameters vary with the
    seed: the maintenance station is a random station (often one the walks
    pass), ``M`` in {0, 60, 120, 300}, turnaround in {0, 0, 20, 60} and
    ``l_max_km`` between about two and five average trips, so that the
    distance limit binds. Same seed, same result.
    """
    rng = np.random.default_rng(seed)
    K = n_stations
    km = rng.integers(50, 401, size=(K, K))
    mins = rng.integers(30, 241, size=(K, K))
    np.fill_diagonal(km, 0)
    np.fill_diagonal(mins, 0)
    codes = tuple(f"S{i}" for i in range(K))
    net = Network(codes, km, mins)
    P = days * 1440
    o, d, dep, arr, tkm = [], [], [], [], []

    def add(a, b, t):
        dur = int(mins[a, b]) + int(rng.integers(0, 31))
        t = min(t, P - dur)
        o.append(a)
        d.append(b)
        dep.append(t)
        arr.append(t + dur)
        tkm.append(int(km[a, b]) + int(rng.integers(-20, 21)))

    n_walk = (2 * n_trips + 2) // 3
    while len(o) < n_walk:
        home = here = int(rng.integers(K))
        t = int(rng.integers(0, P // 3))
        for step in range(int(rng.integers(2, 5))):
            if len(o) >= n_walk or t >= P - 60:
                break
            last = step > 0 and (rng.random() < 0.5 or len(o) + 1 >= n_walk)
            if last and here != home:
                nxt = home
            else:
                nxt = int(rng.choice([x for x in range(K) if x != here]))
            add(here, nxt, t)
            t = arr[-1] + int(rng.integers(0, 181))
            here = nxt
            if nxt == home:
                break
    while len(o) < n_trips:
        a, b = rng.choice(K, size=2, replace=False)
        add(int(a), int(b), int(rng.integers(0, P - 60)))
    tt = Timetable(net, tuple(f"t{i}" for i in range(n_trips)), o, d, dep, arr, tkm, days)
    mean_km = float(np.mean(tkm))
    params = Params(
        maintenance_station=codes[int(rng.choice(o + d))],
        maintenance_minutes=int(rng.choice([0, 60, 120, 300])),
        l_max_km=max(1, int(mean_km * rng.uniform(2.0, 5.0))),
        min_turnaround=int(rng.choice([0, 0, 20, 60])),
    )
    return tt, params


def random_case(seed: int, n_trips: int, n_stations: int, *, rule: str = "once", n_maint: int = 1,
                days: int = 1) -> tuple[Timetable, Params]:
    """:func:`random_timetable` with the maintenance rule and ``n_maint`` maintenance stations.

    The timetable and the first station are those of :func:`random_timetable`
    (same seed); the further stations are drawn from the other stations by a
    second generator of the same seed. Under ``"interval"`` ``l_max_km`` is
    redrawn between 1.5 and 3 average trips, so that longer cycles need
    several maintenance stops.
    """
    tt, params = random_timetable(seed, n_trips, n_stations, days=days)
    rng = np.random.default_rng([seed, 7])
    first = params.maintenance_station
    others = [c for c in tt.network.codes if c != first]
    extra = [str(c) for c in rng.choice(others, size=min(n_maint - 1, len(others)), replace=False)] if n_maint > 1 else []
    changes = {"maintenance_stations": (first, *extra), "maintenance_rule": rule}
    if rule == "interval":
        changes["l_max_km"] = max(1, int(float(np.mean(tt.km)) * rng.uniform(1.5, 3.0)))
    return tt, params.replace(**changes)
