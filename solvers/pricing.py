r"""Pricing for column generation: a resource-constrained shortest path.

Given duals :math:`\pi_t` of the set-partitioning rows
:math:`\sum_{j \ni t} x_j = 1`, a cost :math:`a` per empty km and a cost
:math:`b` per cycle, pricing finds mode-2 cycles (README, "Problem
semantics") of negative reduced cost

.. math::  \bar c_j = a\,\mathrm{empty\_km}_j + b - \sum_{t \in j} \pi_t ,

without enumerating cycles (colgen prices the combined objective with
:math:`a = 1, b = 1/(N+1)`, see :mod:`rsbench.solvers.colgen`). For every
start station ``s`` a label-setting algorithm runs over a time-space network:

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
  Connections with maintenance are taken only by labels without it.
- the cycle is closed after any trip by the cheapest feasible way home:
  stay (``d_u = s``), an empty leg ``d_u -> s``, maintenance at ``H`` then
  ``H -> s``, or ``d_u -> H``, maintenance, ``H -> s``; maintenance may also
  be the final stop at ``s = H``.

Connections and closures do not depend on the duals: they are computed once
per instance (:class:`PricingNetwork`: ``conn_*`` per trip, ``close_km`` /
``close_kind`` per start, flag and trip).

Labels and dominance
--------------------
Time is not a label resource: at a line node it is the departure time. A
label is ``(rc, km, flag)``: reduced cost so far, full + empty km so far
(``<= l_max``), maintenance done. Trips are taken in time order, so paths are
elementary. Label ``A`` dominates ``B`` at the same node when ``rc_A <=
rc_B``, ``km_A <= km_B`` and ``flag_A = flag_B``, and also across flags
(``flag_A = 1``, ``flag_B = 0``) when the network satisfies ``km[a, b] <=
km[a, H] + km[H, b]`` and ``min[a, b] <= min[a, H] + M + min[H, b]``.

Rule "interval"
---------------
Under ``maintenance_rule = "interval"`` (at most ``l_max`` km between
consecutive maintenance stops, counted cyclically; README "Problem
semantics") maintenance can happen at any station of
``maintenance_stations``, as often as wanted. A label is ``(rc, tail,
head, flag)``: ``tail`` the km since the last stop (all km so far while
``flag = 0``), ``head`` the km before the first stop (``= tail`` while
``flag = 0``). A connection or closure may hold up to three stops (before,
between and after its empty legs); it is described by its empty km, the
km before its first stop (``pre``) and after its last (``post``): a
maintained connection needs ``tail + pre <= l_max`` and leaves ``tail =
post``, ``head = tail + pre`` for a label without a stop. A cycle closes
when ``post + head <= l_max`` (with a stop on the way home) or ``tail +
empty + head <= l_max`` (without). ``A`` dominates ``B`` when ``rc_A <=
rc_B``, ``tail_A <= tail_B``, ``head_A <= head_B`` and ``flag_A >= flag_B``:
``A`` can make ``B``'s every later stop, and its stretches are no longer
(for ``flag_B = 0`` both km of ``B`` are its total, against which ``A``'s
first stretch and its stretch around the period's end compare). The
completion bounds drop the km there (a stop resets them).

Completion bounds
-----------------
Before labelling from ``s``, a backward pass over the same network without
the km resource gives, for every line node ``g`` and flag ``f``, the least
reduced cost ``cb[f, g]`` of any completion from there; it is a relaxation,
so a label with ``rc + cb[f, g] > theta`` cannot close below ``theta`` and is
dropped. ``theta`` starts at ``max(0, -eps)`` and falls to the
``want``-th best candidate found so far. Every cycle of reduced cost below 0
is therefore still found (or dominated by one at least as good):
:attr:`PricingResult.min_rc` is the exact minimum whenever it is negative.

Branching decisions
-------------------
:class:`ArcRules` restricts the cycles to those that respect arc decisions
of a branch-and-price node: arcs are ``(i, j)`` for consecutive scheduled
trips, ``(src_s, j)`` for the first trip of a cycle from ``s`` and ``(i,
sink_s)`` for its last trip. A forbidden arc is never used; a forced arc
``i -> j`` makes ``j`` the only successor of ``i`` and ``i`` the only
predecessor of ``j``. Labels whose last trip has a rule still ahead are
*special*: they neither dominate nor are dominated (their futures differ),
and a label forced to ``j`` is placed at ``j``'s node directly.

Notes
-----
Labels per node are a Pareto front in ``(rc, km)``; the work is
``O(K * N * F * K)`` label extensions for ``K`` stations, ``N`` trips and
fronts of size ``F``, far less after the completion bounds. A label cap
(``max_labels``) keeps the ``F`` cheapest labels only: a heuristic, never
used for a bound. Start stations are priced in parallel threads (the
kernel releases the GIL); the result does not depend on the thread count.
"""

from __future__ import annotations

import math
import threading
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..formulations.pool import encode_empty
from ..instances.model import Instance

__all__ = [
    "PricingNetwork",
    "PricedColumn",
    "PricingResult",
    "ArcRules",
    "price",
    "single_trip_columns",
    "warm_up",
    "cycle_feasible",
    "smallest_maintenance_stop",
    "maintenance_stops",
    "column_arcs",
    "check_maintenance_rule",
]

# label kinds (how a label entered its line node)
START, START_MAINT, START_EMPTY = 0, 1, 2
DIRECT, MAINT_DIRECT, EMPTY, EMPTY_MAINT, MAINT_EMPTY, EMPTY_MAINT_EMPTY = 3, 4, 5, 6, 7, 8
# rule "interval" only (several maintenance stops in one connection; ``_via``: the middle station)
MAINT_EMPTY_MAINT, MAINT_EMPTY_MAINT_EMPTY, EMPTY_MAINT_EMPTY_MAINT, MAINT_EMPTY_MAINT_EMPTY_MAINT = 9, 10, 11, 12
START_EMPTY_MAINT, START_EMPTY2, START_EMPTY2_MAINT = 13, 14, 15
# how a cycle is closed after its last trip
END_HOME, END_EMPTY, END_MAINT_EMPTY, END_EMPTY_MAINT_EMPTY = 0, 1, 2, 3
INF = np.inf
#: the km limit is split into this many units for the completion bounds
KM_UNITS = 48


def check_maintenance_rule(params) -> None:
    """Refuse (ValueError naming the field) the maintenance rules the pricing does not handle.

    The pricing handles the paper's rule ``maintenance_rule = "once"`` at
    the one station ``maintenance_station``, and the rule ``"interval"``
    at any list ``maintenance_stations``. It does not handle ``"once"``
    with several maintenance stations. Written with ``getattr`` so that it
    works with and without the fields ``maintenance_rule`` and
    ``maintenance_stations`` in :class:`~rsbench.instances.model.Params`.
    """
    rule = getattr(params, "maintenance_rule", "once")
    stations = getattr(params, "maintenance_stations", None)
    if rule not in ("once", "interval"):
        raise ValueError(f"params.maintenance_rule: column generation handles 'once' and 'interval', got {rule!r}")
    if rule == "once" and stations is not None and list(stations) != [params.maintenance_station]:
        raise ValueError(
            f"params.maintenance_stations: under the rule 'once' column generation handles the one station "
            f"{params.maintenance_station!r} only, got {list(stations)!r} (the rule 'interval' takes several)"
        )


