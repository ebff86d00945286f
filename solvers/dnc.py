"""Divide-and-conquer MWIS, the paper's Algorithm 1.

.. code-block:: text

    I <- {} ;  G' <- G
    while G' is not empty:
        G'' <- SelectSubgraph(G', k)        # k nodes of the current graph
        I'  <- SolveSubgraph(G'')           # an independent set of G''
        I   <- I  u  I'
        G'  <- G' \\ (I' u N_G'(I'))         # global update

SelectSubgraph strategies (:data:`SELECTORS`), all over the *current* graph,
ties broken by a seeded permutation (:func:`rsbench.solvers.greedy.tie_rank`):

- ``full-trips`` (the paper's default): the k cycles with the most full
  (scheduled) trips;
- ``random``: k nodes uniformly at random;
- ``top-weight``: the k heaviest nodes;
- ``weight-degree``: the k nodes with the largest :math:`w / (\\deg_{G'} + 1)`.
  With ``k = 1`` and an exact solver this is exactly the greedy Algorithm 2
  (on positive weights; same seed, same tie rank).

SolveSubgraph is any subgraph solver of the registry (by name) or a callable
``solver(sub, rng) -> SubgraphSolution``.

Termination: when I' is empty (every node of G'' has w <= 0 for the exact
solvers, or a sampler found nothing) the global update would not shrink G';
then the nodes of G'' are dropped from G' instead (they are recorded in the
log as ``dropped``), so the loop always ends.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from ..formulations.conflict import ConflictGraph
from ..formulations.pool import CyclePool
from ..formulations.subgraph import SubgraphSolution
from . import registry
from .greedy import tie_rank

__all__ = ["SELECTORS", "select_subgraph", "make_subgraph_solver", "dnc_mwis"]

SELECTORS = ("full-trips", "random", "top-weight", "weight-degree")


def select_subgraph(graph: ConflictGraph, k: int, strategy: str, rank: np.ndarray, rng) -> np.ndarray:
    """The global indices of ``min(k, |G'|)`` active nodes chosen by ``strategy``."""
    nodes = graph.active_nodes()
    k = min(int(k), len(nodes))
    if strategy == "full-trips":
        return nodes[np.lexsort((rank[nodes], -graph.n_full[nodes]))[:k]]
    if strategy == "top-weight":
        return nodes[np.lexsort((rank[nodes], -graph.weight[nodes]))[:k]]
    if strategy == "random":
        return np.sort(rng.choice(nodes, size=k, replace=False))
    if strategy == "weight-degree":
        return graph.top_ratio(k, rank)
    raise registry.UnknownNameError(f"unknown selection strategy {strategy!r}; valid: {', '.join(SELECTORS)}")


def make_subgraph_solver(name: str, **options) -> Callable:
    """Build a registered subgraph solver by name (availability checked)."""
    spec = registry.get_subgraph_solver(name)
    avail = spec.availability()
    if not avail:
        raise RuntimeError(f"subgraph solver {name!r} is unavailable: {avail.reason}")
    return spec.load()(**options)


#: Largest list or dict of solver info kept per subgraph (``physical_qubits`` of a 54-qubit device fits).
INFO_MAX_ITEMS = 64


def _json_ready(v, depth: int = 0) -> bool:
    """Whether a solver info value goes into the round log as it is: ``None``, a bool, int, finite
    or not float, a str, or a list / str-keyed dict of at most :data:`INFO_MAX_ITEMS` such values
    (nested at most twice: ``attempts`` is a list of small dicts). Arrays and objects are left out."""
    if v is None or isinstance(v, (bool, int, float, str)):
        return True
    if depth >= 2 or not isinstance(v, (list, tuple, dict)) or len(v) > INFO_MAX_ITEMS:
        return False
    if isinstance(v, dict):
        return all(isinstance(k, str) and _json_ready(x, depth + 1) for k, x in v.items())
    return all(_json_ready(x, depth + 1) for x in v)


def _check_k(k) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k: expected a whole number >= 1 (subgraph size), got {k!r}")
    return int(k)


def dnc_mwis(
    graph,
    *,
    k: int = 20,
    select: str = "full-trips",
    solver: str | Callable = "exact-clique",
    seed: int = 0,
    solver_options: dict | None = None,
) -> tuple[np.ndarray, dict]:
    """Algorithm 1 on ``graph`` (a ConflictGraph, consumed, or a CyclePool).

    Returns
    -------
    picks : ndarray
        Global node indices of I, in the order added (independent).
    info : dict
        ``subgraphs``: one entry per iteration with ``size``, ``edges``,
        ``chosen``, ``weight``, ``removed``, ``dropped``, ``seconds`` and the
        solver's own info (``fraction_independent``, ...); and totals.
    """
    k = _check_k(k)
    if select not in SELECTORS:
        raise registry.UnknownNameError(f"unknown selection strategy {select!r}; valid: {', '.join(SELECTORS)}")
    if isinstance(graph, CyclePool):
        graph = ConflictGraph(graph)
    if not isinstance(graph, ConflictGraph):
        raise TypeError(f"dnc_mwis: expected a ConflictGraph or CyclePool, got {type(graph).__name__}")
    name = solver if isinstance(solver, str) else getattr(solver, "__name__", "callable")
    solve = make_subgraph_solver(solver, **(solver_options or {})) if isinstance(solver, str) else solver
    rank = tie_rank(graph.n_nodes, seed)
    ss = np.random.SeedSequence(int(seed))
    select_rng = np.random.default_rng(ss.spawn(1)[0])
    solver_ss = ss.spawn(1)[0]
    picks: list[int] = []
    log: list[dict] = []
    it = 0
    while graph.n_active:
        t0 = time.perf_counter()
        nodes = select_subgraph(graph, k, select, rank, select_rng)
        sub = graph.subgraph(nodes)
        t1 = time.perf_counter()
        sol = solve(sub, np.random.default_rng(solver_ss.spawn(1)[0]))
        t2 = time.perf_counter()
        if not isinstance(sol, SubgraphSolution):
            raise TypeError(f"subgraph solver {name!r}: expected a SubgraphSolution, got {type(sol).__name__}")
        local = np.unique(np.asarray(sol.nodes, dtype=np.int64))
        if local.size and (local[0] < 0 or local[-1] >= sub.k):
            raise RuntimeError(f"subgraph solver {name!r}: node index out of range 0..{sub.k - 1}")
        mask = np.zeros(sub.k, dtype=bool)
        mask[local] = True
        if not sub.is_independent(mask):
            raise RuntimeError(f"subgraph solver {name!r} returned a set that is not independent")
        chosen = sub.nodes[local]
        if chosen.size:
            removed = graph.remove_with_neighbours(chosen)
            dropped = 0
        else:
            removed = graph.remove(nodes)
            dropped = len(nodes)
        picks.extend(chosen.tolist())
        entry = {
            "iteration": it,
            "size": int(sub.k),
            "edges": int(len(sub.edges)),
            "chosen": int(len(chosen)),
            "weight": int(sub.weights[local].sum()),
            "removed": int(len(removed)),
            "dropped": dropped,
            "remaining": int(graph.n_active),
            "select_seconds": t1 - t0,
            "solve_seconds": t2 - t1,
            "seconds": time.perf_counter() - t0,
        }
        entry.update({f"solver_{key}": v for key, v in sol.info.items() if _json_ready(v)})
        log.append(entry)
        it += 1
    picks_a = np.asarray(picks, dtype=np.int64)
    return picks_a, {
        "subgraphs": log,
        "iterations": it,
        "weight": int(graph.weight[picks_a].sum()) if picks else 0,
        "k": k,
        "select": select,
        "solver": name,
    }
