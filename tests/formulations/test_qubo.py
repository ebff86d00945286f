"""QUBO / Ising of a subgraph: energies, penalties, lambda, qiskit identities, qubit order."""

import itertools

import numpy as np
import pytest

from rsbench.formulations import qubo
from rsbench.formulations.pool import CyclePool
from rsbench.formulations.subgraph import Subgraph
from rsbench.instances.model import Network, Timetable, Trip


def random_subgraph(rng, k, p=0.4, low=1, high=60):
    edges = [(i, j) for i in range(k) for j in range(i + 1, k) if rng.random() < p]
    return Subgraph(rng.integers(low, high, k), np.array(edges, dtype=np.int64).reshape(-1, 2))


def brute_mwis(sub):
    """Heaviest independent set weight by enumerating every subset (slow, obvious)."""
    best = 0
    for r in range(sub.k + 1):
        for s in itertools.combinations(range(sub.k), r):
            x = np.zeros(sub.k, bool)
            x[list(s)] = True
            if sub.is_independent(x):
                best = max(best, sub.weight_of(list(s)))
    return best


def selection_of(b, k):
    """Selected mask of basis state b, written out independently of the module (bit 0 = selected)."""
    return np.array([((b >> i) & 1) == 0 for i in range(k)])


SUBGRAPHS = [(seed, k, low) for seed, k, low in [(0, 1, 1), (1, 4, 1), (2, 6, 1), (3, 8, 1), (4, 7, -20), (5, 8, -5)]]


@pytest.mark.parametrize("seed,k,low", SUBGRAPHS)
def test_energy_is_minus_weight_on_independent_and_penalised_otherwise(seed, k, low):
    rng = np.random.default_rng(seed)
    sub = random_subgraph(rng, k, low=low)
    m = qubo.ising(sub)
    d = qubo.diagonal(m)
    assert d.shape == (2**k,)
    for b in range(2**k):
        x = selection_of(b, k)
        w = int(sub.weights[x].sum())
        inside = int(np.sum(x[sub.edges[:, 0]] & x[sub.edges[:, 1]])) if sub.edges.size else 0
        assert d[b] == pytest.approx(m.energy_of_bits(b), abs=1e-9)
        assert d[b] == qubo.energy(sub, x)
        if inside == 0:
            assert d[b] == -w  # offset included: exactly -C(x)
        else:
            assert d[b] == -w + 4 * m.lam * inside
            assert d[b] > -w


@pytest.mark.parametrize("seed,k,low", SUBGRAPHS)
def test_default_lambda_ground_states_independent_and_optimal(seed, k, low):
    rng = np.random.default_rng(seed)
    sub = random_subgraph(rng, k, low=low)
    d = qubo.diagonal(sub)
    ground = np.flatnonzero(d == d.min())
    for b in ground:
        assert sub.is_independent(selection_of(b, k))
    assert -d.min() == brute_mwis(sub)


def test_default_lambda_is_papers_for_positive_weights_and_handles_nonpositive():
    assert qubo.default_lambda([1, 7, 3]) == 28  # max_i 4 w_i
    assert qubo.default_lambda([-9, 2]) == 36
    assert qubo.default_lambda([0]) == 1
    with pytest.raises(ValueError, match="lam"):
        qubo.ising(Subgraph(np.array([1]), np.zeros((0, 2))), lam=0)


def test_too_small_lambda_gives_dependent_ground_state():
    sub = Subgraph(np.array([10, 10]), np.array([[0, 1]]))
    d = qubo.diagonal(sub, lam=1.0)  # edge penalty 4 < 10
    b = int(np.argmin(d))
    assert b == 0 and not sub.is_independent(selection_of(b, 2))
    assert d[b] == -16
    d_ok = qubo.diagonal(sub)
    assert sub.is_independent(selection_of(int(np.argmin(d_ok)), 2))


