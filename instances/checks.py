"""Checks on an instance before any solver work starts.

:func:`unserviceable_trips` finds the trips that no feasible mode-2 cycle
(README "Problem semantics") can contain: such a timetable has no complete
plan, and every solver should refuse it up front, naming the trips.

Method
------
For each trip ``i`` (``a -> b``, departing ``d``, arriving ``e``):

1. *Cheap sufficient constructions.* The cycles whose only scheduled trip is
   ``i``: the start is ``s = a`` or ``s = H`` (a cycle may only start with an
   empty leg when it starts at ``H`` with maintenance at stop 0); the legs
   are an optional prefix ``H -> a`` (empty, only for ``s = H``), the trip,
   and one of the suffixes: nothing (``b = s``), ``b -> s`` (empty), or
   ``b -> H``, maintenance, ``H -> s`` (two empty legs with the maintenance
   stop between them); every maintenance stop index is tried. If one of them
   is feasible the trip is serviceable.
2. *Exact* for the rest: a minimum-km dynamic programme over prefixes and
   suffixes through the trips (``_exact_serviceable``), ``O(K n^2)`` time
   in a numba kernel, ``O(K n)`` memory. It is exact because after a scheduled trip the train's place and
   time are fixed, so only the km used and whether maintenance has happened
   matter for what can follow.

Both parts re-derive feasibility from the README rules in this module (the
``instances`` layer does not depend on ``formulations``).
"""

from __future__ import annotations

import numba
import numpy as np

from .model import Instance

__all__ = ["unserviceable_trips", "cycle_feasible"]


