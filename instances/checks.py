"""Checks on an instance before any solver work starts.

:func:`unserviceable_trips` finds the trips that no feasible mode-2 cycle
(README "Problem semantics") can contain: such a timetable has no complete
plan, and every solver should refuse it up front, naming the trips. Both
maintenance rules and any number of maintenance stations ``H`` apply.

Method
------
1. *Exact under the rule "once"* (``_exact_serviceable``), for every trip:
   a dynamic programme over prefixes and suffixes through the trips, in a
   numba kernel. It is exact because after a scheduled trip the train's
   place and time are fixed, so only the km used and whether maintenance
   happened matter for what can follow: the minimum km per maintenance
   flag. A connection from an arrival at ``x`` to a departure from ``y``
   is a wait or one empty leg, or a maintenance stop at ``h`` in ``H``
   with at most one empty leg before and one after; each of these ``1 +
   |H|`` kinds needs ``need[x, y, c]`` minutes and costs ``cost[x, y, c]``
   km, whatever the trips. So the best source of a trip ``j2`` through
   kind ``c`` is the least prefix km over the trips arriving at ``x`` by
   ``dep[j2] - need[x, y, c]``: a running minimum per ``(x, y, c)``,
   advanced along the trips in arrival order while the targets come in
   departure order (suffixes: the mirror image). ``O(n log n + K^3 |H|
   n)`` time, ``O(K n)`` memory. Under "interval" a "once" cycle is an
   "interval" cycle, so this is a sufficient check.
2. Under ``"interval"``, for the trips left: the *cheap constructions*
   (``_single_trip_ok``), the cycles whose only scheduled trip is ``i``
   (an optional empty leg from a maintenance station, the trip, nothing or
   one empty leg or two with a maintenance station between them, every set
   of maintenance stops), then the *exact* programme
   ``_exact_serviceable_interval``: per prefix the Pareto front of (km
   before the first maintenance stop, km since the last), per suffix of
   (km to the first, km after the last), over every way of connecting two
   trips (at most two empty legs, any choice of maintenance stops between
   them). As under "once" the sources of each gap option are aggregated
   in time order (the least unmaintained km and the front of the union),
   ``O(n log n + K^2 Q n F)`` time for ``Q`` gap options and fronts of
   ``F`` labels, ``O(K n F)`` memory.

The quadratic programmes these replaced (every pair of trips tried) are
kept as the reference in ``tests/oracles/serviceable_quadratic.py``.

Both parts re-derive feasibility from the README rules in this module (the
``instances`` layer does not depend on ``formulations``).
"""

from __future__ import annotations

import itertools

import numba
import numpy as np

from .model import Instance

__all__ = ["unserviceable_trips", "cycle_feasible"]


def cycle_feasible(inst: Instance, start: int, legs, m) -> bool:
    """Whether a cycle given by station indices is feasible (README rules).

    ``legs`` is a sequence of ``("T", i)`` (scheduled trip ``i``) and
    ``("E", a, b)`` (empty leg ``a -> b``); ``m`` the maintenance stop index,
    or a sequence of them (one under the rule ``"once"``).

    Examples
    --------
    >>> from rsbench.instances.model import Instance, Network, Params, Timetable, Trip
    >>> net = Network(("A", "B"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    >>> tt = Timetable.from_trips(net, [Trip("t1", "A", "B", 200, 260, 100)], days=1)
    >>> inst = Instance("x", tt, Params(maintenance_station="A"))
    >>> cycle_feasible(inst, 0, [("T", 0), ("E", 1, 0)], 0)   # maintenance 0..200 at A
    True
    >>> cycle_feasible(inst, 0, [("E", 0, 1)], 0)   # no scheduled trip
    False
    """
    tt = inst.timetable
    net = tt.network
    p = inst.params
    depots = set(inst.maintenance_indices)
    mm, tau, period = p.maintenance_minutes, p.min_turnaround, tt.period
    stops = [m] if isinstance(m, (int, np.integer)) else list(m)
    n_legs = len(legs)
    if n_legs == 0 or not stops or stops != sorted(set(stops)) or not all(0 <= x <= n_legs for x in stops):
        return False
    if p.maintenance_rule == "once" and len(stops) != 1:
        return False
    chosen = set(stops)
    cur, t, prev, in_row = start, 0, None, 0
    km_at = [0]  # km at each stop
    scheduled = 0
    for k, leg in enumerate(legs):
        here = k in chosen
        if here and cur not in depots:
            return False
        if leg[0] == "T":
            i = leg[1]
            if tt.origin[i] != cur:
                return False
            dep = int(tt.departure[i])
            need = t + (tau if k >= 1 else 0)
            if here:
                need = max(need, t + mm)
            if dep < need:
                return False
            t = int(tt.arrival[i])
            cur = int(tt.destination[i])
            km_at.append(km_at[-1] + int(tt.km[i]))
            scheduled += 1
            in_row = 0
        else:
            _, a, b = leg
            if a != cur or a == b or in_row == 2:
                return False
            if here:
                dep = t + mm
            elif k >= 1 and prev == "T":
                dep = t
            else:
                return False
            t = dep + int(net.minutes[a, b])
            cur = b
            km_at.append(km_at[-1] + int(net.km[a, b]))
            in_row += 1
        prev = leg[0]
    if cur != start or t > period or scheduled == 0:
        return False
    if n_legs in chosen and (cur not in depots or period - t < mm):
        return False
    total = km_at[-1]
    if p.maintenance_rule == "once":
        return total <= p.l_max_km
    gaps = [km_at[y] - km_at[x] for x, y in zip(stops, stops[1:])]
    gaps.append(total - km_at[stops[-1]] + km_at[stops[0]])  # around the end of the period
    return max(gaps) <= p.l_max_km