def test_diagonal_matches_reference_across_chunks():
    """18 qubits: couplings inside and across the 8-bit chunks, random fields."""
    rng = np.random.default_rng(7)
    n = 18
    pairs = np.array([(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.3])
    m = qubo.Ising(rng.normal(size=n), pairs, rng.normal(size=len(pairs)), 1.5)
    d = qubo.diagonal(m)
    z = 1.0 - 2.0 * ((np.arange(2**n)[:, None] >> np.arange(n)[None, :]) & 1)
    ref = m.offset + z @ m.h + np.sum(m.couplings * z[:, pairs[:, 0]] * z[:, pairs[:, 1]], axis=1)
    assert np.max(np.abs(d - ref)) < 1e-9


def test_sparse_pauli_op_diagonal_and_qubit_order():
    rng = np.random.default_rng(3)
    sub = random_subgraph(rng, 6)
    op, offset = qubo.to_sparse_pauli_op(sub)
    diag = np.real(op.to_matrix(sparse=True).diagonal()) + offset
    assert np.allclose(diag, qubo.diagonal(sub))
    # qiskit labels read right to left: a field on node 0 is "IIIIIZ"
    one = Subgraph(np.array([5, 1]), np.zeros((0, 2)))
    op1, off1 = qubo.to_sparse_pauli_op(one)
    labels = dict(zip(op1.paulis.to_labels(), np.real(op1.coeffs)))
    assert labels == {"IZ": -2.5, "ZI": -0.5} and off1 == -3.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_quadratic_program_to_ising_equals_papers_h(seed):
    from qiskit_optimization.converters import QuadraticProgramToQubo
    from qiskit_optimization.translators import to_ising

    rng = np.random.default_rng(seed)
    sub = random_subgraph(rng, 6, low=-10)
    qp = qubo.to_quadratic_program(sub)
    qp2 = QuadraticProgramToQubo().convert(qp)
    ours, our_off = qubo.to_sparse_pauli_op(sub)
    for prog in (qp, qp2):
        op, off = to_ising(prog)
        assert np.allclose((op - ours).simplify(atol=1e-12).coeffs, 0)
        assert off == pytest.approx(our_off)  # the documented constant difference is 0
    # the QP objective over measured bits b equals the diagonal
    d = qubo.diagonal(sub)
    for b in range(2**sub.k):
        bits = [(b >> i) & 1 for i in range(sub.k)]
        assert qp.objective.evaluate(bits) == pytest.approx(d[b])


def tiny_pool():
    net = Network(("A", "B"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    trips = [
        Trip("t0", "A", "B", 100, 160, 100),
        Trip("t1", "B", "A", 200, 260, 100),
        Trip("t2", "A", "B", 300, 360, 100),
        Trip("t3", "B", "A", 400, 460, 100),
    ]
    tt = Timetable.from_trips(net, trips, days=1)
    rows = [(0, [0, 1], 0), (0, [2, 3], 0), (0, [0, 1, 2, 3], 0)]
    return CyclePool.from_cycles(tt, 1, rows)


def test_bitstring_to_nodes_to_plan_end_to_end():
    pool = tiny_pool()
    # local 0 = pool cycle 2 (all four trips), local 1 = cycle 0, local 2 = cycle 1
    sub = Subgraph(pool.weight[[2, 0, 1]], np.array([[0, 1], [0, 2]]), nodes=np.array([2, 0, 1]))
    d = qubo.diagonal(sub)
    b = int(np.argmin(d))
    # weights 800 (local 0) against 400 + 400 (locals 1, 2): two optimal sets of weight 800
    assert d[b] == -800
    ground = sorted(np.flatnonzero(d == d.min()).tolist())
    # b=0b110: only local 0 selected; b=0b001: locals 1 and 2 selected
    assert ground == [0b001, 0b110]
    assert qubo.bits_to_nodes(0b110, 3).tolist() == [0]
    assert qubo.bits_to_nodes(0b001, 3).tolist() == [1, 2]
    assert qubo.nodes_to_bits([1, 2], 3) == 0b001
    key = "001"  # qiskit count key: rightmost character is qubit 0
    assert qubo.count_key_to_bits(key) == 0b001
    plan = qubo.to_plan(pool, sub, qubo.count_key_to_bits(key))
    legs = sorted(c.legs for c in plan.cycles)
    assert legs == [("t0", "t1"), ("t2", "t3")]
    plan0 = qubo.to_plan(pool, sub, 0b110)
    assert [c.legs for c in plan0.cycles] == [("t0", "t1", "t2", "t3")]


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="b: expected"):
        qubo.bits_to_nodes(8, 3)
    with pytest.raises(ValueError, match="count key"):
        qubo.count_key_to_bits("01x")
    with pytest.raises(ValueError, match="Ising.couplings"):
        qubo.Ising(np.zeros(2), np.array([[0, 1]]), np.zeros(2))
    with pytest.raises(ValueError, match="Ising.edges"):
        qubo.Ising(np.zeros(2), np.array([[1, 0]]), np.zeros(1))
    with pytest.raises(TypeError, match="Subgraph"):
        qubo.ising("not a subgraph")


@pytest.mark.parametrize("factor", [0.2501, 0.5, 1.0, 1.5, 2.0, 4.0])
@pytest.mark.parametrize("seed,k,low", SUBGRAPHS)
def test_any_lambda_above_quarter_max_w_keeps_ground_states_independent(factor, seed, k, low):
    """The lambda ablation's range: with 4 lambda > max w every ground state is an optimal independent set."""
    sub = random_subgraph(np.random.default_rng(seed), k, low=low)
    maxw = max(int(np.abs(sub.weights).max()), 1)
    d = qubo.diagonal(sub, lam=factor * maxw)  # non-integer lambda: compare up to rounding
    for b in np.flatnonzero(d <= d.min() + 1e-9):
        assert sub.is_independent(selection_of(b, k))
    assert -d.min() == pytest.approx(brute_mwis(sub))


def test_lambda_below_quarter_max_w_can_make_the_ground_state_dependent():
    # a heavy edge and a light edge: 4 lambda below the heavy weights but above the light ones
    sub = Subgraph(np.array([10, 10, 1, 1]), np.array([[0, 1], [2, 3]]))
    d = qubo.diagonal(sub, lam=0.2 * 10)  # edge penalty 8 < 10
    ground = selection_of(int(np.argmin(d)), 4)
    assert ground.tolist() == [True, True, True, False] or ground.tolist() == [True, True, False, True]
    assert not sub.is_independent(ground)


def test_selection_masks_and_basis_states_are_one_inverse_pair():
    rng = np.random.default_rng(0)
    for k in (1, 5, 20, 63):
        states = rng.integers(0, 2 ** min(k, 62), 50)
        masks = qubo.selection_masks(states, k)
        assert qubo.basis_states(masks, k).tolist() == states.tolist()
        for b, m in zip(states[:5], masks[:5]):
            assert qubo.masks_to_nodes(m, k).tolist() == np.flatnonzero(selection_of(int(b), k)).tolist()
            assert qubo.bits_to_nodes(b, k).tolist() == qubo.masks_to_nodes(m, k).tolist()
    with pytest.raises(ValueError, match="states"):
        qubo.selection_masks([8], 3)
    with pytest.raises(ValueError, match="k: expected"):
        qubo.basis_states([1], 64)
