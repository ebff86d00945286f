"""Pruning and completing many sampled node sets at once (compiled).

The same procedures as :func:`rsbench.solvers.pruning.prune_to_independent`
(the paper's pruning, ties to the lowest local index among equal weight /
degree ratios) and :func:`rsbench.solvers.pruning.complete_to_maximal`
(greedy completion by ``w / (deg + 1)``, ties by a seeded rank), on many
node sets at once: boolean rows (:func:`prune_rows`, :func:`complete_rows`,
any ``k``) or selection masks (:func:`prune_masks`, :func:`complete_masks`,
bit ``i`` set = node ``i`` selected, ``k <= 63``; measured basis states
become masks by :func:`rsbench.formulations.qubo.selection_masks`). Each
sample costs ``O(k^2)`` (pruning) or ``O(k^3)`` at worst (completion). The
tests check both against the references on random subgraphs and masks.

Examples
--------
>>> from rsbench.formulations.subgraph import Subgraph
>>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
>>> kept, indep = prune_masks(g, np.array([0b111, 0b101]))
>>> [bin(x) for x in kept], indep.tolist()
(['0b101', '0b101'], [False, True])
"""

from __future__ import annotations

import numba
import numpy as np

from ..formulations.qubo import masks_to_nodes
from ..formulations.subgraph import Subgraph

__all__ = ["prune_rows", "prune_masks", "complete_rows", "complete_masks", "mask_weights", "masks_to_nodes"]


@numba.njit(cache=True)
def _prune_batch(masks, adj, w):
    """Paper's pruning on every row of ``masks`` (in place); see prune_rows."""
    s, k = masks.shape
    deg = np.zeros(k, dtype=np.int64)
    independent = np.zeros(s, dtype=np.bool_)
    for r in range(s):
        m = masks[r]
        any_edge = False
        for i in range(k):
            d = 0
            if m[i]:
                for j in range(k):
                    if m[j] and adj[i, j]:
                        d += 1
            deg[i] = d
            if d > 0:
                any_edge = True
        independent[r] = not any_edge
        while any_edge:
            victim = -1
            best = 0.0
            for i in range(k):
                if m[i] and deg[i] > 0:
                    ratio = w[i] / deg[i]
                    if victim < 0 or ratio < best:  # strict: ties keep the lowest index
                        victim = i
                        best = ratio
            m[victim] = False
            deg[victim] = 0
            any_edge = False
            for j in range(k):
                if m[j] and adj[victim, j]:
                    deg[j] -= 1
            for j in range(k):
                if m[j] and deg[j] > 0:
                    any_edge = True
                    break
    return independent


