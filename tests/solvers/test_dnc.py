"""Divide-and-conquer (Algorithm 1) against exact MWIS and against greedy."""

import numpy as np
import pytest

from rsbench.formulations.conflict import ConflictGraph
from rsbench.formulations.subgraph import Subgraph, SubgraphSolution
from rsbench.solvers.dnc import SELECTORS, dnc_mwis
from rsbench.solvers.greedy import greedy_mwis
from rsbench.solvers.pruning import prune_to_independent
from rsbench.solvers.registry import UnknownNameError
from rsbench.solvers.prune_batch import prune_rows as prune_batch
from rsbench.solvers.subgraph import make_exact_clique, make_exact_ilp, make_random
from tests.oracles.mwis_brute import brute_mwis_subgraph, brute_packing, random_pool


def positive_pool(n_trips, n_cycles, seed):
    pool = random_pool(n_trips, n_cycles, seed=seed, max_len=4, empty_frac=0.3)
    keep = np.flatnonzero(pool.weight > 0)
    return pool.select(keep)


@pytest.mark.parametrize("solver", ["exact-clique", "exact-ilp"])
@pytest.mark.parametrize("seed", range(4))
def test_whole_graph_with_exact_solver_is_exact_mwis(solver, seed):
    pool = positive_pool(14, 16, seed)
    best, _ = brute_packing(pool)
    picks, info = dnc_mwis(pool, k=len(pool), solver=solver, seed=seed)
    assert ConflictGraph(pool).is_independent(picks)
    assert int(pool.weight[picks].sum()) == best
    assert info["iterations"] == 1


@pytest.mark.parametrize("seed", range(8))
def test_k1_weight_degree_equals_greedy(seed):
    pool = positive_pool(30, 200, seed)
    g_picks, _ = greedy_mwis(pool, seed=seed)
    d_picks, _ = dnc_mwis(pool, k=1, select="weight-degree", solver="exact-clique", seed=seed)
    assert d_picks.tolist() == g_picks.tolist()


