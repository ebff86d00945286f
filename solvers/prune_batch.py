"""Pruning many sampled node sets at once (the paper's procedure, compiled).

The same procedure as :func:`rsbench.solvers.pruning.prune_to_independent`,
with the same tie rule (the lowest local index among equal weight / degree
ratios), on many node sets at once: boolean rows (:func:`prune_rows`, any
``k``) or integer bit masks (:func:`prune_masks`, bit ``i`` set = node ``i``
selected, ``k <= 63``). Each sample costs ``O(k^2)``, so 10,000 samples of a
20-node subgraph take milliseconds. The tests check it
against the reference on random subgraphs and masks.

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

from ..formulations.subgraph import Subgraph

__all__ = ["prune_rows", "prune_masks", "mask_weights", "masks_to_nodes"]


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


def prune_masks(sub: Subgraph, masks) -> tuple[np.ndarray, np.ndarray]:
    """Prune every selection bit mask; returns ``(pruned_masks, was_independent)``.

    Parameters
    ----------
    sub : Subgraph
        At most 63 nodes.
    masks : int array
        Bit ``i`` of ``masks[s]`` set means node ``i`` is in sample ``s``.
    """
    if sub.k > 63:
        raise ValueError(f"sub: at most 63 nodes for bit masks, got {sub.k}")
    m = np.ascontiguousarray(masks, dtype=np.int64).reshape(-1)
    if m.size and (m.min() < 0 or (sub.k < 63 and m.max() >> sub.k)):
        raise ValueError(f"masks: expected integers in [0, 2^{sub.k})")
    bits = np.int64(1) << np.arange(sub.k, dtype=np.int64)
    rows, indep = prune_rows(sub, (m[:, None] & bits) != 0)
    return rows.astype(np.int64) @ bits, indep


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


def masks_to_nodes(mask: int, k: int) -> np.ndarray:
    """Local indices of the set bits of one mask."""
    return np.flatnonzero((int(mask) >> np.arange(k)) & 1)
