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
"""

from __future__ import annotations

import numpy as np

__all__ = ["shortest_km", "transport_bound"]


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
    return int(sum(int(sp[x, y]) * f for (_, x), out in ((u, flow[u]) for u in flow if u[0] == "d")
                   for (_, y), f in out.items()))