def _single_trip_ok(inst: Instance, i: int) -> bool:
    tt = inst.timetable
    depots = inst.maintenance_indices
    a, b = int(tt.origin[i]), int(tt.destination[i])
    interval = inst.params.maintenance_rule == "interval"
    for s in dict.fromkeys((a, *depots)):
        prefixes = [[]] if s == a else []
        if s in depots and a != s:
            prefixes.append([("E", s, a)])
        suffixes = [[]] if b == s else [[("E", b, s)]]
        for h in depots:
            if h != b and h != s:
                suffixes.append([("E", b, h), ("E", h, s)])
        for pre in prefixes:
            for suf in suffixes:
                legs = pre + [("T", i)] + suf
                n_stops = len(legs) + 1
                sets = (
                    [list(c) for r in range(1, n_stops + 1) for c in itertools.combinations(range(n_stops), r)]
                    if interval
                    else [[m] for m in range(n_stops)]
                )
                if any(cycle_feasible(inst, s, legs, m) for m in sets):
                    return True
    return False


INF = np.iinfo(np.int64).max // 4


@numba.njit(cache=True)
def _connections(K, hs, mm, tau, ekm, emin):
    """Every way to connect two trips: ``need[x, y, c]`` minutes and ``cost[x, y, c]`` km.

    From an arrival at ``x`` to a departure from ``y``: ``c = 0`` without
    maintenance (a wait, or one empty leg), ``c = 1 + i`` with one
    maintenance stop at ``hs[i]`` (at most one empty leg before it and one
    after). The connection is possible iff ``departure - arrival >= need``.
    """
    C = 1 + hs.shape[0]
    need = np.empty((K, K, C), dtype=np.int64)
    cost = np.empty((K, K, C), dtype=np.int64)
    mt = max(mm, tau)
    for x in range(K):
        for y in range(K):
            if x == y:
                need[x, y, 0] = tau
                cost[x, y, 0] = 0
            else:
                need[x, y, 0] = emin[x, y] + tau
                cost[x, y, 0] = ekm[x, y]
            for i in range(hs.shape[0]):
                h = hs[i]
                if x == h and y == h:
                    need[x, y, 1 + i] = mt
                    cost[x, y, 1 + i] = 0
                elif x == h:
                    need[x, y, 1 + i] = mm + emin[h, y] + tau
                    cost[x, y, 1 + i] = ekm[h, y]
                elif y == h:
                    need[x, y, 1 + i] = emin[x, h] + mt
                    cost[x, y, 1 + i] = ekm[x, h]
                else:
                    need[x, y, 1 + i] = emin[x, h] + mm + emin[h, y] + tau
                    cost[x, y, 1 + i] = ekm[x, h] + ekm[h, y]
    return need, cost


