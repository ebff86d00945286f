"""The IQM path: availability without credentials, unreachable servers, QPU accounting, routing.

The fast tests run on ``generic-9q`` (qiskit's GenericBackendV2 with IQM's
native gates) and never import iqm-client's qiskit adapter unless they need
``IQMProvider`` itself (the closed-port tests); the runs on iqm-client's own
fake backends, whose import builds every fake backend's noise model, are
behind the ``slow`` marker. No test touches the network: servers are local
sockets opened and closed in the test.
"""

import json
import os
import socket
import time

import numpy as np
import pytest

from rsbench.formulations.qubo import ising
from rsbench.formulations.subgraph import Subgraph, SubgraphSolution
from rsbench.solvers import dnc, iqm, qaoa_sim
from rsbench.solvers.qaoa import train_p1
from rsbench.solvers.registry import availability
from tests.oracles.routed import routed_probabilities

ENV = ("IQM_SERVER_URL", "IQM_QUANTUM_COMPUTER", "IQM_TOKEN", "IQM_TOKENS_FILE")
TOKEN = "sekrit-token-1234567890"


@pytest.fixture
def no_credentials(monkeypatch):
    for k in ENV:
        monkeypatch.delenv(k, raising=False)


@pytest.fixture
def no_network(monkeypatch):
    """Any attempt to open a connection fails the test."""

    def refuse(*args, **kwargs):
        raise AssertionError("the test tried to use the network")

    monkeypatch.setattr(socket.socket, "connect", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


def five_cycle():
    return Subgraph(np.array([5, 3, 4, 6, 2]), np.array([[0, 1], [1, 2], [2, 3], [3, 4], [0, 4]]))


def dense(k, seed=0):
    """A near-clique like the paper-190 subgraphs: every pair but a few."""
    rng = np.random.default_rng(seed)
    edges = [(i, j) for i in range(k) for j in range(i + 1, k) if rng.random() < 0.85]
    return Subgraph(rng.integers(1000, 8000, k), np.array(edges, dtype=np.int64).reshape(-1, 2))


def tvd(p, q):
    return 0.5 * float(np.abs(np.asarray(p) - np.asarray(q)).sum())


# --- availability without credentials ---------------------------------------------------------


def test_hardware_unavailable_names_the_missing_variables(no_credentials, no_network):
    hw = iqm.hardware_availability()
    assert not hw
    for var in ("IQM_SERVER_URL", "IQM_QUANTUM_COMPUTER", "IQM_TOKEN", "IQM_TOKENS_FILE"):
        assert var in hw.reason
    with pytest.raises(iqm.IqmUnavailableError, match="backend 'iqm' unavailable: .*IQM_SERVER_URL") as exc:
        iqm.make_qaoa_iqm("iqm")
    assert exc.value.reason == str(exc.value)
    av = iqm.iqm_availability(backend="iqm")
    assert not av and "IQM_QUANTUM_COMPUTER" in av.reason
    reg = availability("qaoa-iqm")  # the fake backends still work offline
    assert reg.ok and "fake backends available offline" in reg.reason and "hardware:" in reg.reason
    assert iqm.iqm_availability(backend="generic-9q").ok


def test_only_the_missing_variables_are_named(monkeypatch, no_credentials, no_network):
    monkeypatch.setenv("IQM_SERVER_URL", "http://127.0.0.1:9")
    monkeypatch.setenv("IQM_TOKEN", TOKEN)
    hw = iqm.hardware_availability()
    assert not hw and "IQM_QUANTUM_COMPUTER" in hw.reason and "IQM_SERVER_URL" not in hw.reason
    assert TOKEN not in hw.reason
    monkeypatch.setenv("IQM_QUANTUM_COMPUTER", "emerald")
    assert iqm.hardware_availability().ok and TOKEN not in iqm.hardware_availability().reason


def test_token_is_scrubbed_from_messages(monkeypatch, tmp_path, no_credentials):
    monkeypatch.setenv("IQM_TOKEN", TOKEN)
    assert iqm._scrub(f"auth failed for {TOKEN}") == "auth failed for ***"
    monkeypatch.delenv("IQM_TOKEN")
    tokens = tmp_path / "tokens.json"
    tokens.write_text(json.dumps({"access_token": "file-token-abcdefghijklmnop"}), encoding="utf-8")
    monkeypatch.setenv("IQM_TOKENS_FILE", str(tokens))
    assert "file-token" not in iqm._scrub("bad token file-token-abcdefghijklmnop")


def test_bad_options_are_refused_with_the_valid_ones():
    with pytest.raises(ValueError, match="backend: expected one of"):
        iqm.make_qaoa_iqm("fake-emerald")
    with pytest.raises(ValueError, match="shots"):
        iqm.make_qaoa_iqm("generic-9q", shots=0)
    with pytest.raises(ValueError, match="routing: expected one of swap-network, sabre"):
        iqm.make_qaoa_iqm("generic-9q", routing="lookahead")
    with pytest.raises(ValueError, match="timeout"):
        iqm.make_qaoa_iqm("generic-9q", timeout=float("inf"))
    with pytest.raises(ValueError, match="retries"):
        iqm.make_qaoa_iqm("generic-9q", retries=True)
    with pytest.raises(ValueError, match="unknown option.*shot.*valid: backend, shots"):
        iqm.make_qaoa_iqm("generic-9q", shot=10)
    assert "stand-in for Emerald" in iqm.make_qaoa_iqm("fake-aphrodite").label


# --- unreachable servers (local sockets only) ---------------------------------------------------


def _free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there any more: connections are refused
    return port


def _hardware_env(monkeypatch, url):
    for k in ENV:
        monkeypatch.delenv(k, raising=False)
    monkeypatch.setenv("IQM_SERVER_URL", url)
    monkeypatch.setenv("IQM_QUANTUM_COMPUTER", "emerald")
    monkeypatch.setenv("IQM_TOKEN", TOKEN)


@pytest.fixture(params=["requests", pytest.param("iqm-client", marks=pytest.mark.slow)])
def client(request, monkeypatch):
    """How the solver reaches the server. ``iqm-client``: the real ``IQMProvider`` (slow: importing
    the adapter builds every fake backend). ``requests``: the same HTTP library, called directly
    in place of loading the backend, so the fast suite exercises the solver's retry, timeout and
    message handling against the same local sockets without that import."""
    if request.param == "iqm-client":
        pytest.importorskip("iqm.qiskit_iqm")  # imported outside the timeout, as the solver does
        return request.param
    import requests

    def load(name):
        assert name == "iqm"
        requests.get(os.environ["IQM_SERVER_URL"] + "/api/v1/quantum-computers",
                     headers={"Authorization": f"Bearer {os.environ['IQM_TOKEN']}"}, timeout=120)
        raise AssertionError("the local server answered")

    monkeypatch.setattr(iqm, "load_backend", load)
    monkeypatch.setattr(iqm, "_import_ok", lambda module, load=True: None)
    return request.param


def test_closed_port_is_unavailable_with_the_reason_and_no_token(monkeypatch, client):
    _hardware_env(monkeypatch, f"http://127.0.0.1:{_free_port()}")
    solver = iqm.make_qaoa_iqm("iqm", retries=1, timeout=10)  # building touches no network
    with pytest.raises(iqm.IqmUnavailableError) as exc:
        solver(five_cycle(), np.random.default_rng(0))
    msg = str(exc.value)
    assert "unreachable after 2 attempt(s)" in msg and "127.0.0.1" in msg
    assert "ConnectionError" in msg and "refused" in msg.lower()
    assert TOKEN not in msg and TOKEN not in repr(exc.value.__dict__)
    assert exc.value.__cause__ is None and exc.value.__context__ is None


def test_silent_server_ends_within_the_timeout(monkeypatch, client):
    """A server that accepts connections but never answers: the attempt ends at ``timeout``."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)  # the kernel completes the handshake; nobody ever reads or answers
    try:
        _hardware_env(monkeypatch, f"http://127.0.0.1:{srv.getsockname()[1]}")
        solver = iqm.make_qaoa_iqm("iqm", retries=0, timeout=1.5)
        with pytest.raises(iqm.IqmUnavailableError, match=r"unreachable after 1 attempt\(s\): TimeoutError: connecting "
                                                           r"to the IQM server did not finish within 1.5 s"):
            solver(five_cycle(), np.random.default_rng(0))
    finally:
        srv.close()


# --- QPU accounting -------------------------------------------------------------------------


def test_qpu_seconds_from_iqm_client_timeline_entries():
    models = pytest.importorskip("iqm.station_control.interface.models.jobs_new")
    from datetime import datetime, timedelta, timezone

    t0 = datetime(2026, 1, 5, 10, 0, tzinfo=timezone.utc)
    timeline = [
        models.TimelineEntry(source="iqm-server", status="created", timestamp=t0),
        models.TimelineEntry(source="iqm-station-control", status="execution_started", timestamp=t0 + timedelta(seconds=4)),
        models.TimelineEntry(source="iqm-station-control", status="execution_ended", timestamp=t0 + timedelta(seconds=6.5)),
        models.TimelineEntry(source="iqm-server", status="completed", timestamp=t0 + timedelta(seconds=7)),
    ]
    assert iqm.qpu_seconds_from_timeline(timeline) == 2.5
    assert iqm.qpu_seconds_from_timeline(timeline[:2]) is None  # unknown, not 0
    assert iqm.qpu_seconds_from_timeline(None) is None
    js = iqm._timeline_json(timeline)
    assert js[1] == {"status": "execution_started", "source": "iqm-station-control", "timestamp": "2026-01-05T10:00:04+00:00"}
    with pytest.raises(ValueError, match="timeline entry"):
        iqm.qpu_seconds_from_timeline([{"status": "execution_started"}])


class _FakeJob:
    def __init__(self, result):
        self._result = result

    def job_id(self):
        return "0195f1c2-job-1"

    def result(self, timeout):
        return self._result


class _HardwareLike:
    """The generic-9q target with a ``run`` that returns what iqm-client's IQMJob does: counts,
    a job id, a timeline and a calibration set id (offline: a noiseless Aer run)."""

    def __init__(self):
        self._inner = iqm.load_backend("generic-9q")
        self.target, self.coupling_map, self.num_qubits = self._inner.target, self._inner.coupling_map, 9
        self.runs = 0

    def __getattr__(self, name):
        return getattr(self._inner, name)

    def run(self, tc, shots):
        from qiskit.result import Result

        from rsbench.solvers.qaoa_qiskit import aer_run_counts

        self.runs += 1
        if self.runs == 1:
            raise ConnectionError("first submission lost")  # the retry loop takes the second
        counts = aer_run_counts(tc, shots, seed=3)
        res = Result.from_dict({
            "backend_name": "emerald", "backend_version": "", "qobj_id": "", "job_id": "0195f1c2-job-1",
            "success": True,
            "results": [{"shots": shots, "success": True, "data": {"counts": {hex(int(k, 2)): v for k, v in counts.items()}},
                         "header": {"name": "qaoa"}, "calibration_set_id": "cal-7"}],
            "timeline": [{"status": "created", "source": "iqm-server", "timestamp": "2026-01-05T10:00:00+00:00"},
                         {"status": "execution_started", "source": "iqm-station-control", "timestamp": "2026-01-05T10:00:02+00:00"},
                         {"status": "execution_ended", "source": "iqm-station-control", "timestamp": "2026-01-05T10:00:02.750+00:00"}],
        })
        return _FakeJob(res)


def test_hardware_path_records_qpu_seconds_job_ids_and_times(monkeypatch):
    _hardware_env(monkeypatch, "http://127.0.0.1:9")
    solver = iqm.make_qaoa_iqm("iqm", shots=400, retries=1)
    solver._backend = _HardwareLike()  # what connect() would have loaded
    sol = solver(five_cycle(), np.random.default_rng(0))
    i = sol.info
    assert i["qpu_seconds"] == 0.75 and i["job_ids"] == ["0195f1c2-job-1"] and i["calibration_set_id"] == "cal-7"
    assert i["submitted_at"] <= i["completed_at"] and i["timeline"][1]["status"] == "execution_started"
    assert [a["stage"] for a in i["attempts"]] == ["run", "run"]
    assert "ConnectionError: first submission lost" in i["attempts"][0]["outcome"] and i["attempts"][1]["outcome"] == "ok"
    assert five_cycle().is_independent(np.isin(np.arange(5), sol.nodes))
    assert TOKEN not in json.dumps(i)


@pytest.mark.parametrize("backend", ["generic-9q", pytest.param("fake-garnet", marks=pytest.mark.slow)])
def test_noisy_run_transpiles_runs_and_prunes_with_the_seed(backend):
    """generic-9q in the fast suite; iqm-client's fake Garnet (slow: its import builds every noise model)."""
    if backend.startswith("fake-"):
        pytest.importorskip("iqm.qiskit_iqm.fake_backends")
    sub = five_cycle()
    solver = iqm.make_qaoa_iqm(backend, shots=300)
    a = solver(sub, np.random.default_rng(1))
    b = solver(sub, np.random.default_rng(1))
    assert sub.is_independent(np.isin(np.arange(5), a.nodes))
    assert np.array_equal(a.nodes, b.nodes) and a.info["fraction_independent"] == b.info["fraction_independent"]
    i = a.info
    assert i["backend"] == backend and i["routing"] == "swap-network" and i["optimization_level"] == 3
    assert i["qpu_seconds"] is None and i["job_ids"] == [] and i["calibration_set_id"] is None  # nothing ran on a QPU
    assert (i["gate_ns_per_shot"] > 0) if backend.startswith("fake-") else i["gate_ns_per_shot"] is None
    assert set(i["gate_counts"]) <= {"r", "cz", "measure", "barrier"} and i["gate_counts"]["cz"] == i["two_qubit_gates"]
    assert i["two_qubit_gates"] >= i["ideal_two_qubit_gates"] == 10
    n_dev = 9 if backend == "generic-9q" else 20
    assert len(i["physical_qubits"]) == 5 and max(i["physical_qubits"]) < n_dev
    assert 0 <= i["p_optimum"] <= 1 and 0 < i["p_optimum_ideal"] <= 1
    assert i["best_weight"] <= i["optimum_weight"] == 11
    with pytest.raises(ValueError, match="max_qubits"):
        iqm.make_qaoa_iqm(backend, max_qubits=4)(sub, np.random.default_rng(0))


def test_iqm_info_reaches_the_dnc_round_log():
    """List-valued info (physical_qubits, attempts, gate_counts) and None survive into the log."""
    solver = iqm.make_qaoa_iqm("generic-9q", shots=100)
    info = solver(five_cycle(), np.random.default_rng(0)).info
    kept = {k for k, v in info.items() if dnc._json_ready(v)}
    assert {"physical_qubits", "attempts", "gate_counts", "qpu_seconds", "job_ids", "gammas"} <= kept
    assert kept == set(info)  # the solver reports nothing the log would drop

    def stub(sub, rng):
        return SubgraphSolution(np.array([0]), {"qpu_seconds": None, "physical_qubits": [3, 4], "gate_counts": {"cz": 4},
                                                "attempts": [{"stage": "run", "outcome": "ok"}],
                                                "state": np.zeros(4), "big": list(range(1000))})

    from tests.oracles.mwis_brute import random_pool

    pool = random_pool(8, 6, seed=1, max_len=3, empty_frac=0.0)
    _, log = dnc.dnc_mwis(pool, k=3, solver=stub, seed=0)
    entry = log["subgraphs"][0]
    assert entry["solver_qpu_seconds"] is None and entry["solver_physical_qubits"] == [3, 4]
    assert entry["solver_gate_counts"] == {"cz": 4} and entry["solver_attempts"][0]["outcome"] == "ok"
    assert "solver_state" not in entry and "solver_big" not in entry  # arrays and long lists stay out
    json.dumps(log)


# --- routing -----------------------------------------------------------------------------------


@pytest.mark.parametrize("routing", iqm.ROUTINGS)
@pytest.mark.parametrize("level", [1, 3])
@pytest.mark.parametrize("p", [1, 2])
def test_routed_circuit_samples_the_ideal_distribution(routing, level, p):
    """Noiseless: the transpiled circuit's measured distribution equals the QAOA state's."""
    sub = dense(6, seed=p)
    m = ising(sub)
    ang = train_p1(m) if p == 1 else {"gammas": [0.4 / m.scale, 0.7 / m.scale], "betas": [0.5, 0.2]}
    be = iqm.load_backend("generic-9q")
    tc = iqm.transpile_qaoa(m, ang["gammas"], ang["betas"], be, routing=routing, optimization_level=level, seed=4)
    assert set(tc.count_ops()) <= {"r", "cz", "measure", "barrier"}
    for inst in tc.data:  # every CZ on a coupled pair of the device
        if inst.operation.name == "cz":
            assert tuple(tc.find_bit(q).index for q in inst.qubits) in set(be.coupling_map.get_edges())
    ideal = qaoa_sim.evolve(m, ang["gammas"], ang["betas"]).probabilities()
    assert tvd(routed_probabilities(tc), ideal) < 1e-9


def test_swap_network_uses_a_line_and_fewer_cz_on_a_near_clique():
    from rsbench.solvers.qaoa_qiskit import line_path, measured_qubits

    be = iqm.load_backend("generic-9q")
    path = line_path(be.coupling_map, 8)
    assert len(set(path)) == 8 and all(be.coupling_map.distance(a, b) == 1 for a, b in zip(path, path[1:]))
    with pytest.raises(ValueError, match="no path of 10 connected qubits"):
        line_path(be.coupling_map, 10)
    m = ising(dense(8))
    a = train_p1(m)
    sw = iqm.transpile_qaoa(m, a["gammas"], a["betas"], be, routing="swap-network", optimization_level=3, seed=1)
    sa = iqm.transpile_qaoa(m, a["gammas"], a["betas"], be, routing="sabre", optimization_level=1, seed=1)
    assert sorted(measured_qubits(sw)) == sorted(path)
    assert iqm.transpile_stats(sw)["depth"] < iqm.transpile_stats(sa)["depth"]


def test_gate_time_per_shot_is_the_critical_path():
    from qiskit import QuantumCircuit

    qc = QuantumCircuit(3)
    qc.r(0.1, 0.2, 0)
    qc.cz(0, 1)
    qc.r(0.1, 0.2, 2)
    qc.cz(1, 2)
    qc.measure_all()
    assert iqm.gate_time_per_shot(qc, {"r": 40.0, "cz": 120.0}) == 280.0  # r, cz, cz on the path via qubit 1


# --- iqm-client's own fake backends (slow: importing them builds every noise model) ------------


@pytest.mark.slow
@pytest.mark.parametrize("routing", iqm.ROUTINGS)
def test_routed_circuit_on_fake_garnet_samples_the_ideal_distribution(routing):
    pytest.importorskip("iqm.qiskit_iqm.fake_backends")
    m = ising(dense(8, seed=3))
    a = train_p1(m)
    be = iqm.load_backend("fake-garnet")
    tc = iqm.transpile_qaoa(m, a["gammas"], a["betas"], be, routing=routing, optimization_level=3, seed=2)
    from iqm.qiskit_iqm.iqm_circuit_validation import validate_circuit

    validate_circuit(tc, be)  # IQM's own check of native gates and connectivity
    assert tvd(routed_probabilities(tc), qaoa_sim.evolve(m, a["gammas"], a["betas"]).probabilities()) < 1e-9
