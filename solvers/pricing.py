"""Pricing for column generation: a resource-constrained shortest path.

Given duals ``pi_t`` of the set-partitioning rows ``sum_{j ∋ t} x_j = 1``,
pricing finds mode-2 cycles (README, "Problem semantics") of negative
reduced cost

.. math::  \\bar c_j = \\mathrm{empty\\_km}_j - \\sum_{t \\in j} \\pi_t ,

without enumerating cycles. For every start station ``s`` a label-setting
algorithm runs over a time-space network:

- a **line node** per scheduled trip ``u``, on the waiting line of its
  origin: a label there means "at ``o_u``, ready to depart at ``dep_u`` or
  later". Waiting arcs join consecutive departures of a station.
- after trip ``u`` (at ``d_u``, time ``arr_u``, the last leg scheduled) a
  label enters the waiting line of a station ``x`` at the first departure
  ``>= ready`` through one *connection*:

  ============  ======================================  ==================
  connection    legs                                    ready at ``x``
  ============  ======================================  ==================
  direct        none (``x = d_u``)                      ``arr + turn``
  maint-direct  maintenance at ``d_u = H``              ``arr + max(M, turn)``
  empty         ``d_u -> x``                            ``arr + min + turn``
  empty-maint   ``d_u -> H``, maintenance at ``H``      ``arr + min + max(M, turn)``
  maint-empty   maintenance at ``d_u = H``, ``H -> x``  ``arr + M + min + turn``
  empty-m-empty ``d_u -> H``, maintenance, ``H -> x``   ``arr + min + M + min + turn``
  ============  ======================================  ==================

  and the start (stop 0) enters at time 0, or, when ``s = H``, at ``M``
  (maintenance at stop 0) or via an empty leg ``H -> x`` leaving at ``M``.
  Connections with maintenance are taken only by labels without it (an
  empty leg after an empty leg is allowed only at the maintenance stop).
- the cycle is closed after any trip by the cheapest feasible way home:
  stay (``d_u = s``), an empty leg ``d_u -> s``, maintenance at ``H`` then
  ``H -> s``, or ``d_u -> H``, maintenance, ``H -> s``; maintenance may also
  be the final stop at ``s = H``.

Time is not a label resource: at a line node it is the departure time, after
a trip its arrival time. A label is ``(rc, km, flag)``: reduced cost so far,
full + empty km so far (``<= l_max``), maintenance done. Trips are taken in
time order, so paths are elementary. Label ``A`` dominates ``B`` at the same
node when ``rc_A <= rc_B``, ``km_A <= km_B`` and ``flag_A = flag_B``, and also
across flags (``flag_A = 1``, ``flag_B = 0``) when the network satisfies
``km[a, b] <= km[a, H] + km[H, b]`` and ``min[a, b] <= min[a, H] + M +
min[H, b]`` for all ``a, b`` (then every completion of ``B`` through a
maintenance connection has a no-worse completion of ``A`` with a direct empty
leg). Every completion of ``B`` is a completion of ``A`` with the same added
reduced cost and km, so dominance keeps at least one optimal path: with no
label cap the pricing is exact, and :attr:`PricingResult.min_rc` is the
minimum reduced cost over all mode-2 cycles.

Notes
-----
Labels per node are a Pareto front in ``(rc, km)``; the work is
``O(K * N * F * K)`` label extensions for ``K`` stations, ``N`` trips and
fronts of size ``F``. A label cap (``max_labels``) keeps the ``F`` cheapest
labels only: a fast heuristic for early rounds, never for the final one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from ..formulations.pool import encode_empty
from ..instances.model import Instance

__all__ = [
    "PricingNetwork",
    "PricedColumn",
    "PricingResult",
    "price",
    "cycle_violations",
    "smallest_maintenance_stop",
]

# label kinds (how a label entered its line node)
START, START_MAINT, START_EMPTY = 0, 1, 2
DIRECT, MAINT_DIRECT, EMPTY, EMPTY_MAINT, MAINT_EMPTY, EMPTY_MAINT_EMPTY = 3, 4, 5, 6, 7, 8
# how a cycle is closed after its last trip
END_HOME, END_EMPTY, END_MAINT_EMPTY, END_EMPTY_MAINT_EMPTY = 0, 1, 2, 3



@dataclass(frozen=True)
class PricingNetwork:
    """Arrays of an instance laid out for the pricing kernel."""

    n_trips: int
    n_stations: int
    period: int
    maint_station: int
    maint_minutes: int
    turnaround: int
    l_max: int
    km: np.ndarray  #: (K, K) int64
    minutes: np.ndarray  #: (K, K) int64
    origin: np.ndarray
    destination: np.ndarray
    departure: np.ndarray
    arrival: np.ndarray
    trip_km: np.ndarray
    order: np.ndarray  #: trips by (departure, origin, index): the processing order
    pos: np.ndarray  #: pos[u] = position of trip u in ``order``
    line_ptr: np.ndarray  #: (K+1,) CSR of each station's departures, in time order
    line_trips: np.ndarray  #: trips of each station's waiting line
    line_deps: np.ndarray  #: their departures
    cross_flag: bool  #: maintenance triangle holds: flag-1 labels dominate flag-0

    @classmethod
    def from_instance(cls, instance: Instance) -> "PricingNetwork":
        tt = instance.timetable
        net = tt.network
        p = instance.params
        k = net.n_stations
        h = instance.maintenance_index
        order = np.lexsort((np.arange(tt.n_trips), tt.origin, tt.departure)).astype(np.int64)
        pos = np.empty(tt.n_trips, dtype=np.int64)
        pos[order] = np.arange(tt.n_trips)
        line_ptr = np.zeros(k + 1, dtype=np.int64)
        np.cumsum(np.bincount(tt.origin, minlength=k), out=line_ptr[1:])
        by_station = np.lexsort((pos, tt.origin)).astype(np.int64)
        km = np.ascontiguousarray(net.km, dtype=np.int64)
        mins = np.ascontiguousarray(net.minutes, dtype=np.int64)
        via_km = km[:, h][:, None] + km[h, :][None, :]
        via_min = mins[:, h][:, None] + p.maintenance_minutes + mins[h, :][None, :]
        cross = bool(np.all(km <= via_km) and np.all(mins <= via_min))
        return cls(
            n_trips=tt.n_trips,
            n_stations=k,
            period=tt.period,
            maint_station=h,
            maint_minutes=p.maintenance_minutes,
            turnaround=p.min_turnaround,
            l_max=p.l_max_km,
            km=km,
            minutes=mins,
            origin=np.ascontiguousarray(tt.origin, dtype=np.int64),
            destination=np.ascontiguousarray(tt.destination, dtype=np.int64),
            departure=np.ascontiguousarray(tt.departure, dtype=np.int64),
            arrival=np.ascontiguousarray(tt.arrival, dtype=np.int64),
            trip_km=np.ascontiguousarray(tt.km, dtype=np.int64),
            order=order,
            pos=pos,
            line_ptr=line_ptr,
            line_trips=by_station,
            line_deps=np.ascontiguousarray(tt.departure[by_station], dtype=np.int64),
            cross_flag=cross,
        )


@dataclass(frozen=True)
class PricedColumn:
    """A cycle found by pricing: pool-style leg codes and its reduced cost."""

    start: int
    legs: tuple[int, ...]  #: trip index >= 0, or encode_empty(a, b, K)
    maint_stop: int
    empty_km: int
    reduced_cost: float

    @property
    def trips(self) -> tuple[int, ...]:
        return tuple(c for c in self.legs if c >= 0)


@dataclass(frozen=True)
class PricingResult:
    """Columns of negative reduced cost, best first, and what was searched."""

    columns: list[PricedColumn]
    min_rc: float  #: the least reduced cost of any closed cycle seen (exact if ``exact``)
    exact: bool  #: no label cap: ``min_rc`` is the minimum over all cycles
    n_labels: int
    n_candidates: int


# --------------------------------------------------------------------------
# numba kernel
# --------------------------------------------------------------------------


@nb.njit(cache=True)
def _grow(arr, cap):
    out = np.empty(cap, dtype=arr.dtype)
    out[: len(arr)] = arr
    return out


@nb.njit(cache=True)
def _price_station(
    s, h, k, period, mm, turn, lmax, km, mins, origin, dest, dep, arr, tkm,
    order, pos, line_ptr, line_trips, line_deps, cross, pi, allowed, max_labels, eps,
):
    n = len(order)
    cap = 4096
    l_rc = np.empty(cap, dtype=np.float64)
    l_km = np.empty(cap, dtype=np.int64)
    l_flag = np.empty(cap, dtype=np.int8)
    l_pred = np.empty(cap, dtype=np.int64)
    l_trip = np.empty(cap, dtype=np.int64)
    l_kind = np.empty(cap, dtype=np.int8)
    l_x = np.empty(cap, dtype=np.int64)
    l_next = np.empty(cap, dtype=np.int64)
    head = np.full(n, -1, dtype=np.int64)  # per processing position
    nl = 0
    ccap = 1024
    c_lab = np.empty(ccap, dtype=np.int64)
    c_trip = np.empty(ccap, dtype=np.int64)
    c_end = np.empty(ccap, dtype=np.int8)
    c_rc = np.empty(ccap, dtype=np.float64)
    nc = 0
    min_rc = np.inf
    # connection targets of one label, inserted after they are prepared
    tx = np.empty(4 * k + 8, dtype=np.int64)
    tready = np.empty(4 * k + 8, dtype=np.int64)
    tflag = np.empty(4 * k + 8, dtype=np.int8)
    tkmv = np.empty(4 * k + 8, dtype=np.int64)
    tcost = np.empty(4 * k + 8, dtype=np.float64)
    tkind = np.empty(4 * k + 8, dtype=np.int8)
    tpred = -1
    ttrip = -1
    buf = np.empty(256, dtype=np.int64)
    keys = np.empty(256, dtype=np.float64)

    for phase in range(n + 1):
        nt = 0
        base_rc = 0.0
        base_km = 0
        if phase == 0:
            # start labels at s
            tpred = -1
            ttrip = -1
            tx[nt] = s; tready[nt] = 0; tflag[nt] = 0; tkmv[nt] = 0; tcost[nt] = 0.0; tkind[nt] = START
            nt += 1
            if s == h:
                tx[nt] = s; tready[nt] = mm; tflag[nt] = 1; tkmv[nt] = 0; tcost[nt] = 0.0; tkind[nt] = START_MAINT
                nt += 1
                for x in range(k):
                    if x != h:
                        tx[nt] = x; tready[nt] = mm + mins[h, x] + turn; tflag[nt] = 1
                        tkmv[nt] = km[h, x]; tcost[nt] = km[h, x]; tkind[nt] = START_EMPTY
                        nt += 1
            ns = 1
        else:
            g = phase - 1
            u = order[g]
            # gather and filter the labels of line node g
            cnt = 0
            lab = head[g]
            while lab >= 0:
                if cnt >= len(buf):
                    buf = _grow(buf, 2 * len(buf))
                    keys = _grow(keys, 2 * len(keys))
                buf[cnt] = lab
                keys[cnt] = l_rc[lab]
                cnt += 1
                lab = l_next[lab]
            if cnt == 0:
                continue
            perm = np.argsort(keys[:cnt], kind="mergesort")
            sel = buf[:cnt].copy()
            ns = 0
            min0 = lmax + 1
            min1 = lmax + 1
            for q in range(cnt):
                lab = sel[perm[q]]
                f = l_flag[lab]
                kv = l_km[lab]
                if f == 1:
                    if min1 <= kv:
                        continue
                    min1 = kv
                else:
                    if min0 <= kv or (cross and min1 <= kv):
                        continue
                    min0 = kv
                buf[ns] = lab
                ns += 1
                if max_labels > 0 and ns >= max_labels:
                    break
            # waiting arc: survivors move on to the next departure of the same station
            st = origin[u]
            # rank of u in its station's line (ordered by processing position)
            lo = line_ptr[st]
            hi = line_ptr[st + 1]
            while lo < hi:
                mid = (lo + hi) // 2
                if pos[line_trips[mid]] < g:
                    lo = mid + 1
                else:
                    hi = mid
            r = lo + 1
            if r < line_ptr[st + 1]:
                gn = pos[line_trips[r]]
                for q in range(ns):
                    lab = buf[q]
                    l_next[lab] = head[gn]
                    head[gn] = lab
            head[g] = -1
            if not allowed[u]:
                continue
        # extend each survivor (or the virtual start) through its trip
        for q in range(ns):
            if phase == 0:
                lrc = 0.0
                lkm = 0
                lfl = 0
                tpred = -1
            else:
                lab = buf[q]
                u = order[phase - 1]
                lkm = l_km[lab] + tkm[u]
                if lkm > lmax:
                    continue
                lrc = l_rc[lab] - pi[u]
                lfl = l_flag[lab]
                tpred = lab
                ttrip = u
                d = dest[u]
                a = arr[u]
                # close the cycle
                best = np.inf
                bend = -1
                if d == s:
                    if lfl == 1 or (s == h and period - a >= mm):
                        best = 0.0
                        bend = END_HOME
                else:
                    e = mins[d, s]
                    if a + e <= period and lkm + km[d, s] <= lmax and (
                        lfl == 1 or (s == h and period - (a + e) >= mm)
                    ):
                        best = km[d, s]
                        bend = END_EMPTY
                if lfl == 0 and s != h:
                    if d == h:
                        if a + mm + mins[h, s] <= period and lkm + km[h, s] <= lmax:
                            if km[h, s] < best:
                                best = km[h, s]
                                bend = END_MAINT_EMPTY
                    else:
                        c2 = km[d, h] + km[h, s]
                        if a + mins[d, h] + mm + mins[h, s] <= period and lkm + c2 <= lmax:
                            if c2 < best:
                                best = c2
                                bend = END_EMPTY_MAINT_EMPTY
                if bend >= 0:
                    rcc = lrc + best
                    if rcc < min_rc:
                        min_rc = rcc
                    if rcc < -eps:
                        if nc >= ccap:
                            ccap *= 2
                            c_lab = _grow(c_lab, ccap)
                            c_trip = _grow(c_trip, ccap)
                            c_end = _grow(c_end, ccap)
                            c_rc = _grow(c_rc, ccap)
                        c_lab[nc] = lab
                        c_trip[nc] = u
                        c_end[nc] = bend
                        c_rc[nc] = rcc
                        nc += 1
                # connections to the waiting lines
                nt = 0
                tx[nt] = d; tready[nt] = a + turn; tflag[nt] = lfl; tkmv[nt] = lkm; tcost[nt] = 0.0; tkind[nt] = DIRECT
                nt += 1
                if lfl == 0 and d == h:
                    tx[nt] = d; tready[nt] = a + max(mm, turn); tflag[nt] = 1; tkmv[nt] = lkm; tcost[nt] = 0.0
                    tkind[nt] = MAINT_DIRECT
                    nt += 1
                for x in range(k):
                    if x == d:
                        continue
                    kx = lkm + km[d, x]
                    if kx > lmax:
                        continue
                    tx[nt] = x; tready[nt] = a + mins[d, x] + turn; tflag[nt] = lfl; tkmv[nt] = kx
                    tcost[nt] = km[d, x]; tkind[nt] = EMPTY
                    nt += 1
                    if lfl == 0 and x == h:
                        tx[nt] = x; tready[nt] = a + mins[d, x] + max(mm, turn); tflag[nt] = 1; tkmv[nt] = kx
                        tcost[nt] = km[d, x]; tkind[nt] = EMPTY_MAINT
                        nt += 1
                if lfl == 0:
                    for x in range(k):
                        if x == h:
                            continue
                        if d == h:
                            kx = lkm + km[h, x]
                            if kx <= lmax:
                                tx[nt] = x; tready[nt] = a + mm + mins[h, x] + turn; tflag[nt] = 1; tkmv[nt] = kx
                                tcost[nt] = km[h, x]; tkind[nt] = MAINT_EMPTY
                                nt += 1
                        else:
                            kx = lkm + km[d, h] + km[h, x]
                            if kx <= lmax:
                                tx[nt] = x; tready[nt] = a + mins[d, h] + mm + mins[h, x] + turn; tflag[nt] = 1
                                tkmv[nt] = kx; tcost[nt] = km[d, h] + km[h, x]; tkind[nt] = EMPTY_MAINT_EMPTY
                                nt += 1
            # insert the prepared targets
            for z in range(nt):
                x = tx[z]
                lo = line_ptr[x]
                hi = line_ptr[x + 1]
                ready = tready[z]
                while lo < hi:
                    mid = (lo + hi) // 2
                    if line_deps[mid] < ready:
                        lo = mid + 1
                    else:
                        hi = mid
                if lo >= line_ptr[x + 1]:
                    continue
                gn = pos[line_trips[lo]]
                if nl >= cap:
                    cap *= 2
                    l_rc = _grow(l_rc, cap)
                    l_km = _grow(l_km, cap)
                    l_flag = _grow(l_flag, cap)
                    l_pred = _grow(l_pred, cap)
                    l_trip = _grow(l_trip, cap)
                    l_kind = _grow(l_kind, cap)
                    l_x = _grow(l_x, cap)
                    l_next = _grow(l_next, cap)
                l_rc[nl] = lrc + tcost[z]
                l_km[nl] = tkmv[z]
                l_flag[nl] = tflag[z]
                l_pred[nl] = tpred
                l_trip[nl] = ttrip if phase > 0 else -1
                l_kind[nl] = tkind[z]
                l_x[nl] = x
                l_next[nl] = head[gn]
                head[gn] = nl
                nl += 1
    return (
        c_lab[:nc], c_trip[:nc], c_end[:nc], c_rc[:nc], min_rc, nl,
        l_pred[:nl], l_trip[:nl], l_kind[:nl], l_x[:nl],
    )


# --------------------------------------------------------------------------
# Python side
# --------------------------------------------------------------------------


def _reconstruct(net: PricingNetwork, s: int, lab: int, last: int, end: int, l_pred, l_trip, l_kind, l_x):
    """Legs (pool leg codes) of the cycle closed after trip ``last``."""
    k, h = net.n_stations, net.maint_station
    enc = lambda a, b: encode_empty(int(a), int(b), k)  # noqa: E731
    d = int(net.destination[last])
    tail: list[int] = [int(last)]
    if end == END_EMPTY:
        tail.append(enc(d, s))
    elif end == END_MAINT_EMPTY:
        tail.append(enc(h, s))
    elif end == END_EMPTY_MAINT_EMPTY:
        tail += [enc(d, h), enc(h, s)]
    rev: list[list[int]] = [tail]
    while lab >= 0:
        kind, x, prev = int(l_kind[lab]), int(l_x[lab]), int(l_trip[lab])
        seg: list[int] = []
        if kind == START_EMPTY:
            seg = [enc(h, x)]
        elif kind in (EMPTY, EMPTY_MAINT):
            seg = [enc(net.destination[prev], x)]
        elif kind == MAINT_EMPTY:
            seg = [enc(h, x)]
        elif kind == EMPTY_MAINT_EMPTY:
            seg = [enc(net.destination[prev], h), enc(h, x)]
        rev.append(seg)
        if prev >= 0:
            rev.append([prev])
        lab = int(l_pred[lab])
    legs: list[int] = []
    for seg in reversed(rev):
        legs += seg
    return tuple(legs)


def price(
    net: PricingNetwork,
    duals: np.ndarray,
    *,
    allowed: np.ndarray | None = None,
    max_labels: int = 0,
    max_columns: int = 200,
    eps: float = 1e-6,
    stations=None,
) -> PricingResult:
    """Columns of reduced cost ``< -eps`` for duals ``duals`` (one per trip).

    Parameters
    ----------
    net : PricingNetwork
    duals : (N,) float array
        ``pi_t`` of the partitioning rows.
    allowed : (N,) bool array, optional
        Trips a column may contain (default all); used when diving.
    max_labels : int
        Keep at most this many labels per node (0: no cap, exact pricing).
    max_columns : int
        Return at most this many columns, the most negative first, at most
        ``max_columns // K + 1`` per last trip for diversity.
    stations : iterable of int, optional
        Start stations to price (default all).

    Returns
    -------
    PricingResult
    """
    pi = np.ascontiguousarray(duals, dtype=np.float64)
    if pi.shape != (net.n_trips,):
        raise ValueError(f"duals: expected shape ({net.n_trips},), got {pi.shape}")
    if allowed is None:
        allowed = np.ones(net.n_trips, dtype=np.bool_)
    allowed = np.ascontiguousarray(allowed, dtype=np.bool_)
    if int(max_labels) < 0:
        raise ValueError(f"max_labels: expected >= 0, got {max_labels}")
    found = []
    min_rc = np.inf
    n_labels = 0
    n_cand = 0
    for s in range(net.n_stations) if stations is None else stations:
        out = _price_station(
            int(s), net.maint_station, net.n_stations, net.period, net.maint_minutes, net.turnaround,
            net.l_max, net.km, net.minutes, net.origin, net.destination, net.departure, net.arrival,
            net.trip_km, net.order, net.pos, net.line_ptr, net.line_trips, net.line_deps, net.cross_flag,
            pi, allowed, int(max_labels), float(eps),
        )
        c_lab, c_trip, c_end, c_rc, mrc, nl, l_pred, l_trip, l_kind, l_x = out
        min_rc = min(min_rc, float(mrc))
        n_labels += int(nl)
        n_cand += len(c_rc)
        if len(c_rc):
            best = np.argsort(c_rc, kind="stable")[: 4 * max_columns]
            found += [(float(c_rc[i]), int(s), int(c_lab[i]), int(c_trip[i]), int(c_end[i]), out) for i in best]
    found.sort(key=lambda r: (r[0], r[1], r[3]))
    cols: list[PricedColumn] = []
    seen = set()
    per_last: dict[int, int] = {}
    limit_last = max(1, max_columns // max(1, net.n_stations)) + 1
    for rc, s, lab, last, end, out in found:
        if len(cols) >= max_columns:
            break
        if per_last.get(last, 0) >= limit_last:
            continue
        legs = _reconstruct(net, s, lab, last, end, out[6], out[7], out[8], out[9])
        key = (s, legs)
        if key in seen:
            continue
        seen.add(key)
        m = smallest_maintenance_stop(net, s, legs)
        if m is None:  # pragma: no cover - a kernel bug, never expected
            raise RuntimeError(f"pricing produced an infeasible cycle: start {s}, legs {legs}")
        ekm = sum(int(net.km[divmod(-1 - c, net.n_stations)]) for c in legs if c < 0)
        cols.append(PricedColumn(s, legs, m, ekm, rc))
        per_last[last] = per_last.get(last, 0) + 1
    return PricingResult(cols, min_rc, max_labels == 0, n_labels, n_cand)


# --------------------------------------------------------------------------
# cycle check (a plain reading of README "Problem semantics")
# --------------------------------------------------------------------------


def cycle_violations(net: PricingNetwork, start: int, legs, m: int) -> list[str]:
    """Why cycle ``(start, legs, m)`` breaks the mode-2 rules ([] if it is feasible)."""
    k, h, mm, turn = net.n_stations, net.maint_station, net.maint_minutes, net.turnaround
    legs = [int(c) for c in legs]
    L = len(legs)
    errs: list[str] = []
    if L == 0 or not any(c >= 0 for c in legs):
        return ["no scheduled trip"]
    if not 0 <= m <= L:
        return [f"maintenance stop {m} outside 0..{L}"]
    t, st, prev = 0, int(start), None
    total_km = 0
    for i, c in enumerate(legs):
        if c >= 0:
            if net.origin[c] != st:
                errs.append(f"leg {i}: trip departs from {net.origin[c]}, train at {st}")
            dur = int(net.departure[c]) - t
            if dur < 0:
                errs.append(f"stop {i}: negative duration {dur}")
            if i >= 1 and dur < turn:
                errs.append(f"stop {i}: turnaround {dur} < {turn}")
            if m == i and (st != h or dur < mm):
                errs.append(f"stop {i}: not a maintenance stop")
            t, st, prev = int(net.arrival[c]), int(net.destination[c]), "S"
            total_km += int(net.trip_km[c])
        else:
            a, b = divmod(-1 - c, k)
            if a != st or a == b:
                errs.append(f"leg {i}: empty leg {a}->{b} from station {st}")
            if i == 0:
                if m != 0 or st != h:
                    errs.append("leg 0: empty leg at stop 0 without maintenance at H")
                depart = mm
            elif prev == "S":
                depart = t + (mm if m == i else 0)
                if m == i and st != h:
                    errs.append(f"stop {i}: maintenance away from H")
            else:
                if m != i or st != h:
                    errs.append(f"leg {i}: empty leg after an empty leg without maintenance")
                depart = t + mm
            t, st, prev = depart + int(net.minutes[a, b]), b, "E"
            total_km += int(net.km[a, b])
    if st != start:
        errs.append(f"ends at {st}, not at the start {start}")
    if t > net.period:
        errs.append(f"last arrival {t} after the period {net.period}")
    if m == L and (st != h or net.period - t < mm):
        errs.append(f"stop {L}: not a maintenance stop")
    if total_km > net.l_max:
        errs.append(f"km {total_km} > l_max {net.l_max}")
    return errs


def smallest_maintenance_stop(net: PricingNetwork, start: int, legs) -> int | None:
    """The smallest ``m`` that makes ``(start, legs, m)`` feasible, or None."""
    for m in range(len(legs) + 1):
        if not cycle_violations(net, start, legs, m):
            return m
    return None
