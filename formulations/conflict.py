"""The MWIS conflict graph, implicit: derived from the trip-to-cycle incidence.

Nodes are the cycles of a :class:`~rsbench.formulations.pool.CyclePool`; two
cycles ``i != j`` are adjacent when they share a scheduled trip,

.. math::  (i, j) \\in E \\iff T(i) \\cap T(j) \\neq \\emptyset,

with :math:`T(i)` the trips of cycle ``i``. A paper-sized pool has around
:math:`10^5` nodes and up to :math:`10^{10}` edges, so the edge set is never
stored. :class:`ConflictGraph` keeps the *current* graph :math:`G'` (the
graph shrinks as solvers remove picked nodes and their neighbours) as a set
of active nodes and answers:

- the neighbours of a node, :math:`N_{G'}(i) = \\bigcup_{t \\in T(i)} S_t
  \\setminus \\{i\\}` with :math:`S_t` the active cycles on trip ``t``;
- exact degrees in the current graph,

  .. math::  \\deg_{G'}(i) = \\Bigl|\\bigcup_{t \\in T(i)} S_t\\Bigr| - 1 ;

- removal of a node set with (or without) its neighbours;
- the induced subgraph of a node set, as a
  :class:`~rsbench.formulations.subgraph.Subgraph` or a networkx Graph with
  integer weights.

How degrees are computed
------------------------
The active nodes are numbered ``0 .. m-1`` (their *positions*) and every trip
keeps a bitset :math:`B_t` of the positions of its active cycles
(``ceil(m / 64)`` words). The degree is then the popcount of
:math:`\\bigvee_{t \\in T(i)} B_t` minus one. Cycles are ordered
lexicographically by their trip sequence, so consecutive cycles share
prefixes: the OR of each prefix is kept on a stack and reused, which cuts the
work from one OR per trip to about one OR per distinct prefix. Degrees are
cached and recomputed only for nodes that a removal can have changed (those
on a trip that lost a cycle), and the bitsets are rebuilt over the remaining
nodes only (compaction), so the work shrinks with the graph.
"""

from __future__ import annotations

import networkx as nx
import numba
import numpy as np

from .pool import CyclePool
from .subgraph import Subgraph

__all__ = ["ConflictGraph"]


# --------------------------------------------------------------------------- kernels
@numba.njit(cache=True)
def _hit(trip_ptr, trip_idx, nodes, trip_mask):
    """``out[k]`` is True when node ``nodes[k]`` has a trip with ``trip_mask``."""
    out = np.zeros(len(nodes), dtype=np.bool_)
    for k in range(len(nodes)):
        i = nodes[k]
        for p in range(trip_ptr[i], trip_ptr[i + 1]):
            if trip_mask[trip_idx[p]]:
                out[k] = True
                break
    return out


@numba.njit(cache=True)
def _mark_trips(trip_ptr, trip_idx, nodes, n_trips):
    mask = np.zeros(n_trips, dtype=np.bool_)
    for k in range(len(nodes)):
        i = nodes[k]
        for p in range(trip_ptr[i], trip_ptr[i + 1]):
            mask[trip_idx[p]] = True
    return mask


@numba.njit(cache=True)
def _build_bits(trip_ptr, trip_idx, act, n_trips):
    m = len(act)
    words = (m + 63) // 64
    bits = np.zeros((n_trips, max(words, 1)), dtype=np.uint64)
    for pos in range(m):
        i = act[pos]
        w = pos >> 6
        b = np.uint64(1) << np.uint64(pos & 63)
        for p in range(trip_ptr[i], trip_ptr[i + 1]):
            bits[trip_idx[p], w] |= b
    return bits


@numba.njit(cache=True)
def _popcount_row(row):
    c = 0
    for x in row:
        # SWAR popcount (numba has no portable popcount intrinsic)
        x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
        x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
        x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
        c += (x * np.uint64(0x0101010101010101)) >> np.uint64(56)
    return c


