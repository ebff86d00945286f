"""The IQM path: availability without credentials, and a fake-backend run."""

import numpy as np
import pytest

from rsbench.formulations.subgraph import Subgraph
from rsbench.solvers import iqm
from rsbench.solvers.registry import availability

ENV = ("IQM_SERVER_URL", "IQM_QUANTUM_COMPUTER", "IQM_TOKEN", "IQM_TOKENS_FILE")


@pytest.fixture
def no_credentials(monkeypatch):
    for k in ENV:
        monkeypatch.delenv(k, raising=False)


def test_hardware_unavailable_gives_clear_reason(no_credentials):
    hw = iqm.hardware_availability()
    assert not hw and "IQM_SERVER_URL" in hw.reason and "IQM_TOKEN" in hw.reason
    with pytest.raises(iqm.IqmUnavailableError, match="backend 'iqm' unavailable: .*IQM_SERVER_URL"):
        iqm.make_qaoa_iqm("iqm")
    reg = availability("qaoa-iqm")
    assert reg.ok and "fake backends available offline" in reg.reason and "hardware:" in reg.reason


def test_token_never_in_reason_or_scrubbed_messages(monkeypatch, no_credentials):
    monkeypatch.setenv("IQM_TOKEN", "sekrit-token-123")
    hw = iqm.hardware_availability()
    assert "sekrit" not in hw.reason and "IQM_SERVER_URL" in hw.reason
    assert iqm._scrub("auth failed for sekrit-token-123") == "auth failed for ***"


def test_bad_backend_and_options():
    with pytest.raises(ValueError, match="backend: expected one of"):
        iqm.make_qaoa_iqm("fake-emerald")
    with pytest.raises(ValueError, match="shots"):
        iqm.make_qaoa_iqm("fake-garnet", shots=0)
    assert "stand-in for Emerald" in iqm.make_qaoa_iqm("fake-aphrodite").label


def test_fake_garnet_run_on_5_node_subgraph():
    pytest.importorskip("iqm.qiskit_iqm.fake_backends")
    sub = Subgraph(np.array([5, 3, 4, 6, 2]), np.array([[0, 1], [1, 2], [2, 3], [3, 4], [0, 4]]))
    solver = iqm.make_qaoa_iqm("fake-garnet", shots=300)
    a = solver(sub, np.random.default_rng(1))
    b = solver(sub, np.random.default_rng(1))
    assert sub.is_independent(np.isin(np.arange(5), a.nodes))
    assert np.array_equal(a.nodes, b.nodes) and a.info["fraction_independent"] == b.info["fraction_independent"]
    info = a.info
    assert info["backend"] == "fake-garnet" and info["calibration_set_id"] is None
    assert info["two_qubit_gates"] >= 5 and info["depth"] > 0  # at least one CZ per edge
    assert len(info["physical_qubits"]) == 5 and max(info["physical_qubits"]) < 20
    assert 0 <= info["p_optimum"] <= 1 and 0 < info["p_optimum_ideal"] <= 1
    assert info["best_weight"] <= info["optimum_weight"] == 11
    with pytest.raises(ValueError, match="max_qubits"):
        iqm.make_qaoa_iqm("fake-garnet", max_qubits=4)(sub, np.random.default_rng(0))
