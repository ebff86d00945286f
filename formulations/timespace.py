r"""A maintenance-aware lower bound: the two-layer time-space flow relaxation.

The station transportation bound (:mod:`rsbench.formulations.bounds`)
ignores times, the km limit and maintenance; on a timetable balanced per
station it is 0, although every plan pays empty km to bring its trains to
the maintenance station and home. This module states every complete plan
as a flow in a time-space network and bounds its empty km by the flow's
LP, which sees times, maintenance and (in aggregate) the km limit.

The network
-----------
Per station ``s`` the *station nodes* are the distinct times of
``{0, P} | {departures from s}`` (``P`` the period), each in two *layers*:
layer 0 before the cycle's first maintenance stop, layer 1 after it. A
train standing at ``s`` waits from each node to the next (cost 0). Each
trip ``i`` is an arc from the node of its departure to its *trip-end
node* ``(i, l)`` in both layers, and the two copies together carry
exactly 1 (every trip is in one cycle). From the trip-end node (station
``a = d_i``, time ``t = arr_i``) the train

- stays at ``a``: to the first node of ``a`` at or after ``t``;
- runs empty to ``b != a``: to the first node of ``b`` at or after ``t +
  min(a, b)``, cost ``km(a, b)``;
- (layer 0 to layer 1, for each maintenance station ``M``) is maintained
  at ``a = M`` and then stays or runs empty to ``b``, or runs empty to
  ``M``, is maintained there, and stays or runs on empty to ``b != M``:
  to the first node at or after the arrival plus ``maintenance_minutes``
  (and the last empty leg), at the legs' km;
- (rule ``"interval"``, layer 1) runs empty to a maintenance station, is
  maintained and runs on: the only way to two empty legs in a row.

A cycle starts at ``(s, 0)`` in layer 0 (the start node also has the
maintenance stop at stop 0 at a maintenance station, optionally followed
by one empty leg) and ends at ``(s, P)`` in layer 1; the *wrap arc*
``(s, P, 1) -> (s, 0, 0)`` closes it and counts one train.

Why it is a relaxation
----------------------
Every cycle valid under :func:`rsbench.formulations.validate` maps to a
path from ``(s, 0, 0)`` to ``(s, P, 1)`` with the same empty km, leg by
leg (README "Problem semantics"): a trip departs at or after the time
the train reaches its origin, so the first node at or after that time
precedes (or is) the departure node; an empty leg may only follow a
scheduled trip or the maintenance stop, and two in a row only around a
maintenance stop, which the arcs above enumerate (a second maintenance
stop before an empty leg only delays it, and a later arrival is reached
by waiting from an earlier one); the first maintenance stop moves the
path from layer 0 to layer 1 (one stop under ``"once"``, at least one
under ``"interval"``). Turnaround times are dropped (a relaxation). Sum
the paths of a complete plan: every node is balanced, every trip carries
1, and the wrap arcs carry the trains. Each cycle has at most
``l_max`` km under ``"once"``, so

.. math::

    \sum_i km_i + \sum_a e_a x_a \le l_{max} \sum_{s} x_{wrap(s)}

holds too (not under ``"interval"``, where a cycle may have several
stops). The LP over all of this is therefore at most every plan's empty
km. It ignores the cycle's home (a unit of flow may leave ``s`` and come
back to ``s'``) and each cycle's own km limit; :func:`timespace_bound` is
at least the transportation bound (each path between two trips is a walk
between their stations) and at most the set-partitioning LP over every
cycle (each cycle is a path; a convex combination of cycles is a flow).
Both inequalities are tested against an independent LP over the full
mode-2 pool.

The optional fleet row ``sum_s x_wrap(s) = m`` (or ``<= m``) bounds the
empty km of plans with exactly (at most) ``m`` trains.

The duals as master duals
-------------------------
:func:`timespace_duals` turns the LP's row duals into the form the
set-partitioning master of column generation takes them. Write ``p_v``
for the conservation duals, ``y_t`` for the cover duals, ``lambda <= 0``
for the km row's (0 without it), ``mu`` for the fleet row's (0 without
it), ``theta >= 0`` for the cost of a wrap arc (0 in :func:`timespace_lp`;
a train's cost where a caller sets one), and

.. math::

    d_a = c_a - p_{tail(a)} + p_{head(a)} - y_{t(a)} [a \text{ trip arc}]
          - \lambda k_a - \mu [a \text{ wrap}]

for the arc reduced costs (``k_a = e_a`` on an arc of ``e_a > 0`` empty
km, ``-l_max`` on a wrap arc, 0 otherwise). A cycle
``j`` from home ``s`` with empty km ``e_j`` and trip km ``f_j`` maps to a
path from ``(s, 0, 0)`` to ``(s, P, 1)`` with the same empty km (above),
closed by ``s``'s wrap arc. This holds in each of the three networks the
LP is solved over: the one-commodity network (every wrap arc in one
copy), :func:`by_groups` (the path lies in the copy of the group of
``s``, which holds ``s``'s wrap arc; arcs on no cycle through a wrap arc
of the copy are dropped, and the cycle's own arcs are on such a cycle)
and :func:`by_home` (singleton groups). So the potentials cancel along
the closed path:

.. math::

    \sum_{a \in j} d_a = e_j + \theta - \mu - \sum_{t \in j} y_t - \lambda (e_j - l_{max}).

Without the km row (``lambda = 0``, and always under ``"interval"``) the
master reduced cost of ``j`` at duals ``(y, mu)``, column cost ``e_j +
theta``, is exactly ``sum_{a in j} d_a``. With it, the cycle's own limit ``e_j +
f_j <= l_max`` and ``lambda <= 0`` give ``-lambda (e_j - l_max) >=
-lambda f_j``, so at the *folded* duals ``pi_t = y_t - lambda km_t``

.. math::

    rc_j = e_j + \theta - \mu - \sum_{t \in j} \pi_t
         = \sum_{a \in j} d_a - \lambda (l_{max} - e_j - f_j) \ge \sum_{a \in j} d_a .

At an optimal dual solution every ``d_a >= 0`` where the arc bounds ``x
<= u`` have dual 0. A trip arc's ``x <= 1`` is implied by its cover row,
but a vertex may hold a copy at it with ``d_a < 0``; :func:`timespace_duals`
folds that into the cover dual (``y_t + min(0, min_a d_a)`` over the
trip's copies, which keeps the dual objective since at most one copy
carries the 1); ``x <= N`` on the other arcs can bind only on an arc
that carries ``N`` units (the tests check the claim over enumerated
mode-2 pools, and column generation never assumes it: it prices at the
duals before it claims their bound). So every cycle prices at ``>= 0`` and
the master's Lagrangian bound at ``(pi, mu)`` is ``sum_t pi_t + m mu``:
the dual objective, the LP value. With ``theta = 0`` a column that pays a
train ``tau >= 0`` (the master's ``e_j + tau``) prices at ``>= tau``: the
duals stay feasible, the bound misses ``tau`` per train. (With ``theta =
0`` the km row never raises the LP value: it bounds the empty km, which
the LP minimises, from above by ``l_max`` times the wrap flow less the
trip km, and a wrap flow costs nothing; its dual matters with a train
cost.) An interior point
without crossover leaves some ``d_a`` slightly negative: the bound at its
duals is then what an exact pricing proves (any duals give a valid
Lagrangian bound), and :func:`lagrangian` bounds the LP at any duals too.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

__all__ = ["TimeSpaceNetwork", "TimeSpaceBound", "TimeSpaceDuals", "timespace_network", "timespace_lp",
           "timespace_bound", "timespace_duals", "by_home", "by_groups", "copies", "lagrangian", "solve_lp"]

#: Arc kinds.
WAIT, WRAP, TRIP, MOVE = 0, 1, 2, 3


@dataclass(frozen=True)
class TimeSpaceNetwork:
    """The arcs of the two-layer time-space network (see the module docstring).

    Attributes
    ----------
    n_nodes : int
        Station nodes of both layers, then trip-end nodes of both layers.
    tail, head : ndarray of int64
        Per arc.
    cost : ndarray of int64
        Empty km of the arc.
    kind : ndarray of int8
        :data:`WAIT`, :data:`WRAP`, :data:`TRIP` or :data:`MOVE`.
    trip : ndarray of int64
        The trip of a :data:`TRIP` arc, -1 otherwise.
    layer : ndarray of int8
        Layer of the arc's tail.
    trip_km : int
        Sum of the trips' km.
    n_trips : int
    leg_from, leg_to : ndarray of int64, shape (n_arcs, 2)
        The arc's empty legs as station indices, in order (``-1`` where the
        arc has fewer than two; only :data:`MOVE` arcs have any): a train on
        the arc runs ``leg_from[a, 0] -> leg_to[a, 0]``, then ``leg_from[a,
        1] -> leg_to[a, 1]``.
    maint : ndarray of int8
        Maintenance stops on the arc, as bits: bit 0 a stop at the arc's
        tail before its first empty leg (after the trip of the trip-end
        node, or stop 0 at the start node), bit 1 a stop after its first
        empty leg (at that leg's destination). With ``L`` legs already on
        the cycle, bit ``k`` is the cycle's maintenance stop ``L + k``.
    home : ndarray of int64
        The copy of the arc (:func:`by_groups`: the group's index; with
        :func:`by_home`, ``timespace_bound(homes=True)``, the home station);
        ``-1`` in the single network.

    Notes
    -----
    The metadata only interprets the arcs (for decoding a flow into
    cycles); the LP reads ``tail``, ``head``, ``cost``, ``kind`` and ``trip``.
    """

    n_nodes: int
    tail: np.ndarray
    head: np.ndarray
    cost: np.ndarray
    kind: np.ndarray
    trip: np.ndarray
    layer: np.ndarray
    trip_km: int
    n_trips: int
    leg_from: np.ndarray | None = field(default=None, repr=False)
    leg_to: np.ndarray | None = field(default=None, repr=False)
    maint: np.ndarray | None = field(default=None, repr=False)
    home: np.ndarray | None = field(default=None, repr=False)

    @property
    def n_arcs(self) -> int:
        return len(self.tail)


@dataclass(frozen=True)
class TimeSpaceBound:
    """Result of :func:`timespace_bound`.

    Attributes
    ----------
    bound : int
        ``ceil`` of the LP value (less a tolerance): a lower bound on the
        empty km of every complete plan (with the fleet row: of every plan
        with that many trains); 0 when ``status`` is not ``"optimal"``.
    lp_value : float
        The LP optimum (``nan`` unless optimal).
    status : str
        ``"optimal"``, ``"time limit"`` (stopped, with duals HiGHS marks
        valid), ``"infeasible"`` (no plan has that fleet) or the HiGHS model
        status otherwise (then no bound is claimed).
    trains : float
        The LP's trains (wrap flow).
    arcs, rows : int
        Size of the LP.
    seconds : float
        Build plus solve time.
    x : ndarray of float or None
        The arc flows (``keep_x``).
    duals : TimeSpaceDuals or None
        The row duals as master duals (``duals=True``, where the LP gave
        duals): :func:`timespace_duals`.
    """

    bound: int
    lp_value: float
    status: str
    trains: float
    arcs: int
    rows: int
    seconds: float
    x: np.ndarray | None = field(default=None, repr=False)
    duals: TimeSpaceDuals | None = field(default=None, repr=False)


@dataclass(frozen=True)
class TimeSpaceDuals:
    """The time-space LP's row duals in the master's form (:func:`timespace_duals`; module docstring, "The duals").

    Attributes
    ----------
    pi : ndarray of float
        Per trip, the folded duals ``y_t - lambda km_t`` (dual feasible for
        the master at an optimal dual solution).
    cover : ndarray of float
        The cover rows' duals ``y_t``, the trip arcs' bound duals folded in.
    km_dual : float
        ``lambda <= 0``, the km row's dual (0 without it).
    fleet_dual : float
        ``mu``, the fleet row's dual (0 without it; ``<= 0`` for ``"le"``).
    bound : float
        :func:`lagrangian`'s bound of the LP at its row duals (valid at any
        duals): at most the LP value, equal at an optimal dual solution.
    """

    pi: np.ndarray = field(repr=False)
    cover: np.ndarray = field(repr=False)
    km_dual: float
    fleet_dual: float
    bound: float


def _landing(times: list[np.ndarray], station: np.ndarray, t: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """Global index (layer 0) of the first node of ``station`` at or after ``t``; -1 past the period."""
    out = np.full(len(t), -1, dtype=np.int64)
    for s in np.unique(station):
        m = station == s
        k = np.searchsorted(times[s], t[m], side="left")
        ok = k < len(times[s])
        idx = np.where(ok, offset[s] + k, -1)
        out[m] = idx
    return out


def timespace_network(timetable, params) -> TimeSpaceNetwork:
    """The time-space network of ``timetable`` under ``params`` (see the module docstring)."""
    net = timetable.network
    K = net.n_stations
    P = int(timetable.period)
    km = np.asarray(net.km, dtype=np.int64)
    mins = np.asarray(net.minutes, dtype=np.int64)
    org = np.asarray(timetable.origin, dtype=np.int64)
    dst = np.asarray(timetable.destination, dtype=np.int64)
    dep = np.asarray(timetable.departure, dtype=np.int64)
    arr = np.asarray(timetable.arrival, dtype=np.int64)
    n = len(org)
    mm = int(params.maintenance_minutes)
    depots = [net.index(c) for c in params.maintenance_stations]
    interval = params.maintenance_rule == "interval"

    times = [np.unique(np.concatenate([[0, P], dep[org == s]])) for s in range(K)]
    size = np.array([len(x) for x in times], dtype=np.int64)
    offset = np.concatenate([[0], np.cumsum(size)[:-1]])
    ns = int(size.sum())  # station nodes per layer
    n_nodes = 2 * ns + 2 * n

    tails, heads, costs, kinds, trips, layers = [], [], [], [], [], []
    legs_f, legs_t, maints = [], [], []

    def add(tl, hd, cost, kind, layer, trip=None, legs=(), maint=0):
        tl = np.asarray(tl, dtype=np.int64)
        hd = np.asarray(hd, dtype=np.int64)
        keep = (tl >= 0) & (hd >= 0)
        m = int(keep.sum())
        if m == 0:
            return
        tails.append(tl[keep])
        heads.append(hd[keep])
        costs.append(np.broadcast_to(np.asarray(cost, dtype=np.int64), keep.shape)[keep])
        kinds.append(np.full(m, kind, dtype=np.int8))
        layers.append(np.full(m, layer, dtype=np.int8))
        trips.append(np.full(m, -1, dtype=np.int64) if trip is None else np.asarray(trip, dtype=np.int64)[keep])
        lf = np.full((m, 2), -1, dtype=np.int64)
        lt = np.full((m, 2), -1, dtype=np.int64)
        for q, (a, b) in enumerate(legs):  # per-arc metadata: the empty legs a -> b (arrays or scalars)
            lf[:, q] = np.broadcast_to(np.asarray(a, dtype=np.int64), keep.shape)[keep]
            lt[:, q] = np.broadcast_to(np.asarray(b, dtype=np.int64), keep.shape)[keep]
        legs_f.append(lf)
        legs_t.append(lt)
        maints.append(np.full(m, maint, dtype=np.int8))

    def lift(idx, layer):  # station node index in a layer (-1 stays -1)
        return np.where(idx >= 0, idx + layer * ns, -1)

    for layer in (0, 1):
        base = layer * ns
        for s in range(K):  # waiting
            a = np.arange(offset[s], offset[s] + size[s] - 1)
            add(a + base, a + 1 + base, 0, WAIT, layer)
    last = offset + size - 1
    add(last + ns, offset, 0, WRAP, 1)  # (s, P, 1) -> (s, 0, 0)

    dep_node = _landing(times, org, dep, offset)  # exact: dep is a node time
    trip_end = lambda layer: 2 * ns + layer * n + np.arange(n)  # noqa: E731
    ids = np.arange(n)
    for layer in (0, 1):
        add(lift(dep_node, layer), trip_end(layer), 0, TRIP, layer, trip=ids)
        te = trip_end(layer)
        add(te, lift(_landing(times, dst, arr, offset), layer), 0, MOVE, layer)  # stay
        for b in range(K):  # one empty leg
            m = dst != b
            add(te[m], lift(_landing(times, np.full(int(m.sum()), b), arr[m] + mins[dst[m], b], offset), layer),
                km[dst[m], b], MOVE, layer, legs=((dst[m], b),))
    te0, te1 = trip_end(0), trip_end(1)
    for M in depots:
        at = dst == M
        # maintained at a = M, then stay ...
        add(te0[at], lift(_landing(times, dst[at], arr[at] + mm, offset), 1), 0, MOVE, 0, maint=1)
        # ... or run empty to b
        for b in range(K):
            if b == M:
                continue
            add(te0[at], lift(_landing(times, np.full(int(at.sum()), b), arr[at] + mm + mins[M, b], offset), 1),
                km[M, b], MOVE, 0, legs=((M, b),), maint=1)
        away = ~at
        t_m = arr[away] + mins[dst[away], M] + mm  # empty to M, maintained
        c_m = km[dst[away], M]
        add(te0[away], lift(_landing(times, np.full(int(away.sum()), M), t_m, offset), 1), c_m, MOVE, 0,
            legs=((dst[away], M),), maint=2)
        for b in range(K):
            if b == M:
                continue
            h = _landing(times, np.full(int(away.sum()), b), t_m + mins[M, b], offset)
            two = ((dst[away], M), (M, b))
            add(te0[away], lift(h, 1), c_m + km[M, b], MOVE, 0, legs=two, maint=2)
            if interval:  # two empty legs around a further stop
                add(te1[away], lift(h, 1), c_m + km[M, b], MOVE, 1, legs=two, maint=2)
        # the start: maintenance at stop 0 at M, then stay or one empty leg (or, "interval", two around a stop)
        start = offset[M]
        add([start], lift(_landing(times, np.array([M]), np.array([mm]), offset), 1), 0, MOVE, 0, maint=1)
        for b in range(K):
            if b == M:
                continue
            t_b = mm + mins[M, b]
            add([start], lift(_landing(times, np.array([b]), np.array([t_b]), offset), 1), km[M, b], MOVE, 0,
                legs=((M, b),), maint=1)
            if interval and b in depots:
                for c in range(K):
                    if c == b:
                        continue
                    add([start], lift(_landing(times, np.array([c]), np.array([t_b + mm + mins[b, c]]), offset), 1),
                        km[M, b] + km[b, c], MOVE, 0, legs=((M, b), (b, c)), maint=3)
    cat = lambda xs, dt: np.concatenate(xs).astype(dt) if xs else np.zeros(0, dt)  # noqa: E731
    return TimeSpaceNetwork(
        n_nodes=n_nodes, tail=cat(tails, np.int64), head=cat(heads, np.int64), cost=cat(costs, np.int64),
        kind=cat(kinds, np.int8), trip=cat(trips, np.int64), layer=cat(layers, np.int8),
        trip_km=int(np.asarray(timetable.km, dtype=np.int64).sum()), n_trips=n,
        leg_from=cat(legs_f, np.int64).reshape(-1, 2), leg_to=cat(legs_t, np.int64).reshape(-1, 2),
        maint=cat(maints, np.int8), home=np.full(sum(len(t) for t in tails), -1, dtype=np.int64),
    )


def lagrangian(a, cost, col_upper, row_lower, row_upper, y) -> tuple[float, np.ndarray]:
    r"""The Lagrangian bound of the LP at the row duals ``y``, valid for every ``y``, and the reduced costs there.

    For :math:`\min\{c^T x : l \le A x \le u, 0 \le x \le \bar u\}` and any ``y``,
    :math:`c^T x \ge y^T A x + (c - A^T y)^T x \ge \sum_r \phi_r(y_r) + \sum_j \bar u_j \min(0, d_j)`
    with :math:`\phi_r(y_r) = y_r l_r` for :math:`y_r > 0`, :math:`y_r u_r` for :math:`y_r < 0`
    (a dual sign that points at an infinite row bound is clipped to 0 first) and :math:`d = c - A^T y`
    at the clipped duals, returned with the bound. An interior-point solution without crossover is
    only nearly dual feasible; this bound is exact for what it is.
    """
    y = np.asarray(y, dtype=np.float64).copy()
    y[(y > 0) & ~np.isfinite(row_lower)] = 0.0
    y[(y < 0) & ~np.isfinite(row_upper)] = 0.0
    d = np.asarray(cost, dtype=np.float64) - a.T @ y
    rows = np.where(y > 0, y * np.where(np.isfinite(row_lower), row_lower, 0.0),
                    y * np.where(np.isfinite(row_upper), row_upper, 0.0))
    return float(rows.sum() + (np.asarray(col_upper) * np.minimum(d, 0.0)).sum()), d


def _safe_bound(a, cost, col_upper, row_lower, row_upper, y) -> float:
    """:func:`lagrangian`'s bound alone."""
    return lagrangian(a, cost, col_upper, row_lower, row_upper, y)[0]