@numba.njit(cache=True)
def _degrees(trip_ptr, trip_idx, act, positions, bits, max_len):
    """Exact degrees of the active nodes at ``positions`` (ascending, lex order).

    A stack ``acc[d]`` holds the OR of the bitsets of the first ``d + 1``
    trips of the previous node; the next node reuses the common prefix.
    """
    words = bits.shape[1]
    acc = np.zeros((max_len + 1, words), dtype=np.uint64)
    prev = np.full(max_len, -1, dtype=np.int64)
    prev_len = 0
    prev_count = -1
    out = np.empty(len(positions), dtype=np.int64)
    for k in range(len(positions)):
        i = act[positions[k]]
        a, b = trip_ptr[i], trip_ptr[i + 1]
        n = b - a
        common = 0
        while common < n and common < prev_len and prev[common] == trip_idx[a + common]:
            common += 1
        if common == n and n == prev_len and prev_count >= 0:
            out[k] = prev_count - 1
            continue
        for d in range(common, n):
            t = trip_idx[a + d]
            prev[d] = t
            if d == 0:
                for w in range(words):
                    acc[0, w] = bits[t, w]
            else:
                for w in range(words):
                    acc[d, w] = acc[d - 1, w] | bits[t, w]
        prev_len = n
        prev_count = _popcount_row(acc[n - 1]) if n > 0 else 1
        out[k] = prev_count - 1
    return out


@numba.njit(cache=True)
def _trip_counts(trip_ptr, trip_idx, act, n_trips):
    cnt = np.zeros(n_trips, dtype=np.int64)
    for pos in range(len(act)):
        i = act[pos]
        for p in range(trip_ptr[i], trip_ptr[i + 1]):
            cnt[trip_idx[p]] += 1
    return cnt


@numba.njit(cache=True)
def _max_count(trip_ptr, trip_idx, nodes, cnt):
    """``max_t cnt[t]`` over the trips of each node: ``deg + 1 >=`` this."""
    out = np.zeros(len(nodes), dtype=np.int64)
    for k in range(len(nodes)):
        i = nodes[k]
        m = 1
        for p in range(trip_ptr[i], trip_ptr[i + 1]):
            if cnt[trip_idx[p]] > m:
                m = cnt[trip_idx[p]]
        out[k] = m
    return out


