r"""Pruning a sampled node set to an independent set, and completing it to a maximal one.

Pruning, section III-B of the paper: on the subgraph induced by the sample,
while it has edges, give every node with edges the ratio weight / degree
(degree within the induced subgraph) and remove the node with the lowest
ratio. Ties go to the lowest local index, so pruning is deterministic. Nodes
without edges are never removed.

Completion (an option of the sampling solvers, not in the paper): extend an
independent set ``S`` to a maximal one by the rule of the greedy Algorithm 2
on the *free* nodes ``F`` (positive weight, not in ``S``, no neighbour in
``S``): repeatedly add

.. math::  v = \arg\max_{u \in F} \frac{w_u}{\deg_F(u) + 1}

and remove ``v`` and its neighbours from ``F``, with ``deg_F`` the degree
inside the current ``F``. Ties go to the smallest ``rank[u]``, a seeded
permutation (as in :func:`rsbench.solvers.greedy.tie_rank`), not to the
lowest index. Nodes with ``w <= 0`` are never added (they cannot raise the
weight), so the result is maximal among the positive-weight nodes.

These are the plain reference versions; :mod:`rsbench.solvers.prune_batch`
runs both on many samples at once and is tested against them.
"""

from __future__ import annotations

import numpy as np

from ..formulations.subgraph import Subgraph

__all__ = ["prune_to_independent", "complete_to_maximal"]


def _as_mask(sub: Subgraph, selected) -> np.ndarray:
    """A boolean mask of length ``k`` from a mask or an array of local indices (a copy)."""
    sel = np.asarray(selected)
    mask = np.zeros(sub.k, dtype=bool)
    if sel.dtype == bool:
        mask[:] = sel
    else:
        mask[sel.astype(np.int64)] = True
    return mask


def prune_to_independent(sub: Subgraph, selected) -> np.ndarray:
    """Return the pruned, independent subset of ``selected`` (local indices).

    ``selected`` is a boolean mask of length ``k`` or an array of indices.
    This is the plain reference version; batch samplers may use a faster one
    that the tests check against this.

    Examples
    --------
    A path 0 - 1 - 2 with weights 3, 4, 3: node 1 has ratio 4/2 = 2, the ends
    3/1 = 3, so node 1 goes and {0, 2} stays.

    >>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    >>> prune_to_independent(g, np.array([True, True, True])).tolist()
    [0, 2]
    """
    mask = _as_mask(sub, selected)
    adj = sub.adjacency
    w = sub.weights.astype(np.float64)
    deg = (adj[mask][:, mask]).sum(axis=1) if mask.any() else np.zeros(0)
    idx = np.flatnonzero(mask)
    deg_full = np.zeros(sub.k, dtype=np.int64)
    deg_full[idx] = deg
    while True:
        has_edges = mask & (deg_full > 0)
        if not has_edges.any():
            break
        cand = np.flatnonzero(has_edges)
        ratio = w[cand] / deg_full[cand]
        victim = cand[int(np.argmin(ratio))]  # argmin returns the first, i.e. lowest index, on ties
        mask[victim] = False
        nb = np.flatnonzero(adj[victim] & mask)
        deg_full[nb] -= 1
        deg_full[victim] = 0
    return np.flatnonzero(mask)


def complete_to_maximal(sub: Subgraph, selected, rank) -> np.ndarray:
    """Extend the independent set ``selected`` greedily (module docstring); local indices, ascending.

    ``rank`` is a permutation of ``0 .. k-1``; among equal ratios
    ``w / (deg + 1)`` the node with the smaller rank is added first. The
    ratios are compared exactly (``w_u (d_v + 1) > w_v (d_u + 1)`` in integers).

    Examples
    --------
    A path 0 - 1 - 2 - 3 with weights 3, 4, 3, 5, starting from {3}: the free
    nodes are 0 and 1 (2 touches 3); ratios 3/2 and 4/2, so 1 joins.

    >>> g = Subgraph(np.array([3, 4, 3, 5]), np.array([[0, 1], [1, 2], [2, 3]]))
    >>> complete_to_maximal(g, [3], np.arange(4)).tolist()
    [1, 3]
    """
    mask = _as_mask(sub, selected)
    rank = np.asarray(rank, dtype=np.int64)
    if rank.shape != (sub.k,) or sorted(rank.tolist()) != list(range(sub.k)):
        raise ValueError(f"rank: expected a permutation of 0..{sub.k - 1}")
    if not sub.is_independent(mask):
        raise ValueError("selected: expected an independent set")
    adj = sub.adjacency
    w = [int(x) for x in sub.weights]
    free = {i for i in range(sub.k) if not mask[i] and w[i] > 0 and not (adj[i] & mask).any()}
    while free:
        deg = {u: sum(1 for v in free if adj[u, v]) for u in free}
        best = None
        for u in sorted(free, key=lambda u: rank[u]):  # first of equal ratios = smallest rank
            if best is None or w[u] * (deg[best] + 1) > w[best] * (deg[u] + 1):
                best = u
        mask[best] = True
        free -= {best} | {v for v in free if adj[best, v]}
    return np.flatnonzero(mask)