def solve_lp(lp, *, solver: str = "ipm", threads: int = 1, time_limit: float | None = None, what: str = "timespace"):
    """``lp`` (a :func:`timespace_lp`) solved by HiGHS: ``(model status, solution)``.

    ``solver`` as in :func:`timespace_bound` (interior points without crossover); the run is
    :func:`~rsbench.formulations._highs.run_highs`'s (the scheduler reset, so that ``threads``
    holds beside other HiGHS of the process).
    """
    import highspy

    from ._highs import new_highs, run_highs

    h = new_highs()
    h.setOptionValue("threads", int(threads))
    if solver in ("ipm", "hipo", "ipx", "pdlp"):
        h.setOptionValue("solver", solver)
        h.setOptionValue("run_crossover", "off")
    elif solver != "simplex":
        raise ValueError(f"{what}: solver: expected 'ipm', 'hipo', 'ipx', 'pdlp' or 'simplex', got {solver!r}")
    if time_limit is not None:
        h.setOptionValue("time_limit", max(float(time_limit), 0.01))
    if h.passModel(lp) == highspy.HighsStatus.kError:
        raise RuntimeError(f"{what}: HiGHS passModel failed ({lp.num_col_} arcs, {lp.num_row_} rows)")
    run_highs(h)  # threads=1 after a HiGHS with other threads in the process ran "Not Set"
    return h.getModelStatus(), h.getSolution(), h