@numba.njit(cache=True)
def _station_lists(st, key, K):
    """The trips grouped by station ``st[j]``, each group in increasing ``key``: ``(ptr, trips)`` (CSR)."""
    n = st.shape[0]
    ptr = np.zeros(K + 1, dtype=np.int64)
    for j in range(n):
        ptr[st[j] + 1] += 1
    for x in range(K):
        ptr[x + 1] += ptr[x]
    order = np.argsort(key, kind="mergesort")
    fill = ptr[:-1].copy()
    trips = np.empty(n, dtype=np.int64)
    for j in order:
        trips[fill[st[j]]] = j
        fill[st[j]] += 1
    return ptr, trips


@numba.njit(cache=True)
def _serviceable_core(o, d, dep, arr, tkm, ekm, emin, hs, mm, tau, period, lmax):
    n = o.shape[0]
    K = ekm.shape[0]
    C = 1 + hs.shape[0]
    is_h = np.zeros(K, dtype=np.bool_)
    for h in hs:
        is_h[h] = True
    pre = np.full((n, K, 2), INF, dtype=np.int64)
    suf = np.full((n, K, 2), INF, dtype=np.int64)
    # starts: (s, minute 0) -> first trip j
    for j in range(n):
        y = o[j]
        pre[j, y, 0] = tkm[j]
        if is_h[y] and dep[j] >= mm:
            pre[j, y, 1] = tkm[j]
        for h in hs:
            if y != h and dep[j] >= mm + emin[h, y] + tau:
                pre[j, h, 1] = min(pre[j, h, 1], ekm[h, y] + tkm[j])
    # ends: after trip j -> back at s by the end of the period
    for j in range(n):
        x = d[j]
        t = arr[j]
        for s in range(K):
            if x == s:
                suf[j, s, 0] = 0
                if is_h[s] and period - t >= mm:
                    suf[j, s, 1] = 0
            else:
                a2 = t + emin[x, s]
                if a2 <= period:
                    suf[j, s, 0] = min(suf[j, s, 0], ekm[x, s])
                    if is_h[s] and period - a2 >= mm:
                        suf[j, s, 1] = min(suf[j, s, 1], ekm[x, s])
            for h in hs:
                if s == h:
                    continue
                if x == h:
                    if t + mm + emin[h, s] <= period:
                        suf[j, s, 1] = min(suf[j, s, 1], ekm[h, s])
                elif t + emin[x, h] + mm + emin[h, s] <= period:
                    suf[j, s, 1] = min(suf[j, s, 1], ekm[x, h] + ekm[h, s])
    need, cost = _connections(K, hs, mm, tau, ekm, emin)
    # forward, trips j2 in departure order: best[x, y, c, s, f] is the least prefix km over the
    # trips j arriving at x with arr[j] + need[x, y, c] <= dep[j2] (all done: arr[j] <= dep[j2])
    aptr, atrips = _station_lists(d, arr, K)
    ptr = np.empty((K, K, C), dtype=np.int64)
    for x in range(K):
        ptr[x] = aptr[x]
    best = np.full((K, K, C, K, 2), INF, dtype=np.int64)
    for j2 in range(n):
        y = o[j2]
        w = tkm[j2]
        for x in range(K):
            hi = aptr[x + 1]
            for c in range(C):
                q = ptr[x, y, c]
                thr = dep[j2] - need[x, y, c]
                while q < hi and arr[atrips[q]] <= thr:
                    j = atrips[q]
                    for s in range(K):
                        for f in range(2):
                            if pre[j, s, f] < best[x, y, c, s, f]:
                                best[x, y, c, s, f] = pre[j, s, f]
                    q += 1
                ptr[x, y, c] = q
                k = cost[x, y, c] + w
                for s in range(K):
                    if c == 0:
                        for f in range(2):
                            v = best[x, y, 0, s, f]
                            if v < INF and v + k < pre[j2, s, f]:
                                pre[j2, s, f] = v + k
                    else:
                        v = min(best[x, y, c, s, 0], best[x, y, c, s, 1])
                        if v < INF and v + k < pre[j2, s, 1]:
                            pre[j2, s, 1] = v + k
    # backward, trips j by decreasing arrival: best[x, y, c, s, f] is the least km + suffix km over
    # the trips j2 from y with dep[j2] >= arr[j] + need[x, y, c] (all done: arr[j2] > arr[j])
    dptr, dtrips = _station_lists(o, dep, K)
    for x in range(K):
        for y in range(K):
            ptr[x, y] = dptr[y + 1]
    best[:] = INF
    by_arr = np.argsort(arr, kind="mergesort")
    for r in range(n - 1, -1, -1):
        j = by_arr[r]
        x = d[j]
        for y in range(K):
            lo = dptr[y]
            for c in range(C):
                q = ptr[x, y, c]
                thr = arr[j] + need[x, y, c]
                while q > lo and dep[dtrips[q - 1]] >= thr:
                    j2 = dtrips[q - 1]
                    w = tkm[j2]
                    for s in range(K):
                        for f in range(2):
                            v = suf[j2, s, f]
                            if v < INF and v + w < best[x, y, c, s, f]:
                                best[x, y, c, s, f] = v + w
                    q -= 1
                ptr[x, y, c] = q
                k = cost[x, y, c]
                for s in range(K):
                    if c == 0:
                        for f in range(2):
                            v = best[x, y, 0, s, f]
                            if v < INF and v + k < suf[j, s, f]:
                                suf[j, s, f] = v + k
                    else:
                        v = min(best[x, y, c, s, 0], best[x, y, c, s, 1])
                        if v < INF and v + k < suf[j, s, 1]:
                            suf[j, s, 1] = v + k
    ok = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        for s in range(K):
            b = INF
            if pre[j, s, 1] < INF:
                q = min(suf[j, s, 0], suf[j, s, 1])
                if q < INF:
                    b = min(b, pre[j, s, 1] + q)
            if pre[j, s, 0] < INF and suf[j, s, 1] < INF:
                b = min(b, pre[j, s, 0] + suf[j, s, 1])
            if b <= lmax:
                ok[j] = True
                break
    return ok


