r"""A cheap lower bound on the empty km of every complete plan: the station transportation bound.

Every cycle of a complete plan (README "Problem semantics", modes 1 and 2)
is a closed walk in station space. Let ``sigma(i)`` be the trip after trip
``i`` in its cycle, cyclically (the last trip's successor is the first, the
walk passing through the home station ``s``; a single-trip cycle has
``sigma(i) = i``). Between ``i`` and ``sigma(i)`` the train goes from the
destination ``d_i`` to the origin ``o_sigma(i)`` by empty legs only
(possibly none, possibly via the maintenance station), a walk of at least
the shortest-path distance ``sp(d_i, o_sigma(i))`` km (Floyd-Warshall over
the km matrix; ``sp(x, x) = 0``). ``sigma`` is a permutation of the trips,
so

.. math::

    E \;\ge\; \min_{\sigma \in S_N} \sum_i sp(d_i, o_{\sigma(i)})
      \;=\; \min_{f \ge 0} \Big\{ \sum_{x, y} sp(x, y) f_{xy} :
      \sum_y f_{xy} = a_x, \; \sum_x f_{xy} = b_y \Big\},

the assignment problem aggregated by station pairs: a transportation
problem with ``a_x`` trips arriving at ``x`` and ``b_y`` departing from
``y`` (the same total ``N``; integral, so the two minima agree). It ignores
times, the km limit and maintenance, so it is weak where the timetable is
balanced per station; it costs a min-cost flow on ``K x K`` arcs. With the
trains tie-break of column generation (cost ``E + T / (N+1)``, ``T >= 1``)
the combined bound is ``E_lb + 1/(N+1)``.

Transportation duals
--------------------
The LP dual of the transportation problem,

.. math::

    E_{lb} = \max_{\alpha, \beta} \Big\{ \sum_x a_x \alpha_x + \sum_y b_y \beta_y :
      \alpha_x + \beta_y \le sp(x, y) \;\; \forall x, y \Big\},

gives every trip ``i`` the dual ``pi_i = alpha_{d_i} + beta_{o_i}``
(:func:`transport_duals`), and ``sum_i pi_i = sum_x a_x alpha_x + sum_y
b_y beta_y = E_lb``. These are dual feasible for the set-partitioning
master of column generation (:mod:`rsbench.solvers.master`, column cost
``c_j = k e_j + tau`` with ``k, tau >= 0``) once scaled by ``k``: a cycle
``j`` with trips ``i_1, ..., i_L`` in driving order has

.. math::

    \sum_{l} \pi_{i_l} = \sum_l \big(\alpha_{d_{i_l}} + \beta_{o_{i_{l+1}}}\big)
      \le \sum_l sp(d_{i_l}, o_{i_{l+1}}) \le e_j

(indices cyclic: the ``alpha`` of each trip is paired with the ``beta`` of
its successor, and each term is bounded by the walk between them as
above), so its reduced cost ``c_j - k sum_l pi_{i_l} >= tau >= 0``. At
``k pi`` the Lagrangian bound of the master (no column prices negative) is
``k E_lb``: the transportation bound, whatever the times, the km limit, the
maintenance rule or the branching rules (they only remove cycles). The
potentials are read off the optimal flow exactly: shortest-path distances
``dist`` in its residual network (no negative cycle, the flow being
optimal) give ``alpha_x = -dist(x)`` at the supply side and ``beta_y =
dist(y)`` at the demand side; complementary slackness on the arcs that
carry flow makes the dual objective equal ``E_lb``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["shortest_km", "transport_bound", "transport_duals", "TransportDuals"]


def shortest_km(km) -> np.ndarray:
    """All-pairs shortest-path km of a (K, K) km matrix (Floyd-Warshall; the diagonal set to 0).

    Examples
    --------
    >>> shortest_km([[0, 5, 1], [5, 0, 1], [1, 1, 0]]).tolist()
    [[0, 2, 1], [2, 0, 1], [1, 1, 0]]
    """
    d = np.array(km, dtype=np.int64)
    if d.ndim != 2 or d.shape[0] != d.shape[1]:
        raise ValueError(f"km: expected a square matrix, got shape {d.shape}")
    np.fill_diagonal(d, 0)
    for m in range(d.shape[0]):
        d = np.minimum(d, d[:, m : m + 1] + d[m : m + 1, :])
    return d


def transport_bound(timetable) -> int:
    """Least empty km of any complete plan of ``timetable``'s trips, by the transportation relaxation.

    Parameters
    ----------
    timetable : Timetable
        Its ``origin``, ``destination`` (station indices) and ``network.km``.

    Returns
    -------
    int
        ``min sum sp(x, y) f_xy`` over flows from the trips' destinations
        (supplies) to their origins (demands); see the module docstring for
        the proof that every complete plan has at least that many empty km.

    Examples
    --------
    >>> from rsbench.instances.model import Network, Timetable, Trip
    >>> net = Network(("A", "B", "C"), [[0, 10, 30], [10, 0, 25], [30, 25, 0]], [[0, 9, 9], [9, 0, 9], [9, 9, 0]])
    >>> tt = Timetable.from_trips(net, [Trip("a", "A", "B", 60, 90, 10), Trip("b", "C", "A", 100, 200, 30)], 1)
    >>> transport_bound(tt)  # B -> C (25 km) closes the walk A-B, C-A
    25
    """
    return _transport(timetable)[0]


def _transport(timetable):
    """``(E_lb, flow, sp, supply, demand)``: the min-cost flow of the transportation problem (integers, exact)."""
    import networkx as nx

    k = timetable.network.n_stations
    sp = shortest_km(timetable.network.km)
    supply = np.bincount(np.asarray(timetable.destination, dtype=np.int64), minlength=k)
    demand = np.bincount(np.asarray(timetable.origin, dtype=np.int64), minlength=k)
    g = nx.DiGraph()
    for x in range(k):
        g.add_node(("d", x), demand=-int(supply[x]))
        g.add_node(("o", x), demand=int(demand[x]))
    for x in range(k):
        if supply[x] == 0:
            continue
        for y in range(k):
            if demand[y]:
                g.add_edge(("d", x), ("o", y), weight=int(sp[x, y]))
    flow = nx.min_cost_flow(g)  # network simplex on integers: exact
    f = np.zeros((k, k), dtype=np.int64)
    for u, out in flow.items():
        if u[0] == "d":
            for (_, y), v in out.items():
                f[u[1], y] = v
    return int((sp * f).sum()), f, sp, supply, demand


@dataclass(frozen=True)
class TransportDuals:
    """Optimal potentials of the transportation problem and the trip duals they give (module docstring).

    Attributes
    ----------
    bound : int
        ``E_lb`` (:func:`transport_bound`), equal to ``pi.sum()``.
    pi : (N,) int64 array
        ``alpha[d_i] + beta[o_i]`` per trip.
    alpha, beta : (K,) int64 arrays
        Potentials of the stations as destinations (supply) and as origins
        (demand), ``alpha_x + beta_y <= sp(x, y)`` for every ``x`` with a
        trip arriving and ``y`` with one departing (0 elsewhere).
    """

    bound: int
    pi: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray


def transport_duals(timetable) -> TransportDuals:
    """Trip duals ``pi_i = alpha_{d_i} + beta_{o_i}`` of the transportation bound, dual feasible for the master.

    Parameters
    ----------
    timetable : Timetable

    Returns
    -------
    TransportDuals
        Whole-number potentials (Bellman-Ford over the optimal flow's
        residual network, ``2 K`` nodes); ``pi.sum() == transport_bound``.

    Examples
    --------
    >>> from rsbench.instances.model import Network, Timetable, Trip
    >>> net = Network(("A", "B", "C"), [[0, 10, 30], [10, 0, 25], [30, 25, 0]], [[0, 9, 9], [9, 0, 9], [9, 9, 0]])
    >>> tt = Timetable.from_trips(net, [Trip("a", "A", "B", 60, 90, 10), Trip("b", "C", "A", 100, 200, 30)], 1)
    >>> td = transport_duals(tt)
    >>> td.bound, int(td.pi.sum())
    (25, 25)
    """
    bound, f, sp, supply, demand = _transport(timetable)
    k = len(sp)
    xs, ys = np.flatnonzero(supply), np.flatnonzero(demand)
    # residual arcs: d_x -> o_y at sp (uncapacitated), o_y -> d_x at -sp where f > 0; nodes d: 0..K-1, o: K..2K-1
    tail, head, cost = [], [], []
    for x in xs:
        for y in ys:
            tail.append(x), head.append(k + y), cost.append(int(sp[x, y]))
            if f[x, y] > 0:
                tail.append(k + y), head.append(x), cost.append(-int(sp[x, y]))
    tail, head, cost = (np.array(v, dtype=np.int64) for v in (tail, head, cost))
    dist = np.zeros(2 * k, dtype=np.int64)  # a virtual source at 0 to every node
    for _ in range(2 * k + 1):
        cand = dist[tail] + cost
        new = dist.copy()
        np.minimum.at(new, head, cand)
        if np.array_equal(new, dist):
            break
        dist = new
    else:  # pragma: no cover - an optimal flow has no negative residual cycle
        raise RuntimeError("transport_duals: negative residual cycle (the flow is not optimal)")
    alpha = np.zeros(k, dtype=np.int64)
    beta = np.zeros(k, dtype=np.int64)
    alpha[xs] = -dist[xs]
    beta[ys] = dist[k + ys]
    pi = alpha[np.asarray(timetable.destination)] + beta[np.asarray(timetable.origin)]
    return TransportDuals(bound, pi.astype(np.int64), alpha, beta)
