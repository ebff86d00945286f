r"""Arc branching for branch-and-price over cycles.

An *arc* joins two consecutive nodes of a cycle in the codes of
:class:`~rsbench.solvers.pricing.ArcRules`: ``(i, j)`` two consecutive
scheduled trips, ``(N+s, j)`` the start station ``s`` and the first trip,
``(i, N+s)`` the last trip and the return to ``s``. The flow of an arc in
an LP solution ``x`` is

.. math::  y_{ab} = \sum_{j \ni (a, b)} x_j .

Every trip has in-flow and out-flow 1 in a solution of the partitioning
rows. If every arc flow is 0 or 1, each trip has exactly one successor of
flow 1 and the chains ``N+s -> t_1 -> ... -> t_k -> N+s`` of flow-1 arcs
are the only trip sequences of the columns in the support; the columns on
one chain cover the same trips, and an optimal LP uses only the cheapest
of them, so one column per chain is an integer plan of the LP's cost
(:func:`plan_from_flows`). Otherwise an arc with ``0 < y < 1`` exists and
the node is split into ``y = 0`` (the arc is forbidden) and ``y = 1`` (the
arc is forced: for ``i -> j`` no other arc leaves ``i`` or enters ``j``);
both children exclude the current LP solution, and there are finitely many
arcs, so the tree is finite.

:func:`compatible` says which stored columns respect a node's decisions
(those that do not are switched off in the master); the pricing respects
them through :class:`~rsbench.solvers.pricing.ArcRules`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .master import ColumnStore, is_exact_cover

__all__ = ["Decision", "Node", "arc_flows", "choose_arc", "compatible", "plan_from_flows"]


@dataclass(frozen=True, order=True)
class Decision:
    """Arc ``a -> b`` (node codes) forbidden (``value = 0``) or forced (``value = 1``)."""

    a: int
    b: int
    value: int


@dataclass(order=True)
class Node:
    """A branch-and-price node: the decisions on the path from the root.

    ``bound`` is a valid lower bound on the master objective over the node's
    subproblem (the parent's until the node is priced).
    """

    bound: float
    order: int
    decisions: tuple = field(compare=False, default=())
    depth: int = field(compare=False, default=0)


def _entries(ptr: np.ndarray, ids: np.ndarray, lens: np.ndarray) -> np.ndarray:
    """Positions in the store's trip arrays of the columns ``ids``, column after column."""
    total = int(lens.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    first = np.zeros(len(ids), dtype=np.int64)
    np.cumsum(lens[:-1], out=first[1:])
    return np.arange(total, dtype=np.int64) + np.repeat(ptr[ids] - first, lens)


def arc_flows(store: ColumnStore, ids: np.ndarray, values: np.ndarray):
    """Arc flows of an LP solution: ``(codes, flows)`` with arc code ``a * (N + K) + b``."""
    n, k = store.n, store.k
    ptr, trips, pred, succ = store.trip_ptr, store.trip_idx, store.pred, store.succ
    ids = np.asarray(ids, dtype=np.int64)
    lens = ptr[ids + 1] - ptr[ids]
    sel = _entries(ptr, ids, lens)
    w = np.repeat(np.asarray(values, dtype=np.float64), lens)
    into = pred[sel] * (n + k) + trips[sel]  # every arc into a trip
    last = succ[sel] >= n
    out_end = trips[sel][last] * (n + k) + succ[sel][last]  # the arcs back to the start
    codes = np.concatenate([into, out_end])
    flows = np.concatenate([w, w[last]])
    uniq, inv = np.unique(codes, return_inverse=True)
    return uniq, np.bincount(inv, weights=flows, minlength=len(uniq))


def choose_arc(codes: np.ndarray, flows: np.ndarray, n_codes: int, n_trips: int | None = None,
               tol: float = 1e-6):
    """The arc to branch on ``(a, b, flow)``, or None if every flow is integral.

    With ``n_trips``, the fractional arcs at a start station (``N+s -> j``
    or ``i -> N+s``) come first: they decide where cycles begin and end,
    which moves the bound on the degenerate LPs of our timetables far more
    than an arc between two trips (measured: the 46-trip case of the slow
    test closes in 6 s instead of staying open after 60 s). Among the
    candidates, the most fractional; ties: the smallest code.
    """
    frac = (flows > tol) & (flows < 1 - tol)
    if not frac.any():
        return None
    if n_trips is not None:
        a_all, b_all = np.divmod(codes, n_codes)
        outer = frac & ((a_all >= n_trips) | (b_all >= n_trips))
        if outer.any():
            frac = outer
    cand = np.flatnonzero(frac)
    i = cand[np.argmin(np.abs(flows[cand] - 0.5), axis=0)]
    a, b = divmod(int(codes[i]), n_codes)
    return a, b, float(flows[i])


def compatible(store: ColumnStore, decisions, ids=None) -> np.ndarray:
    """Bool per stored column (or per column of ``ids``): it respects every decision.

    A column breaks ``forbid(a, b)`` when it uses the arc; it breaks
    ``force(a, b)`` when it contains trip ``a`` (``a < N``) followed by
    anything but ``b``, or trip ``b`` (``b < N``) preceded by anything but
    ``a``. ``O(nnz)`` for any number of decisions.
    """
    n, k = store.n, store.k
    ids = np.arange(len(store), dtype=np.int64) if ids is None else np.asarray(ids, dtype=np.int64)
    ok = np.ones(len(ids), dtype=bool)
    if not decisions or not len(ids):
        return ok
    ptr = store.trip_ptr
    lens = ptr[ids + 1] - ptr[ids]
    ent = _entries(ptr, ids, lens)
    trips, pred, succ = store.trip_idx[ent], store.pred[ent], store.succ[ent]
    row = np.repeat(np.arange(len(ids)), lens)
    need_succ = np.full(n, -1, dtype=np.int64)
    need_pred = np.full(n, -1, dtype=np.int64)
    forb = []
    for d in decisions:
        if d.value == 0:
            forb.append(d.a * (n + k) + d.b)
        else:
            if d.a < n:
                need_succ[d.a] = d.b
            if d.b < n:
                need_pred[d.b] = d.a
    bad = ((need_succ[trips] >= 0) & (need_succ[trips] != succ)) | ((need_pred[trips] >= 0) & (need_pred[trips] != pred))
    if forb:
        forb = np.array(forb, dtype=np.int64)
        bad |= np.isin(pred * (n + k) + trips, forb) | np.isin(trips * (n + k) + succ, forb)
    ok[row[bad]] = False
    return ok


def plan_from_flows(store: ColumnStore, ids: np.ndarray, values: np.ndarray, tol: float = 1e-6):
    """One column per distinct trip sequence of the support (the cheapest), when the arc flows are integral.

    Returns store ids, or None when the chosen columns are not an exact
    cover (the flows were not integral).
    """
    best: dict[tuple, int] = {}
    for j, v in zip(ids, values):
        if v <= tol:
            continue
        c = store.columns[int(j)]
        key = (c.start, c.trips)
        if key not in best or c.empty_km < store.columns[best[key]].empty_km:
            best[key] = int(j)
    sel = np.array(sorted(best.values()), dtype=np.int64)
    return sel if is_exact_cover(store, sel, store.n) else None
