"""Brute-force references for the packing / partitioning ILP over a pool.

Every function here enumerates all ``2^n`` subsets of the cycles (or of the
nodes of a :class:`~rsbench.formulations.subgraph.Subgraph`); they exist to
check the solvers in :mod:`rsbench.solvers.ilp` and are only
meant for ``n <= ~20``.

``random_pool`` makes a seeded pool over a random timetable whose cycles are
random trip subsets: fine for the ILP (which only sees the incidence, the
weights and the empty km) but *not* feasible cycles, so plans built from it
must not be given to the validator.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from rsbench.formulations.pool import CyclePool
from rsbench.instances.model import Timetable
from rsbench.instances.networks import hub_network

__all__ = ["brute_packing", "brute_partitioning", "brute_mwis_subgraph", "random_timetable", "random_pool", "graph_pool"]

_MAX_N = 22


def _check_size(n: int) -> None:
    if n > _MAX_N:
        raise ValueError(f"brute force over 2^{n} subsets: expected n <= {_MAX_N}")


def _subsets(n: int):
    for r in range(n + 1):
        yield from itertools.combinations(range(n), r)


def _disjoint(pool: CyclePool, subset) -> bool:
    seen: set[int] = set()
    for j in subset:
        trips = pool.trips_of(j).tolist()
        if seen.intersection(trips):
            return False
        seen.update(trips)
    return True


def brute_packing(pool: CyclePool) -> tuple[int, list[tuple[int, ...]]]:
    """Optimum of max sum w_j x_j s.t. no trip in two chosen cycles.

    Returns the optimal weight and every optimal subset (sorted tuples).
    """
    _check_size(len(pool))
    best, arg = 0, [()]
    for s in _subsets(len(pool)):
        if not _disjoint(pool, s):
            continue
        w = int(sum(int(pool.weight[j]) for j in s))
        if w > best:
            best, arg = w, [s]
        elif w == best and s not in arg:
            arg.append(s)
    return best, arg


def brute_partitioning(pool: CyclePool) -> tuple[tuple[int, int], list[tuple[int, ...]]] | None:
    """Lexicographic optimum of (empty km, trains) over exact covers.

    Returns ``((empty_km, trains), optimal subsets)`` or None when no subset
    covers every trip exactly once.
    """
    _check_size(len(pool))
    n_trips = pool.n_trips
    best, arg = None, []
    for s in _subsets(len(pool)):
        if not _disjoint(pool, s):
            continue
        covered = sum(len(pool.trips_of(j)) for j in s)
        if covered != n_trips:
            continue
        key = (int(sum(int(pool.empty_km[j]) for j in s)), len(s))
        if best is None or key < best:
            best, arg = key, [s]
        elif key == best:
            arg.append(s)
    return None if best is None else (best, arg)


def brute_mwis_subgraph(weights, edges) -> int:
    """Maximum weight of an independent set of a small graph (all subsets)."""
    w = np.asarray(weights, dtype=np.int64)
    e = np.asarray(edges, dtype=np.int64).reshape(-1, 2)
    _check_size(len(w))
    best = 0
    for s in _subsets(len(w)):
        m = np.zeros(len(w), dtype=bool)
        m[list(s)] = True
        if e.size and np.any(m[e[:, 0]] & m[e[:, 1]]):
            continue
        best = max(best, int(w[m].sum()))
    return best


def random_timetable(n_trips: int, seed: int = 0, n_stations: int = 5, days: int = 2) -> Timetable:
    """A seeded random timetable on the built-in hub network (no structure)."""
    rng = np.random.default_rng(seed)
    net = hub_network(n_stations)
    k = net.n_stations
    o = rng.integers(0, k, n_trips)
    d = (o + rng.integers(1, k, n_trips)) % k
    minutes = net.minutes[o, d]
    period = days * 1440
    dep = rng.integers(0, period - minutes.max(), n_trips)
    return Timetable(
        net, tuple(f"t{i:04d}" for i in range(n_trips)), o, d, dep, dep + minutes, net.km[o, d], days
    )


def random_pool(
    n_trips: int,
    n_cycles: int,
    seed: int = 0,
    *,
    max_len: int = 4,
    empty_frac: float = 0.5,
    cover_all: bool = False,
) -> CyclePool:
    """A seeded pool of ``n_cycles`` random trip subsets (1..max_len trips).

    A fraction ``empty_frac`` of the cycles get one empty leg (a random
    station pair) so that partitioning has empty km to trade against trains.
    With ``cover_all`` the first ``n_trips`` cycles are the singletons (which
    may get an empty leg too), so the partitioning problem is feasible; the
    pool then has ``max(n_cycles, n_trips)`` cycles.
    """
    rng = np.random.default_rng(seed)
    tt = random_timetable(n_trips, seed)
    k = tt.network.n_stations
    rows = []

    def row(trips):
        legs = list(trips)
        if rng.random() < empty_frac:
            a = int(rng.integers(0, k))
            b = int((a + rng.integers(1, k)) % k)
            legs.append(-1 - (a * k + b))
        return (int(tt.origin[trips[0]]), legs, 0)

    if cover_all:
        rows.extend(row([t]) for t in range(n_trips))
    while len(rows) < n_cycles:
        size = int(rng.integers(1, max_len + 1))
        trips = rng.choice(n_trips, size=min(size, n_trips), replace=False)
        rows.append(row(trips[np.argsort(tt.departure[trips], kind="stable")].tolist()))
    return CyclePool.from_cycles(tt, 2, rows)


def graph_pool(n_nodes: int, p: float, seed: int = 0, *, max_weight: int = 100) -> CyclePool:
    """A pool whose conflict graph is a seeded G(n, p) random graph.

    Every edge is a trip shared by exactly its two end cycles, so packing is
    MWIS with edge constraints (a weak LP relaxation, hence hard for its
    size); weights are random integers ``1..max_weight`` (not the km
    weights), which the ILP accepts as they are. Meant for status tests.
    """
    rng = np.random.default_rng(seed)
    iu, ju = np.triu_indices(n_nodes, 1)
    keep = rng.random(len(iu)) < p
    iu, ju = iu[keep], ju[keep]
    tt = random_timetable(max(len(iu), 1), seed)
    rows = []
    for v in range(n_nodes):
        legs = np.flatnonzero((iu == v) | (ju == v)).tolist()
        rows.append((0, legs or [0], 0))
    pool = CyclePool.from_cycles(tt, 1, rows)
    w = rng.integers(1, max_weight + 1, n_nodes).astype(np.int64)
    return dataclasses.replace(pool, weight=w)
