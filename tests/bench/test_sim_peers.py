"""The speed peers run our circuit: every peer, form and precision against the numpy reference."""

import numpy as np
import pytest

from rsbench import sim_peers
from tests.oracles.qaoa_ref import energies, random_ising, reference_state

CASES = [
    (peer, mode, prec)
    for peer in sim_peers.PEERS
    for mode in sim_peers.MODES[peer]
    for prec in sim_peers.PRECISIONS[peer]
]


def _need(peer):
    av = sim_peers.availability(peer)
    if not av:
        pytest.skip(av.reason)


@pytest.mark.parametrize("peer,mode,precision", CASES)
def test_peer_state_and_samples_match_reference(peer, mode, precision):
    """Fidelity with the reference state (1e-12 in double, 1e-6 in single precision); samples are
    seeded and their mean energy agrees with the exact expectation (an error in bit order would not)."""
    _need(peer)
    rng = np.random.default_rng(7)
    m = random_ising(rng, 9, p=0.5)
    g, b = rng.normal(size=3), rng.normal(size=3)
    run = sim_peers.build(peer, m, g, b, mode=mode, precision=precision)
    psi = run.state()
    ref = reference_state(m, g, b)
    tol = 1e-12 if precision == "double" else 1e-6
    assert psi.shape == ref.shape
    assert abs(1 - abs(np.vdot(ref, psi)) ** 2) < tol
    probs = np.abs(ref) ** 2
    assert 0.5 * np.abs(probs - np.abs(psi) ** 2).sum() < np.sqrt(tol)
    shots = 4000
    s1 = run.sample_ints(run.sample(shots, 3))
    s2 = run.sample_ints(run.sample(shots, 3))
    assert len(s1) == shots and np.array_equal(np.sort(s1), np.sort(s2))
    e = energies(m)
    mean, sd = probs @ e, np.sqrt(probs @ (e - probs @ e) ** 2)
    assert abs(e[s1].mean() - mean) < 5 * sd / np.sqrt(shots)


def test_peer_errors_name_the_field(monkeypatch):
    m = random_ising(np.random.default_rng(0), 3)
    with pytest.raises(ValueError, match="peer"):
        sim_peers.build("nope", m, [0.1], [0.2])
    with pytest.raises(ValueError, match="mode"):
        sim_peers.build("qsim", m, [0.1], [0.2], mode="diagonal")
    with pytest.raises(ValueError, match="precision"):
        sim_peers.build("qulacs", m, [0.1], [0.2], precision="single")
    with pytest.raises(ValueError, match="gammas, betas"):
        sim_peers.build("aer", m, [0.1, 0.2], [0.2])
    monkeypatch.setitem(sim_peers.PEERS, "qulacs", ("no_such_module_rsbench", "qulacs"))
    av = sim_peers.availability("qulacs")
    assert not av and "pip install qulacs" in av.reason
