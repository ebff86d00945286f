"""Pruning a sampled node set to an independent set (the paper's procedure).

Section III-B, "Pruning": on the subgraph induced by the sample, while it has
edges, give every node with edges the ratio weight / degree (degree within
the induced subgraph) and remove the node with the lowest ratio. Ties go to
the lowest local index, so pruning is deterministic. Nodes without edges are
never removed.
"""

from __future__ import annotations

import numpy as np

from ..formulations.subgraph import Subgraph

__all__ = ["prune_to_independent"]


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
    sel = np.asarray(selected)
    mask = np.zeros(sub.k, dtype=bool)
    if sel.dtype == bool:
        mask[:] = sel
    else:
        mask[sel.astype(np.int64)] = True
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