def by_home(g: TimeSpaceNetwork, K: int) -> TimeSpaceNetwork:
    """One copy of the network per home station ``s``, whose only wrap arc is ``s``'s (cycles come home)."""
    return by_groups(g, [[s] for s in range(K)])


def by_groups(g: TimeSpaceNetwork, groups) -> TimeSpaceNetwork:
    """One copy of the network per group of home stations, with only the group's wrap arcs.

    A cycle ends where it started, so it is a path in the copy of the group
    of its home: with ``groups`` a partition of the stations this is a
    relaxation between the one-commodity network (one group) and
    :func:`by_home` (singletons). Arcs on no cycle through one of the
    copy's wrap arcs are dropped.
    """
    wrap = np.flatnonzero(g.kind == WRAP)
    station_of_wrap = np.full(g.n_arcs, -1, dtype=np.int64)
    station_of_wrap[wrap] = np.arange(len(wrap))  # wrap arcs are added station by station
    parts = []
    for c, grp in enumerate(groups):
        keep = (g.kind != WRAP) | np.isin(station_of_wrap, np.asarray(list(grp), dtype=np.int64))
        idx = np.flatnonzero(keep)
        parts.append((c, idx[_alive(g, idx, g.n_nodes)]))
    off = lambda c: c * g.n_nodes  # noqa: E731
    cat = np.concatenate
    return TimeSpaceNetwork(
        n_nodes=len(groups) * g.n_nodes, tail=cat([g.tail[i] + off(c) for c, i in parts]),
        head=cat([g.head[i] + off(c) for c, i in parts]), cost=cat([g.cost[i] for _, i in parts]),
        kind=cat([g.kind[i] for _, i in parts]), trip=cat([g.trip[i] for _, i in parts]),
        layer=cat([g.layer[i] for _, i in parts]), trip_km=g.trip_km, n_trips=g.n_trips,
        **_copy_metadata(g, parts),
    )