def _sorted_trip_arrays(inst: Instance):
    """The trips' arrays in departure order (and the order)."""
    tt = inst.timetable
    order = np.argsort(tt.departure, kind="stable")
    arrays = tuple(
        np.ascontiguousarray(a[order]) for a in (tt.origin, tt.destination, tt.departure, tt.arrival, tt.km)
    )
    return order, arrays


def _exact_serviceable(inst: Instance, core=None) -> np.ndarray:
    """Exact under the rule "once": for every trip, whether some feasible mode-2 cycle contains it.

    Dynamic programme over the trips in departure order. After a scheduled
    trip ``j`` the train is at ``destination[j]`` at ``arrival[j]``, fixed
    times, so the minimum km of a prefix (start ``s`` at minute 0 .. trip
    ``j`` done) for each maintenance flag decides feasibility of every
    continuation; the same holds backwards for suffixes (after trip ``j`` ..
    back at ``s`` by ``P``). Between two trips a *connection* is a direct
    wait, one empty leg, or (with maintenance) a wait at a station ``h`` of
    ``H`` with at most one empty leg before and one after. Trip ``i`` is
    serviceable iff for some ``s``: ``pre[s, f1, i] + suf[s, f2, i] <=
    l_max`` with ``f1 or f2``. ``O(n log n + K^3 |H| n)`` time (numba; see the module docstring), ``O(K n)``
    memory. (Under "interval" a sufficient check: a "once" cycle is an
    "interval" cycle.) ``core``: the kernel, default the near-linear one
    (the tests pass the quadratic reference of ``tests/oracles``).
    """
    tt = inst.timetable
    net = tt.network
    p = inst.params
    order, (o, d, dep, arr, tkm) = _sorted_trip_arrays(inst)
    ok_sorted = (core or _serviceable_core)(
        o, d, dep, arr, tkm,
        np.ascontiguousarray(net.km),
        np.ascontiguousarray(net.minutes),
        np.array(inst.maintenance_indices, dtype=np.int64),
        p.maintenance_minutes,
        p.min_turnaround,
        tt.period,
        p.l_max_km,
    )
    ok = np.empty(tt.n_trips, dtype=bool)
    ok[order] = ok_sorted
    return ok


# --- the rule "interval" ------------------------------------------------------------------

#: where a gap between two scheduled legs (or the period's ends) lies in the cycle
_CONN, _START, _END = 0, 1, 2


