"""The implicit conflict graph against a networkx graph built from all pairs."""

import itertools

import networkx as nx
import numpy as np
import pytest

from rsbench.formulations.conflict import ConflictGraph
from tests.oracles.mwis_brute import random_pool


def reference_graph(pool) -> nx.Graph:
    """The obvious graph: every pair of cycles that share a trip."""
    g = nx.Graph()
    g.add_nodes_from(range(len(pool)))
    trips = [set(pool.trips_of(i).tolist()) for i in range(len(pool))]
    for i, j in itertools.combinations(range(len(pool)), 2):
        if trips[i] & trips[j]:
            g.add_edge(i, j)
    return g


@pytest.mark.parametrize("seed", range(6))
def test_degrees_neighbours_and_removals_match_reference(seed):
    rng = np.random.default_rng(seed)
    pool = random_pool(25, 120, seed=seed, max_len=5)
    ref = reference_graph(pool)
    g = ConflictGraph(pool)
    while g.n_active:
        nodes = g.active_nodes()
        assert nodes.tolist() == sorted(ref.nodes)
        assert g.degrees().tolist() == [ref.degree(i) for i in nodes]
        probe = int(rng.choice(nodes))
        assert g.neighbours(probe).tolist() == sorted(ref.neighbors(probe))
        assert g.degree(probe) == ref.degree(probe)
        pick = rng.choice(nodes, size=min(2, len(nodes)), replace=False)
        if rng.random() < 0.3:
            removed = g.remove(pick)
            expect = set(pick.tolist())
        else:
            removed = g.remove_with_neighbours(pick)
            expect = set(pick.tolist()).union(*(ref.neighbors(int(p)) for p in pick))
        assert set(removed.tolist()) == expect
        ref.remove_nodes_from(expect)


def test_subgraph_and_networkx_match_reference():
    pool = random_pool(20, 60, seed=3)
    ref = reference_graph(pool)
    nodes = np.array([5, 1, 17, 30, 2, 44, 59])
    sub = ConflictGraph(pool).subgraph(nodes)
    assert sub.nodes.tolist() == nodes.tolist()
    assert sub.weights.tolist() == pool.weight[nodes].tolist()
    got = {(int(nodes[a]), int(nodes[b])) for a, b in sub.edges}
    want = {tuple(sorted(e)) for e in ref.subgraph(nodes.tolist()).edges}
    assert {tuple(sorted(e)) for e in got} == want
    g = ConflictGraph(pool).to_networkx(nodes)
    assert sorted(g.nodes) == sorted(nodes.tolist())
    assert set(map(frozenset, g.edges)) == set(map(frozenset, ref.subgraph(nodes.tolist()).edges))
    assert all(isinstance(d["weight"], int) for _, d in g.nodes(data=True))


def test_identical_trip_sequences_share_degree():
    # two cycles with the same trips (mode 2: different empty legs) conflict
    g = ConflictGraph.from_trip_sets([[0, 1], [0, 1], [2], [1, 2]], [3, 3, 1, 2])
    assert g.degrees().tolist() == [2, 2, 1, 3]


def test_bad_input_is_rejected_with_a_message():
    g = ConflictGraph.from_trip_sets([[0], [0, 1]], [1, 1])
    with pytest.raises(ValueError, match="indices in 0..1"):
        g.degrees([5])
    g.remove([0])
    with pytest.raises(ValueError, match="not in the current graph"):
        g.remove_with_neighbours([0])
    with pytest.raises(TypeError, match="CyclePool"):
        ConflictGraph([[0]])
    assert g.is_independent([1])
