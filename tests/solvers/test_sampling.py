"""Sampling solvers: completion (batch against the reference), finish(), best-of-m, options, and sa."""

import itertools

import numpy as np
import pytest

from rsbench.formulations import qubo
from rsbench.formulations.subgraph import Subgraph
from rsbench.solvers import prune_batch, sampling
from rsbench.solvers.pruning import complete_to_maximal, prune_to_independent
from rsbench.solvers.registry import availability, get_subgraph_solver
from rsbench.solvers.subgraph import exact_clique_mwis, make_random
from tests.oracles.mwis_brute import brute_mwis_subgraph


def random_subgraph(rng, k, p=0.35, low=1, high=3000):
    edges = [(i, j) for i in range(k) for j in range(i + 1, k) if rng.random() < p]
    return Subgraph(rng.integers(low, high, k), np.array(edges, dtype=np.int64).reshape(-1, 2))


def is_maximal_among_positive(sub, mask):
    """No positive-weight node outside the set is free of neighbours inside it (written out plainly)."""
    for i in range(sub.k):
        if not mask[i] and sub.weights[i] > 0 and not any(mask[j] and sub.adjacency[i, j] for j in range(sub.k)):
            return False
    return True


@pytest.mark.parametrize("seed,k,low,high", [(0, 6, 1, 4), (1, 12, -3, 6), (2, 20, 1, 4000), (3, 16, 1, 3), (4, 9, 2, 3)])
def test_batch_completion_equals_reference(seed, k, low, high):
    rng = np.random.default_rng(seed)
    sub = random_subgraph(rng, k, p=0.3, low=low, high=high)  # small weight ranges give ratio ties
    raw = rng.integers(0, 2**k, 200)
    pruned, _ = prune_batch.prune_masks(sub, raw)
    rank = rng.permutation(k)
    done = prune_batch.complete_masks(sub, pruned, rank)
    for p_, d in zip(pruned, done):
        ref = complete_to_maximal(sub, qubo.masks_to_nodes(p_, k), rank)
        assert qubo.masks_to_nodes(d, k).tolist() == ref.tolist()
        m = np.isin(np.arange(k), ref)
        assert sub.is_independent(m) and is_maximal_among_positive(sub, m)
        assert (int(p_) & ~int(d)) == 0  # completion only adds


def test_completion_ties_follow_the_rank_not_the_index():
    # a triangle of equal weights: every ratio ties, so the rank alone decides which node joins
    tri = Subgraph(np.array([5, 5, 5]), np.array([[0, 1], [0, 2], [1, 2]]))
    picks = {complete_to_maximal(tri, [], rank).tolist()[0] for rank in itertools.permutations(range(3))}
    assert picks == {0, 1, 2}  # every node wins under some rank
    for rank in itertools.permutations(range(3)):
        batch = prune_batch.complete_masks(tri, np.array([0]), np.array(rank))
        assert qubo.masks_to_nodes(batch[0], 3).tolist() == [int(np.argmin(rank))]


def test_completion_skips_nonpositive_and_rejects_dependent_sets():
    path = Subgraph(np.array([3, 0, -2, 4]), np.array([[0, 1], [2, 3]]))
    assert complete_to_maximal(path, [], np.arange(4)).tolist() == [0, 3]
    with pytest.raises(ValueError, match="independent"):
        prune_batch.complete_masks(path, np.array([0b0011]), np.arange(4))
    with pytest.raises(ValueError, match="rank"):
        prune_batch.complete_masks(path, np.array([0]), np.array([0, 0, 1, 2]))


def test_expected_best_of_matches_block_maxima():
    rng = np.random.default_rng(0)
    values = rng.integers(0, 50, 8)
    counts = rng.integers(1, 20, 8)
    pool = np.repeat(values, counts)
    m = 5
    exact = sampling.expected_best_of(values, counts, m)
    # every ordered m-tuple of draws, weighted: brute force on a tiny case
    small_v, small_c = np.array([1, 4, 9]), np.array([2, 1, 1])
    tot = small_c.sum()
    brute = sum(
        max(t) * np.prod([small_c[list(small_v).index(x)] / tot for x in t])
        for t in itertools.product(small_v, repeat=3)
    )
    assert sampling.expected_best_of(small_v, small_c, 3) == pytest.approx(brute)
    sim = rng.choice(pool, (20000, m)).max(axis=1).mean()
    assert exact == pytest.approx(sim, rel=0.02)