def _gap_options(inst: Instance, context: int) -> np.ndarray:
    """Every non-dominated way through a gap, by station pair: ``(need, kind, a, b)``.

    A gap runs from a stop at ``x`` to a scheduled departure from ``y``
    (``_CONN``: after a scheduled trip; ``_START``: from stop 0 at ``x`` at
    minute 0) or to the end of the period at ``y`` (``_END``), through at
    most two empty legs ``x -> z -> y``, each of its stops maintained or
    not (README rules: maintenance only at ``H``; an empty leg right after a
    scheduled trip or from a maintenance stop; a maintenance stop followed
    by an empty leg delays it ``M``, followed by a scheduled leg lasts ``M``;
    the turnaround before a scheduled leg at a stop ``k >= 1``; maintenance
    in the final stop needs ``P - r >= M``). ``need``: the least minutes
    from the gap's start to the departure (``_END``: to the end of the
    period). ``kind`` 0 (no maintenance): ``a`` = its km. ``kind`` 1: ``a``
    the km before its first maintenance stop, ``b`` after its last, the km
    between two of its stops ``<= l_max``. Returns ``(K, K, Q, 4)`` with
    ``need = -1`` for unused rows.
    """
    net = inst.timetable.network
    p = inst.params
    K = net.n_stations
    depots = set(inst.maintenance_indices)
    M, tau, lmax = p.maintenance_minutes, p.min_turnaround, p.l_max_km
    ekm, emin = net.km, net.minutes
    table: dict[tuple[int, int], list[tuple[int, int, int, int]]] = {}
    for x in range(K):
        for y in range(K):
            paths = [[x]] if x == y else [[x, y]]
            paths += [[x, z, y] for z in range(K) if z != x and z != y]
            found = []
            for path in paths:
                m = len(path) - 1
                legs = [(path[k], path[k + 1]) for k in range(m)]
                for mask in itertools.product((0, 1), repeat=m + 1):
                    if any(mask[k] and path[k] not in depots for k in range(m + 1)):
                        continue
                    # an empty leg departs right after the scheduled trip, or from a maintenance stop
                    if any(not mask[k] and not (k == 0 and context != _START) for k in range(m)):
                        continue
                    r = 0
                    for k, (u, v) in enumerate(legs):
                        r += M * mask[k] + int(emin[u, v])
                    if context == _CONN:
                        need = r + max(tau, M * mask[m])
                    elif context == _START:
                        need = r + max(tau if m >= 1 else 0, M * mask[m])
                    else:
                        need = r + M * mask[m]
                    km = [int(ekm[u, v]) for u, v in legs]
                    pos = [k for k in range(m + 1) if mask[k]]
                    if not pos:
                        found.append((need, 0, sum(km), 0))
                        continue
                    parts = [sum(km[pos[i]:pos[i + 1]]) for i in range(len(pos) - 1)]
                    a, b = sum(km[: pos[0]]), sum(km[pos[-1]:])
                    if max([a, b, *parts]) <= lmax:
                        found.append((need, 1, a, b))
            table[(x, y)] = [
                o for o in found
                if not any(q != o and q[1] == o[1] and q[0] <= o[0] and q[2] <= o[2] and q[3] <= o[3] for q in found)
            ]
    width = max(1, max(len(v) for v in table.values()))
    out = np.full((K, K, width, 4), -1, dtype=np.int64)
    for (x, y), opts in table.items():
        for q, o in enumerate(sorted(set(opts))):
            out[x, y, q] = o
    return out


_OVERFLOW = -1


@numba.njit(cache=True, inline="always")
def _front_add(fh, ft, fn, s, j, h, t):
    """Add ``(h, t)`` to the Pareto front of ``(s, j)`` (both smaller is better); ``False`` if it is full."""
    n = fn[s, j]
    for i in range(n):
        if fh[s, j, i] <= h and ft[s, j, i] <= t:
            return True
    k = 0
    for i in range(n):
        if not (h <= fh[s, j, i] and t <= ft[s, j, i]):
            fh[s, j, k] = fh[s, j, i]
            ft[s, j, k] = ft[s, j, i]
            k += 1
    if k >= fh.shape[2]:
        fn[s, j] = k
        return False
    fh[s, j, k] = h
    ft[s, j, k] = t
    fn[s, j] = k + 1
    return True


@numba.njit(cache=True, inline="always")
def _gap_option(table, x, y, q, gap):
    """Option ``q`` of ``table`` from ``x`` to ``y`` as ``(kind, a, b)``; ``kind = -1`` if unused or too slow for ``gap``."""
    need = table[x, y, q, 0]
    if need < 0 or gap < need:
        return -1, 0, 0
    return table[x, y, q, 1], table[x, y, q, 2], table[x, y, q, 3]


