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
   suffixes through the trips (``_exact_serviceable``), ``O(K n^2)`` numpy
   work. It is exact because after a scheduled trip the train's place and
   time are fixed, so only the km used and whether maintenance has happened
   matter for what can follow.

Both parts re-derive feasibility from the README rules in this module (the
``instances`` layer does not depend on ``formulations``).
"""

from __future__ import annotations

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
    """
    tt = inst.timetable
    net = tt.network
    p = inst.params
    h = inst.maintenance_index
    mm, tau, period, lmax = p.maintenance_minutes, p.min_turnaround, tt.period, p.l_max_km
    K, n = net.n_stations, tt.n_trips
    o, d = tt.origin, tt.destination
    dep, arr, tkm = tt.departure, tt.arrival, tt.km
    ekm, emin = net.km, net.minutes
    order = np.argsort(dep, kind="stable")

    def connections(j):
        """km of the cheapest connection j -> every trip, without / with maintenance."""
        x, t = int(d[j]), int(arr[j])
        y = o
        no = np.full(n, INF, dtype=np.int64)
        same = (y == x) & (dep >= t + tau)
        no[same] = 0
        ok = (y != x) & (dep >= t + emin[x, y] + tau)
        no[ok] = np.minimum(no[ok], ekm[x, y][ok])
        wm = np.full(n, INF, dtype=np.int64)
        if x == h:
            ok = (y == h) & (dep >= t + max(mm, tau))
            wm[ok] = 0
            ok = (y != h) & (dep >= t + mm + emin[h, y] + tau)
            wm[ok] = np.minimum(wm[ok], ekm[h, y][ok])
        else:
            ok = (y == h) & (dep >= t + emin[x, h] + max(mm, tau))
            wm[ok] = np.minimum(wm[ok], ekm[x, h])
            ok = (y != h) & (dep >= t + emin[x, h] + mm + emin[h, y] + tau)
            wm[ok] = np.minimum(wm[ok], ekm[x, h] + ekm[h, y][ok])
        return no, wm

    # pre[s, f, j]: min km from (s, 0) up to and including trip j, flag f
    pre = np.full((K, 2, n), INF, dtype=np.int64)
    for s in range(K):
        first = o == s
        pre[s, 0, first] = tkm[first]
        if s == h:
            pre[s, 1, first & (dep >= mm)] = tkm[first & (dep >= mm)]
            ok = (o != h) & (dep >= mm + emin[h, o] + tau)
            pre[s, 1, ok] = np.minimum(pre[s, 1, ok], ekm[h, o][ok] + tkm[ok])
    # suf[s, f, j]: min km after trip j back to s by P, flag f
    suf = np.full((K, 2, n), INF, dtype=np.int64)
    for j in range(n):
        x, t = int(d[j]), int(arr[j])
        for s in range(K):
            if x == s:
                suf[s, 0, j] = 0
                if s == h and period - t >= mm:
                    suf[s, 1, j] = 0
            else:
                a2 = t + int(emin[x, s])
                if a2 <= period:
                    suf[s, 0, j] = min(suf[s, 0, j], int(ekm[x, s]))
                    if s == h and period - a2 >= mm:
                        suf[s, 1, j] = min(suf[s, 1, j], int(ekm[x, s]))
            if s != h:
                if x == h:
                    if t + mm + int(emin[h, s]) <= period:
                        suf[s, 1, j] = min(suf[s, 1, j], int(ekm[h, s]))
                elif t + int(emin[x, h]) + mm + int(emin[h, s]) <= period:
                    suf[s, 1, j] = min(suf[s, 1, j], int(ekm[x, h] + ekm[h, s]))
    conns = {}
    for j in order:
        conns[j] = connections(j)
    for j in order:  # forward
        no, wm = conns[j]
        for f in (0, 1):
            base = pre[:, f, j][:, None]
            if np.all(base >= INF):
                continue
            pre[:, f, :] = np.minimum(pre[:, f, :], np.minimum(base + no + tkm, INF))
            pre[:, 1, :] = np.minimum(pre[:, 1, :], np.minimum(base + wm + tkm, INF))
    for j in order[::-1]:  # backward
        no, wm = conns[j]
        for f in (0, 1):
            nxt = suf[:, f, :] + tkm  # (K, n)
            suf[:, f, j] = np.minimum(suf[:, f, j], np.min(np.minimum(nxt + no, INF), axis=1))
            suf[:, 1, j] = np.minimum(suf[:, 1, j], np.min(np.minimum(nxt + wm, INF), axis=1))
    best = np.minimum(
        np.minimum(pre[:, 1, :] + suf[:, 0, :], pre[:, 1, :] + suf[:, 1, :]),
        pre[:, 0, :] + suf[:, 1, :],
    ).min(axis=0)
    return best <= lmax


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