def test_finish_prunes_completes_and_breaks_ties():
    path = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    out = sampling.finish(path, np.array([0b111, 0b010, 0b010, 0b001]))
    assert out.nodes.tolist() == [0, 2] and out.best_weight == 6 and out.shots == 4
    info = out.info()
    assert info["fraction_independent"] == 0.75 and info["mean_weight"] == (6 + 4 + 4 + 3) / 4
    assert out.share_at_least(6) == 0.25
    done = sampling.finish(path, np.array([0b001]), complete="greedy", rng=np.random.default_rng(0))
    assert done.nodes.tolist() == [0, 2]
    with pytest.raises(ValueError, match="complete"):
        sampling.finish(path, np.array([1]), complete="all")
    # equal weights: first drawn against smallest mask
    two = Subgraph(np.array([5, 5]), np.array([[0, 1]]))
    assert sampling.finish(two, np.array([0b10, 0b01]), ties="first-drawn").nodes.tolist() == [1]
    assert sampling.finish(two, np.array([0b10, 0b01]), ties="smallest-mask").nodes.tolist() == [0]


def test_options_refuse_unknown_keys_with_the_valid_ones():
    with pytest.raises(ValueError, match="valid: shots, complete"):
        make_random(shot=5)
    with pytest.raises(ValueError, match="complete"):
        make_random(complete="yes")
    with pytest.raises(ValueError, match="shots"):
        make_random(shots=0)


@pytest.mark.parametrize("complete", ["none", "greedy"])
def test_random_completion_never_loses_and_is_seeded(complete):
    sub = random_subgraph(np.random.default_rng(3), 14)
    a = make_random(shots=300, complete=complete)(sub, np.random.default_rng(1))
    b = make_random(shots=300, complete=complete)(sub, np.random.default_rng(1))
    assert a.nodes.tolist() == b.nodes.tolist() and a.info["complete"] == complete
    none = make_random(shots=300)(sub, np.random.default_rng(1))
    assert a.info["mean_weight"] >= none.info["mean_weight"]
    assert sub.weight_of(a.nodes) <= brute_mwis_subgraph(sub.weights, sub.edges)


# ------------------------------------------------------------------------- sa

needs_sa = pytest.mark.skipif(not availability("sa"), reason="dwave-samplers not installed (pip install 'rsbench[anneal]')")


@needs_sa
def test_sa_bqm_energy_is_the_diagonal_and_spin_plus_is_selected():
    from rsbench.solvers.sa import to_bqm

    sub = random_subgraph(np.random.default_rng(5), 7, low=-20, high=60)
    m = qubo.ising(sub)
    bqm = to_bqm(m)
    d = qubo.diagonal(m)
    for b in range(2**sub.k):
        spins = {i: 1 - 2 * ((b >> i) & 1) for i in range(sub.k)}  # bit 0 -> z = +1
        assert bqm.energy(spins) == pytest.approx(d[b])
        # z = +1 is selected: on an independent set the energy is minus its weight
        sel = np.array([spins[i] == 1 for i in range(sub.k)])
        if sub.is_independent(sel):
            assert d[b] == -sub.weights[sel].sum()


@needs_sa
def test_sa_is_seeded_finds_optimum_and_reports_shots():
    from rsbench.solvers.sa import make_sa

    sub = random_subgraph(np.random.default_rng(6), 12)
    solver = get_subgraph_solver("sa").load()(num_reads=400, num_sweeps=20)
    a = solver(sub, np.random.default_rng(2))
    b = solver(sub, np.random.default_rng(2))
    assert a.nodes.tolist() == b.nodes.tolist() and a.info["sa_seed"] == b.info["sa_seed"]
    assert sub.is_independent(np.isin(np.arange(sub.k), a.nodes))
    assert a.info["shots"] == 400 and a.info["best_weight"] == sub.weight_of(a.nodes)
    assert sub.weight_of(a.nodes) == sub.weight_of(exact_clique_mwis(sub))
    with pytest.raises(ValueError, match="valid: num_reads"):
        make_sa(reads=4)
    with pytest.raises(ValueError, match="num_sweeps"):
        make_sa(num_sweeps=0)


@needs_sa
def test_sa_reads_are_pruned_by_the_papers_procedure():
    from rsbench.solvers.sa import make_sa

    sub = random_subgraph(np.random.default_rng(7), 10, p=0.5)
    # a tiny penalty makes dependent low-energy reads; each is pruned as the reference does
    sol, out = make_sa(num_reads=200, num_sweeps=10, lam=0.1).run(sub, np.random.default_rng(0))
    assert out.independent.mean() < 1.0
    for raw, fin in zip(out.masks, out.final):
        ref = prune_to_independent(sub, qubo.masks_to_nodes(raw, sub.k))
        assert qubo.masks_to_nodes(fin, sub.k).tolist() == ref.tolist()


def test_sa_unavailable_names_the_pip_command(monkeypatch):
    import builtins

    from rsbench.solvers import sa

    real = builtins.__import__

    def fake(name, *args, **kwargs):
        if name.startswith("dwave"):
            raise ImportError("no module named dwave")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake)
    av = sa.sa_availability()
    assert not av and "pip install" in av.reason and "anneal" in av.reason