@numba.njit(cache=True)
def _merge(aV, ah, at, an, slot, V, fh, ft, fn, j, w):
    """Fold trip ``j``'s labels into the aggregate ``slot``: ``aV = min(aV, V + w)``, front ``(h + w, t)``.

    ``False`` when the aggregate front is full.
    """
    for s in range(aV.shape[0]):
        if V[s, j] < INF and V[s, j] + w < aV[s, slot]:
            aV[s, slot] = V[s, j] + w
        for i in range(fn[s, j]):
            if not _front_add(ah, at, an, s, slot, fh[s, j, i] + w, ft[s, j, i]):
                return False
    return True


@numba.njit(cache=True)
def _extend_prefixes(sP0, sh, st, sn, slot, P0, ph, pt, pn, j2, kind, a, b, w, lmax):
    """Prefixes of the aggregate ``slot``, then a gap option ``(kind, a, b)`` and trip ``j2`` of ``w`` km.

    The aggregate holds the least unmaintained km ``sP0`` and the Pareto
    front ``(sh, st)`` over every trip that reaches the gap in time.
    Without maintenance in the gap the km add up; through one the first
    stop is in the gap (from ``sP0``) or earlier (the least head whose tail
    reaches the gap within ``l_max``), and the tail restarts at ``b + w``.
    ``False`` when a front is full.
    """
    for s in range(sP0.shape[0]):
        if kind == 0:
            if sP0[s, slot] + a + w <= lmax:
                P0[s, j2] = min(P0[s, j2], sP0[s, slot] + a + w)
            for i in range(sn[s, slot]):
                t2 = st[s, slot, i] + a + w
                if t2 <= lmax and not _front_add(ph, pt, pn, s, j2, sh[s, slot, i], t2):
                    return False
        elif b + w <= lmax:
            h = INF
            if sP0[s, slot] + a <= lmax:
                h = sP0[s, slot] + a  # the first maintenance stop is in this gap
            for i in range(sn[s, slot]):
                if st[s, slot, i] + a <= lmax and sh[s, slot, i] < h:
                    h = sh[s, slot, i]
            if h < INF and not _front_add(ph, pt, pn, s, j2, h, b + w):
                return False
    return True


@numba.njit(cache=True)
def _extend_suffixes(sQ0, sf, sl, sn, slot, Q0, qf, ql, qn, j, kind, a, b, lmax):
    """Suffixes after trip ``j`` through a gap option ``(kind, a, b)`` and the aggregate ``slot``.

    The aggregate holds, over every trip ``j2`` the gap reaches in time,
    the least ``w_j2 + Q0`` and the front of ``(w_j2 + f, l)``. ``False``
    when a front is full.
    """
    for s in range(sQ0.shape[0]):
        if kind == 0:
            if a + sQ0[s, slot] <= lmax:
                Q0[s, j] = min(Q0[s, j], a + sQ0[s, slot])
            for i in range(sn[s, slot]):
                f2 = a + sf[s, slot, i]
                if f2 <= lmax and not _front_add(qf, ql, qn, s, j, f2, sl[s, slot, i]):
                    return False
        else:
            last = INF
            if b + sQ0[s, slot] <= lmax:
                last = b + sQ0[s, slot]  # the last maintenance stop is in this gap
            for i in range(sn[s, slot]):
                if b + sf[s, slot, i] <= lmax and sl[s, slot, i] < last:
                    last = sl[s, slot, i]
            if last < INF and not _front_add(qf, ql, qn, s, j, a, last):
                return False
    return True


@numba.njit(cache=True)
def _interval_ends(o, d, dep, arr, tkm, start, end, period, lmax, P0, ph, pt, pn, Q0, qf, ql, qn):
    """The one-trip prefixes (from stop 0 to each trip) and suffixes (after it to the period's end).

    ``False`` when a front is full.
    """
    n = o.shape[0]
    K = start.shape[0]
    Q = start.shape[2]
    for j in range(n):
        y = o[j]
        for s in range(K):
            for q in range(Q):
                kind, a, b = _gap_option(start, s, y, q, dep[j])
                if kind < 0:
                    continue
                if kind == 0:
                    if a + tkm[j] <= lmax:
                        P0[s, j] = min(P0[s, j], a + tkm[j])
                elif b + tkm[j] <= lmax:
                    if not _front_add(ph, pt, pn, s, j, a, b + tkm[j]):
                        return False
        x = d[j]
        for s in range(K):
            for q in range(Q):
                kind, a, b = _gap_option(end, x, s, q, period - arr[j])
                if kind < 0:
                    continue
                if kind == 0:
                    Q0[s, j] = min(Q0[s, j], a)
                elif not _front_add(qf, ql, qn, s, j, a, b):
                    return False
    return True