@dataclass(frozen=True, eq=False)
class PricingNetwork:
    """Arrays of an instance laid out for the pricing kernel (dual-independent)."""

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
    line_next: np.ndarray  #: line_next[g]: position of the next departure on g's line (-1: none)
    cross_flag: bool  #: flag-1 labels dominate flag-0 (the maintenance triangle under "once"; always under "interval")
    conn_ptr: np.ndarray  #: (N+1,) CSR over trips of the connections after each trip
    conn_node: np.ndarray  #: target line node (position) of each connection
    conn_x: np.ndarray  #: its station
    conn_ekm: np.ndarray  #: its empty km
    conn_kind: np.ndarray  #: DIRECT .. MAINT_EMPTY_MAINT_EMPTY_MAINT
    close_km: np.ndarray  #: (K, 2, N) empty km of the cheapest time-feasible closure (-1: none)
    close_kind: np.ndarray  #: (K, 2, N) its END_* kind
    start_node: np.ndarray  #: (K, K+2) line node of each start label of s (-1: none)
    start_kind: np.ndarray  #: (K, K+2)
    start_x: np.ndarray  #: (K, K+2) station of the start label
    start_ekm: np.ndarray  #: (K, K+2)
    start_flag: np.ndarray  #: (K, K+2)
    origin_count: np.ndarray  #: trips departing from each station (bounds the cycles starting there)
    interval: bool = False  #: the rule "interval" (else "once")
    maint_mask: np.ndarray | None = None  #: (K,) bool: maintenance stations
    conn_via: np.ndarray | None = None  #: middle station of a connection's two empty legs
    conn_pre: np.ndarray | None = None  #: "interval": km of a connection before its first maintenance
    conn_post: np.ndarray | None = None  #: "interval": km after its last maintenance
    start_tail: np.ndarray | None = None  #: (K, S) km since the last maintenance of each start label
    start_via: np.ndarray | None = None  #: (K, S) middle station of its two empty legs
    close_ptr: np.ndarray | None = None  #: "interval": CSR over ``s * N + u`` of the ways home (:func:`_close_options`)
    close_opt: tuple = ()  #: "interval": their (empty km, pre, post, maintained, code) arrays

    @classmethod
    def from_instance(cls, instance: Instance) -> "PricingNetwork":
        tt = instance.timetable
        net = tt.network
        p = instance.params
        check_maintenance_rule(p)
        k = net.n_stations
        n = tt.n_trips
        h = instance.maintenance_index
        interval = p.maintenance_rule == "interval"
        is_h = np.zeros(k, dtype=np.bool_)
        is_h[list(instance.maintenance_indices)] = True
        order = np.lexsort((np.arange(n), tt.origin, tt.departure)).astype(np.int64)
        pos = np.empty(n, dtype=np.int64)
        pos[order] = np.arange(n)
        line_ptr = np.zeros(k + 1, dtype=np.int64)
        np.cumsum(np.bincount(tt.origin, minlength=k), out=line_ptr[1:])
        by_station = np.lexsort((pos, tt.origin)).astype(np.int64)
        line_next = np.full(n, -1, dtype=np.int64)
        for x in range(k):
            seg = pos[by_station[line_ptr[x] : line_ptr[x + 1]]]
            line_next[seg[:-1]] = seg[1:]
        km = np.ascontiguousarray(net.km, dtype=np.int64)
        mins = np.ascontiguousarray(net.minutes, dtype=np.int64)
        via_km = km[:, h][:, None] + km[h, :][None, :]
        via_min = mins[:, h][:, None] + p.maintenance_minutes + mins[h, :][None, :]
        cross = interval or bool(np.all(km <= via_km) and np.all(mins <= via_min))
        line_deps = np.ascontiguousarray(tt.departure[by_station], dtype=np.int64)
        dest = np.ascontiguousarray(tt.destination, dtype=np.int64)
        arr = np.ascontiguousarray(tt.arrival, dtype=np.int64)
        lmax = p.l_max_km
        conn = _connections(n, k, h, p.maintenance_minutes, p.min_turnaround, km, mins, dest, arr,
                            line_ptr, by_station, line_deps, pos, is_h, interval, lmax, _conn_cap(k, interval))
        if interval:
            close_km, close_kind, close_ptr, *close_opt = _closures_interval(
                n, k, is_h, tt.period, p.maintenance_minutes, km, mins, dest, arr, lmax)
        else:
            close_km, close_kind = _closures(n, k, h, tt.period, p.maintenance_minutes, km, mins, dest, arr)
            close_ptr = np.zeros(1, dtype=np.int64)
            close_opt = [np.zeros(0, dtype=np.int64)] * 3 + [np.zeros(0, dtype=np.int8), np.zeros(0, dtype=np.int64)]
        starts = _start_labels(k, h, p.maintenance_minutes, p.min_turnaround, km, mins, line_ptr, by_station,
                               line_deps, pos, is_h, interval, lmax)
        return cls(
            n_trips=n,
            n_stations=k,
            period=tt.period,
            maint_station=h,
            maint_minutes=p.maintenance_minutes,
            turnaround=p.min_turnaround,
            l_max=p.l_max_km,
            km=km,
            minutes=mins,
            origin=np.ascontiguousarray(tt.origin, dtype=np.int64),
            destination=dest,
            departure=np.ascontiguousarray(tt.departure, dtype=np.int64),
            arrival=arr,
            trip_km=np.ascontiguousarray(tt.km, dtype=np.int64),
            order=order,
            pos=pos,
            line_ptr=line_ptr,
            line_trips=by_station,
            line_deps=line_deps,
            line_next=line_next,
            cross_flag=cross,
            **dict(zip(("conn_ptr", "conn_node", "conn_x", "conn_ekm", "conn_kind", "conn_via", "conn_pre",
                        "conn_post"), conn)),
            close_km=close_km,
            close_kind=close_kind,
            **dict(zip(("start_node", "start_kind", "start_x", "start_ekm", "start_flag", "start_tail", "start_via"),
                       starts)),
            origin_count=np.bincount(tt.origin, minlength=k).astype(np.int64),
            interval=interval,
            maint_mask=is_h,
            close_ptr=close_ptr,
            close_opt=tuple(close_opt),
        )


@dataclass(frozen=True)
class PricedColumn:
    """A cycle found by pricing: pool-style leg codes and its reduced cost."""

    start: int
    legs: tuple[int, ...]  #: trip index >= 0, or encode_empty(a, b, K)
    maint_stop: int
    empty_km: int
    reduced_cost: float
    #: every maintenance stop (rule "interval": the canonical list, the fewest stops; else ``(maint_stop,)``)
    maint_stops: tuple[int, ...] = ()

    @property
    def trips(self) -> tuple[int, ...]:
        return tuple(c for c in self.legs if c >= 0)

    @property
    def stops(self) -> tuple[int, ...]:
        """The maintenance stops, as :meth:`CyclePool.from_cycles` takes them."""
        return self.maint_stops or (self.maint_stop,)


@dataclass(frozen=True)
class PricingResult:
    """Columns of negative reduced cost, best first, and what was searched.

    ``min_rc`` is the least reduced cost of any cycle whenever that is
    negative (with no label cap; ``exact``); ``station_min_rc`` the same per
    start station (``inf`` where no cycle closed below the pruning level).
    """

    columns: list[PricedColumn]
    min_rc: float
    exact: bool
    n_labels: int
    n_candidates: int
    station_min_rc: np.ndarray
    n_kept: int = 0  #: labels that survived dominance at their node (summed over nodes they waited at)


# --------------------------------------------------------------------------
# dual-independent tables
# --------------------------------------------------------------------------


@nb.njit(cache=True)
def _first_at(x, ready, line_ptr, line_trips, line_deps, pos):
    """Position of the first departure at station ``x`` at or after ``ready`` (-1: none)."""
    lo = line_ptr[x]
    hi = line_ptr[x + 1]
    end = hi
    while lo < hi:
        mid = (lo + hi) // 2
        if line_deps[mid] < ready:
            lo = mid + 1
        else:
            hi = mid
    if lo >= end:
        return -1
    return pos[line_trips[lo]]


@nb.njit(cache=True)
def _targets(d, a, h, k, mm, turn, km, mins, tx, tready, tekm, tkind, is_h, interval, lmax, tvia, tpre, tpost):
    """Connections after a trip arriving at ``d`` at minute ``a``: (station, ready, empty km, kind).

    Rule "once": the table of the module docstring, at the one station
    ``h``. Rule "interval": maintenance at any station of ``is_h``, in
    any stop of the connection (each empty leg followed or preceded by
    one; at most two empty legs, the second after a maintenance stop),
    with ``tvia`` the middle station of two empty legs, ``tpre`` the km
    before its first maintenance and ``tpost`` those after its last
    (connections whose km between two of their own stops exceed ``l_max``
    are left out). Returns how many.
    """
    nt = 0
    if not interval:
        tx[nt] = d; tready[nt] = a + turn; tekm[nt] = 0; tkind[nt] = DIRECT
        nt += 1
        if d == h:
            tx[nt] = d; tready[nt] = a + max(mm, turn); tekm[nt] = 0; tkind[nt] = MAINT_DIRECT
            nt += 1
        for x in range(k):
            if x == d:
                continue
            tx[nt] = x; tready[nt] = a + mins[d, x] + turn; tekm[nt] = km[d, x]; tkind[nt] = EMPTY
            nt += 1
            if x == h:
                tx[nt] = x; tready[nt] = a + mins[d, x] + max(mm, turn); tekm[nt] = km[d, x]; tkind[nt] = EMPTY_MAINT
                nt += 1
        for x in range(k):
            if x == h:
                continue
            if d == h:
                tx[nt] = x; tready[nt] = a + mm + mins[h, x] + turn; tekm[nt] = km[h, x]; tkind[nt] = MAINT_EMPTY
            else:
                tx[nt] = x; tready[nt] = a + mins[d, h] + mm + mins[h, x] + turn
                tekm[nt] = km[d, h] + km[h, x]; tkind[nt] = EMPTY_MAINT_EMPTY
            nt += 1
        for z in range(nt):
            tvia[z] = h; tpre[z] = 0; tpost[z] = 0
        return nt
    mt = max(mm, turn)
    nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, d, a + turn, 0, DIRECT, d, 0, 0)
    if is_h[d]:
        nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, d, a + mt, 0, MAINT_DIRECT, d, 0, 0)
    for x in range(k):
        if x == d:
            continue
        e = km[d, x]
        t = a + mins[d, x]
        nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + turn, e, EMPTY, x, 0, 0)
        if is_h[x]:
            nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + mt, e, EMPTY_MAINT, x, e, 0)
        if is_h[d]:
            nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + mm + turn, e, MAINT_EMPTY, x, 0, e)
            if is_h[x] and e <= lmax:
                nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + mm + mt, e, MAINT_EMPTY_MAINT, x, 0, 0)
    for v in range(k):
        if v == d or not is_h[v]:
            continue
        e1 = km[d, v]
        for x in range(k):
            if x == v:
                continue
            e2 = km[v, x]
            t = a + mins[d, v] + mm + mins[v, x]
            nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + turn, e1 + e2, EMPTY_MAINT_EMPTY, v, e1,
                      e2)
            if is_h[x] and e2 <= lmax:
                nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + mt, e1 + e2, EMPTY_MAINT_EMPTY_MAINT,
                          v, e1, 0)
            if is_h[d] and e1 <= lmax:
                nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + mm + turn, e1 + e2,
                          MAINT_EMPTY_MAINT_EMPTY, v, 0, e2)
                if is_h[x] and e2 <= lmax:
                    nt = _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, t + mm + mt, e1 + e2,
                              MAINT_EMPTY_MAINT_EMPTY_MAINT, v, 0, 0)
    return nt