def copies(g: TimeSpaceNetwork, keep) -> tuple[TimeSpaceNetwork, np.ndarray]:
    """Copies of ``g``, copy ``c`` with only the arcs of the mask ``keep[c]`` (then those on a cycle through a wrap arc).

    Like :func:`by_groups` with an arc mask per copy in place of a group of
    wrap arcs: ``home`` is the copy's index. A restricted model (say, one
    copy per home station whose arcs are those some plan's cycles from that
    home use) is a restriction of the homes model (:func:`by_home`, the
    copies with every arc and one wrap arc each): every flow of it is one
    of that model. Returns the network and each arc's index in ``g``.
    """
    parts = []
    for c, mask in enumerate(keep):
        idx = np.flatnonzero(np.asarray(mask, dtype=bool))
        parts.append((c, idx[_alive(g, idx, g.n_nodes)]))
    off = np.concatenate([np.full(len(i), c * g.n_nodes, dtype=np.int64) for c, i in parts])
    src = np.concatenate([i for _, i in parts]).astype(np.int64)
    return TimeSpaceNetwork(
        n_nodes=len(parts) * g.n_nodes, tail=g.tail[src] + off, head=g.head[src] + off, cost=g.cost[src],
        kind=g.kind[src], trip=g.trip[src], layer=g.layer[src], trip_km=g.trip_km, n_trips=g.n_trips,
        **_copy_metadata(g, parts),
    ), src