@numba.njit(cache=True)
def _label_arrays(K, n, cap):
    """Per start and trip: prefixes ``P0`` (unmaintained km) and the front ``(h, t)``; suffixes ``Q0`` and ``(f, l)``."""
    # prefixes: P0 unmaintained km; front (h, t)
    P0 = np.full((K, n), INF, dtype=np.int64)
    ph = np.zeros((K, n, cap), dtype=np.int64)
    pt = np.zeros((K, n, cap), dtype=np.int64)
    pn = np.zeros((K, n), dtype=np.int64)
    # suffixes: Q0 unmaintained km; front (f, l): km to the first stop, from the last one
    Q0 = np.full((K, n), INF, dtype=np.int64)
    qf = np.zeros((K, n, cap), dtype=np.int64)
    ql = np.zeros((K, n, cap), dtype=np.int64)
    qn = np.zeros((K, n), dtype=np.int64)
    return P0, ph, pt, pn, Q0, qf, ql, qn


@numba.njit(cache=True)
def _interval_ok(ok, P0, ph, pt, pn, Q0, qf, ql, qn, lmax):
    """Set ``ok[j]`` when a prefix through trip ``j`` and a suffix after it close a cycle."""
    n = ok.shape[0]
    K = P0.shape[0]
    # trip j on a cycle from s: a prefix through j and a suffix after it, with a maintenance stop
    for j in range(n):
        for s in range(K):
            if ok[j]:
                break
            p0 = P0[s, j]
            q0 = Q0[s, j]
            for i in range(qn[s, j]):
                if ql[s, j, i] + p0 + qf[s, j, i] <= lmax:
                    ok[j] = True
            for i in range(pn[s, j]):
                if pt[s, j, i] + q0 + ph[s, j, i] <= lmax:
                    ok[j] = True
                for i2 in range(qn[s, j]):
                    if pt[s, j, i] + qf[s, j, i2] <= lmax and ql[s, j, i2] + ph[s, j, i] <= lmax:
                        ok[j] = True


