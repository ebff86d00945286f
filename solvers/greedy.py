"""Greedy maximum-weight independent set, the paper's Algorithm 2.

While the current graph :math:`G'` has nodes, pick

.. math::  v = \\arg\\max_{u \\in V(G')} \\frac{w_u}{\\deg_{G'}(u) + 1},

add it to :math:`I` and set :math:`G' \\gets G' \\setminus (\\{v\\} \\cup
N_{G'}(v))`. Degrees are exact in the current, shrinking graph, and the
argmax is found lazily by
:meth:`~rsbench.formulations.conflict.ConflictGraph.top_ratio` (degree lower
bounds from per-trip counts prune the candidates; the answer is exact).
Ties go to the node with the smaller *tie rank*, a permutation of the nodes
drawn from the seed (:func:`tie_rank`), so the same seed gives the same set.

Every node is eventually picked or removed, also nodes with
:math:`w \\le 0` (the algorithm as written; the paper assumes positive
weights). This keeps greedy a complete cover of what the pool can service.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..formulations.conflict import ConflictGraph
from ..formulations.pool import CyclePool
from .options import make_options
from .pipeline import LoopOptions, outer_loop, pipeline_result, run_clock

__all__ = ["tie_rank", "best_ratio_order", "greedy_mwis", "GreedyOptions", "run_greedy"]


def tie_rank(n: int, seed: int) -> np.ndarray:
    """Secondary key of node ``i`` for ties: ``rank[i]``, a seeded permutation.

    >>> tie_rank(4, 0).tolist() == tie_rank(4, 0).tolist()
    True
    """
    return np.random.default_rng(int(seed)).permutation(int(n)).astype(np.int64)


def best_ratio_order(nodes: np.ndarray, weights: np.ndarray, degrees: np.ndarray, rank: np.ndarray, k: int):
    r"""The ``k`` nodes with the largest ``w / (deg + 1)``, best first.

    ``weights`` and ``rank`` are indexed by global node, ``degrees`` is
    aligned with ``nodes``; ties go to the smaller ``rank``. The ratio is a
    float64: IEEE division is correctly rounded, so equal fractions give equal
    floats, and two different fractions with :math:`|w| \le 10^5`,
    :math:`\deg < 10^8` differ by a relative :math:`\ge 10^{-13}`, far above
    the rounding error, so this order equals the exact one (and the pick of
    :func:`greedy_mwis`, which compares in integers).
    """
    nodes = np.asarray(nodes, dtype=np.int64)
    ratio = weights[nodes] / (np.asarray(degrees, dtype=np.float64) + 1.0)
    order = np.lexsort((rank[nodes], -ratio))
    return nodes[order[:k]]


def greedy_mwis(graph, *, seed: int = 0, rank: np.ndarray | None = None) -> tuple[np.ndarray, dict]:
    """Algorithm 2 on ``graph`` (a ConflictGraph, consumed, or a CyclePool).

    Returns
    -------
    picks : ndarray
        Global node indices in the order picked (an independent set).
    info : dict
        ``picks`` count, ``weight`` of the set, ``seconds`` spent on degrees.
    """
    if isinstance(graph, CyclePool):
        graph = ConflictGraph(graph)
    if not isinstance(graph, ConflictGraph):
        raise TypeError(f"greedy_mwis: expected a ConflictGraph or CyclePool, got {type(graph).__name__}")
    if rank is None:
        rank = tie_rank(graph.n_nodes, seed)
    picks = []
    w = graph.weight
    while graph.n_active:
        v = int(graph.top_ratio(1, rank)[0])
        picks.append(v)
        graph.remove_with_neighbours([v])
    picks_a = np.asarray(picks, dtype=np.int64)
    return picks_a, {"picks": len(picks), "weight": int(w[picks_a].sum()) if picks else 0}


# --------------------------------------------------------------------------- the method
@dataclass(frozen=True)
class GreedyOptions(LoopOptions):
    """Options of the ``greedy`` method: the outer loop's (:class:`LoopOptions`), nothing more."""


def run_greedy(instance, *, seed: int = 0, options: GreedyOptions | None = None,
               enumerate_fn: Callable | None = None, **overrides):
    """Method ``greedy``: the outer loop with greedy MWIS (Algorithm 2) in every round.

    Round ``r`` breaks ties with seed ``seed + r``. ``enumerate_fn`` replaces
    the enumerator (tests pass a reference one); ``overrides`` are fields of
    :class:`GreedyOptions`.
    """
    opts = make_options(GreedyOptions, options, overrides)
    stop = run_clock("greedy", opts)
    t0, c0 = time.perf_counter(), time.process_time()

    def mwis(pool, r):
        picks, info = greedy_mwis(pool, seed=seed + r)
        return picks, {"picks": info["picks"]}

    plan, rounds = outer_loop(instance, mwis, seed=seed, options=opts, enumerate_fn=enumerate_fn, stop=stop)
    return pipeline_result(instance, "greedy", plan, rounds, t0, c0, {"seed": seed, **opts.to_dict()})
