"""Greedy (Algorithm 2) against a plain networkx implementation."""

import itertools
from fractions import Fraction

import networkx as nx
import numpy as np
import pytest

from rsbench.formulations.conflict import ConflictGraph
from rsbench.solvers.greedy import best_ratio_order, greedy_mwis, tie_rank
from tests.oracles.mwis_brute import random_pool


def reference_greedy(pool, seed):
    """Algorithm 2 verbatim on an explicit graph, exact fractions, seeded ties."""
    g = nx.Graph()
    g.add_nodes_from(range(len(pool)))
    trips = [set(pool.trips_of(i).tolist()) for i in range(len(pool))]
    g.add_edges_from((i, j) for i, j in itertools.combinations(range(len(pool)), 2) if trips[i] & trips[j])
    rank = tie_rank(len(pool), seed)
    picks = []
    while g.number_of_nodes():
        v = max(g.nodes, key=lambda u: (Fraction(int(pool.weight[u]), g.degree(u) + 1), -rank[u]))
        picks.append(v)
        g.remove_nodes_from([v, *g.neighbors(v)])
    return picks


@pytest.mark.parametrize("seed", range(8))
def test_greedy_equals_reference(seed):
    # weights of both signs (empty legs), many ties in degree
    pool = random_pool(20, 90, seed=seed, max_len=4, empty_frac=0.7)
    picks, info = greedy_mwis(pool, seed=seed)
    assert picks.tolist() == reference_greedy(pool, seed)
    assert info["weight"] == int(pool.weight[picks].sum())


@pytest.mark.parametrize("seed", range(5))
def test_top_ratio_equals_full_sort(seed):
    pool = random_pool(30, 300, seed=seed, max_len=6, empty_frac=0.2)
    g = ConflictGraph(pool)
    rank = tie_rank(len(pool), seed)
    rng = np.random.default_rng(seed)
    while g.n_active:
        for k in (1, 5, 40):
            ref = best_ratio_order(g.active_nodes(), g.weight, g.degrees(), rank, k)
            fresh = ConflictGraph(pool)
            fresh.remove(np.setdiff1d(np.arange(len(pool)), g.active_nodes()))
            assert fresh.top_ratio(k, rank).tolist() == ref.tolist()  # all degrees dirty
            assert g.top_ratio(k, rank).tolist() == ref.tolist()  # cached degrees
        g.remove_with_neighbours([int(rng.choice(g.active_nodes()))])


def test_same_seed_same_picks_and_input_check():
    pool = random_pool(25, 150, seed=2)
    assert greedy_mwis(pool, seed=3)[0].tolist() == greedy_mwis(pool, seed=3)[0].tolist()
    with pytest.raises(TypeError, match="ConflictGraph or CyclePool"):
        greedy_mwis([1, 2, 3])