def cycle_feasible(inst: Instance, start: int, legs, m: int) -> bool:
    """Whether a cycle given by station indices is feasible (README rules).

    ``legs`` is a sequence of ``("T", i)`` (scheduled trip ``i``) and
    ``("E", a, b)`` (empty leg ``a -> b``); ``m`` the maintenance stop index.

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
    h = inst.maintenance_index
    mm, tau, period = p.maintenance_minutes, p.min_turnaround, tt.period
    n_legs = len(legs)
    if n_legs == 0 or not 0 <= m <= n_legs:
        return False
    cur, t, km, prev = start, 0, 0, None
    scheduled = 0
    for k, leg in enumerate(legs):
        if k == m and cur != h:
            return False
        if leg[0] == "T":
            i = leg[1]
            if tt.origin[i] != cur:
                return False
            dep = int(tt.departure[i])
            need = t + (tau if k >= 1 else 0)
            if k == m:
                need = max(need, t + mm)
            if dep < need:
                return False
            t = int(tt.arrival[i])
            cur = int(tt.destination[i])
            km += int(tt.km[i])
            scheduled += 1
        else:
            _, a, b = leg
            if a != cur or a == b:
                return False
            if k == m:
                dep = t + mm
            elif k >= 1 and prev == "T":
                dep = t
            else:
                return False
            t = dep + int(net.minutes[a, b])
            cur = b
            km += int(net.km[a, b])
        prev = leg[0]
    if cur != start or t > period or km > p.l_max_km or scheduled == 0:
        return False
    if m == n_legs and (cur != h or period - t < mm):
        return False
    return True


def _single_trip_ok(inst: Instance, i: int) -> bool:
    tt = inst.timetable
    h = inst.maintenance_index
    a, b = int(tt.origin[i]), int(tt.destination[i])
    for s in {a, h}:
        prefixes = [[]] if s == a else []
        if s == h and a != h:
            prefixes.append([("E", h, a)])
        suffixes = []
        if b == s:
            suffixes.append([])
        else:
            suffixes.append([("E", b, s)])
        if b != h and s != h:
            suffixes.append([("E", b, h), ("E", h, s)])
        for pre in prefixes:
            for suf in suffixes:
                legs = pre + [("T", i)] + suf
                if any(cycle_feasible(inst, s, legs, m) for m in range(len(legs) + 1)):
                    return True
    return False


INF = np.iinfo(np.int64).max // 4


@numba.njit(cache=True)
def _connection(x, t, y, dep2, h, mm, tau, ekm, emin):
    """km of the cheapest connection from (station x, time t) to a trip from y at dep2.

    Returns (without maintenance, with maintenance); INF when impossible.
    """
    c0 = INF
    if y == x:
        if dep2 >= t + tau:
            c0 = 0
    elif dep2 >= t + emin[x, y] + tau:
        c0 = ekm[x, y]
    c1 = INF
    mt = max(mm, tau)
    if x == h:
        if y == h:
            if dep2 >= t + mt:
                c1 = 0
        elif dep2 >= t + mm + emin[h, y] + tau:
            c1 = ekm[h, y]
    else:
        if y == h:
            if dep2 >= t + emin[x, h] + mt:
                c1 = ekm[x, h]
        elif dep2 >= t + emin[x, h] + mm + emin[h, y] + tau:
            c1 = ekm[x, h] + ekm[h, y]
    return c0, c1


@numba.njit(cache=True)
def _serviceable_core(o, d, dep, arr, tkm, ekm, emin, h, mm, tau, period, lmax):
    n = o.shape[0]
    k = ekm.shape[0]
    pre = np.full((k, 2, n), INF, dtype=np.int64)
    suf = np.full((k, 2, n), INF, dtype=np.int64)
    # starts: (s, minute 0) -> first trip j
    for j in range(n):
        y = o[j]
        pre[y, 0, j] = tkm[j]
        if y == h and dep[j] >= mm:
            pre[y, 1, j] = tkm[j]
        if y != h and dep[j] >= mm + emin[h, y] + tau:
            pre[h, 1, j] = min(pre[h, 1, j], ekm[h, y] + tkm[j])
    # ends: after trip j -> back at s by the end of the period
    for j in range(n):
        x = d[j]
        t = arr[j]
        for s in range(k):
            if x == s:
                suf[s, 0, j] = 0
                if s == h and period - t >= mm:
                    suf[s, 1, j] = 0
            else:
                a2 = t + emin[x, s]
                if a2 <= period:
                    suf[s, 0, j] = min(suf[s, 0, j], ekm[x, s])
                    if s == h and period - a2 >= mm:
                        suf[s, 1, j] = min(suf[s, 1, j], ekm[x, s])
            if s != h:
                if x == h:
                    if t + mm + emin[h, s] <= period:
                        suf[s, 1, j] = min(suf[s, 1, j], ekm[h, s])
                elif t + emin[x, h] + mm + emin[h, s] <= period:
                    suf[s, 1, j] = min(suf[s, 1, j], ekm[x, h] + ekm[h, s])
    # forward over trips in departure order (the arrays are sorted by departure)
    for j in range(n):
        for j2 in range(j + 1, n):
            if dep[j2] < arr[j]:
                continue
            c0, c1 = _connection(d[j], arr[j], o[j2], dep[j2], h, mm, tau, ekm, emin)
            if c0 >= INF and c1 >= INF:
                continue
            cm = min(c0, c1)
            for s in range(k):
                p0 = pre[s, 0, j]
                p1 = pre[s, 1, j]
                if p0 < INF:
                    if c0 < INF:
                        pre[s, 0, j2] = min(pre[s, 0, j2], p0 + c0 + tkm[j2])
                    if c1 < INF:
                        pre[s, 1, j2] = min(pre[s, 1, j2], p0 + c1 + tkm[j2])
                if p1 < INF:
                    pre[s, 1, j2] = min(pre[s, 1, j2], p1 + cm + tkm[j2])
    # backward
    for j in range(n - 1, -1, -1):
        for j2 in range(j + 1, n):
            if dep[j2] < arr[j]:
                continue
            c0, c1 = _connection(d[j], arr[j], o[j2], dep[j2], h, mm, tau, ekm, emin)
            if c0 >= INF and c1 >= INF:
                continue
            for s in range(k):
                q0 = suf[s, 0, j2]
                q1 = suf[s, 1, j2]
                if c0 < INF:
                    if q0 < INF:
                        suf[s, 0, j] = min(suf[s, 0, j], c0 + tkm[j2] + q0)
                    if q1 < INF:
                        suf[s, 1, j] = min(suf[s, 1, j], c0 + tkm[j2] + q1)
                if c1 < INF:
                    q = min(q0, q1)
                    if q < INF:
                        suf[s, 1, j] = min(suf[s, 1, j], c1 + tkm[j2] + q)
    ok = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        for s in range(k):
            best = INF
            if pre[s, 1, j] < INF:
                q = min(suf[s, 0, j], suf[s, 1, j])
                if q < INF:
                    best = min(best, pre[s, 1, j] + q)
            if pre[s, 0, j] < INF and suf[s, 1, j] < INF:
                best = min(best, pre[s, 0, j] + suf[s, 1, j])
            if best <= lmax:
                ok[j] = True
                break
    return ok


def _exact_serviceable(inst: Instance) -> np.ndarray:
    """Exact: for every trip, whether some feasible mode-2 cycle contains it.

    Dynamic programme over the trips in departure order. After a scheduled
    trip ``j`` the train is at ``destination[j]`` at ``arrival[j]``, fixed
    times, so the minimum km of a prefix (start ``s`` at minute 0 .. trip
    ``j`` done) for each maintenance flag decides feasibility of every
    continuation; the same holds backwards for suffixes (after trip ``j`` ..
    back at ``s`` by ``P``). Between two trips a *connection* is a direct
    wait, one empty leg, or (with maintenance) a wait at ``H`` with at most
    one empty leg before and one after. Trip ``i`` is serviceable iff for
    some ``s``: ``pre[s, f1, i] + suf[s, f2, i] <= l_max`` with ``f1 or f2``.
    ``O(K n^2)`` time (numba), ``O(K n)`` memory.
    """
    tt = inst.timetable
    net = tt.network
    p = inst.params
    order = np.argsort(tt.departure, kind="stable")
    ok_sorted = _serviceable_core(
        np.ascontiguousarray(tt.origin[order]),
        np.ascontiguousarray(tt.destination[order]),
        np.ascontiguousarray(tt.departure[order]),
        np.ascontiguousarray(tt.arrival[order]),
        np.ascontiguousarray(tt.km[order]),
        np.ascontiguousarray(net.km),
        np.ascontiguousarray(net.minutes),
        inst.maintenance_index,
        p.maintenance_minutes,
        p.min_turnaround,
        tt.period,
        p.l_max_km,
    )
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
    rest = [i for i in range(tt.n_trips) if not _single_trip_ok(inst, i)]
    if not rest:
        return []
    ok = _exact_serviceable(inst)
    return [tt.ids[i] for i in rest if not ok[i]]
