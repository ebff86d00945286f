"""The fast simulator against qiskit-aer and a slow numpy reference; sampling; seeds."""

import numpy as np
import pytest
from scipy import stats

from rsbench.formulations import qubo
from rsbench.formulations.subgraph import Subgraph
from rsbench.solvers import qaoa_qiskit, qaoa_sim
from tests.oracles.qaoa_ref import random_ising, reference_state


def tvd(p, q):
    return 0.5 * np.abs(np.asarray(p) - np.asarray(q)).sum()


@pytest.mark.parametrize("n,p", [(1, 1), (3, 2), (8, 1), (11, 3), (12, 2)])
def test_probabilities_match_aer(n, p):
    rng = np.random.default_rng(n * 10 + p)
    m = random_ising(rng, n)
    g, b = rng.normal(size=p), rng.normal(size=p)
    ours = qaoa_sim.probabilities(qaoa_sim.simulate(m, g, b))
    aer = qaoa_qiskit.aer_probabilities(m, g, b)
    assert tvd(ours, aer) <= 1e-9


@pytest.mark.parametrize(
    "n", [2, 5, 9, 10, 11, 15, 16, 18, pytest.param(21, marks=pytest.mark.slow), pytest.param(25, marks=pytest.mark.slow)]
)
def test_state_matches_reference_including_phase(n):
    """Crosses the block (10 qubits), super-block (15) and 5-qubit high-pass boundaries (20, 25),
    the tiny-block path (n < 6) and the parallel kernels (n >= 18)."""
    rng = np.random.default_rng(n)
    m = random_ising(rng, n, p=0.25 if n > 16 else 0.4)
    g, b = rng.normal(size=2), rng.normal(size=2)
    ours = qaoa_sim.simulate(m, g, b)
    ref = reference_state(m, g, b)
    assert np.max(np.abs(ours - ref)) < 1e-10


def test_mwis_hamiltonian_matches_aer_and_key_order():
    """The paper's H on an asymmetric subgraph: Aer's count keys parse to our indices."""
    sub = Subgraph(np.array([9, 1, 4, 7, 2]), np.array([[0, 1], [1, 2], [2, 3], [0, 4]]))
    m = qubo.ising(sub).scaled(1 / qubo.ising(sub).scale)
    g, b = [0.7], [-0.4]
    ours = qaoa_sim.probabilities(qaoa_sim.simulate(m, g, b))
    assert tvd(ours, qaoa_qiskit.aer_probabilities(m, g, b)) <= 1e-9
    assert not np.allclose(ours, ours[[int(f"{i:05b}"[::-1], 2) for i in range(32)]])  # order matters
    shots = 20000
    counts = qaoa_qiskit.counts_to_array(qaoa_qiskit.aer_counts(m, g, b, shots, seed=5), 5)
    mine = qaoa_sim.sample_counts(ours, shots, np.random.default_rng(5))
    keep = ours * shots >= 5  # chi-square on cells with enough expected counts, the rest pooled
    pooled = ours[~keep].sum() * shots >= 5
    for obs in (counts, mine):
        f_obs, f_exp = obs[keep].astype(float), ours[keep] * shots
        if pooled:
            f_obs, f_exp = np.append(f_obs, obs[~keep].sum()), np.append(f_exp, ours[~keep].sum() * shots)
        f_exp *= f_obs.sum() / f_exp.sum()  # drop the unpooled remainder's share
        assert stats.chisquare(f_obs, f_exp).pvalue > 1e-4
        assert tvd(obs / shots, ours) < 0.05


def test_sampling_is_seeded_and_unbiased():
    probs = np.array([0.1, 0.0, 0.6, 0.3])
    a = qaoa_sim.sample(probs, 5000, np.random.default_rng(11))
    b = qaoa_sim.sample(probs, 5000, np.random.default_rng(11))
    c = qaoa_sim.sample(probs, 5000, np.random.default_rng(12))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    h = np.bincount(a, minlength=4) / 5000
    assert h[1] == 0 and np.max(np.abs(h - probs)) < 0.03
    with pytest.raises(ValueError, match="shots"):
        qaoa_sim.sample(probs, 0, np.random.default_rng(0))


@pytest.mark.parametrize("n", [1, 4, 10, 13])
def test_split_tables_rebuild_the_diagonal(n):
    rng = np.random.default_rng(100 + n)
    m = random_ising(rng, n, p=0.5)
    e_lo, e_hi, F = qaoa_sim.split_tables(m)
    lb = min(n, 10)
    b = np.arange(2**n)
    lo, hi = b & (2**lb - 1), b >> lb
    z = 1.0 - 2.0 * ((lo[:, None] >> np.arange(lb)[None, :]) & 1)
    rebuilt = e_lo[lo] + e_hi[hi] + np.sum(F[hi] * z, axis=1)
    assert np.allclose(rebuilt, qubo.diagonal(m), atol=1e-12)


@pytest.mark.parametrize("size", [3, 64, 4096, 2**14, 2**19])
def test_sampler_equals_cumsum_searchsorted(size):
    """The block sampler against the obvious inverse CDF on the same draws, spread and peaked."""
    rng = np.random.default_rng(size)
    for probs in (rng.random(size), np.where(np.arange(size) == size // 3, 1.0, 1e-12)):
        probs = probs / probs.sum()
        got = qaoa_sim.sample(probs, 3000, np.random.default_rng(1))
        cdf = np.cumsum(probs)
        want = np.minimum(np.searchsorted(cdf, np.random.default_rng(1).random(3000) * cdf[-1], side="right"), size - 1)
        assert np.array_equal(got, want)


def test_state_sample_and_thread_count_do_not_change_results():
    """Samples from the split state equal samples from its probabilities; one thread gives
    bit-for-bit the state and samples of two (the kernels split work, not arithmetic)."""
    import numba

    rng = np.random.default_rng(18)
    m = random_ising(rng, 18, p=0.3)
    g, b = rng.normal(size=3), rng.normal(size=3)
    st = qaoa_sim.evolve(m, g, b)
    s2 = st.sample(5000, np.random.default_rng(3))
    assert np.array_equal(s2, qaoa_sim.sample(st.probabilities(), 5000, np.random.default_rng(3)))
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        st1 = qaoa_sim.evolve(m, g, b)
        s1 = st1.sample(5000, np.random.default_rng(3))
    finally:
        numba.set_num_threads(before)
    assert np.array_equal(st1.re, st.re) and np.array_equal(st1.im, st.im)
    assert np.array_equal(s1, s2)


def test_angles_validated():
    m = random_ising(np.random.default_rng(0), 3)
    with pytest.raises(ValueError, match="gammas, betas"):
        qaoa_sim.simulate(m, [0.1, 0.2], [0.1])
    with pytest.raises(TypeError, match="Ising"):
        qaoa_sim.simulate("x", [0.1], [0.1])


@pytest.mark.slow
def test_26_qubits_fits_stays_normalised_and_samples():
    rng = np.random.default_rng(26)
    n = 26
    sub = Subgraph(rng.integers(1, 100, n), np.array([(i, (i + 1) % n) for i in range(n - 1)] + [(0, n - 1)]))
    m = qubo.ising(sub)
    m = m.scaled(1 / m.scale)
    st = qaoa_sim.evolve(m, [0.3, 0.5], [-0.4, -0.2])
    pr = st.probabilities()
    assert abs(pr.sum() - 1) < 1e-9
    s = qaoa_sim.sample(pr, 1000, np.random.default_rng(0))
    assert s.min() >= 0 and s.max() < 2**n