def _copy_metadata(g: TimeSpaceNetwork, parts) -> dict:
    """The per-arc metadata of the copies ``parts`` (``(copy, arc indices)``) of ``g``; ``home`` is the copy."""
    if g.leg_from is None:
        return {}
    cat = np.concatenate
    return dict(leg_from=cat([g.leg_from[i] for _, i in parts]), leg_to=cat([g.leg_to[i] for _, i in parts]),
                maint=cat([g.maint[i] for _, i in parts]),
                home=cat([np.full(len(i), s, dtype=np.int64) for s, i in parts]))


def _alive(g: TimeSpaceNetwork, idx: np.ndarray, n_nodes: int) -> np.ndarray:
    """Which of the arcs ``idx`` lie on a cycle through one of their wrap arcs (reachable from and to a wrap)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import breadth_first_order

    tl, hd = g.tail[idx], g.head[idx]
    w = idx[g.kind[idx] == WRAP]
    if len(w) == 0:
        return np.zeros(len(idx), dtype=bool)
    # a super node joined to every wrap arc's head (the starts) and from every wrap arc's tail (the ends)
    sup = n_nodes
    fwd = csr_matrix((np.ones(len(idx) + 2 * len(w)),
                      (np.concatenate([tl, np.full(len(w), sup), g.tail[w]]),
                       np.concatenate([hd, g.head[w], np.full(len(w), sup)]))), shape=(n_nodes + 1, n_nodes + 1))
    reach_f = np.zeros(n_nodes + 1, dtype=bool)
    reach_f[breadth_first_order(fwd, sup, directed=True, return_predecessors=False)] = True
    reach_b = np.zeros(n_nodes + 1, dtype=bool)
    reach_b[breadth_first_order(fwd.T.tocsr(), sup, directed=True, return_predecessors=False)] = True
    return reach_f[tl] & reach_b[hd]


def timespace_lp(instance, *, fleet: int | None = None, fleet_row: str = "eq", km_row: bool = True,
                 homes: bool = False, network: TimeSpaceNetwork | None = None):
    """The LP of :func:`timespace_bound` as a ``highspy.HighsLp``, its matrix and its network.

    Columns are the arcs of the network (``homes``: of the per-home copies),
    rows the node balances, then the trips' cover rows, the aggregate km row
    (rule ``"once"``, with ``km_row``) and the fleet row (with ``fleet``);
    ``x <= 1`` on trip arcs, ``x <= N`` on the others. Returns ``(lp, a, g)``
    with ``a`` the constraint matrix (``scipy.sparse.csc_matrix``) and ``g``
    the network whose arcs are the columns.
    """
    import highspy
    from scipy.sparse import csc_matrix

    g = timespace_network(instance.timetable, instance.params) if network is None else network
    if homes:
        g = by_home(g, instance.timetable.network.n_stations)
    n_arcs, n_nodes, n = g.n_arcs, g.n_nodes, g.n_trips
    rows_t, cols_t, vals_t = [], [], []
    arcs = np.arange(n_arcs)
    # conservation: +1 at the tail (outflow), -1 at the head (inflow)
    rows_t += [g.tail, g.head]
    cols_t += [arcs, arcs]
    vals_t += [np.ones(n_arcs), -np.ones(n_arcs)]
    lower = [np.zeros(n_nodes)]
    upper = [np.zeros(n_nodes)]
    r = n_nodes
    tr = g.kind == TRIP  # cover rows: both layers' copies of a trip carry 1
    rows_t.append(r + g.trip[tr])
    cols_t.append(arcs[tr])
    vals_t.append(np.ones(int(tr.sum())))
    lower.append(np.ones(n))
    upper.append(np.ones(n))
    r += n
    wrap = g.kind == WRAP
    if km_row and instance.params.maintenance_rule == "once":
        m = (g.cost > 0) | wrap  # sum e x - l_max sum wrap <= -trip_km
        rows_t.append(np.full(int(m.sum()), r))
        cols_t.append(arcs[m])
        vals_t.append(np.where(wrap[m], -float(instance.params.l_max_km), g.cost[m].astype(np.float64)))
        lower.append(np.array([-highspy.kHighsInf]))
        upper.append(np.array([-float(g.trip_km)]))
        r += 1
    if fleet is not None:
        rows_t.append(np.full(int(wrap.sum()), r))
        cols_t.append(arcs[wrap])
        vals_t.append(np.ones(int(wrap.sum())))
        lower.append(np.array([float(fleet) if fleet_row == "eq" else -highspy.kHighsInf]))
        upper.append(np.array([float(fleet)]))
        r += 1
    a = csc_matrix((np.concatenate(vals_t), (np.concatenate(rows_t), np.concatenate(cols_t))), shape=(r, n_arcs))
    a.sum_duplicates()
    lp = highspy.HighsLp()
    lp.num_col_ = n_arcs
    lp.num_row_ = r
    lp.col_cost_ = g.cost.astype(np.float64)
    lp.col_lower_ = np.zeros(n_arcs)
    # every arc lies on each cycle's path at most once and a plan has at most n cycles: x <= n is valid,
    # and finite bounds make every dual vector give a finite Lagrangian bound (_safe_bound)
    col_upper = np.where(tr, 1.0, float(max(n, 1)))
    lp.col_upper_ = col_upper
    lp.row_lower_ = np.concatenate(lower)
    lp.row_upper_ = np.concatenate(upper)
    mat = lp.a_matrix_
    mat.format_ = highspy.MatrixFormat.kColwise
    mat.num_col_ = n_arcs
    mat.num_row_ = r
    mat.start_ = a.indptr.astype(np.int32)
    mat.index_ = a.indices.astype(np.int32)
    mat.value_ = a.data.astype(np.float64)
    return lp, a, g


def timespace_duals(instance, lp, a, g: TimeSpaceNetwork, row_dual, *, fleet: int | None = None,
                    fleet_row: str = "eq") -> TimeSpaceDuals:
    r"""The row duals of a solved :func:`timespace_lp` as master duals: ``pi_t = y_t - lambda km_t`` and ``mu``.

    ``y_t`` is the cover row's dual with the trip arcs' bound duals folded
    in (``y_t + min(0, min_a d_a)`` over the trip's arcs ``a``, ``d`` the
    arc reduced costs at the row duals), ``lambda <= 0`` the km row's
    dual, ``mu`` the fleet row's. At an optimal dual solution every mode-2
    cycle has master reduced cost ``e_j - mu - sum_{t in j} pi_t >= 0`` and
    the master's Lagrangian bound at ``(pi, mu)`` is the LP value, for the
    one-commodity network, :func:`by_groups` and :func:`by_home` alike
    (proof: module docstring, "The duals as master duals").

    Parameters
    ----------
    instance : Instance
        The instance ``lp`` was built for.
    lp, a, g
        :func:`timespace_lp`'s return values.
    row_dual : array_like of float
        HiGHS's row duals of the solved ``lp`` (its sign convention:
        ``d = c - A^T y``).
    fleet, fleet_row
        The fleet row as given to :func:`timespace_lp` (``"le"``: ``mu``
        clipped to ``<= 0``).

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> inst = generate_sized(12, 4, seed=0, days=1)
    >>> d = timespace_bound(inst, homes=True, solver="simplex", duals=True)
    >>> d.status, round(float(d.duals.pi.sum() - d.lp_value), 6)
    ('optimal', 0.0)
    """
    n, n_nodes = g.n_trips, g.n_nodes
    y = np.asarray(row_dual, dtype=np.float64)
    if y.shape != (lp.num_row_,):
        raise ValueError(f"timespace_duals: row_dual: expected {lp.num_row_} row duals, got shape {y.shape}")
    row_lower, row_upper = np.asarray(lp.row_lower_), np.asarray(lp.row_upper_)
    bound, d = lagrangian(a, lp.col_cost_, lp.col_upper_, row_lower, row_upper, y)
    tr = np.flatnonzero(g.kind == TRIP)
    worst = np.zeros(n)
    np.minimum.at(worst, g.trip[tr], d[tr])
    cover = y[n_nodes: n_nodes + n] + worst
    extra = list(range(n_nodes + n, lp.num_row_))  # the km row (rule "once", with km_row), then the fleet row
    has_fleet = fleet is not None and bool(extra) and row_upper[extra[-1]] == float(fleet)
    if (fleet is not None and not has_fleet) or len(extra) - has_fleet > 1:
        raise ValueError(f"timespace_duals: lp: expected {n_nodes} node rows, {n} cover rows, at most the km row "
                         f"and {'a' if fleet is not None else 'no'} fleet row; got {lp.num_row_} rows")
    fleet_dual = 0.0
    if has_fleet:
        fleet_dual = float(y[extra.pop()])
        if fleet_row == "le":
            fleet_dual = min(fleet_dual, 0.0)
    km_dual = min(float(y[extra[0]]), 0.0) if extra else 0.0  # a <= row: dual <= 0 (as lagrangian clips)
    pi = cover - km_dual * np.asarray(instance.timetable.km, dtype=np.float64)
    return TimeSpaceDuals(pi=pi, cover=cover, km_dual=km_dual, fleet_dual=fleet_dual, bound=float(bound))


def timespace_bound(instance, *, fleet: int | None = None, fleet_row: str = "eq", km_row: bool = True,
                    homes: bool = False, solver: str = "ipm", time_limit: float | None = None, threads: int = 1,
                    keep_x: bool = False, network: TimeSpaceNetwork | None = None,
                    duals: bool = False) -> TimeSpaceBound:
    """The LP bound of the time-space relaxation on the empty km of every complete plan of ``instance``.

    Parameters
    ----------
    instance : Instance
        Its timetable and params (rule, maintenance stations, ``l_max_km``).
    fleet : int, optional
        Bound only plans with ``fleet`` trains (``fleet_row="eq"``) or at most
        ``fleet`` (``"le"``).
    km_row : bool
        The aggregate km row (``"once"`` only; see the module docstring).
    homes : bool
        One copy of the network per home station (:func:`by_home`): a cycle
        ends where it started. Stronger, and about ``K`` times the arcs.
    solver : {"ipm", "ipx", "hipo", "pdlp", "simplex"}
        HiGHS's LP solver (interior points without crossover).
    time_limit : float, optional
        Seconds for HiGHS; a run stopped by it claims no bound (``bound =
        0``) unless HiGHS marks its duals valid. The interior point's duals
        when stopped are marked invalid, and are useless anyway: their
        Lagrangian bound on gen-800 (homes) was -0.03 after 5 s and -1.6e11
        after 20 s.
    threads : int
        HiGHS threads.
    keep_x : bool
        Keep the LP's arc flows in ``x``.
    network : TimeSpaceNetwork, optional
        A network built before (:func:`timespace_network`, or its
        :func:`by_home` copy with ``homes`` False).
    duals : bool
        Keep the row duals as master duals (:func:`timespace_duals`) in
        ``duals``, from this same LP run.

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> from rsbench.formulations.bounds import transport_bound
    >>> inst = generate_sized(30, 5, seed=1)
    >>> tb = timespace_bound(inst)
    >>> tb.status, tb.bound >= transport_bound(inst.timetable)
    ('optimal', True)
    """
    import highspy

    t0 = time.perf_counter()
    lp, a, g = timespace_lp(instance, fleet=fleet, fleet_row=fleet_row, km_row=km_row, homes=homes, network=network)
    n_arcs, r = lp.num_col_, lp.num_row_
    wrap = g.kind == WRAP
    status, sol, h = solve_lp(lp, solver=solver, threads=threads, time_limit=time_limit, what="timespace_bound")
    secs = time.perf_counter() - t0
    if status == highspy.HighsModelStatus.kOptimal or (sol.dual_valid and status == highspy.HighsModelStatus.kTimeLimit):
        val = float(h.getInfo().objective_function_value)
        x = np.asarray(sol.col_value)
        safe = _safe_bound(a, lp.col_cost_, lp.col_upper_, lp.row_lower_, lp.row_upper_, np.asarray(sol.row_dual))
        tol = 1e-7 * max(1.0, abs(safe))
        return TimeSpaceBound(bound=max(0, math.ceil(safe - tol)), lp_value=val,
                              status="optimal" if status == highspy.HighsModelStatus.kOptimal else "time limit",
                              trains=float(x[wrap].sum()), arcs=n_arcs, rows=r, seconds=secs,
                              x=x if keep_x else None,
                              duals=timespace_duals(instance, lp, a, g, sol.row_dual, fleet=fleet,
                                                     fleet_row=fleet_row)
                              if duals else None)
    name = "infeasible" if status == highspy.HighsModelStatus.kInfeasible else h.modelStatusToString(status)
    return TimeSpaceBound(bound=0, lp_value=math.nan, status=name, trains=math.nan, arcs=n_arcs, rows=r, seconds=secs)
