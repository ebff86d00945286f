"""Pruning many sampled node sets at once (the paper's procedure, compiled).

The same procedure as :func:`rsbench.solvers.pruning.prune_to_independent`,
with the same tie rule (the lowest local index among equal weight / degree
ratios), on node sets given as integer bit masks (bit ``i`` set = node ``i``
selected, ``k <= 63``). Each mask costs ``O(k^2)`` bit operations, so
10,000 samples of a 20-node subgraph take milliseconds. The tests check it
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

__all__ = ["neighbour_masks", "prune_masks", "mask_weights", "masks_to_nodes"]


def neighbour_masks(sub: Subgraph) -> np.ndarray:
    """``nb[i]``: bit mask of the neighbours of node ``i`` (int64)."""
    if sub.k > 63:
        raise ValueError(f"sub: at most 63 nodes for bit masks, got {sub.k}")
    nb = np.zeros(sub.k, dtype=np.int64)
    for a, b in sub.edges.tolist():
        nb[a] |= np.int64(1) << b
        nb[b] |= np.int64(1) << a
    return nb


@numba.njit(cache=True)
def _popcount(x):  # pragma: no cover - compiled
    x = x - ((x >> 1) & 0x5555555555555555)
    x = (x & 0x3333333333333333) + ((x >> 2) & 0x3333333333333333)
    x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0F
    return (x * 0x0101010101010101) >> 56 & 0xFF


@numba.njit(cache=True)
def _prune_kernel(masks, nb, w, out, indep):  # pragma: no cover - compiled
    k = len(w)
    deg = np.zeros(k, dtype=np.int64)
    for s in range(len(masks)):
        m = masks[s]
        any_edge = False
        for i in range(k):
            if (m >> i) & 1:
                deg[i] = _popcount(nb[i] & m)
                if deg[i] > 0:
                    any_edge = True
            else:
                deg[i] = 0
        indep[s] = not any_edge
        while any_edge:
            best = -1
            best_ratio = 0.0
            for i in range(k):
                if deg[i] > 0:
                    r = w[i] / deg[i]
                    if best < 0 or r < best_ratio:
                        best = i
                        best_ratio = r
            m &= ~(np.int64(1) << best)
            deg[best] = 0
            any_edge = False
            for j in range(k):
                if (m >> j) & 1:
                    if (nb[best] >> j) & 1:
                        deg[j] -= 1
                    if deg[j] > 0:
                        any_edge = True
        out[s] = m


def prune_masks(sub: Subgraph, masks) -> tuple[np.ndarray, np.ndarray]:
    """Prune every selection mask; returns ``(pruned_masks, was_independent)``.

    Parameters
    ----------
    sub : Subgraph
        At most 63 nodes.
    masks : int array
        Bit ``i`` of ``masks[s]`` set means node ``i`` is in sample ``s``.
    """
    m = np.ascontiguousarray(masks, dtype=np.int64).reshape(-1)
    if m.size and (m.min() < 0 or (sub.k < 63 and m.max() >> sub.k)):
        raise ValueError(f"masks: expected integers in [0, 2^{sub.k})")
    out = np.empty_like(m)
    indep = np.empty(len(m), dtype=np.bool_)
    _prune_kernel(m, neighbour_masks(sub), sub.weights.astype(np.float64), out, indep)
    return out, indep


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