@nb.njit(cache=True, inline="always")
def _put(tx, tready, tekm, tkind, tvia, tpre, tpost, nt, x, ready, ekm, kind, via, pre, post):
    tx[nt] = x; tready[nt] = ready; tekm[nt] = ekm; tkind[nt] = kind; tvia[nt] = via; tpre[nt] = pre
    tpost[nt] = post
    return nt + 1


def _conn_cap(k: int, interval: bool) -> int:
    """Connections after one trip, at most (see :func:`_targets`)."""
    return 4 + 4 * k + 4 * k * k if interval else 3 * k + 4


@nb.njit(cache=True)
def _connections(n, k, h, mm, turn, km, mins, dest, arr, line_ptr, line_trips, line_deps, pos, is_h, interval, lmax,
                 cap):
    tx = np.empty(cap, dtype=np.int64)
    tready = np.empty(cap, dtype=np.int64)
    tekm = np.empty(cap, dtype=np.int64)
    tkind = np.empty(cap, dtype=np.int8)
    tvia = np.empty(cap, dtype=np.int64)
    tpre = np.empty(cap, dtype=np.int64)
    tpost = np.empty(cap, dtype=np.int64)
    ptr = np.zeros(n + 1, dtype=np.int64)
    node = np.empty(n * cap, dtype=np.int64)
    xs = np.empty(n * cap, dtype=np.int64)
    ekm = np.empty(n * cap, dtype=np.int64)
    kind = np.empty(n * cap, dtype=np.int8)
    via = np.empty(n * cap, dtype=np.int64)
    pre = np.empty(n * cap, dtype=np.int64)
    post = np.empty(n * cap, dtype=np.int64)
    tg = np.empty(cap, dtype=np.int64)
    m = 0
    for u in range(n):
        nt = _targets(dest[u], arr[u], h, k, mm, turn, km, mins, tx, tready, tekm, tkind, is_h, interval, lmax,
                      tvia, tpre, tpost)
        for z in range(nt):
            tg[z] = _first_at(tx[z], tready[z], line_ptr, line_trips, line_deps, pos)
        if interval:
            _drop_dominated(nt, tg, tx, tekm, tkind, tvia, tpre, tpost)
        for z in range(nt):
            g = tg[z]
            if g < 0:
                continue
            node[m] = g; xs[m] = tx[z]; ekm[m] = tekm[z]; kind[m] = tkind[z]
            via[m] = tvia[z]; pre[m] = tpre[z]; post[m] = tpost[z]
            m += 1
        ptr[u + 1] = m
    return (ptr, node[:m].copy(), xs[:m].copy(), ekm[:m].copy(), kind[:m].copy(), via[:m].copy(), pre[:m].copy(),
            post[:m].copy())


@nb.njit(cache=True)
def _drop_dominated(nt, tg, tx, tekm, tkind, tvia, tpre, tpost):
    """Rule "interval": drop (``tg = -1``) each connection that another of the same legs into the same node beats.

    Key ``(0, pre, post)`` with maintenance, ``(1, e, e)`` without (``e``
    the empty km; ``pre, post <= e``): a key no larger in every entry gives
    every label no more km since the last stop nor before the first, and a
    maintenance flag no smaller, at the same reduced cost. Ties go to the
    first connection, so the relation is a strict order and the kept ones
    beat every dropped one.
    """
    for z in range(nt):
        if tg[z] < 0:
            continue
        mz = _is_maint(tkind[z])
        ez = _empties(tkind[z])
        az = 0 if mz else 1
        pz = tpre[z] if mz else tekm[z]
        qz = tpost[z] if mz else tekm[z]
        for y in range(nt):
            if y == z or tg[y] != tg[z] or tx[y] != tx[z] or _empties(tkind[y]) != ez:
                continue
            if ez == 2 and tvia[y] != tvia[z]:
                continue
            my = _is_maint(tkind[y])
            ay = 0 if my else 1
            py = tpre[y] if my else tekm[y]
            qy = tpost[y] if my else tekm[y]
            if ay <= az and py <= pz and qy <= qz and (ay < az or py < pz or qy < qz or y < z):
                tg[z] = -1
                break


@nb.njit(cache=True)
def _close(s, h, d, a, flag, period, mm, km, mins):
    """Cheapest time-feasible way home to ``s`` after arriving at ``d`` at ``a``: (empty km, END_*) or (-1, -1)."""
    best = -1
    bend = -1
    if d == s:
        if flag == 1 or (s == h and period - a >= mm):
            return 0, END_HOME
    else:
        e = mins[d, s]
        if a + e <= period and (flag == 1 or (s == h and period - (a + e) >= mm)):
            best = km[d, s]
            bend = END_EMPTY
    if flag == 0 and s != h:
        if d == h:
            if a + mm + mins[h, s] <= period and (bend < 0 or km[h, s] < best):
                best = km[h, s]
                bend = END_MAINT_EMPTY
        else:
            c2 = km[d, h] + km[h, s]
            if a + mins[d, h] + mm + mins[h, s] <= period and (bend < 0 or c2 < best):
                best = c2
                bend = END_EMPTY_MAINT_EMPTY
    return best, bend


@nb.njit(cache=True)
def _closures(n, k, h, period, mm, km, mins, dest, arr):
    ckm = np.full((k, 2, n), -1, dtype=np.int64)
    ckind = np.full((k, 2, n), -1, dtype=np.int8)
    for s in range(k):
        for f in range(2):
            for u in range(n):
                c, e = _close(s, h, dest[u], arr[u], f, period, mm, km, mins)
                ckm[s, f, u] = c
                ckind[s, f, u] = e
    return ckm, ckind


@nb.njit(cache=True)
def _close_options(s, d, a, k, is_h, period, mm, km, mins, lmax, o_ekm, o_pre, o_post, o_maint, o_code, no):
    """Rule "interval": every time-feasible way home to ``s`` after arriving at ``d`` at ``a``, from ``no`` on.

    Each option: empty km, km before its first maintenance (``o_pre``) and
    after its last (``o_post``, which count with the km before the cycle's
    first stop), whether it has one, and its code ``END_* + 4 * via``.
    Maintenance can be in any stop of the way home, the final one (at
    ``s``, ending ``>= M`` before the period's end) included. Returns the
    new count.
    """
    fin = is_h[s]
    if d == s:
        o_ekm[no] = 0; o_pre[no] = 0; o_post[no] = 0; o_maint[no] = 0; o_code[no] = END_HOME
        no += 1
        if fin and period - a >= mm:
            o_ekm[no] = 0; o_pre[no] = 0; o_post[no] = 0; o_maint[no] = 1; o_code[no] = END_HOME
            no += 1
    else:
        e = km[d, s]
        t = a + mins[d, s]
        for md in range(2 if is_h[d] else 1):
            tt = t + md * mm
            if tt > period:
                continue
            o_ekm[no] = e; o_pre[no] = 0; o_post[no] = e; o_maint[no] = md; o_code[no] = END_EMPTY
            no += 1
            if fin and period - tt >= mm and (md == 0 or e <= lmax):
                o_ekm[no] = e; o_pre[no] = e * (1 - md); o_post[no] = 0; o_maint[no] = 1; o_code[no] = END_EMPTY
                no += 1
    for v in range(k):
        if v == d or v == s or not is_h[v]:
            continue
        e1 = km[d, v]
        e2 = km[v, s]
        t = a + mins[d, v] + mm + mins[v, s]
        for md in range(2 if is_h[d] else 1):
            tt = t + md * mm
            if tt > period or (md == 1 and e1 > lmax):
                continue
            code = END_EMPTY_MAINT_EMPTY + 4 * v
            o_ekm[no] = e1 + e2; o_pre[no] = e1 * (1 - md); o_post[no] = e2; o_maint[no] = 1; o_code[no] = code
            no += 1
            if fin and period - tt >= mm and e2 <= lmax:
                o_ekm[no] = e1 + e2; o_pre[no] = e1 * (1 - md); o_post[no] = 0; o_maint[no] = 1; o_code[no] = code
                no += 1
    return no


