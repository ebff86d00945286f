r"""Enumeration of every cycle of a timetable into a :class:`CyclePool`.

The cycles are exactly those of README "Problem semantics": a start station
``s``, legs ``l_0 .. l_{L-1}`` with at least one scheduled trip, and a
maintenance stop ``m`` (under the rule ``"interval"`` one or more);
*all* of them (not only maximal ones), each ``(s, legs)`` once, with the
smallest feasible ``m`` (``"interval"``: the canonical stops, the fewest,
then the lexicographically smallest list). Mode 1 has no empty legs, mode 2
allows them. ``H`` below is the set of maintenance stations; "at ``H``"
means at any of them.

Method
------
A depth-first search over leg sequences from every start station. For a
prefix it keeps a small set of non-dominated *configurations*
``(a, t_s, t_e, f, m)``: the arrival ``a`` at the current stop, the earliest
departure ``t_s`` of a next scheduled leg, the departure ``t_e`` of a next
empty leg (``inf`` if none is allowed), whether maintenance has been placed
(``f``) and at which stop (``m``). Each configuration is one way of placing
the maintenance that keeps the prefix feasible. With ``P`` the period,
``M`` the maintenance minutes, ``T`` the turnaround and ``H`` the maintenance
station:

- stop 0 at ``s``: ``(0, 0, inf, 0, -)``, and if ``s = H`` also
  ``(0, M, M, 1, 0)`` (no turnaround at stop 0; an empty leg only after
  maintenance there);
- a scheduled trip ``j`` (departure ``d_j``, arrival ``a_j`` at ``c``) may
  follow every configuration with ``t_s <= d_j``, giving
  ``(a_j, a_j + T, a_j, f, m)``; an empty leg ``x -> c`` of ``tau`` minutes
  may follow every configuration with ``t_e < inf``, giving
  ``(a', a' + T, inf, f, m)`` with ``a' = t_e + tau <= P``;
- if ``c = H``, each of these children with ``f = 0`` (at most one) also
  gives "maintenance here", ``(a, a + max(M, T), a + M, 1, k)`` with ``k``
  the index of this stop (the stop after leg ``k-1``). It is derived before
  any pruning, so that it exists even when its unmaintained parent is
  dominated;
- the prefix of ``L`` legs is a cycle when it is back at ``s`` and holds a
  scheduled trip, and either a configuration has ``f = 1`` with ``m < L``
  (maintenance at an earlier stop), or ``s = H`` and some configuration has
  ``P - a >= M`` (maintenance in the final stop, ``m = L``). The reported
  ``m`` is the smallest such value.

A configuration ``A`` *dominates* ``B`` when ``t_s(A) <= t_s(B)``,
``t_e(A) <= t_e(B)``, ``f_A = f_B`` or (mode 1 only) ``f_A > f_B``, and, if
``B`` is maintained, ``m_A <= m_B``. Every continuation feasible from ``B``
is then feasible from ``A`` (all later constraints are "at or after"
bounds, monotone in the times) with a maintenance stop no later: either both
are maintained and ``A`` at an earlier or equal stop, or ``B`` is
unmaintained and any stop it could still maintain at comes after every stop
already in ``A``. In mode 2 a maintained configuration must not dominate an
unmaintained one: maintaining *later* allows an empty leg right after
another one (empty, maintenance, empty), which the maintained one cannot
do. Dropping dominated configurations therefore loses neither a cycle nor
its smallest ``m``, and the reported ``m`` is exactly the smallest feasible
one (README: "with the smallest feasible ``m``"). At most three
configurations survive per prefix: the unmaintained one, one maintained at
an earlier stop (those all share their times after one more leg, so only
the smallest ``m`` is kept) and one maintained at this stop.

Rule ``"interval"``. A configuration carries, instead of ``m``, the km
``h`` before its first maintenance stop and the km ``t`` since its last
(``f = 0``: the km so far, which must stay ``<= l_max``). Every stop at
``H`` may be a maintenance stop, maintained or not: a leg of ``w`` km gives
``t + w`` (dropped above ``l_max``, an interval too long) and, at ``H``, also
the child maintained there with ``t = 0``. ``A`` dominates ``B`` when its
times are no later, ``f_A >= f_B`` (in both modes: ``B`` may maintain
wherever ``A`` may, and ``t_A <= h_B``, ``h_A <= h_B`` follow from ``t, h <=``
the km so far) and, if both are maintained, ``h_A <= h_B`` and ``t_A <=
t_B``. The prefix back at ``s`` is a cycle when some configuration, before
dominance, has ``f = 1`` and ``h + t <= l_max`` (the stretch around the end
of the period), or the final stop can be a maintenance stop (``s`` at
``H``, ``P - a >= M``); before dominance because a configuration maintained
at the current stop for going on may dominate one that closes the cycle
without that ``M`` minutes. Dominance keeps existence only; the stops of
each found cycle are computed afterwards, exactly, by a small dynamic
programme over its stops (``canonical_stops``: fewest stops from each
first stop by a backward table, then the earliest stop that keeps the
count). The front of non-dominated configurations is not bounded by a
constant; the driver grows the array and redoes a start station if it
overflows. An empty leg that is the second in a row gives no maintained
child that may start a third. Cuts: a child survives while some
configuration can still reach ``H`` or, with ``t + (km home) + h``, its
first stop within ``l_max`` (``lbm``, the station bound to the nearest
maintenance station, and ``R``); there is no bound on the total km.

Each leg sequence is a distinct path of the search, so every cycle is found
once, without a duplicate check. A child is cut when its km plus a lower
bound on the km still needed to get back to ``s`` (through ``H`` while no
configuration is maintained and ``s != H``) exceeds ``l_max_km``. After a
scheduled trip ``j`` the bound is ``R_s[j]``, the fewest km of any chain of
trips after ``j`` (departing at or after ``a_j + T``) that ends at ``s``, in
mode 2 also allowing an empty leg followed by the station bound; it comes
from a dynamic programme over the trips by decreasing departure (see
``return_bounds``). After an empty leg it is the station bound, a shortest
path over the fewest km of any leg per station pair. Both ignore the
maintenance times, so they are relaxations and no cycle is lost; the bound
also cuts prefixes that can no longer get home in time.

The compiled loop is in :mod:`rsbench.formulations._enumerate_core` (numba,
``cache=True``: the first call in a fresh environment compiles for a few
seconds). It runs in slices of at most :data:`STEP_SLICE` successor
examinations (a departure skipped by the km bound counts as one), halved
while a slice takes over :data:`SLICE_SECONDS` and grown back after; between
slices the driver checks the budgets, grows the output buffers and updates
the progress bar. So a time budget ends the run about one slice after it
is used up.

Complexity: proportional to the number of prefixes within the km bound,
times the out-degree of a station; memory linear in the pool.

Examples
--------
>>> from rsbench.instances.model import Network, Params, Timetable, Trip
>>> net = Network(("A", "H"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
>>> trips = [Trip("x", "H", "A", 200, 260, 100), Trip("y", "A", "H", 300, 360, 100)]
>>> tt = Timetable.from_trips(net, trips, days=1)
>>> pool = enumerate_cycles(tt, Params(maintenance_station="H"))
>>> [pool.cycle(i) for i in range(len(pool))]
[Cycle(start='H', legs=('x', 'y'), maintenance_stop=0)]
>>> enumerate_cycles(tt, Params(maintenance_station="H"), mode=3)
Traceback (most recent call last):
...
ValueError: mode: expected 1 or 2, got 3
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from ..instances.model import Params, Timetable
from . import _enumerate_core as core
from .bounds import shortest_km
from .pool import CyclePool

__all__ = ["enumerate_cycles", "EnumerationBudgetError", "STEP_SLICE", "SLICE_SECONDS", "warm_up"]

#: successor examinations per call of the compiled loop, at most (about 10-50 ms)
STEP_SLICE = 1 << 20
#: the driver shrinks a slice when one call takes longer than this (seconds), and grows it back
SLICE_SECONDS = 0.05


class EnumerationBudgetError(Exception):
    """The cycle or time budget ran out before the enumeration finished.

    Attributes
    ----------
    found : int
        Cycles found when the enumeration stopped.
    max_cycles, max_seconds
        The budgets that were given.
    """

    def __init__(self, found: int, max_cycles, max_seconds, seconds: float):
        self.found = int(found)
        self.max_cycles = max_cycles
        self.max_seconds = max_seconds
        self.seconds = float(seconds)
        parts = []
        if max_cycles is not None:
            parts.append(f"{max_cycles} cycles")
        if max_seconds is not None:
            parts.append(f"{max_seconds:g} s")
        super().__init__(
            f"budget of {' / '.join(parts)} exceeded after {self.found} cycles found "
            f"({self.seconds:.2f} s)"
        )


#: the rules whose kernels are compiled or loaded in this process
_READY: set[str] = set()


def warm_up(rules=None) -> float:
    """Compile (or load from numba's cache) the enumeration kernels; returns the seconds taken.

    ``rules``: the maintenance rules whose kernels to prepare (``"once"``,
    ``"interval"``; default both). Each rule is prepared once per process;
    later calls return 0. The first enumeration in a process pays this once
    (about a second from the cache, several seconds to a minute to compile
    on a cold cache). :func:`enumerate_cycles` calls it for its rule before
    its budget clock starts, so a ``max_seconds`` budget never counts
    compilation; call it yourself to time the enumeration alone.
    """
    from ..instances.model import MAINTENANCE_RULES, Network, Trip

    todo = [r for r in (MAINTENANCE_RULES if rules is None else rules) if r not in _READY]
    if not todo:
        return 0.0
    _READY.update(todo)  # set first: the calls below enumerate too
    t0 = time.perf_counter()
    net = Network(("A", "B"), [[0, 1], [1, 0]], [[0, 1], [1, 0]])
    tt = Timetable.from_trips(net, [Trip("a", "A", "B", 0, 1, 1), Trip("b", "B", "A", 2, 3, 1)], days=1)
    for rule in todo:
        for mode in (1, 2):
            enumerate_cycles(tt, Params(maintenance_station="A", maintenance_rule=rule), mode)
    return time.perf_counter() - t0


def _check_budget(name: str, value, kind):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, kind) or not value > 0:
        what = "whole number" if kind is int else "number"
        raise ValueError(f"{name}: expected a positive {what} or None, got {value!r}")
    if kind is not int and not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return value


def _lower_bounds(timetable: Timetable, mode: int) -> np.ndarray:
    """``lb[c, d]``: a lower bound on the km of any leg chain from ``c`` to ``d``."""
    net = timetable.network
    K = net.n_stations
    big = int(core.INF)
    w = np.full((K, K), big, dtype=np.int64)
    np.minimum.at(w, (timetable.origin, timetable.destination), timetable.km)
    if mode == 2:
        off = ~np.eye(K, dtype=bool)
        w[off] = np.minimum(w[off], net.km[off])
    return np.minimum(shortest_km(w), big)


def _max_depth(timetable: Timetable, params: Params, mode: int) -> int:
    """Most legs any feasible prefix can have (km bound and trip count)."""
    net = timetable.network
    K = net.n_stations
    min_km = int(timetable.km.min())
    n = timetable.n_trips
    cap = n
    interval = params.maintenance_rule == "interval"
    if mode == 2 and K > 1:
        min_km = min(min_km, int(net.km[~np.eye(K, dtype=bool)].min()))
        # "once": at most one empty leg per gap, plus one more around the maintenance;
        # "interval": at most two per gap (never three in a row)
        cap = 3 * n + 2 if interval else 2 * n + 2
    if interval:
        return max(1, cap)  # the km between maintenance stops bound nothing in total
    return max(1, min(params.l_max_km // min_km, cap))


def _maintenance_bounds(lb: np.ndarray, is_h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``lbm[c]``: least km from ``c`` to a maintenance station; ``lbh[y, s]``: from ``y`` via one to ``s``."""
    big = int(core.INF)
    via = lb[:, is_h]  # (K, |H|)
    lbm = np.minimum(via.min(axis=1), big)
    lbh = np.minimum((via[:, :, None] + lb[is_h][None, :, :]).min(axis=1), big)
    return np.ascontiguousarray(lbm, dtype=np.int64), np.ascontiguousarray(lbh, dtype=np.int64)


def enumerate_cycles(
    timetable: Timetable,
    params: Params,
    mode: int = 1,
    *,
    max_cycles: int | None = None,
    max_seconds: float | None = None,
    progress: bool = False,
) -> CyclePool:
    """All cycles of ``timetable`` (README "Problem semantics"), each once.

    Parameters
    ----------
    timetable : Timetable
    params : Params
        Maintenance station and minutes, ``l_max_km``, ``min_turnaround``.
    mode : {1, 2}
        1: scheduled trips only; 2: empty legs allowed.
    max_cycles : int, optional
        Raise :class:`EnumerationBudgetError` once more than this many
        cycles are found.
    max_seconds : float, optional
        Raise :class:`EnumerationBudgetError` once the enumeration has run
        this long (checked between slices of at most :data:`STEP_SLICE`
        steps, each about :data:`SLICE_SECONDS`; the clock starts after the
        kernels are compiled or loaded).
    progress : bool
        Show a tqdm progress bar on stderr (steps are start stations and
        their first legs).

    Returns
    -------
    CyclePool
        Cycles ordered by start station, then depth-first in the order of
        the legs' departures (empty legs after scheduled ones, by
        destination). ``maint_stop`` is the smallest feasible maintenance
        stop of each cycle.

    Raises
    ------
    TypeError
        ``timetable`` or ``params`` of the wrong type.
    ValueError
        Bad ``mode``, budgets, or a maintenance station not in the network.
    EnumerationBudgetError
        A budget was exceeded; ``.found`` says how many cycles were found.
    """
    if not isinstance(timetable, Timetable):
        raise TypeError(f"timetable: expected a Timetable, got {type(timetable).__name__}")
    if not isinstance(params, Params):
        raise TypeError(f"params: expected a Params, got {type(params).__name__}")
    if isinstance(mode, bool) or mode not in (1, 2):
        raise ValueError(f"mode: expected 1 or 2, got {mode!r}")
    max_cycles = _check_budget("max_cycles", max_cycles, int)
    max_seconds = _check_budget("max_seconds", max_seconds, (int, float))
    net = timetable.network
    for code in params.maintenance_stations:
        if code not in net:
            name = "maintenance_stations" if len(params.maintenance_stations) > 1 else "maintenance_station"
            raise ValueError(
                f"params.{name}: unknown station {code!r}; expected one of {', '.join(net.codes)}"
            )
    K = net.n_stations
    is_h = np.zeros(K, dtype=np.bool_)
    for code in params.maintenance_stations:
        is_h[net.index(code)] = True
    interval = params.maintenance_rule == "interval"
    if params.maintenance_rule not in _READY:
        warm_up((params.maintenance_rule,))  # compile or load the kernels before the clock starts
    t0 = time.perf_counter()
    M = params.maintenance_minutes
    turn = params.min_turnaround
    lmax = params.l_max_km
    P = timetable.period

    i64 = np.int64
    origin = np.ascontiguousarray(timetable.origin, dtype=i64)
    order = np.lexsort((np.arange(timetable.n_trips), timetable.departure, origin))
    succ_trip = order.astype(i64)
    succ_dep = np.ascontiguousarray(timetable.departure[order], dtype=i64)
    succ_ptr = np.zeros(K + 1, dtype=i64)
    np.cumsum(np.bincount(origin, minlength=K), out=succ_ptr[1:])
    t_dest = np.ascontiguousarray(timetable.destination, dtype=i64)
    t_dep = np.ascontiguousarray(timetable.departure, dtype=i64)
    t_arr = np.ascontiguousarray(timetable.arrival, dtype=i64)
    t_km = np.ascontiguousarray(timetable.km, dtype=i64)
    e_km = np.ascontiguousarray(net.km, dtype=i64)
    e_min = np.ascontiguousarray(net.minutes, dtype=i64)
    lb = _lower_bounds(timetable, mode)
    lbm, lbh = _maintenance_bounds(lb, is_h)
    R = np.zeros(timetable.n_trips, dtype=i64)
    RH = np.zeros(timetable.n_trips, dtype=i64)
    SM = np.zeros(timetable.n_trips, dtype=i64)
    SMH = np.zeros(timetable.n_trips, dtype=i64)
    KR = np.zeros(timetable.n_trips, dtype=i64)

    D = _max_depth(timetable, params, mode)
    st = np.zeros(4, dtype=i64)
    station, fkm, ekm, nfull, pos, emp = (np.zeros(D + 1, dtype=i64) for _ in range(6))
    path = np.zeros(D, dtype=i64)
    n_fields = core.N_FIELDS if interval else 5
    cfg = np.zeros((D + 1, core.N_CFG, n_fields), dtype=i64)
    cfg_n = np.zeros(D + 1, dtype=i64)

    out = _buffers(1 << 15, 1 << 18)
    # "interval": every maintenance stop of each row (canonical, filled after each slice)
    stops = (np.zeros(1 << 15, dtype=i64), np.zeros(1 << 16, dtype=np.int16), 0) if interval else None
    stop_args = (K, is_h, M, turn, P, lmax, t_dest, t_dep, t_arr, t_km, e_km, e_min)

    bar = None
    if progress:
        from tqdm import tqdm

        first_legs = int(succ_ptr[-1]) + (K if mode == 2 else 0) * K
        bar = tqdm(total=first_legs, desc=f"cycles (mode {mode})", unit="first leg", file=sys.stderr)
    no_limit = np.iinfo(i64).max
    slice_steps = STEP_SLICE
    init_search, run = core.KERNELS[interval]
    try:
        for s in range(K):
            core.return_bounds(
                s, mode, K, is_h, interval, turn, succ_ptr, succ_trip, succ_dep, origin, t_dest, t_arr, t_km, e_km,
                lb, lbh, lbm, R, RH, SM, SMH, KR,
            )
            # after maintenance at a station b another empty leg may follow: its bound back to s
            h_empty_back = np.full(K, int(core.INF), dtype=i64)
            for b in np.flatnonzero(is_h):
                others = np.arange(K) != b
                h_empty_back[b] = min(int(core.INF), int((e_km[b, others] + lb[others, s]).min(initial=core.INF)))
            rows0, legs0 = int(st[1]), int(st[2])
            init_search(s, mode, K, is_h, M, succ_ptr, succ_dep, st, station, fkm, ekm, nfull, pos, emp, cfg, cfg_n)
            shown = 0
            while True:
                t_call = time.perf_counter()
                status = run(
                    s, mode, K, is_h, M, turn, lmax, P,
                    succ_ptr, succ_trip, succ_dep,
                    t_dest, t_dep, t_arr, t_km, e_km, e_min, lb, lbm, h_empty_back, R, RH, SM, SMH, KR,
                    st, station, fkm, ekm, nfull, pos, emp, path, cfg, cfg_n,
                    *out, no_limit if max_cycles is None else max_cycles, slice_steps,
                )
                slice_steps = _next_slice(slice_steps, time.perf_counter() - t_call)
                if status == core.CFG_OVERFLOW and interval:
                    # more non-dominated configurations than the array holds: grow it, redo this start
                    cfg = np.zeros((D + 1, 2 * cfg.shape[1], core.N_FIELDS), dtype=i64)
                    st[1], st[2] = rows0, legs0
                    if interval:
                        stops = (stops[0], stops[1], min(stops[2], rows0))
                    init_search(s, mode, K, is_h, M, succ_ptr, succ_dep, st, station, fkm, ekm, nfull, pos, emp, cfg,
                                cfg_n)
                    if bar is not None:
                        bar.update(-shown)
                        shown = 0
                    continue
                if interval:
                    stops = _fill_stops(stops, out, int(st[1]), stop_args)
                if bar is not None:
                    done = _first_legs_done(st, pos, emp, succ_ptr, s, K, mode)
                    bar.update(done - shown)
                    shown = done
                if status == core.DONE:
                    break
                if status == core.LIMIT:
                    raise EnumerationBudgetError(int(st[1]) + 1, max_cycles, max_seconds, time.perf_counter() - t0)
                if max_seconds is not None and time.perf_counter() - t0 > max_seconds:
                    raise EnumerationBudgetError(int(st[1]), max_cycles, max_seconds, time.perf_counter() - t0)
                if status == core.FULL:
                    out = _grow(out, int(st[1]), int(st[2]), D)
                    continue
                if status == core.CFG_OVERFLOW:  # pragma: no cover - would be a bug
                    raise RuntimeError("enumerate_cycles: more configurations per prefix than expected")
            if max_seconds is not None and time.perf_counter() - t0 > max_seconds and s < K - 1:
                raise EnumerationBudgetError(int(st[1]), max_cycles, max_seconds, time.perf_counter() - t0)
    finally:
        if bar is not None:
            bar.close()
    return _assemble(timetable, mode, out, int(st[1]), int(st[2]), stops)


def _next_slice(steps: int, seconds: float) -> int:
    """The step limit of the next call: halved while a call takes over :data:`SLICE_SECONDS`, else regrown.

    The work per step varies (a step may write a long cycle, or skip many
    departures), so a fixed slice could run for seconds past a time
    budget; a short slice only costs the Python call between them.
    """
    if seconds > SLICE_SECONDS:
        return max(1 << 10, steps // 2)
    if seconds < SLICE_SECONDS / 4:
        return min(STEP_SLICE, steps * 2)
    return steps


def _fill_stops(stops, out, n_rows: int, args) -> tuple:
    """Canonical maintenance stops of the rows written since the last call (rule "interval").

    ``stops`` is ``(stop_end, stop_buf, rows_done)``; ``args`` the network
    and timetable arguments of :func:`core.canonical_stops`.
    """
    stop_end, stop_buf, done = stops
    if n_rows <= done:
        return stop_end, stop_buf, n_rows
    n_legs = int(out[0][n_rows - 1])
    if stop_end.shape[0] < n_rows:
        stop_end = _grown(stop_end, max(2 * stop_end.shape[0], n_rows), done)
    need = n_legs + n_rows  # at most L + 1 stops per cycle
    if stop_buf.shape[0] < need:
        used = int(stop_end[done - 1]) if done else 0
        stop_buf = _grown(stop_buf, max(2 * stop_buf.shape[0], need), used)
    bad = core.canonical_stops(done, n_rows, *args, out[0], out[1], out[2], out[6], stop_end, stop_buf)
    if bad >= 0:  # pragma: no cover - would be a bug
        raise RuntimeError(f"enumerate_cycles: no feasible maintenance stops found for cycle {bad}")
    return stop_end, stop_buf, n_rows


def _grown(a: np.ndarray, size: int, used: int) -> np.ndarray:
    b = np.zeros(size, dtype=a.dtype)
    b[:used] = a[:used]
    return b


def _buffers(rows: int, legs: int) -> tuple[np.ndarray, ...]:
    """Output buffers in the pool's dtypes: end offsets, start, m, km, n_full, legs."""
    return (
        np.empty(rows, dtype=np.int64),  # out_end: leg offset after each cycle
        np.empty(rows, dtype=np.int16),  # out_start
        np.empty(rows, dtype=np.int16),  # out_m
        np.empty(rows, dtype=np.int64),  # out_fkm
        np.empty(rows, dtype=np.int64),  # out_ekm
        np.empty(rows, dtype=np.int32),  # out_nfull
        np.empty(legs, dtype=np.int32),  # out_legs
    )


def _grow(out, n_rows: int, n_legs: int, D: int) -> tuple[np.ndarray, ...]:
    """Double whichever buffers are too small for one more cycle."""
    rows = out[0].shape[0]
    legs = out[6].shape[0]
    new_rows = rows * 2 if n_rows + 1 > rows else rows
    new_legs = max(legs * 2, n_legs + 2 * (D + 1)) if n_legs + D + 1 > legs else legs
    grown = []
    for i, a in enumerate(out):
        size = new_legs if i == 6 else new_rows
        if size == a.shape[0]:
            grown.append(a)
            continue
        b = np.empty(size, dtype=a.dtype)
        used = n_legs if i == 6 else n_rows
        b[:used] = a[:used]
        grown.append(b)
    return tuple(grown)


def _first_legs_done(st, pos, emp, succ_ptr, s, K, mode) -> int:
    """Progress within start ``s``, in first legs examined (for the bar)."""
    lo, hi = int(succ_ptr[s]), int(succ_ptr[s + 1])
    n_emp = K if mode == 2 else 0
    if st[0] < 0:
        return hi - lo + n_emp
    done = int(pos[0]) - lo
    if mode == 2 and pos[0] >= hi:
        done += int(min(emp[0], K))
    return done


def _assemble(timetable: Timetable, mode: int, out, n_rows: int, n_legs: int, stops=None) -> CyclePool:
    """The pool from the filled output buffers (copies, so spare capacity is freed)."""
    end, start, m, fkm, ekm, nfull, legs = out
    leg_ptr = np.zeros(n_rows + 1, dtype=np.int64)
    leg_ptr[1:] = end[:n_rows]
    leg_code = legs[:n_legs].copy()
    n_full = nfull[:n_rows].copy()
    if mode == 1:
        trip_ptr, trip_idx = leg_ptr.copy(), leg_code.copy()
    else:
        trip_ptr = np.zeros(n_rows + 1, dtype=np.int64)
        np.cumsum(n_full, out=trip_ptr[1:])
        trip_idx = leg_code[leg_code >= 0]
    full_km = fkm[:n_rows].copy()
    empty_km = ekm[:n_rows].copy()
    return CyclePool(
        timetable,
        mode,
        trip_ptr,
        trip_idx,
        leg_ptr,
        leg_code,
        start[:n_rows].copy(),
        m[:n_rows].copy(),
        full_km,
        empty_km,
        n_full,
        2 * full_km - empty_km,
        *_stop_csr(stops, n_rows),
    )


def _stop_csr(stops, n_rows: int):
    """``(stop_ptr, stop_idx)`` of the rule "interval", ``(None, None)`` under "once"."""
    if stops is None:
        return None, None
    stop_end, stop_buf, _ = stops
    ptr = np.zeros(n_rows + 1, dtype=np.int64)
    ptr[1:] = stop_end[:n_rows]
    return ptr, stop_buf[: int(ptr[-1])].copy()