@numba.njit(cache=True)
def _interval_core(o, d, dep, arr, tkm, conn, start, end, period, lmax, cap):
    """Whether each trip (sorted by departure) lies on an "interval" cycle; see ``_exact_serviceable_interval``.

    Returns ``(ok, status)``; status ``_OVERFLOW`` when a front needs more
    than ``cap`` labels.
    """
    n = o.shape[0]
    K = conn.shape[0]
    Q = conn.shape[2]
    ok = np.zeros(n, dtype=np.bool_)
    P0, ph, pt, pn, Q0, qf, ql, qn = _label_arrays(K, n, cap)
    if not _interval_ends(o, d, dep, arr, tkm, start, end, period, lmax, P0, ph, pt, pn, Q0, qf, ql, qn):
        return ok, _OVERFLOW
    # one aggregate per gap option (x, y, q), slot (x * K + y) * Q + q, over the trips that reach it in time
    S = K * K * Q
    aV = np.full((K, S), INF, dtype=np.int64)
    ah = np.zeros((K, S, cap), dtype=np.int64)
    at = np.zeros((K, S, cap), dtype=np.int64)
    an = np.zeros((K, S), dtype=np.int64)
    ptr = np.empty(S, dtype=np.int64)
    # forward, trips j2 by departure; the sources j arrive at x, in arrival order, by dep[j2] - need
    aptr, atrips = _station_lists(d, arr, K)
    for slot in range(S):
        ptr[slot] = aptr[slot // (K * Q)]
    for j2 in range(n):
        y = o[j2]
        for x in range(K):
            hi = aptr[x + 1]
            for q in range(Q):
                need = conn[x, y, q, 0]
                if need < 0:
                    continue
                slot = (x * K + y) * Q + q
                p = ptr[slot]
                while p < hi and arr[atrips[p]] <= dep[j2] - need:
                    if not _merge(aV, ah, at, an, slot, P0, ph, pt, pn, atrips[p], 0):
                        return ok, _OVERFLOW
                    p += 1
                ptr[slot] = p
                if not _extend_prefixes(aV, ah, at, an, slot, P0, ph, pt, pn, j2,
                                        conn[x, y, q, 1], conn[x, y, q, 2], conn[x, y, q, 3], tkm[j2], lmax):
                    return ok, _OVERFLOW
    # backward, trips j by decreasing arrival; the targets j2 depart from y, latest first, from arr[j] + need
    aV[:] = INF
    an[:] = 0
    dptr, dtrips = _station_lists(o, dep, K)
    for slot in range(S):
        ptr[slot] = dptr[(slot // Q) % K + 1]
    by_arr = np.argsort(arr, kind="mergesort")
    for r in range(n - 1, -1, -1):
        j = by_arr[r]
        x = d[j]
        for y in range(K):
            lo = dptr[y]
            for q in range(Q):
                need = conn[x, y, q, 0]
                if need < 0:
                    continue
                slot = (x * K + y) * Q + q
                p = ptr[slot]
                while p > lo and dep[dtrips[p - 1]] >= arr[j] + need:
                    j2 = dtrips[p - 1]
                    if not _merge(aV, ah, at, an, slot, Q0, qf, ql, qn, j2, tkm[j2]):
                        return ok, _OVERFLOW
                    p -= 1
                ptr[slot] = p
                if not _extend_suffixes(aV, ah, at, an, slot, Q0, qf, ql, qn, j,
                                        conn[x, y, q, 1], conn[x, y, q, 2], conn[x, y, q, 3], lmax):
                    return ok, _OVERFLOW
    _interval_ok(ok, P0, ph, pt, pn, Q0, qf, ql, qn, lmax)
    return ok, 0


def _exact_serviceable_interval(inst: Instance, cap: int = 8, core=None) -> np.ndarray:
    """Exact under the rule "interval": for every trip, whether some feasible mode-2 cycle contains it.

    As in the rule "once", after a scheduled trip ``j`` place and time are
    fixed. A prefix (start ``s`` at minute 0 .. trip ``j`` done) is
    unmaintained with ``P0`` km, or maintained with ``h`` km before its first
    maintenance stop and ``t`` since its last; every interval before is
    ``<= l_max``, and smaller ``h`` and ``t`` are better for every
    continuation, so the Pareto front of ``(h, t)`` is exact. Suffixes
    (after ``j`` .. back at ``s`` by ``P``) likewise: ``Q0`` km, or ``f`` km
    to the first maintenance stop and ``l`` after the last. A gap between
    two trips is any option of :func:`_gap_options`; through one with
    maintenance a prefix keeps its ``h`` and restarts ``t`` (when ``t + a <=
    l_max``), so only the least ``h`` is carried. Trip ``i`` is serviceable
    iff for some ``s`` either ``l + P0 + f``, ``t + Q0 + h``, or both ``t +
    f`` and ``l + h`` are ``<= l_max`` (the cycle's stretch around the
    period's end is ``l + h``). ``O(n log n + K^2 Q n F)`` time for ``Q`` gap options
    and fronts of ``F`` labels (grown when full), ``O(K n F)`` memory.
    ``core``: the kernel, as in :func:`_exact_serviceable`.
    """
    tt = inst.timetable
    p = inst.params
    order, (o, d, dep, arr, tkm) = _sorted_trip_arrays(inst)
    tables = [_gap_options(inst, c) for c in (_CONN, _START, _END)]
    width = max(t.shape[2] for t in tables)
    conn, start, end = (
        np.concatenate([t, np.full(t.shape[:2] + (width - t.shape[2], 4), -1, dtype=np.int64)], axis=2)
        for t in tables
    )
    while True:
        ok_sorted, status = (core or _interval_core)(o, d, dep, arr, tkm, conn, start, end, tt.period, p.l_max_km, cap)
        if status != _OVERFLOW:
            break
        cap *= 2
    ok = np.empty(tt.n_trips, dtype=bool)
    ok[order] = ok_sorted
    return ok


def unserviceable_trips(inst: Instance) -> list[str]:
    """Ids of the trips that no feasible mode-2 cycle can contain.

    Parameters
    ----------
    inst : Instance

    Returns
    -------
    list of str
        Trip ids in timetable order; empty when every trip is serviceable.

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> unserviceable_trips(generate_sized(20, 5, seed=0))
    []
    """
    tt = inst.timetable
    rest = np.flatnonzero(~_exact_serviceable(inst)).tolist()
    if rest and inst.params.maintenance_rule == "interval":
        # a "once" cycle is an "interval" cycle; the single-trip cycles with several stops next
        rest = [i for i in rest if not _single_trip_ok(inst, i)]
        if rest:
            ok = _exact_serviceable_interval(inst)
            rest = [i for i in rest if not ok[i]]
    return [tt.ids[i] for i in rest]