@nb.njit(cache=True)
def _closures_interval(n, k, is_h, period, mm, km, mins, dest, arr, lmax):
    """Rule "interval": the options of :func:`_close_options` for every start ``s`` and trip ``u``.

    CSR over ``s * n + u``; and ``(K, 2, N)`` the least empty km of an
    option open to each flag (any for 1, one with maintenance for 0),
    without the km checks: the completion bounds' relaxation.
    """
    cap = 6 + 4 * k
    ptr = np.zeros(k * n + 1, dtype=np.int64)
    o_ekm = np.empty(k * n * cap, dtype=np.int64)
    o_pre = np.empty(k * n * cap, dtype=np.int64)
    o_post = np.empty(k * n * cap, dtype=np.int64)
    o_maint = np.empty(k * n * cap, dtype=np.int8)
    o_code = np.empty(k * n * cap, dtype=np.int64)
    ckm = np.full((k, 2, n), -1, dtype=np.int64)
    ckind = np.full((k, 2, n), -1, dtype=np.int8)
    no = 0
    for s in range(k):
        for u in range(n):
            lo = no
            no = _close_options(s, dest[u], arr[u], k, is_h, period, mm, km, mins, lmax, o_ekm, o_pre, o_post, o_maint,
                                o_code, no)
            ptr[s * n + u + 1] = no
            for o in range(lo, no):
                for f in range(2):
                    if (f == 1 or o_maint[o] == 1) and (ckm[s, f, u] < 0 or o_ekm[o] < ckm[s, f, u]):
                        ckm[s, f, u] = o_ekm[o]
                        ckind[s, f, u] = o_code[o] % 4
    return (ckm, ckind, ptr, o_ekm[:no].copy(), o_pre[:no].copy(), o_post[:no].copy(), o_maint[:no].copy(),
            o_code[:no].copy())


@nb.njit(cache=True)
def _start_labels(k, h, mm, turn, km, mins, line_ptr, line_trips, line_deps, pos, is_h, interval, lmax):
    """Start labels of every start station: line node, kind, station, empty km, flag, km since the last stop, via.

    Rule "once": at ``s`` at time 0, and at ``s = h`` also after the
    maintenance at stop 0, or via an empty leg ``h -> x`` after it.
    Rule "interval": at ``s`` at time 0, and at a maintenance station ``s``
    after the maintenance at stop 0 followed by nothing, an empty leg
    ``s -> x``, or two ``s -> v -> x`` with maintenance at ``v``, each
    optionally with maintenance at ``x``.
    """
    S = 2 + 2 * k + 2 * k * k if interval else k + 2
    node = np.full((k, S), -1, dtype=np.int64)
    kind = np.zeros((k, S), dtype=np.int8)
    xs = np.zeros((k, S), dtype=np.int64)
    ekm = np.zeros((k, S), dtype=np.int64)
    flag = np.zeros((k, S), dtype=np.int8)
    tail = np.zeros((k, S), dtype=np.int64)
    via = np.zeros((k, S), dtype=np.int64)
    mt = max(mm, turn)
    for s in range(k):
        z = 0
        node[s, z] = _first_at(s, 0, line_ptr, line_trips, line_deps, pos); kind[s, z] = START; xs[s, z] = s
        z += 1
        if not interval:
            if s == h:
                node[s, z] = _first_at(s, mm, line_ptr, line_trips, line_deps, pos)
                kind[s, z] = START_MAINT; xs[s, z] = s; flag[s, z] = 1
                z += 1
                for x in range(k):
                    if x != h:
                        node[s, z] = _first_at(x, mm + mins[h, x] + turn, line_ptr, line_trips, line_deps, pos)
                        kind[s, z] = START_EMPTY; xs[s, z] = x; ekm[s, z] = km[h, x]; flag[s, z] = 1
                        tail[s, z] = km[h, x]
                        z += 1
            continue
        if not is_h[s]:
            continue
        node[s, z] = _first_at(s, mm, line_ptr, line_trips, line_deps, pos)
        kind[s, z] = START_MAINT; xs[s, z] = s; flag[s, z] = 1
        z += 1
        for x in range(k):
            if x == s:
                continue
            e = km[s, x]
            t = mm + mins[s, x]
            node[s, z] = _first_at(x, t + turn, line_ptr, line_trips, line_deps, pos)
            kind[s, z] = START_EMPTY; xs[s, z] = x; ekm[s, z] = e; flag[s, z] = 1; tail[s, z] = e; via[s, z] = x
            z += 1
            if is_h[x] and e <= lmax:
                node[s, z] = _first_at(x, t + mt, line_ptr, line_trips, line_deps, pos)
                kind[s, z] = START_EMPTY_MAINT; xs[s, z] = x; ekm[s, z] = e; flag[s, z] = 1; via[s, z] = x
                z += 1
        for v in range(k):
            if v == s or not is_h[v] or km[s, v] > lmax:
                continue
            for x in range(k):
                if x == v:
                    continue
                e2 = km[v, x]
                t = mm + mins[s, v] + mm + mins[v, x]
                node[s, z] = _first_at(x, t + turn, line_ptr, line_trips, line_deps, pos)
                kind[s, z] = START_EMPTY2; xs[s, z] = x; ekm[s, z] = km[s, v] + e2; flag[s, z] = 1
                tail[s, z] = e2; via[s, z] = v
                z += 1
                if is_h[x] and e2 <= lmax:
                    node[s, z] = _first_at(x, t + mt, line_ptr, line_trips, line_deps, pos)
                    kind[s, z] = START_EMPTY2_MAINT; xs[s, z] = x; ekm[s, z] = km[s, v] + e2; flag[s, z] = 1
                    via[s, z] = v
                    z += 1
    return node, kind, xs, ekm, flag, tail, via


# --------------------------------------------------------------------------
# branching rules
# --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ArcRules:
    """Arc decisions of a branch-and-price node, as kernel arrays.

    Node codes: a trip ``t`` is ``t``; ``src_s`` (before the first trip of a
    cycle from ``s``) and ``sink_s`` (after its last trip) are ``N + s``.
    ``forced_pred[j]``: the only allowed predecessor code of trip ``j``
    (-1: free); ``forced_succ[i]``: the only allowed successor code of trip
    ``i`` (-1: free); ``forb_ptr`` / ``forb_to``: CSR over predecessor codes
    ``0 .. N+K-1`` of the forbidden successor codes; ``special_until[c]``:
    the last processing position at which a rule of predecessor code ``c``
    still matters (-1: none).
    """

    forced_pred: np.ndarray
    forced_succ: np.ndarray
    forb_ptr: np.ndarray
    forb_to: np.ndarray
    special_until: np.ndarray

    @classmethod
    def none(cls, n_trips: int, n_stations: int) -> "ArcRules":
        return cls.from_decisions(n_trips, n_stations, np.zeros(0, dtype=np.int64), [])

    @classmethod
    def from_decisions(cls, n_trips: int, n_stations: int, pos: np.ndarray, decisions) -> "ArcRules":
        """``decisions``: iterable of ``(a, b, value)``, arc ``a -> b`` in node codes, value 0 (forbid) or 1 (force)."""
        n, k = n_trips, n_stations
        fp = np.full(n, -1, dtype=np.int64)
        fs = np.full(n, -1, dtype=np.int64)
        forb: list[list[int]] = [[] for _ in range(n + k)]
        until = np.full(n + k, -1, dtype=np.int64)
        for a, b, v in decisions:
            a, b = int(a), int(b)
            if not (0 <= a < n + k and 0 <= b < n + k) or (a >= n and b >= n):
                raise ValueError(f"arc ({a}, {b}): expected trip or station codes below {n + k}, not both stations")
            if v == 1:
                if b < n:
                    fp[b] = a
                    if a >= n:
                        until[a] = max(until[a], int(pos[b]))
                if a < n:
                    fs[a] = b
            elif v == 0:
                forb[a].append(b)
                if b < n:
                    until[a] = max(until[a], int(pos[b]))
            else:
                raise ValueError(f"arc ({a}, {b}): decision value expected 0 or 1, got {v!r}")
        ptr = np.zeros(n + k + 1, dtype=np.int64)
        ptr[1:] = np.cumsum([len(f) for f in forb])
        to = np.array([b for f in forb for b in f], dtype=np.int64)
        return cls(fp, fs, ptr, to, until)


# --------------------------------------------------------------------------
# numba kernel
# --------------------------------------------------------------------------


@nb.njit(cache=True)
def _grow(arr, cap):
    out = np.empty(cap, dtype=arr.dtype)
    out[: len(arr)] = arr
    return out