def prune_rows(sub: Subgraph, masks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Prune every row of the boolean ``masks`` (shots x k), as the reference.

    Returns the pruned masks (a copy) and, per row, whether it was already
    independent (no pruning needed).
    """
    m = np.array(masks, dtype=np.bool_, copy=True)
    if m.ndim != 2 or m.shape[1] != sub.k:
        raise ValueError(f"masks: expected shape (shots, {sub.k}), got {m.shape}")
    ind = _prune_batch(m, sub.adjacency, sub.weights.astype(np.float64))
    return m, ind


def _mask_rows(sub: Subgraph, masks) -> tuple[np.ndarray, np.ndarray]:
    """Selection masks as boolean rows (and the bit values to pack them back)."""
    if sub.k > 63:
        raise ValueError(f"sub: at most 63 nodes for bit masks, got {sub.k}")
    m = np.ascontiguousarray(masks, dtype=np.int64).reshape(-1)
    if m.size and (m.min() < 0 or (sub.k < 63 and m.max() >> sub.k)):
        raise ValueError(f"masks: expected integers in [0, 2^{sub.k})")
    bits = np.int64(1) << np.arange(sub.k, dtype=np.int64)
    return (m[:, None] & bits) != 0, bits


def prune_masks(sub: Subgraph, masks) -> tuple[np.ndarray, np.ndarray]:
    """Prune every selection bit mask; returns ``(pruned_masks, was_independent)``.

    Parameters
    ----------
    sub : Subgraph
        At most 63 nodes.
    masks : int array
        Bit ``i`` of ``masks[s]`` set means node ``i`` is in sample ``s``.
    """
    rows, bits = _mask_rows(sub, masks)
    rows, indep = prune_rows(sub, rows)
    return rows.astype(np.int64) @ bits, indep


@numba.njit(cache=True)
def _complete_batch(masks, adj, w, rank):  # pragma: no cover - compiled
    """Greedy completion of every (independent) row of ``masks`` in place; see complete_rows."""
    s, k = masks.shape
    free = np.zeros(k, dtype=np.bool_)
    deg = np.zeros(k, dtype=np.int64)
    added = np.zeros(s, dtype=np.int64)
    for r in range(s):
        m = masks[r]
        nfree = 0
        for i in range(k):
            ok = (not m[i]) and w[i] > 0
            if ok:
                for j in range(k):
                    if m[j] and adj[i, j]:
                        ok = False
                        break
            free[i] = ok
            if ok:
                nfree += 1
        for i in range(k):
            if free[i]:
                d = 0
                for j in range(k):
                    if free[j] and adj[i, j]:
                        d += 1
                deg[i] = d
        while nfree > 0:
            best = -1
            for i in range(k):
                if free[i]:
                    if best < 0:
                        best = i
                    else:
                        lhs = w[i] * (deg[best] + 1)
                        rhs = w[best] * (deg[i] + 1)
                        if lhs > rhs or (lhs == rhs and rank[i] < rank[best]):
                            best = i
            m[best] = True
            added[r] += 1
            free[best] = False
            nfree -= 1
            # best's free neighbours leave F and their free neighbours lose a degree
            # (best's own removal lowers only degrees of nodes that leave with it)
            for j in range(k):
                if free[j] and adj[best, j]:
                    free[j] = False
                    nfree -= 1
                    for q in range(k):
                        if free[q] and adj[j, q]:
                            deg[q] -= 1
    return added


def _check_rank(sub: Subgraph, rank) -> np.ndarray:
    r = np.ascontiguousarray(rank, dtype=np.int64)
    if r.shape != (sub.k,) or not np.array_equal(np.sort(r), np.arange(sub.k)):
        raise ValueError(f"rank: expected a permutation of 0..{sub.k - 1}")
    return r


def complete_rows(sub: Subgraph, masks: np.ndarray, rank) -> tuple[np.ndarray, np.ndarray]:
    """Complete every (independent) boolean row of ``masks`` greedily, as the reference.

    Returns the completed masks (a copy) and the number of nodes added per row.
    ``rank`` is the tie permutation. A dependent row raises ``ValueError``.
    """
    m = np.array(masks, dtype=np.bool_, copy=True)
    if m.ndim != 2 or m.shape[1] != sub.k:
        raise ValueError(f"masks: expected shape (shots, {sub.k}), got {m.shape}")
    if sub.edges.size and np.any(m[:, sub.edges[:, 0]] & m[:, sub.edges[:, 1]]):
        raise ValueError("masks: completion expects independent sets (prune first)")
    added = _complete_batch(m, sub.adjacency, sub.weights.astype(np.int64), _check_rank(sub, rank))
    return m, added


def complete_masks(sub: Subgraph, masks, rank) -> np.ndarray:
    """Complete every independent selection bit mask greedily; returns the completed masks."""
    rows, bits = _mask_rows(sub, masks)
    rows, _ = complete_rows(sub, rows, rank)
    return rows.astype(np.int64) @ bits


@numba.njit(cache=True)
def _weights_kernel(masks, w, out):  # pragma: no cover - compiled
    for s in range(len(masks)):
        t = 0
        m = masks[s]
        for i in range(len(w)):
            if (m >> i) & 1:
                t += w[i]
        out[s] = t


def mask_weights(sub: Subgraph, masks) -> np.ndarray:
    """Total weight of each mask (int64)."""
    m = np.ascontiguousarray(masks, dtype=np.int64).reshape(-1)
    out = np.empty(len(m), dtype=np.int64)
    _weights_kernel(m, sub.weights.astype(np.int64), out)
    return out