# --------------------------------------------------------------------------- graph
class ConflictGraph:
    """The current conflict graph of a pool (see the module docstring).

    Parameters
    ----------
    pool : CyclePool
        Its cycles are the nodes ``0 .. n-1`` (global indices); every node
        starts active.

    Examples
    --------
    Three cycles on trips {0, 1}, {1, 2} and {3}: 0 and 1 conflict (trip 1).

    >>> from rsbench.formulations.conflict import ConflictGraph
    >>> g = ConflictGraph.from_trip_sets([[0, 1], [1, 2], [3]], [5, 4, 2], n_trips=4)
    >>> g.degrees().tolist(), g.neighbours(0).tolist()
    ([1, 1, 0], [1])
    >>> g.remove_with_neighbours([0]).tolist()
    [0, 1]
    >>> g.active_nodes().tolist(), g.degrees().tolist()
    ([2], [0])
    """

    def __init__(self, pool: CyclePool):
        if not isinstance(pool, CyclePool):
            raise TypeError(f"ConflictGraph: expected a CyclePool, got {type(pool).__name__}")
        self._init(pool.trip_ptr, pool.trip_idx, pool.weight, pool.n_full, pool.n_trips)
        self.pool = pool

    @classmethod
    def from_trip_sets(cls, trip_sets, weights, n_trips: int | None = None, n_full=None) -> "ConflictGraph":
        """A graph from plain trip lists (tests and small examples; no pool)."""
        trip_sets = [list(map(int, s)) for s in trip_sets]
        ptr = np.zeros(len(trip_sets) + 1, dtype=np.int64)
        np.cumsum([len(s) for s in trip_sets], out=ptr[1:])
        idx = np.array([t for s in trip_sets for t in s], dtype=np.int32)
        if n_trips is None:
            n_trips = int(idx.max()) + 1 if idx.size else 0
        w = np.asarray(weights, dtype=np.int64)
        if len(w) != len(trip_sets):
            raise ValueError(f"weights: expected {len(trip_sets)} entries, got {len(w)}")
        nf = np.diff(ptr) if n_full is None else np.asarray(n_full, dtype=np.int64)
        g = cls.__new__(cls)
        g._init(ptr, idx, w, nf, n_trips)
        g.pool = None
        return g

    def _init(self, trip_ptr, trip_idx, weight, n_full, n_trips):
        self.trip_ptr = np.ascontiguousarray(trip_ptr, dtype=np.int64)
        self.trip_idx = np.ascontiguousarray(trip_idx, dtype=np.int64)
        self.weight = np.asarray(weight, dtype=np.int64)
        self.n_full = np.asarray(n_full, dtype=np.int64)
        self.n_trips = int(n_trips)
        n = len(self.trip_ptr) - 1
        if self.trip_idx.size and (self.trip_idx.min() < 0 or self.trip_idx.max() >= self.n_trips):
            raise ValueError("ConflictGraph: trip index out of range")
        lengths = np.diff(self.trip_ptr)
        self._max_len = int(lengths.max()) if n else 0
        # lexicographic order of trip sequences (shorter prefix first)
        if n:
            pad = np.full((n, max(self._max_len, 1)), -1, dtype=np.int64)
            col = np.arange(len(self.trip_idx)) - np.repeat(self.trip_ptr[:-1], lengths)
            pad[np.repeat(np.arange(n), lengths), col] = self.trip_idx
            self._lex = np.lexsort(pad.T[::-1]).astype(np.int64)
        else:
            self._lex = np.zeros(0, dtype=np.int64)
        self.active = np.ones(n, dtype=bool)
        self._act = self._lex.copy()  # active nodes in lex order; position = index here
        self._deg = np.zeros(n, dtype=np.int64)  # cached degree by global index
        self._dirty = np.ones(n, dtype=bool)
        self._bits_cache = None

    # size -----------------------------------------------------------------
    @property
    def n_nodes(self) -> int:
        """Number of nodes of the original graph."""
        return len(self.active)

    @property
    def n_active(self) -> int:
        return len(self._act)

    def __len__(self) -> int:
        return self.n_active

    def active_nodes(self) -> np.ndarray:
        """Active nodes, ascending global index."""
        return np.sort(self._act)

    def trips_of(self, i: int) -> np.ndarray:
        return self.trip_idx[self.trip_ptr[i] : self.trip_ptr[i + 1]]

    def _check_nodes(self, nodes, active_only: bool) -> np.ndarray:
        arr = np.unique(np.asarray(nodes, dtype=np.int64).ravel())
        if arr.size and (arr[0] < 0 or arr[-1] >= self.n_nodes):
            raise ValueError(f"nodes: expected indices in 0..{self.n_nodes - 1}")
        if active_only and arr.size and not self.active[arr].all():
            bad = arr[~self.active[arr]][:5].tolist()
            raise ValueError(f"nodes: {bad} are not in the current graph")
        return arr

    # queries --------------------------------------------------------------
    def neighbours(self, i: int) -> np.ndarray:
        """Active neighbours of node ``i`` (ascending), ``i`` itself excluded."""
        i = int(self._check_nodes([i], False)[0])
        nb = self.closed_neighbourhood(np.array([i]), _checked=True)
        return nb[nb != i]

    def closed_neighbourhood(self, nodes, _checked: bool = False) -> np.ndarray:
        """Active nodes in ``nodes`` or sharing a trip with one of them."""
        arr = np.asarray(nodes, dtype=np.int64) if _checked else self._check_nodes(nodes, False)
        mask = _mark_trips(self.trip_ptr, self.trip_idx, arr, self.n_trips)
        hit = _hit(self.trip_ptr, self.trip_idx, self._act, mask)
        return np.sort(self._act[hit])

    def degrees(self, nodes=None) -> np.ndarray:
        """Exact degrees in the current graph, of ``nodes`` (all active by default).

        Without ``nodes`` the result is aligned with :meth:`active_nodes`.
        """
        self._refresh()
        if nodes is None:
            return self._deg[self.active_nodes()]
        arr = np.asarray(nodes, dtype=np.int64)
        self._check_nodes(arr, True)
        return self._deg[arr]

    def degree(self, i: int) -> int:
        return int(self.degrees([i])[0])

    def top_ratio(self, k: int, rank: np.ndarray) -> np.ndarray:
        r"""The ``k`` active nodes with the largest :math:`w / (\deg_{G'} + 1)`.

        Best first; ties go to the smaller ``rank[i]`` (``rank`` indexed by
        global node). Exact, but evaluated lazily: degrees only shrink, and
        :math:`\deg(i) + 1 \ge \max_{t \in T(i)} |S_t|` gives an upper
        bound :math:`w_i / \max_t |S_t|` on the ratio of every node with
        :math:`w_i > 0` (cached exact degrees are used where still valid).
        Candidates are evaluated in the order of their bounds until the
        ``k``-th best exact ratio is larger than every remaining bound. When
        no active node has a positive weight, all degrees are computed.
        Ratios are compared as float64, which orders these fractions exactly
        (see :func:`rsbench.solvers.greedy.best_ratio_order`).
        """
        k = int(k)
        act = self._act
        if k < 1 or not len(act):
            return np.zeros(0, dtype=np.int64)
        w = self.weight
        cand = act[w[act] > 0]
        if len(cand) < k:  # nonpositive nodes are needed too: plain exact order
            nodes = self.active_nodes()
            d = self.degrees()
            ratio = w[nodes] / (d + 1.0)
            return nodes[np.lexsort((rank[nodes], -ratio))[:k]]
        cnt = _trip_counts(self.trip_ptr, self.trip_idx, act, self.n_trips)
        lb = _max_count(self.trip_ptr, self.trip_idx, cand, cnt).astype(np.float64)
        clean = ~self._dirty[cand]
        lb[clean] = self._deg[cand[clean]] + 1.0
        ub = w[cand] / lb
        order = np.lexsort((rank[cand], -ub))
        pos, bits = self._bits()
        best_nodes = np.zeros(0, dtype=np.int64)
        best_ratio = np.zeros(0)
        start, batch = 0, 64
        while start < len(order):
            sel = cand[order[start : start + batch]]
            dirty = sel[self._dirty[sel]]
            if dirty.size:
                p = np.sort(pos[dirty])
                d = _degrees(self.trip_ptr, self.trip_idx, act, p, bits, self._max_len)
                self._deg[act[p]] = d
                self._dirty[act[p]] = False
            nodes = np.concatenate([best_nodes, sel])
            ratio = w[nodes] / (self._deg[nodes] + 1.0)
            top = np.lexsort((rank[nodes], -ratio))[:k]
            best_nodes, best_ratio = nodes[top], ratio[top]
            start += batch
            batch *= 2
            if len(best_nodes) == k and start < len(order) and ub[order[start]] < best_ratio[-1]:
                break
        return best_nodes

    def _bits(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions of the active nodes and the per-trip bitsets (cached
        until the next removal compacts the active set)."""
        act = self._act
        if self._bits_cache is None or self._bits_cache[0] is not act:
            pos = np.full(self.n_nodes, -1, dtype=np.int64)
            pos[act] = np.arange(len(act))
            self._bits_cache = (act, pos, _build_bits(self.trip_ptr, self.trip_idx, act, self.n_trips))
        return self._bits_cache[1], self._bits_cache[2]

    def _refresh(self) -> None:
        dirty_pos = np.flatnonzero(self._dirty[self._act])
        if not dirty_pos.size:
            return
        _, bits = self._bits()
        d = _degrees(self.trip_ptr, self.trip_idx, self._act, dirty_pos.astype(np.int64), bits, self._max_len)
        nodes = self._act[dirty_pos]
        self._deg[nodes] = d
        self._dirty[nodes] = False

    # updates --------------------------------------------------------------
    def remove(self, nodes) -> np.ndarray:
        """Remove exactly ``nodes`` (active ones); return them, ascending."""
        arr = self._check_nodes(nodes, True)
        self._drop(arr)
        return arr

    def remove_with_neighbours(self, nodes) -> np.ndarray:
        """Remove ``nodes`` and all their active neighbours: G' \\ (I ∪ N(I)).

        ``nodes`` must be active. Returns every removed node, ascending.
        """
        arr = self._check_nodes(nodes, True)
        removed = self.closed_neighbourhood(arr, _checked=True)
        self._drop(removed)
        return removed

    def _drop(self, removed: np.ndarray) -> None:
        if not removed.size:
            return
        self.active[removed] = False
        self._act = self._act[self.active[self._act]]
        touched = _mark_trips(self.trip_ptr, self.trip_idx, removed, self.n_trips)
        hit = _hit(self.trip_ptr, self.trip_idx, self._act, touched)
        self._dirty[self._act[hit]] = True

    # subgraphs ------------------------------------------------------------
    def edges_among(self, nodes) -> np.ndarray:
        """Edges ``(a, b)``, local positions ``a < b`` into ``nodes``."""
        arr = np.asarray(nodes, dtype=np.int64)
        k = len(arr)
        if k == 0:
            return np.zeros((0, 2), dtype=np.int64)
        lengths = self.trip_ptr[arr + 1] - self.trip_ptr[arr]
        rows = np.repeat(np.arange(k), lengths)
        pos = np.concatenate([self.trip_idx[self.trip_ptr[i] : self.trip_ptr[i + 1]] for i in arr])
        inc = np.zeros((k, self.n_trips), dtype=np.int32)
        inc[rows, pos] = 1
        share = inc @ inc.T
        a, b = np.nonzero(np.triu(share > 0, 1))
        return np.stack([a, b], axis=1).astype(np.int64)

    def subgraph(self, nodes) -> Subgraph:
        """Induced subgraph on ``nodes`` (global indices, in that order).

        Local index ``q`` is ``nodes[q]``; weights are the pool's integer
        weights; ``meta["n_full"]`` the number of scheduled trips per node.
        """
        arr = np.asarray(nodes, dtype=np.int64).ravel()
        if arr.size and (arr.min() < 0 or arr.max() >= self.n_nodes):
            raise ValueError(f"nodes: expected indices in 0..{self.n_nodes - 1}")
        if len(np.unique(arr)) != len(arr):
            raise ValueError("nodes: duplicate node")
        return Subgraph(self.weight[arr], self.edges_among(arr), arr, {"n_full": self.n_full[arr]})

    def to_networkx(self, nodes) -> nx.Graph:
        """Induced subgraph as a networkx Graph on the *global* node ids,
        node attribute ``weight`` (int)."""
        sub = self.subgraph(nodes)
        g = nx.Graph()
        for q, i in enumerate(sub.nodes.tolist()):
            g.add_node(i, weight=int(sub.weights[q]))
        g.add_edges_from((int(sub.nodes[a]), int(sub.nodes[b])) for a, b in sub.edges.tolist())
        return g

    def is_independent(self, nodes) -> bool:
        """No two of ``nodes`` share a trip."""
        arr = np.asarray(nodes, dtype=np.int64)
        trips = np.concatenate([self.trips_of(int(i)) for i in arr]) if arr.size else np.zeros(0, np.int64)
        return len(np.unique(trips)) == len(trips)