@nb.njit(cache=True)
def _heap_push(heap, size, v):
    """Max-heap of the ``len(heap)`` smallest values pushed; returns the new size."""
    cap = len(heap)
    if size < cap:
        i = size
        heap[i] = v
        size += 1
        while i > 0:
            p = (i - 1) // 2
            if heap[p] < heap[i]:
                heap[p], heap[i] = heap[i], heap[p]
                i = p
            else:
                break
        return size
    if v >= heap[0]:
        return size
    heap[0] = v
    i = 0
    while True:
        l = 2 * i + 1
        r = l + 1
        m = i
        if l < cap and heap[l] > heap[m]:
            m = l
        if r < cap and heap[r] > heap[m]:
            m = r
        if m == i:
            break
        heap[m], heap[i] = heap[i], heap[m]
        i = m
    return size


@nb.njit(cache=True)
def _quick_dominated(f, g, rc, km, hd, cross, q_rc, q_km, q_hd, p_rc, p_km, p_hd):
    """Whether label ``(rc, km, head)`` of flag ``f`` at node ``g`` is dominated by a recorded one there.

    ``head`` (the km before the first maintenance stop) is 0 for every
    label under the rule "once", where the test is on ``(rc, km)`` alone.
    """
    if (q_rc[f, g] <= rc and q_km[f, g] <= km and q_hd[f, g] <= hd) or (
        p_rc[f, g] <= rc and p_km[f, g] <= km and p_hd[f, g] <= hd
    ):
        return True
    if cross and f == 0:
        return (q_rc[1, g] <= rc and q_km[1, g] <= km and q_hd[1, g] <= hd) or (
            p_rc[1, g] <= rc and p_km[1, g] <= km and p_hd[1, g] <= hd
        )
    return False


@nb.njit(cache=True)
def _record(f, g, rc, km, hd, q_rc, q_km, q_hd, p_rc, p_km, p_hd):
    """Remember the least-rc and the least-km label of each node and flag."""
    if rc < q_rc[f, g] or (rc == q_rc[f, g] and km < q_km[f, g]):
        q_rc[f, g] = rc
        q_km[f, g] = km
        q_hd[f, g] = hd
    if km < p_km[f, g] or (km == p_km[f, g] and rc < p_rc[f, g]):
        p_km[f, g] = km
        p_rc[f, g] = rc
        p_hd[f, g] = hd


@nb.njit(cache=True)
def _flag_after(kind, flag, interval):
    """Flag after a connection of ``kind`` from a label with ``flag`` (-1: a second maintenance under "once")."""
    if _is_maint(kind):
        return 1 if (interval or flag == 0) else -1
    return flag


@nb.njit(cache=True)
def _is_maint(kind):
    return kind == MAINT_DIRECT or kind == EMPTY_MAINT or kind == MAINT_EMPTY or (
        EMPTY_MAINT_EMPTY <= kind <= MAINT_EMPTY_MAINT_EMPTY_MAINT
    )


@nb.njit(cache=True)
def _empties(kind):
    """Empty legs of a label's entry (connection or start) of ``kind``."""
    if kind == EMPTY_MAINT_EMPTY or (MAINT_EMPTY_MAINT_EMPTY <= kind <= MAINT_EMPTY_MAINT_EMPTY_MAINT) or (
        kind == START_EMPTY2 or kind == START_EMPTY2_MAINT
    ):
        return 2
    if kind == EMPTY or kind == EMPTY_MAINT or kind == MAINT_EMPTY or kind == MAINT_EMPTY_MAINT or (
        kind == START_EMPTY or kind == START_EMPTY_MAINT
    ):
        return 1
    return 0


@nb.njit(cache=True)
def _forbidden(code, target, forb_ptr, forb_to):
    for q in range(forb_ptr[code], forb_ptr[code + 1]):
        if forb_to[q] == target:
            return True
    return False


