"""Slow, obvious reference for the transportation bound: the least cost over every successor permutation."""

from __future__ import annotations

import itertools

import numpy as np


def shortest_km_dijkstra(km) -> np.ndarray:
    """All-pairs shortest km by a plain O(K^3) Dijkstra from each station (no numpy tricks)."""
    km = np.asarray(km)
    k = len(km)
    out = np.zeros((k, k), dtype=np.int64)
    for s in range(k):
        dist = [float("inf")] * k
        dist[s] = 0
        done = [False] * k
        for _ in range(k):
            u = min((d, i) for i, d in enumerate(dist) if not done[i])[1]
            done[u] = True
            for v in range(k):
                if u != v and dist[u] + int(km[u][v]) < dist[v]:
                    dist[v] = dist[u] + int(km[u][v])
        out[s] = dist
    return out


def permutation_bound(timetable) -> int:
    """``min over permutations sigma of sum_i sp(d_i, o_sigma(i))`` by trying them all (at most 8 trips)."""
    n = timetable.n_trips
    if n > 8:
        raise ValueError(f"permutation_bound: at most 8 trips, got {n}")
    sp = shortest_km_dijkstra(timetable.network.km)
    d, o = list(timetable.destination), list(timetable.origin)
    return min(sum(int(sp[d[i], o[p[i]]]) for i in range(n)) for p in itertools.permutations(range(n)))
