"""Small MWIS instances: the subgraphs that divide-and-conquer hands out.

A :class:`Subgraph` has ``k`` nodes numbered ``0 .. k-1`` (local indices),
integer weights, and an edge list with ``i < j``, each edge once. ``nodes``
maps local indices back to cycle indices of the pool they came from.
Subgraph solvers return a :class:`SubgraphSolution` of local indices.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import networkx as nx
import numpy as np

__all__ = ["Subgraph", "SubgraphSolution"]


@dataclass(frozen=True, eq=False)
class Subgraph:
    """An MWIS instance on ``k`` nodes.

    Examples
    --------
    >>> g = Subgraph(np.array([3, 2, 2]), np.array([[0, 1], [0, 2]]))
    >>> g.k, g.is_independent(np.array([False, True, True]))
    (3, True)
    >>> g.weight_of(np.array([1, 2]))
    4
    """

    weights: np.ndarray
    edges: np.ndarray
    nodes: np.ndarray | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        w = np.asarray(self.weights)
        if w.ndim != 1 or (w.size and w.dtype.kind not in "iu"):
            raise ValueError("Subgraph.weights: expected a 1-D integer array")
        w = w.astype(np.int64)
        e = np.asarray(self.edges, dtype=np.int64).reshape(-1, 2)
        if e.size:
            if np.any(e[:, 0] >= e[:, 1]):
                e = np.sort(e, axis=1)
                if np.any(e[:, 0] == e[:, 1]):
                    raise ValueError("Subgraph.edges: self-loop")
            if e.min() < 0 or e.max() >= len(w):
                raise ValueError("Subgraph.edges: node index out of range")
            e = np.unique(e, axis=0)
        nodes = np.arange(len(w)) if self.nodes is None else np.asarray(self.nodes, dtype=np.int64)
        if len(nodes) != len(w):
            raise ValueError("Subgraph.nodes: expected one global index per node")
        object.__setattr__(self, "weights", w)
        object.__setattr__(self, "edges", e)
        object.__setattr__(self, "nodes", nodes)

    @property
    def k(self) -> int:
        return len(self.weights)

    @cached_property
    def adjacency(self) -> np.ndarray:
        """Dense boolean adjacency matrix (k x k)."""
        a = np.zeros((self.k, self.k), dtype=bool)
        if self.edges.size:
            a[self.edges[:, 0], self.edges[:, 1]] = True
            a[self.edges[:, 1], self.edges[:, 0]] = True
        return a

    @cached_property
    def degree(self) -> np.ndarray:
        return self.adjacency.sum(axis=1)

    def to_networkx(self) -> nx.Graph:
        """Graph with integer node attribute ``weight``."""
        g = nx.Graph()
        for i, w in enumerate(self.weights):
            g.add_node(i, weight=int(w))
        g.add_edges_from(map(tuple, self.edges.tolist()))
        return g

    def is_independent(self, mask: np.ndarray) -> bool:
        m = np.asarray(mask, dtype=bool)
        if not self.edges.size:
            return True
        return not np.any(m[self.edges[:, 0]] & m[self.edges[:, 1]])

    def weight_of(self, nodes) -> int:
        return int(self.weights[np.asarray(nodes, dtype=np.int64)].sum())


@dataclass
class SubgraphSolution:
    """Local node indices of an independent set, and solver information.

    ``info`` may carry, for sampling solvers: ``shots``,
    ``fraction_independent`` (raw samples that needed no pruning),
    ``p_optimum`` (probability of an optimal set where known), angles, ...
    """

    nodes: np.ndarray
    info: dict = field(default_factory=dict)