@nb.njit(cache=True)
def _completion_bounds(s, n, order, line_next, allowed, pi, kcost, ccost, tkm, conn_ptr, conn_node, conn_ekm,
                       conn_kind, close_km, single, unit, nb_units, interval):
    """``cb[f, g, r]``: least reduced cost of completing from line node ``g`` with flag ``f``, ``r`` km units left.

    A leg of ``k`` km uses ``k // unit`` units, a relaxation of the km limit
    (``sum_i k_i // unit <= (sum_i k_i) // unit``): a label with ``km``
    used looks up ``r = (l_max - km) // unit``. Under the rule "interval"
    (``nb_units = 0``) the km are left out altogether: a stop can reset
    them, so only the relaxation without them is a bound.
    """
    R = nb_units
    cb = np.full((2, n, R + 1), INF)
    A = np.empty(R + 1)
    for g in range(n - 1, -1, -1):
        u = order[g]
        nx = line_next[g]
        tu = 0 if interval else tkm[u] // unit
        for f in range(2):
            row = cb[f, g]
            if nx >= 0:
                row[:] = cb[f, nx]
            if not allowed[u] or tu > R:
                continue
            A[:] = INF
            ck = close_km[s, f, u]
            if ck >= 0:
                c = kcost * ck + ccost
                for r in range(0 if interval else ck // unit, R + 1):
                    if c < A[r]:
                        A[r] = c
            if not single:
                for e in range(conn_ptr[u], conn_ptr[u + 1]):
                    nf = _flag_after(conn_kind[e], f, interval)
                    if nf < 0:
                        continue
                    sh = 0 if interval else conn_ekm[e] // unit
                    c = kcost * conn_ekm[e]
                    src = cb[nf, conn_node[e]]
                    for r in range(sh, R + 1):
                        v = c + src[r - sh]
                        if v < A[r]:
                            A[r] = v
            p = pi[u]
            for r in range(tu, R + 1):
                v = A[r - tu] - p
                if v < row[r]:
                    row[r] = v
    return cb


@nb.njit(cache=True, nogil=True)
def _price_station(
    s, n, k, lmax, order, pos, line_next, origin, tkm, cross,
    conn_ptr, conn_node, conn_x, conn_ekm, conn_kind, close_km, close_kind,
    start_node, start_kind, start_x, start_ekm, start_flag,
    pi, allowed, kcost, ccost, fp, fs, forb_ptr, forb_to, until,
    max_labels, theta, want, single, km_units,
    interval, conn_via, conn_pre, conn_post, start_tail, start_via,
    cl_ptr, cl_ekm, cl_pre, cl_post, cl_maint, cl_code,
):
    """Label the time-space network from start ``s`` (module docstring); the candidates and the label arrays.

    Rule "interval": ``l_km`` is the km since the last maintenance stop
    (all km so far before the first), ``l_head`` the km before the first
    stop (equal to ``l_km`` while unmaintained); label ``A`` dominates ``B``
    when no worse in reduced cost, head and tail and maintained if ``B``
    is (``A`` can take ``B``'s every completion with the same stops).
    Closures try every way home of :func:`_close_options`.
    """
    if interval:
        unit = lmax + 1
        R = 0
    else:
        unit = max(1, -(-lmax // max(1, km_units)))
        R = lmax // unit
    cb = _completion_bounds(s, n, order, line_next, allowed, pi, kcost, ccost, tkm, conn_ptr, conn_node, conn_ekm,
                            conn_kind, close_km, single, unit, R, interval)
    tol = 1e-9
    thp = max(theta, 0.0)  # pruning level: every cycle below it is found
    heap = np.empty(max(want, 1), dtype=np.float64)
    hsize = 0
    cap = 4096
    l_rc = np.empty(cap, dtype=np.float64)
    l_km = np.empty(cap, dtype=np.int64)
    l_head = np.empty(cap, dtype=np.int64)
    l_via = np.empty(cap, dtype=np.int64)
    l_flag = np.empty(cap, dtype=np.int8)
    l_pred = np.empty(cap, dtype=np.int64)
    l_trip = np.empty(cap, dtype=np.int64)
    l_kind = np.empty(cap, dtype=np.int8)
    l_x = np.empty(cap, dtype=np.int64)
    l_next = np.empty(cap, dtype=np.int64)
    head = np.full(n, -1, dtype=np.int64)
    nl = 0
    ccap = 1024
    c_lab = np.empty(ccap, dtype=np.int64)
    c_trip = np.empty(ccap, dtype=np.int64)
    c_end = np.empty(ccap, dtype=np.int64)
    c_rc = np.empty(ccap, dtype=np.float64)
    nc = 0
    min_rc = INF
    buf = np.empty(256, dtype=np.int64)
    keys = np.empty(256, dtype=np.float64)
    spec = np.empty(256, dtype=np.bool_)
    src = n + s
    src_special_until = until[src]
    n_kept = 0
    # the least-rc and least-km label recorded at each node and flag: a cheap dominance test at insertion
    q_rc = np.full((2, n), INF)
    q_km = np.zeros((2, n), dtype=np.int64)
    q_hd = np.zeros((2, n), dtype=np.int64)
    p_rc = np.full((2, n), INF)
    p_km = np.full((2, n), lmax + 1, dtype=np.int64)
    p_hd = np.zeros((2, n), dtype=np.int64)

    # start labels
    for z in range(start_node.shape[1]):
        g = start_node[s, z]
        if g < 0:
            continue
        f = start_flag[s, z]
        km0 = start_tail[s, z] if interval else start_ekm[s, z]
        if km0 > lmax:
            continue
        rc0 = kcost * start_ekm[s, z]
        if rc0 + cb[f, g, (lmax - km0) // unit] > thp + tol:
            continue
        if nl >= cap:
            cap *= 2
            l_rc = _grow(l_rc, cap); l_km = _grow(l_km, cap); l_flag = _grow(l_flag, cap)
            l_head = _grow(l_head, cap); l_via = _grow(l_via, cap)
            l_pred = _grow(l_pred, cap); l_trip = _grow(l_trip, cap); l_kind = _grow(l_kind, cap)
            l_x = _grow(l_x, cap); l_next = _grow(l_next, cap)
        l_rc[nl] = rc0; l_km[nl] = km0; l_flag[nl] = f; l_pred[nl] = -1; l_trip[nl] = -1
        l_kind[nl] = start_kind[s, z]; l_x[nl] = start_x[s, z]; l_via[nl] = start_via[s, z]
        l_head[nl] = km0 if (interval and f == 0) else 0
        l_next[nl] = head[g]; head[g] = nl
        nl += 1

    for g in range(n):
        u = order[g]
        # gather, prune by the completion bound, mark the special labels
        cnt = 0
        lab = head[g]
        while lab >= 0:
            nxt_lab = l_next[lab]
            if l_rc[lab] + cb[l_flag[lab], g, (lmax - l_km[lab]) // unit] <= thp + tol:
                if cnt >= len(buf):
                    buf = _grow(buf, 2 * len(buf)); keys = _grow(keys, 2 * len(keys)); spec = _grow(spec, 2 * len(spec))
                last = l_trip[lab]
                if last >= 0:
                    sp = fs[last] >= 0 or until[last] >= g
                else:
                    sp = src_special_until >= g
                buf[cnt] = lab
                keys[cnt] = l_rc[lab]
                spec[cnt] = sp
                cnt += 1
            lab = nxt_lab
        head[g] = -1
        if cnt == 0:
            continue
        perm = np.argsort(keys[:cnt], kind="mergesort")
        sel = buf[:cnt].copy()
        sspec = spec[:cnt].copy()
        ns = 0
        min0 = lmax + 1
        min1 = lmax + 1
        kept = 0
        for q in range(cnt):
            lab = sel[perm[q]]
            if not sspec[perm[q]] and interval:
                f = l_flag[lab]
                kv = l_km[lab]
                hv = l_head[lab]
                gone = False
                for q2 in range(ns):
                    o = buf[q2]
                    if not spec[q2] and l_flag[o] >= f and l_km[o] <= kv and l_head[o] <= hv:
                        gone = True
                        break
                if gone:
                    continue
            elif not sspec[perm[q]]:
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
            if not sspec[perm[q]] and max_labels > 0:
                if kept >= max_labels:
                    continue
                kept += 1
            buf[ns] = lab
            spec[ns] = sspec[perm[q]]
            ns += 1
        n_kept += ns
        # waiting arc: survivors (not forced to this trip) move on along the line
        nx = line_next[g]
        if nx >= 0:
            for q in range(ns):
                lab = buf[q]
                last = l_trip[lab]
                if last >= 0 and fs[last] >= 0:
                    continue  # forced to its successor: placed at that node, waits nowhere
                f = l_flag[lab]
                if l_rc[lab] + cb[f, nx, (lmax - l_km[lab]) // unit] <= thp + tol:
                    sp = (fs[last] >= 0 or until[last] >= nx) if last >= 0 else src_special_until >= nx
                    if not sp:
                        if _quick_dominated(f, nx, l_rc[lab], l_km[lab], l_head[lab], cross, q_rc, q_km, q_hd, p_rc,
                                            p_km, p_hd):
                            continue
                        _record(f, nx, l_rc[lab], l_km[lab], l_head[lab], q_rc, q_km, q_hd, p_rc, p_km, p_hd)
                    l_next[lab] = head[nx]
                    head[nx] = lab
        if not allowed[u]:
            continue
        fpu = fp[u]
        fsu = fs[u]
        close_ok = (fsu < 0 or fsu == src) and not _forbidden(u, src, forb_ptr, forb_to)
        conn_ok = (fsu < 0 or fsu < n) and not single
        if fsu >= 0 and fsu < n and not allowed[fsu]:
            conn_ok = False
        for q in range(ns):
            lab = buf[q]
            last = l_trip[lab]
            # may this label take u?
            if fpu >= 0:
                if last >= 0:
                    if fpu != last:
                        continue
                elif fpu != src:
                    continue
            if spec[q]:
                code = last if last >= 0 else src
                if last >= 0 and fs[last] >= 0 and fs[last] != u:
                    continue
                if _forbidden(code, u, forb_ptr, forb_to):
                    continue
            lkm = l_km[lab] + tkm[u]
            if lkm > lmax:
                continue
            lrc = l_rc[lab] - pi[u]
            lfl = l_flag[lab]
            lhd = l_head[lab] if lfl == 1 else (lkm if interval else 0)
            if close_ok:
                if interval:
                    ck, cend = _best_close(s * n + u, lfl, lkm, lhd, lmax, cl_ptr, cl_ekm, cl_pre, cl_post, cl_maint,
                                           cl_code)
                else:
                    ck = close_km[s, lfl, u]
                    cend = close_kind[s, lfl, u]
                    if lkm + ck > lmax:
                        ck = -1
                if ck >= 0:
                    rcc = lrc + kcost * ck + ccost
                    if rcc < min_rc:
                        min_rc = rcc
                    if rcc < theta:
                        if nc >= ccap:
                            ccap *= 2
                            c_lab = _grow(c_lab, ccap); c_trip = _grow(c_trip, ccap)
                            c_end = _grow(c_end, ccap); c_rc = _grow(c_rc, ccap)
                        c_lab[nc] = lab; c_trip[nc] = u; c_end[nc] = cend; c_rc[nc] = rcc
                        nc += 1
                        if want > 0:
                            hsize = _heap_push(heap, hsize, rcc)
                            if hsize == want and heap[0] < thp:
                                thp = heap[0]
            if not conn_ok:
                continue
            for e in range(conn_ptr[u], conn_ptr[u + 1]):
                kd = conn_kind[e]
                nf = _flag_after(kd, lfl, interval)
                if nf < 0:
                    continue
                if interval and _is_maint(kd):
                    kx = lkm + conn_pre[e]
                    if kx > lmax:
                        continue
                    hx = lhd if lfl == 1 else kx
                    kx = conn_post[e]
                else:
                    kx = lkm + conn_ekm[e]
                    if kx > lmax:
                        continue
                    hx = lhd if (lfl == 1 or not interval) else kx
                gn = conn_node[e]
                if fsu >= 0:  # forced successor: straight to its node
                    if conn_x[e] != origin[fsu] or gn > pos[fsu]:
                        continue
                    gn = pos[fsu]
                nrc = lrc + kcost * conn_ekm[e]
                if nrc + cb[nf, gn, (lmax - kx) // unit] > thp + tol:
                    continue
                if not (fsu >= 0 or until[u] >= gn):
                    if _quick_dominated(nf, gn, nrc, kx, hx, cross, q_rc, q_km, q_hd, p_rc, p_km, p_hd):
                        continue
                    _record(nf, gn, nrc, kx, hx, q_rc, q_km, q_hd, p_rc, p_km, p_hd)
                if nl >= cap:
                    cap *= 2
                    l_rc = _grow(l_rc, cap); l_km = _grow(l_km, cap); l_flag = _grow(l_flag, cap)
                    l_head = _grow(l_head, cap); l_via = _grow(l_via, cap)
                    l_pred = _grow(l_pred, cap); l_trip = _grow(l_trip, cap); l_kind = _grow(l_kind, cap)
                    l_x = _grow(l_x, cap); l_next = _grow(l_next, cap)
                l_rc[nl] = nrc; l_km[nl] = kx; l_flag[nl] = nf; l_pred[nl] = lab; l_trip[nl] = u
                l_kind[nl] = kd; l_x[nl] = conn_x[e]; l_head[nl] = hx; l_via[nl] = conn_via[e]
                l_next[nl] = head[gn]; head[gn] = nl
                nl += 1
    return (
        c_lab[:nc].copy(), c_trip[:nc].copy(), c_end[:nc].copy(), c_rc[:nc].copy(), min_rc, nl,
        l_pred[:nl].copy(), l_trip[:nl].copy(), l_kind[:nl].copy(), l_x[:nl].copy(), n_kept, l_via[:nl].copy(),
    )


@nb.njit(cache=True)
def _best_close(row, flag, tail, head, lmax, cl_ptr, cl_ekm, cl_pre, cl_post, cl_maint, cl_code):
    """Rule "interval": the cheapest way home open to label ``(flag, tail, head)``: (empty km, code) or (-1, -1).

    With maintenance on the way: ``tail + pre <= l_max`` and ``post`` plus
    the km before the first stop (``head``, or ``tail + pre`` for a label
    without one) ``<= l_max``; without: a maintained label with ``tail +
    empty km + head <= l_max``.
    """
    best = -1
    code = -1
    for o in range(cl_ptr[row], cl_ptr[row + 1]):
        e = cl_ekm[o]
        if best >= 0 and e >= best:
            continue
        if cl_maint[o] == 1:
            t1 = tail + cl_pre[o]
            if t1 > lmax:
                continue
            hd = head if flag == 1 else t1
            if cl_post[o] + hd > lmax:
                continue
        elif flag == 0 or tail + e + head > lmax:
            continue
        best = e
        code = cl_code[o]
    return best, code


# --------------------------------------------------------------------------
# Python side
# --------------------------------------------------------------------------


def _empty_km(net: PricingNetwork, legs) -> int:
    k = net.n_stations
    return sum(int(net.km[divmod(-1 - c, k)]) for c in legs if c < 0)


def _run_station(net, s, pi, allowed, kcost, ccost, rules, max_labels, theta, want, single, km_units=KM_UNITS):
    return _price_station(
        int(s), net.n_trips, net.n_stations, net.l_max, net.order, net.pos, net.line_next, net.origin,
        net.trip_km, net.cross_flag, net.conn_ptr, net.conn_node, net.conn_x, net.conn_ekm, net.conn_kind,
        net.close_km, net.close_kind, net.start_node, net.start_kind, net.start_x, net.start_ekm,
        net.start_flag, pi, allowed, float(kcost), float(ccost), rules.forced_pred, rules.forced_succ,
        rules.forb_ptr, rules.forb_to, rules.special_until, int(max_labels), float(theta), int(want), bool(single),
        int(km_units), net.interval, net.conn_via, net.conn_pre, net.conn_post, net.start_tail, net.start_via,
        net.close_ptr, *net.close_opt,
    )


_POOLS: dict[int, ThreadPoolExecutor] = {}
_POOL_LOCK = threading.Lock()


def _pool(threads: int) -> ThreadPoolExecutor:
    with _POOL_LOCK:
        ex = _POOLS.get(threads)
        if ex is None:
            ex = _POOLS[threads] = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="rsbench-pricing")
        return ex


def _stations_out(net, stations, threads, *args):
    stations = list(stations)
    if threads <= 1 or len(stations) <= 1:
        return [_run_station(net, s, *args) for s in stations]
    ex = _pool(int(threads))
    return list(ex.map(lambda s: _run_station(net, s, *args), stations))


def price(
    net: PricingNetwork,
    duals: np.ndarray,
    *,
    allowed: np.ndarray | None = None,
    max_labels: int = 0,
    max_columns: int = 200,
    eps: float = 1e-6,
    stations=None,
    km_cost: float = 1.0,
    col_cost: float = 0.0,
    rules: ArcRules | None = None,
    threads: int = 1,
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
    eps : float
        Columns of reduced cost below ``-eps`` are returned.
    stations : iterable of int, optional
        Start stations to price (default all).
    km_cost, col_cost : float
        ``a`` and ``b`` of the reduced cost (module docstring).
    rules : ArcRules, optional
        Branching decisions every column must respect.
    threads : int
        Start stations priced in parallel (same result for any value).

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
    if allowed.shape != (net.n_trips,):
        raise ValueError(f"allowed: expected shape ({net.n_trips},), got {allowed.shape}")
    if int(max_labels) < 0:
        raise ValueError(f"max_labels: expected >= 0, got {max_labels}")
    if int(max_columns) < 1:
        raise ValueError(f"max_columns: expected >= 1, got {max_columns}")
    if not (math.isfinite(km_cost) and km_cost >= 0 and math.isfinite(col_cost)):
        raise ValueError(f"km_cost, col_cost: expected finite costs (km_cost >= 0), got {km_cost!r}, {col_cost!r}")
    if rules is None:
        rules = ArcRules.none(net.n_trips, net.n_stations)
    stations = list(range(net.n_stations) if stations is None else stations)
    want = min(int(max_columns), 1 << 20)
    outs = _stations_out(net, stations, threads, pi, allowed, km_cost, col_cost, rules, max_labels, -float(eps),
                         want, False)
    return _collect(net, stations, outs, max_columns, max_labels == 0)


@nb.njit(cache=True)
def _reconstruct_nb(s, lab, last, end, l_pred, l_trip, l_kind, l_x, l_via, dest, h, k, interval):
    """Legs (pool leg codes) of the cycle closed after trip ``last``.

    ``end`` is the closure's ``END_*`` kind, under the rule "interval"
    ``END_* + 4 * via`` (the maintenance station between two empty legs).
    """
    rev = np.empty(64, dtype=np.int64)  # legs in reverse order
    m = 0
    d = dest[last]
    kind_end = end % 4 if interval else end
    via_end = end // 4 if interval else h
    if kind_end == END_EMPTY or kind_end == END_MAINT_EMPTY:
        rev[m] = -1 - (d * k + s); m += 1
    elif kind_end == END_EMPTY_MAINT_EMPTY:
        rev[m] = -1 - (via_end * k + s); m += 1
        rev[m] = -1 - (d * k + via_end); m += 1
    rev[m] = last; m += 1
    while lab >= 0:
        if m + 3 > len(rev):
            rev = _grow(rev, 2 * len(rev))
        kind = l_kind[lab]
        x = l_x[lab]
        prev = l_trip[lab]
        frm = s if prev < 0 else dest[prev]
        ne = _empties(kind)
        if ne == 1:
            rev[m] = -1 - (frm * k + x); m += 1
        elif ne == 2:
            v = l_via[lab]
            rev[m] = -1 - (v * k + x); m += 1
            rev[m] = -1 - (frm * k + v); m += 1
        if prev >= 0:
            rev[m] = prev; m += 1
        lab = l_pred[lab]
    return rev[:m][::-1].copy()


@nb.njit(cache=True)
def _cycle_ok(start, legs, mark, k, is_h, interval, mm, turn, period, lmax, origin, dest, dep, arr, tkm, km, mins):
    """Whether ``(start, legs)`` with maintenance in the stops ``mark`` (bool, ``L + 1``) is a feasible mode-2 cycle.

    README "Problem semantics": one stop under the rule "once" and
    ``full + empty km <= l_max``; at least one under "interval" and at
    most ``l_max`` km between consecutive stops, the km after the last and
    before the first counting together.
    """
    L = len(legs)
    if L == 0 or len(mark) != L + 1:
        return False
    nm = 0
    for i in range(L + 1):
        if mark[i]:
            nm += 1
    if nm == 0 or (nm != 1 and not interval):
        return False
    t = 0
    st = start
    prev_sched = False
    total = 0
    seg = 0  # km since the last stop (all so far before the first)
    head = -1  # km before the first stop (-1: none yet)
    empties = 0
    any_trip = False
    for i in range(L + 1):
        if mark[i]:  # a stop with maintenance (i = L: the final stop, ending >= M before the period's end)
            if not is_h[st] or (i == L and period - t < mm):
                return False
            if head < 0:
                head = seg
            elif seg > lmax:
                return False
            seg = 0
        if i == L:
            break
        c = legs[i]
        if c >= 0:
            any_trip = True
            if origin[c] != st:
                return False
            dur = dep[c] - t
            if dur < 0 or (i >= 1 and dur < turn):
                return False
            if mark[i] and dur < mm:
                return False
            t = arr[c]
            st = dest[c]
            prev_sched = True
            empties = 0
            total += tkm[c]
            seg += tkm[c]
        else:
            v = -1 - c
            a = v // k
            b = v % k
            if a != st or a == b or empties == 2:
                return False
            if i == 0:
                if not mark[0]:
                    return False
                depart = mm
            elif prev_sched:
                depart = t + (mm if mark[i] else 0)
            else:
                if not mark[i]:
                    return False
                depart = t + mm
            t = depart + mins[a, b]
            st = b
            prev_sched = False
            empties += 1
            total += km[a, b]
            seg += km[a, b]
    if not any_trip or st != start or t > period:
        return False
    if not interval:
        return total <= lmax
    return seg + head <= lmax


@nb.njit(cache=True)
def _smallest_stop(start, legs, k, is_h, mm, turn, period, lmax, origin, dest, dep, arr, tkm, km, mins):
    """Rule "once": the smallest feasible maintenance stop of ``(start, legs)`` (-1: none)."""
    mark = np.zeros(len(legs) + 1, dtype=np.bool_)
    for m in range(len(legs) + 1):
        mark[m] = True
        if _cycle_ok(start, legs, mark, k, is_h, False, mm, turn, period, lmax, origin, dest, dep, arr, tkm, km, mins):
            return m
        mark[m] = False
    return -1


def _stops(net: PricingNetwork, start: int, legs: np.ndarray) -> tuple[int, ...]:
    """The canonical maintenance stops of ``(start, legs)`` (``()``: infeasible).

    Rule "once": the smallest feasible stop; rule "interval": the fewest
    stops, then the lexicographically smallest list, as the enumerator
    gives them (:func:`rsbench.formulations._enumerate_core.canonical_stops`).
    """
    legs = np.ascontiguousarray(legs, dtype=np.int64)
    if not net.interval:
        m = _smallest_stop(int(start), legs, net.n_stations, net.maint_mask, net.maint_minutes, net.turnaround,
                           net.period, net.l_max, net.origin, net.destination, net.departure, net.arrival,
                           net.trip_km, net.km, net.minutes)
        return () if m < 0 else (int(m),)
    from ..formulations._enumerate_core import canonical_stops

    L = len(legs)
    out_end = np.array([L], dtype=np.int64)
    out_start = np.array([start], dtype=np.int16)
    out_m = np.zeros(1, dtype=np.int16)
    stop_end = np.zeros(1, dtype=np.int64)
    stop_buf = np.zeros(L + 1, dtype=np.int16)
    bad = canonical_stops(0, 1, net.n_stations, net.maint_mask, net.maint_minutes, net.turnaround, net.period,
                          net.l_max, net.destination, net.departure, net.arrival, net.trip_km, net.km, net.minutes,
                          out_end, out_start, out_m, legs.astype(np.int32), stop_end, stop_buf)
    if bad >= 0:
        return ()
    stops = tuple(int(x) for x in stop_buf[: int(stop_end[0])])
    mark = np.zeros(L + 1, dtype=np.bool_)
    mark[list(stops)] = True
    if not _cycle_ok_net(net, start, legs, mark):  # pragma: no cover - the two readings of the rule disagree
        raise RuntimeError(f"maintenance stops {stops} of start {start}, legs {tuple(legs)} fail the cycle check")
    return stops


def _cycle_ok_net(net: PricingNetwork, start: int, legs: np.ndarray, mark: np.ndarray) -> bool:
    return bool(_cycle_ok(int(start), legs, mark, net.n_stations, net.maint_mask, net.interval, net.maint_minutes,
                          net.turnaround, net.period, net.l_max, net.origin, net.destination, net.departure,
                          net.arrival, net.trip_km, net.km, net.minutes))


def _column(net: PricingNetwork, s, lab, last, end, out, rc) -> PricedColumn:
    legs = _reconstruct_nb(s, lab, last, end, out[6], out[7], out[8], out[9], out[11], net.destination,
                           net.maint_station, net.n_stations, net.interval)
    stops = _stops(net, s, legs)
    legs = tuple(int(c) for c in legs)
    if not stops:  # pragma: no cover - a kernel bug, never expected
        raise RuntimeError(f"pricing produced an infeasible cycle: start {s}, legs {legs}")
    return PricedColumn(int(s), legs, stops[0], _empty_km(net, legs), float(rc), stops if net.interval else ())


def _collect(net, stations, outs, max_columns, exact) -> PricingResult:
    st_min = np.full(net.n_stations, np.inf)
    parts = []
    n_labels = n_cand = n_kept = 0
    for z, (s, out) in enumerate(zip(stations, outs)):
        c_lab, c_trip, c_end, c_rc, mrc, nl = out[:6]
        n_kept += int(out[10])
        st_min[s] = float(mrc)
        n_labels += int(nl)
        n_cand += len(c_rc)
        if len(c_rc):
            best = np.argsort(c_rc, kind="stable")[:max_columns]
            parts.append((c_rc[best], np.full(len(best), z), c_lab[best], c_trip[best], c_end[best]))
    cols: list[PricedColumn] = []
    if parts:
        rc, zs, labs, lasts, ends = (np.concatenate(a) for a in zip(*parts))
        order = np.lexsort((lasts, zs, rc))
        seen = set()
        per_last: dict[int, int] = {}
        limit_last = max(1, max_columns // max(1, net.n_stations)) + 1
        for i in order:
            if len(cols) >= max_columns:
                break
            last = int(lasts[i])
            if per_last.get(last, 0) >= limit_last:
                continue
            z = int(zs[i])
            col = _column(net, stations[z], int(labs[i]), last, int(ends[i]), outs[z], rc[i])
            key = (col.start, col.legs)
            if key in seen:
                continue
            seen.add(key)
            cols.append(col)
            per_last[last] = per_last.get(last, 0) + 1
    min_rc = float(st_min.min()) if len(stations) else np.inf
    return PricingResult(cols, min_rc, exact, n_labels, n_cand, st_min, n_kept)


def single_trip_columns(net: PricingNetwork, threads: int = 1) -> list[PricedColumn | None]:
    """For every trip, its cheapest cycle with no other scheduled trip (None where there is none).

    One run of the kernel with no connections after a trip: each trip is
    reached only from the start labels and closed at once, so every
    single-trip cycle is examined (up to dominance). Among the cheapest in
    empty km the first start station wins.
    """
    n, k = net.n_trips, net.n_stations
    rules = ArcRules.none(n, k)
    outs = _stations_out(net, range(k), threads, np.zeros(n), np.ones(n, dtype=np.bool_), 1.0, 0.0, rules, 0,
                         np.inf, 0, True)
    best: list[tuple | None] = [None] * n
    for s, out in enumerate(outs):
        c_lab, c_trip, c_end, c_rc = out[:4]
        for i in np.argsort(c_rc, kind="stable"):
            t = int(c_trip[i])
            if best[t] is None or c_rc[i] < best[t][0]:
                best[t] = (float(c_rc[i]), s, int(c_lab[i]), int(c_end[i]), out)
    cols: list[PricedColumn | None] = []
    for t, b in enumerate(best):
        if b is None:
            cols.append(None)
            continue
        rc, s, lab, end, out = b
        cols.append(_column(net, s, lab, t, end, out, rc))
    return cols


_WARM = False


def warm_up() -> None:
    """Compile (or load from numba's cache) every pricing kernel, on a two-trip network.

    Called by column generation before its clock starts, so no time limit
    counts JIT compilation.
    """
    global _WARM
    if _WARM:
        return
    from ..instances.model import Network, Params, Timetable, Trip

    net = Network(("A", "H"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    tt = Timetable.from_trips(net, [Trip("a", "H", "A", 200, 260, 100), Trip("b", "A", "H", 300, 360, 100)], 1)
    for rule in ("once", "interval"):  # the same kernels; "interval" adds its tables and the stop lists
        pn = PricingNetwork.from_instance(Instance("warm-up", tt, Params(maintenance_station="H",
                                                                         maintenance_rule=rule)))
        price(pn, np.full(2, 500.0), max_columns=5)
        price(pn, np.full(2, 500.0), max_columns=5, max_labels=1,
              rules=ArcRules.from_decisions(2, 2, pn.pos, [(0, 1, 1), (2 + 1, 0, 0)]))
        single_trip_columns(pn)
    _WARM = True


# --------------------------------------------------------------------------
# arcs of a cycle
# --------------------------------------------------------------------------


def column_arcs(n_trips: int, start: int, trips) -> list[tuple[int, int]]:
    """Arcs of a cycle in node codes: ``(N+s, t1), (t1, t2), ..., (tk, N+s)``."""
    nodes = [n_trips + int(start), *map(int, trips), n_trips + int(start)]
    return list(zip(nodes[:-1], nodes[1:]))


# --------------------------------------------------------------------------
# cycle check
# --------------------------------------------------------------------------


def cycle_feasible(net: PricingNetwork, start: int, legs, m) -> bool:
    """Whether ``(start, legs)`` with maintenance stop(s) ``m`` is a feasible mode-2 cycle (README "Problem semantics").

    ``legs`` are pool leg codes (a trip index, or ``encode_empty(a, b, K)``);
    ``m`` is a stop index or, under the rule ``"interval"``, a sequence of
    them.
    """
    arr = np.asarray(legs, dtype=np.int64)
    stops = [int(x) for x in m] if np.ndim(m) else [int(m)]
    if not all(0 <= x <= len(arr) for x in stops) or len(set(stops)) != len(stops):
        return False
    mark = np.zeros(len(arr) + 1, dtype=np.bool_)
    mark[stops] = True
    return _cycle_ok_net(net, start, arr, mark)


def maintenance_stops(net: PricingNetwork, start: int, legs) -> tuple[int, ...] | None:
    """The canonical maintenance stops of ``(start, legs)``, or None if it is no cycle.

    Rule ``"once"``: ``(m,)``, the smallest feasible stop; ``"interval"``:
    the fewest stops, then the lexicographically smallest list (as the
    enumerator stores them).
    """
    stops = _stops(net, start, np.asarray(legs, dtype=np.int64))
    return stops or None


def smallest_maintenance_stop(net: PricingNetwork, start: int, legs) -> int | None:
    """The first canonical maintenance stop of ``(start, legs)`` (:func:`maintenance_stops`), or None."""
    stops = maintenance_stops(net, start, legs)
    return None if stops is None else stops[0]
