"""QAOA angles (analytic p=1, linear ramp, COBYLA), batch pruning, and the subgraph solvers."""

import numpy as np
import pytest

from rsbench.formulations import qubo
from rsbench.formulations.subgraph import Subgraph
from rsbench.solvers import prune_batch, qaoa, qaoa_sim
from rsbench.solvers.pruning import prune_to_independent
from rsbench.solvers.registry import get_subgraph_solver


def random_ising(rng, n, p=0.5, fields=True):
    pairs = np.array([(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < p], dtype=np.int64)
    pairs = pairs.reshape(-1, 2)
    h = rng.normal(size=n) if fields else np.zeros(n)
    return qubo.Ising(h, pairs, rng.normal(size=len(pairs)), rng.normal())


def random_subgraph(rng, k, p=0.35, low=1, high=3000):
    edges = [(i, j) for i in range(k) for j in range(i + 1, k) if rng.random() < p]
    return Subgraph(rng.integers(low, high, k), np.array(edges, dtype=np.int64).reshape(-1, 2))


@pytest.mark.parametrize("seed,n,fields", [(0, 1, True), (1, 2, True), (2, 5, True), (3, 7, False), (4, 8, True), (5, 9, True)])
def test_analytic_p1_matches_statevector(seed, n, fields):
    rng = np.random.default_rng(seed)
    m = random_ising(rng, n, fields=fields)
    for g, b in rng.normal(scale=1.5, size=(4, 2)):
        exact = qaoa_sim.expectation(m, qaoa_sim.simulate(m, [g], [b]))
        assert qaoa.p1_expectation(m, g, b) == pytest.approx(exact, abs=1e-10)


def test_analytic_p1_matches_statevector_on_mwis_hamiltonian():
    sub = random_subgraph(np.random.default_rng(9), 8)
    m = qubo.ising(sub)
    for g, b in [(0.01, 0.3), (0.003, -0.7), (0.2, 1.1)]:
        exact = qaoa_sim.expectation(m, qaoa_sim.simulate(m, [g], [b]))
        assert qaoa.p1_expectation(m, g, b) == pytest.approx(exact, rel=1e-10, abs=1e-8)


def test_train_p1_beats_grid_and_is_consistent():
    rng = np.random.default_rng(4)
    sub = random_subgraph(rng, 8)
    m = qubo.ising(sub)
    a = qaoa.train_p1(m)
    sv = qaoa_sim.expectation(m, qaoa_sim.simulate(m, a["gammas"], a["betas"]))
    assert a["energy"] == pytest.approx(sv, rel=1e-9)
    assert a["energy"] < m.offset  # better than |+>, so the signs are right
    s = m.scale
    coarse = min(
        qaoa.p1_expectation(m, gn / s, b) for gn in np.linspace(0.05, np.pi, 25) for b in np.linspace(-1.5, 1.5, 25)
    )
    assert a["energy"] <= coarse + 1e-9


def test_linear_ramp_sign_lowers_energy():
    sub = random_subgraph(np.random.default_rng(2), 8)
    m = qubo.ising(sub)
    r = qaoa.linear_ramp(m, p=5, deltas=(0.3, 0.6))
    assert len(r["gammas"]) == 5 and np.all(r["betas"] < 0) and np.all(np.diff(r["gamma_norm"]) > 0)
    e = qaoa_sim.expectation(m, qaoa_sim.simulate(m, r["gammas"], r["betas"]))
    flipped = qaoa_sim.expectation(m, qaoa_sim.simulate(m, r["gammas"], -r["betas"]))
    assert e < m.offset < flipped


def test_cobyla_does_not_get_worse():
    sub = random_subgraph(np.random.default_rng(6), 7)
    m = qubo.ising(sub)
    r = qaoa.linear_ramp(m, p=2)
    start = qaoa_sim.expectation(m, qaoa_sim.simulate(m, r["gammas"], r["betas"]))
    o = qaoa.optimise_angles(m, r["gammas"], r["betas"], maxiter=60)
    assert o["energy"] <= start + 1e-12
    assert o["energy"] == pytest.approx(qaoa_sim.expectation(m, qaoa_sim.simulate(m, o["gammas"], o["betas"])))


@pytest.mark.parametrize("seed,k,low,high", [(0, 6, 1, 5), (1, 12, -3, 6), (2, 20, 1, 4000), (3, 16, 1, 3)])
def test_batch_pruning_equals_reference(seed, k, low, high):
    rng = np.random.default_rng(seed)
    sub = random_subgraph(rng, k, p=0.4, low=low, high=high)  # small weight ranges give ratio ties
    masks = rng.integers(0, 2**k, 300)
    pruned, indep = prune_batch.prune_masks(sub, masks)
    for m, p_, ind in zip(masks, pruned, indep):
        sel = np.array([(m >> i) & 1 for i in range(k)], dtype=bool)
        ref = prune_to_independent(sub, sel)
        assert prune_batch.masks_to_nodes(p_, k).tolist() == ref.tolist()
        assert ind == sub.is_independent(sel)
        assert sub.is_independent(np.isin(np.arange(k), ref))


def test_solve_samples_uses_bit0_selected_and_counts_independent():
    sub = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    # states: 0b000 selects all (dependent), 0b010 selects {0, 2}, 0b101 selects {1}
    nodes, info = qaoa.solve_samples(sub, np.array([0b000, 0b010, 0b010, 0b101]))
    assert nodes.tolist() == [0, 2] and info["best_weight"] == 6
    assert info["fraction_independent"] == 0.75


@pytest.mark.parametrize("make", [qaoa.make_qaoa_p1, qaoa.make_qaoa_p5])
def test_solver_returns_independent_set_with_info_and_is_seeded(make):
    sub = random_subgraph(np.random.default_rng(8), 10)
    solver = make(shots=2000)
    a = solver(sub, np.random.default_rng(3))
    b = solver(sub, np.random.default_rng(3))
    assert np.array_equal(a.nodes, b.nodes) and a.info["fraction_independent"] == b.info["fraction_independent"]
    mask = np.isin(np.arange(sub.k), a.nodes)
    assert sub.is_independent(mask)
    info = a.info
    assert info["shots"] == 2000 and 0 <= info["fraction_independent"] <= 1
    assert 0 < info["p_optimum"] <= 1
    d = qubo.diagonal(sub)
    assert info["optimum_weight"] == -d.min() and info["best_weight"] <= info["optimum_weight"]
    assert info["best_weight"] == sub.weight_of(a.nodes)
    for key in ("gammas", "betas", "seconds", "lam"):
        assert key in info


def test_p_optimum_is_exact_statevector_mass():
    sub = random_subgraph(np.random.default_rng(5), 6)
    sol = qaoa.make_qaoa_p1(shots=100)(sub, np.random.default_rng(0))
    m = qubo.ising(sub)
    probs = qaoa_sim.probabilities(qaoa_sim.simulate(m, sol.info["gammas"], sol.info["betas"]))
    d = qubo.diagonal(sub)
    assert sol.info["p_optimum"] == pytest.approx(probs[d == d.min()].sum())


def test_registry_names_resolve_and_options_validated():
    sub = random_subgraph(np.random.default_rng(1), 5)
    for name in ("qaoa-p1", "qaoa-p5"):
        solver = get_subgraph_solver(name).load()(shots=50)
        assert sub.is_independent(np.isin(np.arange(5), solver(sub, np.random.default_rng(0)).nodes))
    assert qaoa.make_qaoa_p5(angles="cobyla", cobyla_maxiter=20, shots=50)(sub, np.random.default_rng(0)).nodes.size
    with pytest.raises(ValueError, match="analytic"):
        qaoa.make_qaoa_p1(p=2)
    with pytest.raises(ValueError, match="shots"):
        qaoa.make_qaoa_p5(shots=0)
    with pytest.raises(ValueError, match="max_qubits"):
        qaoa.make_qaoa_p1(max_qubits=3)(sub, np.random.default_rng(0))
    empty = Subgraph(np.zeros(0, dtype=np.int64), np.zeros((0, 2)))
    assert qaoa.make_qaoa_p1()(empty, np.random.default_rng(0)).nodes.size == 0


# ------------------------------------------------------------------ levers: targets, transfer, options


def cvar_reference(probs, energies, alpha):
    """Mean of the lowest alpha of the mass, written out: walk the states in energy order."""
    left, tot = alpha, 0.0
    for b in sorted(range(len(energies)), key=lambda b: energies[b]):
        take = min(probs[b], left)
        tot += take * energies[b]
        left -= take
        if left <= 1e-15:
            break
    return tot / alpha


@pytest.mark.parametrize("alpha", [0.01, 0.1, 0.5, 1.0])
def test_cvar_target_equals_plain_reference(alpha):
    sub = random_subgraph(np.random.default_rng(11), 7)
    m = qubo.ising(sub)
    probs = qaoa_sim.evolve(m, [0.3 / m.scale], [-0.4]).probabilities()
    target = qaoa.Target(sub, m, "cvar", alpha=alpha)
    d = qubo.diagonal(m) / m.scale
    assert target(probs) == pytest.approx(cvar_reference(probs, d, alpha), rel=1e-12)
    if alpha == 1.0:
        assert target(probs) == pytest.approx(float(probs @ d))


def test_best_target_is_expected_best_of_pruned_weights():
    from rsbench.solvers.sampling import expected_best_of

    sub = random_subgraph(np.random.default_rng(12), 8)
    m = qubo.ising(sub)
    # W[b] written out with the plain pruning reference
    W = np.array([sub.weight_of(prune_to_independent(sub, qubo.bits_to_nodes(b, sub.k))) for b in range(2**sub.k)])
    assert qaoa.final_weights(sub).tolist() == W.tolist()
    probs = qaoa_sim.evolve(m, [0.2 / m.scale], [-0.5]).probabilities()
    for n in (1, 7, 100):
        t = qaoa.Target(sub, m, "best", best_of=n)
        assert -t(probs) == pytest.approx(expected_best_of(W, probs, n) / W.max(), rel=1e-9)


@pytest.mark.parametrize("objective", ["cvar", "best"])
def test_trained_objective_improves_its_target(objective):
    sub = random_subgraph(np.random.default_rng(13), 9)
    sol = qaoa.make_qaoa_p5(objective=objective, shots=500, train_maxiter=40)(sub, np.random.default_rng(0))
    assert sol.info["objective"] == objective
    assert sol.info["train_objective"] <= sol.info["start_objective"]
    assert sub.is_independent(np.isin(np.arange(sub.k), sol.nodes))
    with pytest.raises(ValueError, match="train_max_k"):
        qaoa.make_qaoa_p1(objective=objective, train_max_k=5)(sub, np.random.default_rng(0))


def test_transfer_trains_once_and_reports_its_set_and_time():
    opts = dict(objective="cvar", angles="transfer", transfer_k=6, transfer_count=2, train_maxiter=20, shots=200)
    solver = qaoa.make_qaoa_p1(**opts)
    sub = random_subgraph(np.random.default_rng(14), 8)
    a = solver(sub, np.random.default_rng(0))
    b = qaoa.make_qaoa_p1(**opts)(random_subgraph(np.random.default_rng(15), 9), np.random.default_rng(0))
    assert "k=6" in a.info["transfer_set"] and a.info["transfer_seconds"] > 0
    assert b.info["transfer_cached"] and b.info["transfer_seconds"] == a.info["transfer_seconds"]
    # the same normalised angles on both subgraphs
    assert a.info["gamma_norm"] == b.info["gamma_norm"] and a.info["betas"] == b.info["betas"]
    assert a.info["gammas"][0] == pytest.approx(a.info["gamma_norm"][0] / a.info["scale"])


def test_lam_factor_and_completion_and_unknown_options():
    sub = random_subgraph(np.random.default_rng(16), 8)
    maxw = int(sub.weights.max())
    sol = qaoa.make_qaoa_p1(lam_factor=1.5, shots=200)(sub, np.random.default_rng(0))
    assert sol.info["lam"] == pytest.approx(1.5 * maxw)
    plain = qaoa.make_qaoa_p5(shots=300)(sub, np.random.default_rng(1))
    done = qaoa.make_qaoa_p5(shots=300, complete="greedy")(sub, np.random.default_rng(1))
    assert done.info["mean_weight"] >= plain.info["mean_weight"] and done.info["complete"] == "greedy"
    with pytest.raises(ValueError, match="valid: p, angles, objective"):
        qaoa.make_qaoa_p1(shot=5)
    with pytest.raises(ValueError, match="lam, lam_factor"):
        qaoa.make_qaoa_p1(lam=3, lam_factor=2)
    with pytest.raises(ValueError, match="objective"):
        qaoa.make_qaoa_p1(objective="p_opt")
    with pytest.raises(ValueError, match="alpha"):
        qaoa.make_qaoa_p1(objective="cvar", alpha=0)


def test_solve_samples_completes_basis_states():
    path = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    # 0b011 selects only node 2; completion adds node 0
    nodes, info = qaoa.solve_samples(path, np.array([0b011]), complete="greedy", rng=np.random.default_rng(0))
    assert nodes.tolist() == [0, 2] and info["complete"] == "greedy"
    assert qaoa.solve_samples(path, np.array([0b011]))[0].tolist() == [2]
