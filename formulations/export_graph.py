r"""MWIS graphs and QUBOs as files: METIS, DIMACS, a sparse QUBO, and qiskit's LP.

Two graphs can be written: a divide-and-conquer **subgraph** (a
:class:`~rsbench.formulations.subgraph.Subgraph`), or a whole pool's
**conflict graph** (:func:`pool_graph`, nodes the cycles, an edge between
two cycles that share a trip). The whole graph is built only when it is
small enough: its edge count :math:`|E| = \tfrac12 \sum_i \deg(i)` is
computed first from the implicit graph
(:class:`~rsbench.formulations.conflict.ConflictGraph`, no edge stored), and
above ``max_edges`` the export is refused with that count (the paper-190
mode-1 pool has about :math:`8 \cdot 10^8`).

Graph files hold the **positive-weight nodes** only: a node with
:math:`w \le 0` never raises the weight of an independent set, so the
maximum weight is unchanged, and KaMIS, the MWIS solver these formats are
for, needs positive integer weights. Node ``q + 1`` of the file is entry
``q`` of the ``nodes`` returned (and of the sidecar pool file).

- **METIS** (KaMIS's input): ``%`` comment lines first, then the header
  ``n m 10`` (``fmt = 10``: node weights, no edge weights), then one line per
  node ``q = 1..n``: its weight, then its neighbours, 1-based, ascending;
  each edge is listed on both of its nodes' lines and counted once in ``m``.
- **DIMACS** (the 2nd DIMACS Implementation Challenge's graph format, as
  used by clique and independent-set benchmarks): ``c`` comment lines,
  ``p edge n m``, node weights as ``n q w`` lines (the challenge's node
  descriptor ``n ID VALUE``; some weighted-clique collections use ``v``
  instead, so this is stated here), and one ``e a b`` line per edge with
  ``a < b``. The file is the conflict graph itself: a maximum-weight
  *clique* solver needs its complement.
- **Sparse QUBO** of a subgraph (:func:`qubo_text`): the paper's
  Hamiltonian in the variables :math:`x_i = (z_i + 1)/2` (``x_i = 1``
  selects node ``i``; :mod:`rsbench.formulations.qubo`)

  .. math::  E(x) = \sum_{i \le j} Q_{ij} x_i x_j + c,\quad
             Q_{ii} = -w_i,\; Q_{ij} = 4\lambda \text{ on edges},\; c = 0,

  so :math:`\min E = -` (maximum independent-set weight). Line 1 is ``#``
  and a JSON header (``format`` ``rsbench-qubo``, ``version``, ``n``,
  ``nnz``, ``offset`` = c, ``lambda``, ``sense``, ``variables``), then one
  line ``i j Q_ij`` per nonzero, 0-based, ``i <= j`` (upper triangle, the
  diagonal included), ascending. Every node of the subgraph is a variable,
  also those with :math:`w \le 0` (it is what QAOA is given).
- **QUBO as LP** (:func:`qubo_lp_text`): qiskit-optimization's
  ``QuadraticProgram`` of :func:`~rsbench.formulations.qubo.to_quadratic_program`
  in CPLEX LP form (docplex's writer). Its variables are the *measured bits*
  ``b_i = 1 - x_i`` (``b_i = 0`` selects node ``i``) and its constant makes
  the minimum the same, minus the maximum weight.
"""

from __future__ import annotations

import json

import numpy as np

from .conflict import ConflictGraph
from .pool import CyclePool
from .qubo import default_lambda
from .subgraph import Subgraph

__all__ = [
    "GRAPH_FORMATS",
    "DEFAULT_MAX_EDGES",
    "GraphTooLargeError",
    "conflict_edge_count",
    "pool_graph",
    "positive_part",
    "metis_text",
    "dimacs_text",
    "qubo_coefficients",
    "qubo_text",
    "qubo_lp_text",
]

GRAPH_FORMATS = ("metis", "dimacs")

#: largest whole-pool conflict graph written by default (a METIS file of about 150 MB)
DEFAULT_MAX_EDGES = 10_000_000


class GraphTooLargeError(ValueError):
    """The conflict graph has more edges than the cap; the message gives both numbers."""


def conflict_edge_count(pool: CyclePool) -> int:
    """Edges of the pool's conflict graph, from exact degrees (no edge is materialised)."""
    if len(pool) == 0:
        return 0
    return int(ConflictGraph(pool).degrees().sum()) // 2


def pool_graph(pool: CyclePool, *, max_edges: int = DEFAULT_MAX_EDGES) -> Subgraph:
    """The whole conflict graph of ``pool`` as a Subgraph (``nodes`` = cycle indices), if small enough.

    Raises :class:`GraphTooLargeError` when it has more than ``max_edges``
    edges, before any edge is built.
    """
    m = conflict_edge_count(pool)
    if m > max_edges:
        raise GraphTooLargeError(
            f"the conflict graph of the {len(pool)}-cycle pool has {m:,} edges, above the cap of {max_edges:,} "
            "(--max-edges); export a divide-and-conquer subgraph instead, or raise the cap")
    ptr, cycles = pool.trip_to_cycles()
    parts = []
    for i in range(len(pool)):
        trips = pool.trips_of(i)
        nb = np.unique(np.concatenate([cycles[ptr[t] : ptr[t + 1]] for t in trips]))
        nb = nb[nb > i]
        parts.append(np.stack([np.full(len(nb), i, dtype=np.int64), nb], axis=1))
    edges = np.concatenate(parts) if parts else np.zeros((0, 2), dtype=np.int64)
    return Subgraph(np.asarray(pool.weight, dtype=np.int64), edges, np.arange(len(pool)))