def test_ties_follow_the_seed():
    # 6 disjoint-pair conflicts with identical weights: every choice is a tie
    pool_sets = [[t // 2] for t in range(12)]
    picks = {
        tuple(greedy_mwis(ConflictGraph.from_trip_sets(pool_sets, [5] * 12), seed=s)[0].tolist()) for s in range(20)
    }
    assert len(picks) > 1  # the seed decides the ties...
    a = greedy_mwis(ConflictGraph.from_trip_sets(pool_sets, [5] * 12), seed=7)[0]
    b = greedy_mwis(ConflictGraph.from_trip_sets(pool_sets, [5] * 12), seed=7)[0]
    assert a.tolist() == b.tolist()  # ...and the same seed decides them the same way


@pytest.mark.parametrize("select", SELECTORS)
@pytest.mark.parametrize("solver", ["exact-clique", "random"])
def test_every_strategy_gives_a_maximal_independent_set(select, solver):
    pool = positive_pool(30, 150, 5)
    opts = {"shots": 200} if solver == "random" else {}
    picks, info = dnc_mwis(pool, k=6, select=select, solver=solver, seed=1, solver_options=opts)
    g = ConflictGraph(pool)
    assert g.is_independent(picks)
    if solver == "exact-clique":  # exact on positive weights: nothing is left that could be added
        g.remove_with_neighbours(picks)
        assert g.n_active == 0
    again, _ = dnc_mwis(pool, k=6, select=select, solver=solver, seed=1, solver_options=opts)
    assert again.tolist() == picks.tolist()
    assert sum(e["chosen"] for e in info["subgraphs"]) == len(picks)


def test_full_trips_picks_the_longest_cycles_first():
    g = ConflictGraph.from_trip_sets([[0], [1, 2, 3], [4, 5], [6, 7, 8, 9]], [1, 1, 1, 1])
    _, info = dnc_mwis(g, k=2, select="full-trips", solver="exact-clique")
    first = info["subgraphs"][0]
    assert first["size"] == 2 and first["chosen"] == 2
    assert info["iterations"] == 2


def test_empty_solutions_drop_the_subgraph():
    g = ConflictGraph.from_trip_sets([[0], [1], [2]], [0, -3, 4])
    picks, info = dnc_mwis(g, k=2, select="top-weight", solver="exact-clique")
    assert picks.tolist() == [2]
    assert [e["dropped"] for e in info["subgraphs"]] == [0, 2]  # {2, 0} -> {2}; then {0, 1} dropped


def test_bad_options_name_the_valid_ones():
    pool = positive_pool(10, 10, 0)
    with pytest.raises(ValueError, match="k: expected a whole number >= 1"):
        dnc_mwis(pool, k=0)
    with pytest.raises(UnknownNameError, match="full-trips"):
        dnc_mwis(pool, select="best")
    with pytest.raises(UnknownNameError, match="exact-clique"):
        dnc_mwis(pool, solver="magic")
    with pytest.raises(ValueError, match="unknown options"):
        dnc_mwis(pool, solver="exact-clique", solver_options={"shots": 3})

    def bad(sub, rng):
        return SubgraphSolution(np.arange(sub.k))

    dense = ConflictGraph.from_trip_sets([[0], [0]], [1, 1])
    with pytest.raises(RuntimeError, match="not independent"):
        dnc_mwis(dense, k=2, solver=bad)


# --------------------------------------------------------------------------- subgraph solvers
def random_subgraph(k, p, seed, low=-5):
    rng = np.random.default_rng(seed)
    edges = [(i, j) for i in range(k) for j in range(i + 1, k) if rng.random() < p]
    return Subgraph(rng.integers(low, 50, k), np.array(edges, dtype=np.int64).reshape(-1, 2))


@pytest.mark.parametrize("seed", range(10))
def test_exact_solvers_match_brute_force(seed):
    sub = random_subgraph(12, 0.35, seed)
    best = brute_mwis_subgraph(sub.weights, sub.edges)
    for make in (make_exact_clique, make_exact_ilp):
        sol = make()(sub, None)
        mask = np.zeros(sub.k, bool)
        mask[sol.nodes] = True
        assert sub.is_independent(mask)
        assert sub.weight_of(sol.nodes) == best


@pytest.mark.parametrize("seed", range(10))
def test_batch_pruning_equals_the_reference(seed):
    sub = random_subgraph(15, 0.3, seed)
    masks = np.random.default_rng(seed).random((60, sub.k)) < 0.6
    pruned, ind = prune_batch(sub, masks)
    for r in range(len(masks)):
        ref = prune_to_independent(sub, masks[r])
        assert np.flatnonzero(pruned[r]).tolist() == ref.tolist()
        assert sub.is_independent(pruned[r])
        assert ind[r] == sub.is_independent(masks[r])


def test_pruning_hand_made_cases():
    # star: centre 0 (w=10) with leaves 1..3 (w=4): centre ratio 10/3 < 4/1, so the centre goes
    star = Subgraph(np.array([10, 4, 4, 4]), np.array([[0, 1], [0, 2], [0, 3]]))
    all4 = np.ones((1, 4), bool)
    assert np.flatnonzero(prune_batch(star, all4)[0][0]).tolist() == [1, 2, 3]
    # triangle with equal ratios: ties remove the lowest index first, then again
    tri = Subgraph(np.array([2, 2, 2]), np.array([[0, 1], [0, 2], [1, 2]]))
    assert np.flatnonzero(prune_batch(tri, np.ones((1, 3), bool))[0][0]).tolist() == [2]
    # an independent sample stays as it is
    path = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    out, ind = prune_batch(path, np.array([[True, False, True]]))
    assert out[0].tolist() == [True, False, True] and ind[0]


def test_random_solver_is_seeded_and_reports_fraction_independent():
    sub = random_subgraph(16, 0.3, 3, low=1)
    a = make_random(shots=500)(sub, np.random.default_rng(4))
    b = make_random(shots=500)(sub, np.random.default_rng(4))
    assert a.nodes.tolist() == b.nodes.tolist()
    assert 0.0 <= a.info["fraction_independent"] <= 1.0
    assert a.info["best_weight"] == sub.weight_of(a.nodes)
    assert sub.weight_of(a.nodes) <= brute_mwis_subgraph(sub.weights, sub.edges)
    with pytest.raises(ValueError, match="shots"):
        make_random(shots=0)
