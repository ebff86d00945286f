"""Subgraph solvers of divide-and-conquer (SolveSubgraph of Algorithm 1).

Each factory ``make_x(**options)`` returns a solver ``solver(sub, rng) ->
SubgraphSolution`` that maps a :class:`~rsbench.formulations.subgraph.Subgraph`
to an independent set of its local nodes (see :mod:`rsbench.solvers.registry`).

- ``exact-clique``: a maximum-weight independent set of ``sub`` is a
  maximum-weight clique of its complement; networkx's ``max_weight_clique``
  finds it (branch and bound, integer weights).
- ``exact-ilp``: :math:`\\max \\sum_i w_i x_i` s.t. :math:`x_i + x_j \\le 1`
  for every edge, :math:`x \\in \\{0, 1\\}^k`, solved by HiGHS
  (:func:`solve_mwis_highs`).
- ``random``: ``shots`` (10,000) uniformly random node sets (each node in
  with probability 1/2), each pruned to an independent set by the paper's
  procedure (:func:`rsbench.solvers.pruning.prune_to_independent`, here in a
  batch version checked against it), optionally completed
  (``complete="greedy"``), the heaviest kept (:mod:`rsbench.solvers.sampling`).

Nodes with :math:`w \\le 0` never raise the weight of an independent set, so
the exact solvers leave them out (a zero-weight node could be added without
changing the optimum; the solution returned is the optimum over the positive
nodes, and is empty when no node is positive). ``max_weight_clique`` also
needs integer weights: Subgraph weights are integers by construction.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import networkx as nx
import numpy as np

from ..formulations.subgraph import Subgraph, SubgraphSolution
from ._highs import new_highs
from .sampling import COMPLETIONS, DEFAULT_SHOTS, MAX_SHOTS, SamplingSolver, build_options, check_whole

__all__ = [
    "make_exact_clique",
    "make_exact_ilp",
    "make_random",
    "RandomOptions",
    "RandomSolver",
    "exact_clique_mwis",
    "solve_mwis_highs",
    "dnc_subgraphs",
]


def _no_options(name: str, options: dict) -> None:
    if options:
        raise ValueError(f"subgraph solver {name!r}: unknown options {sorted(options)}; it takes none")


# --------------------------------------------------------------------------- exact-clique
def exact_clique_mwis(sub: Subgraph) -> np.ndarray:
    """Optimal MWIS of ``sub`` (local indices, ascending) via the complement.

    Examples
    --------
    A path 0 - 1 - 2 with weights 3, 4, 3: {0, 2} (weight 6) beats {1}.

    >>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    >>> exact_clique_mwis(g).tolist()
    [0, 2]
    """
    pos = np.flatnonzero(sub.weights > 0)
    if not pos.size:
        return np.zeros(0, dtype=np.int64)
    adj = sub.adjacency[np.ix_(pos, pos)]
    comp = nx.Graph()
    for q, p in enumerate(pos.tolist()):
        comp.add_node(q, weight=int(sub.weights[p]))
    a, b = np.nonzero(np.triu(~adj, 1))
    comp.add_edges_from(zip(a.tolist(), b.tolist()))
    clique, _ = nx.max_weight_clique(comp, weight="weight")
    return np.sort(pos[np.asarray(clique, dtype=np.int64)])


def make_exact_clique(**options):
    """Factory of the ``exact-clique`` solver (no options)."""
    _no_options("exact-clique", options)

    def solver(sub: Subgraph, rng=None) -> SubgraphSolution:
        t0 = time.perf_counter()
        nodes = exact_clique_mwis(sub)
        return SubgraphSolution(nodes, {"seconds": time.perf_counter() - t0, "optimal": True})

    return solver


# --------------------------------------------------------------------------- exact-ilp
def make_exact_ilp(*, time_limit: float | None = None, **options):
    """Factory of the ``exact-ilp`` solver; ``time_limit`` seconds per subgraph.

    The model is :func:`solve_mwis_highs`
    (edge formulation in highspy); with a time limit the incumbent may not be
    optimal.
    """
    _no_options("exact-ilp", options)
    if time_limit is not None and not time_limit > 0:
        raise ValueError(f"exact-ilp: time_limit: expected seconds > 0, got {time_limit!r}")

    def solver(sub: Subgraph, rng=None) -> SubgraphSolution:
        t0 = time.perf_counter()
        nodes = np.sort(np.asarray(solve_mwis_highs(sub, time_limit), dtype=np.int64))
        return SubgraphSolution(nodes, {"seconds": time.perf_counter() - t0})

    return solver


# --------------------------------------------------------------------------- random
@dataclass(frozen=True)
class RandomOptions:
    """Options of the ``random`` solver.

    Parameters
    ----------
    shots : int
        Uniformly random node sets per subgraph (each node in with probability 1/2).
    complete : {"none", "greedy"}
        ``"greedy"`` extends each pruned set to a maximal one
        (:mod:`rsbench.solvers.sampling`).
    """

    shots: int = DEFAULT_SHOTS
    complete: str = "none"

    def __post_init__(self):
        check_whole("random: shots", self.shots, hi=MAX_SHOTS)
        if self.complete not in COMPLETIONS:
            raise ValueError(f"random: complete: expected one of {', '.join(COMPLETIONS)}, got {self.complete!r}")


class RandomSolver(SamplingSolver):
    """``shots`` uniform node sets, pruned (and completed), the heaviest kept; ties to the first drawn."""

    name = "random"
    ties = "first-drawn"

    def sample(self, sub: Subgraph, rng: np.random.Generator) -> tuple[np.ndarray, dict]:
        rows = rng.random((int(self.options.shots), sub.k)) < 0.5
        return rows.astype(np.int64) @ (np.int64(1) << np.arange(sub.k, dtype=np.int64)), {}


def make_random(options: RandomOptions | None = None, **overrides) -> RandomSolver:
    """Factory of the ``random`` solver; ``options`` (:class:`RandomOptions`) with keyword overrides.

    >>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    >>> make_random(shots=50)(g, np.random.default_rng(0)).nodes.tolist()
    [0, 2]
    """
    return RandomSolver(build_options(RandomOptions, options, overrides, "random"))


# --------------------------------------------------------------------------- test subgraphs
_POOLS: dict = {}


def dnc_subgraphs(k: int, count: int, *, seed: int = 0, preset: str = "paper-190", select: str = "full-trips",
                  max_seeds: int = 200) -> list[Subgraph]:
    """``count`` distinct subgraphs of ``k`` nodes as divide-and-conquer hands them to its solver.

    Runs Algorithm 1 (:func:`rsbench.solvers.dnc.dnc_mwis`, selection
    ``select``, the exact subgraph solver) on the first-round mode-1 pool of
    the generated ``preset`` (instance seed 0) with tie seeds ``seed``,
    ``seed + 1``, ... and records every subgraph of exactly ``k`` nodes it
    is handed, skipping node sets seen before, until ``count`` are found.
    The test and training sets of the QAOA levers (README "QAOA levers").
    """
    from ..formulations.conflict import ConflictGraph
    from .dnc import dnc_mwis

    k = check_whole("k", k)
    count = check_whole("count", count)
    if preset not in _POOLS:
        from ..formulations.enumerate import enumerate_cycles
        from ..instances.generator import generate

        inst = generate(preset, seed=0)
        _POOLS[preset] = enumerate_cycles(inst.timetable, inst.params, mode=1)
    pool = _POOLS[preset]
    out: list[Subgraph] = []
    seen: set[bytes] = set()

    def record(sub: Subgraph, rng=None) -> SubgraphSolution:
        key = np.sort(sub.nodes).tobytes()
        if sub.k == k and key not in seen and len(out) < count:
            seen.add(key)
            out.append(sub)
        return SubgraphSolution(exact_clique_mwis(sub))

    for s in range(int(seed), int(seed) + max_seeds):
        dnc_mwis(ConflictGraph(pool), k=k, select=select, solver=record, seed=s)
        if len(out) >= count:
            return out
    raise ValueError(f"dnc_subgraphs: only {len(out)} distinct subgraphs of k={k} in {max_seeds} seeds")


# --------------------------------------------------------------------------- MWIS by HiGHS
def solve_mwis_highs(subgraph: Subgraph, time_limit: float | None = None) -> np.ndarray:
    r"""Exact MWIS of a small graph by HiGHS: local indices of the chosen nodes.

    .. math:: \max \sum_i w_i x_i \quad\text{s.t.}\quad x_i + x_j \le 1
              \;\; \forall (i, j) \in E,\; x \in \{0,1\}^k.

    With ``time_limit`` the incumbent is returned when the limit is hit (it
    is independent but maybe not optimal). Nodes of weight <= 0 are never
    chosen. Raises RuntimeError when HiGHS fails.

    Examples
    --------
    >>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    >>> solve_mwis_highs(g).tolist()
    [0, 2]
    """
    import highspy

    if not isinstance(subgraph, Subgraph):
        raise TypeError(f"subgraph: expected a Subgraph, got {type(subgraph).__name__}")
    if time_limit is not None and not (time_limit > 0):
        raise ValueError(f"time_limit: expected seconds > 0 or None, got {time_limit!r}")
    k = subgraph.k
    w = subgraph.weights
    if k == 0:
        return np.zeros(0, dtype=np.int64)
    e = subgraph.edges
    m = len(e)
    # CSC of the edge-by-node matrix: column i has the rows of the edges at i
    rows = np.concatenate([np.arange(m), np.arange(m)])
    cols = np.concatenate([e[:, 0], e[:, 1]]) if m else np.zeros(0, dtype=np.int64)
    order = np.lexsort((rows, cols))
    counts = np.bincount(cols, minlength=k)
    start = np.zeros(k + 1, dtype=np.int32)
    np.cumsum(counts, out=start[1:])
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = k, m
    lp.col_cost_ = w.astype(np.float64)
    lp.col_lower_ = np.zeros(k)
    lp.col_upper_ = (w > 0).astype(np.float64)
    lp.row_lower_ = np.full(m, -highspy.kHighsInf)
    lp.row_upper_ = np.ones(m)
    lp.sense_ = highspy.ObjSense.kMaximize
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.num_col_, lp.a_matrix_.num_row_ = k, m
    lp.a_matrix_.start_ = start
    lp.a_matrix_.index_ = rows[order].astype(np.int32)
    lp.a_matrix_.value_ = np.ones(2 * m)
    lp.integrality_ = np.full(k, highspy.HighsVarType.kInteger)
    h = new_highs()
    h.setOptionValue("random_seed", 0)
    if time_limit is not None:
        h.setOptionValue("time_limit", float(time_limit))
    h.passModel(lp)
    h.run()
    name = h.getModelStatus().name
    if h.getInfo().primal_solution_status != 2:
        raise RuntimeError(f"HiGHS found no independent set ({name})")
    x = np.asarray(h.getSolution().col_value)
    chosen = np.flatnonzero(x > 0.5)
    mask = np.zeros(k, dtype=bool)
    mask[chosen] = True
    if not subgraph.is_independent(mask):  # HiGHS tolerances: should never happen
        raise RuntimeError("HiGHS returned a dependent set")
    return chosen.astype(np.int64)