def positive_part(sub: Subgraph) -> Subgraph:
    """The subgraph induced by the nodes of positive weight (``nodes`` kept as global indices)."""
    keep = np.flatnonzero(sub.weights > 0)
    pos = np.full(sub.k, -1, dtype=np.int64)
    pos[keep] = np.arange(len(keep))
    e = sub.edges
    both = (pos[e[:, 0]] >= 0) & (pos[e[:, 1]] >= 0) if e.size else np.zeros(0, dtype=bool)
    return Subgraph(sub.weights[keep], pos[e[both]] if e.size else e, sub.nodes[keep], dict(sub.meta))


def _adjacency(sub: Subgraph) -> list[np.ndarray]:
    e = sub.edges
    if not e.size:
        return [np.zeros(0, dtype=np.int64) for _ in range(sub.k)]
    both = np.concatenate([e, e[:, ::-1]])
    order = np.lexsort((both[:, 1], both[:, 0]))
    both = both[order]
    starts = np.searchsorted(both[:, 0], np.arange(sub.k + 1))
    return [both[starts[q] : starts[q + 1], 1] for q in range(sub.k)]


def _check_positive(sub: Subgraph) -> None:
    if sub.k and sub.weights.min() <= 0:
        raise ValueError("weights: graph files hold positive weights only; pass positive_part(sub)")


def metis_text(sub: Subgraph, comments: tuple[str, ...] = ()) -> str:
    """The graph in METIS format with node weights (see the module docstring)."""
    _check_positive(sub)
    out = [f"% {c}" for c in comments]
    out.append(f"{sub.k} {len(sub.edges)} 10")
    for q, nb in enumerate(_adjacency(sub)):
        out.append(" ".join([str(int(sub.weights[q]))] + [str(int(v) + 1) for v in nb]))
    return "\n".join(out) + "\n"


def dimacs_text(sub: Subgraph, comments: tuple[str, ...] = ()) -> str:
    """The graph in DIMACS ``p edge`` format with ``n ID VALUE`` node weights (see the module docstring)."""
    _check_positive(sub)
    out = [f"c {c}" for c in comments]
    out.append(f"p edge {sub.k} {len(sub.edges)}")
    out += [f"n {q + 1} {int(w)}" for q, w in enumerate(sub.weights)]
    out += [f"e {int(a) + 1} {int(b) + 1}" for a, b in sub.edges.tolist()]
    return "\n".join(out) + "\n"


def qubo_coefficients(sub: Subgraph, lam: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``(i, j, Q_ij)`` of the nonzeros (``i <= j``, ascending) and ``lam``: ``E(x) = sum Q_ij x_i x_j``."""
    lam = default_lambda(sub.weights) if lam is None else lam
    diag = np.flatnonzero(sub.weights != 0)
    i = np.concatenate([diag, sub.edges[:, 0]])
    j = np.concatenate([diag, sub.edges[:, 1]])
    q = np.concatenate([-sub.weights[diag].astype(np.float64), np.full(len(sub.edges), 4.0 * lam)])
    order = np.lexsort((j, i))
    return i[order], j[order], q[order], float(lam)


def qubo_text(sub: Subgraph, lam: float | None = None, comments: tuple[str, ...] = ()) -> str:
    """The subgraph's QUBO as a sparse coefficient file (see the module docstring)."""
    i, j, q, lam = qubo_coefficients(sub, lam)
    header = {
        "format": "rsbench-qubo",
        "version": 1,
        "n": int(sub.k),
        "nnz": int(len(q)),
        "offset": 0.0,
        "lambda": lam,
        "sense": "minimize",
        "energy": "sum over lines of Q_ij x_i x_j, plus offset",
        "variables": "x_i = 1 selects node i (cycle i of the sidecar pool file)",
        "notes": list(comments),
    }
    num = lambda v: str(int(v)) if float(v).is_integer() else repr(float(v))  # noqa: E731
    lines = ["# " + json.dumps(header)]
    lines += [f"{a} {b} {num(v)}" for a, b, v in zip(i.tolist(), j.tolist(), q.tolist())]
    return "\n".join(lines) + "\n"


def qubo_lp_text(sub: Subgraph, lam: float | None = None, name: str = "mwis") -> str:
    """qiskit-optimization's ``QuadraticProgram`` of the subgraph in LP form (needs the ``[qaoa]`` extra)."""
    from qiskit_optimization.translators import to_docplex_mp

    from .qubo import to_quadratic_program

    return to_docplex_mp(to_quadratic_program(sub, lam, name=name)).export_as_lp_string()
