"""General-purpose statevector simulators running our QAOA circuit: the speed peers.

Each peer runs the circuit of :mod:`rsbench.solvers.qaoa_sim`,

.. math::

    |\\gamma, \\beta\\rangle = \\prod_{l=1}^{p} e^{-i \\beta_l \\sum_k X_k}
        e^{-i \\gamma_l H} H^{\\otimes n} |0\\rangle,

as its own users would write it, in one of two forms (``mode``):

- ``"gates"``: the native gate set, ``RZ(2 gamma h_i)`` per field,
  ``RZZ(2 gamma J_ij)`` per coupling, ``RX(2 beta)`` per qubit;
- ``"diagonal"``: the cost layer as one diagonal operator
  ``diag(exp(-i gamma (E(b) - offset)))`` over all qubits, then the ``RX``.

=========== ============================ ==================== =============================
peer        library (pip)                precision            diagonal operator
=========== ============================ ==================== =============================
qulacs      ``qulacs``                   complex128           ``gate.DiagonalMatrix``
qsim        ``qsimcirq`` (cirq)          complex64 only       none natively (see below)
lightning   ``pennylane-lightning``      complex128 or 64     ``qml.QubitUnitary`` (sparse)
aer         ``qiskit-aer``               complex128 or 64     ``library.DiagonalGate``
=========== ============================ ==================== =============================

qsim computes in single precision only, and ``cirq.DiagonalGate`` is not
one of its native gates: qsimcirq decomposes it into ``O(2^n)`` CNOT and
RZ gates, so qsim has only the ``"gates"`` form here (its native diagonal
gates are the two- and three-qubit ones, which is what ``ZZPowGate`` is).
Lightning (0.45) applies ``qml.DiagonalQubitUnitary`` as a dense
``2^n x 2^n`` matrix (64 GiB at 16 qubits), so its diagonal form is
``qml.QubitUnitary`` of a scipy CSR diagonal, which it applies with its
sparse-matrix kernel (``applySparseMatrix``, ``2^n`` non-zeros).

A :class:`PeerRun` is built once (circuit objects, transpiling, the
diagonal's exponentials: :attr:`PeerRun.build_seconds`), then
:meth:`PeerRun.sample` is what is timed: the peer computes the full state
and draws ``shots`` samples with its own sampler, seeded. :meth:`PeerRun.state`
gives the final state as complex128 in our index order (bit ``i`` of the
index is qubit ``i``), to check a peer against ours before it is timed.
Every peer uses all cores (OpenMP's default, ``cpu_threads`` for qsim) and
its fusion where it has one (:data:`DEFAULT_FUSION`).

A missing library makes :func:`availability` return ``Availability(False,
reason)`` with the pip command; nothing here imports a peer at module
import.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .formulations.qubo import Ising, count_key_to_bits, diagonal
from .solvers.qaoa_qiskit import qaoa_circuit
from .solvers.registry import Availability

__all__ = [
    "PEERS",
    "MODES",
    "PRECISIONS",
    "DEFAULT_FUSION",
    "PeerRun",
    "availability",
    "build",
    "versions",
]

#: Peer name -> (module to import, pip distribution).
PEERS = {
    "qulacs": ("qulacs", "qulacs"),
    "qsim": ("qsimcirq", "qsimcirq"),
    "lightning": ("pennylane_lightning", "pennylane-lightning"),
    "aer": ("qiskit_aer", "qiskit-aer"),
}
#: The forms each peer runs.
MODES = {"qulacs": ("gates", "diagonal"), "qsim": ("gates",), "lightning": ("gates", "diagonal"), "aer": ("gates", "diagonal")}
#: The precisions each peer offers, its default first ("double": complex128, "single": complex64).
PRECISIONS = {"qulacs": ("double",), "qsim": ("single",), "lightning": ("double", "single"), "aer": ("double", "single")}
#: Fusion setting per peer: qulacs ``QuantumCircuitOptimizer.optimize`` block size, qsim
#: ``max_fused_gate_size``; Aer fuses by default (``fusion_enable``), Lightning has no fusion.
#: Chosen by ``bench_qaoa.py::test_peer_fusion`` (the fastest at 20 qubits).
DEFAULT_FUSION = {"qulacs": 2, "qsim": 2}


def availability(peer: str) -> Availability:
    """Whether ``peer`` can run here; if not, why and the pip command that fixes it."""
    if peer not in PEERS:
        raise ValueError(f"peer: expected one of {sorted(PEERS)}, got {peer!r}")
    module, dist = PEERS[peer]
    try:
        importlib.import_module(module)
    except ImportError as exc:
        return Availability(False, f"{dist} not installed ({exc}); pip install {dist} (or pip install -e '.[peers]')")
    return Availability(True)


def versions() -> dict:
    """Installed versions of the peers' packages (and of what they sit on)."""
    out = {}
    for dist in ("qulacs", "qsimcirq", "cirq-core", "pennylane", "pennylane-lightning", "qiskit-aer", "qiskit", "numba", "numpy"):
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = None
    return out


@dataclass
class PeerRun:
    """A peer's circuit, built: time :meth:`sample`, check :meth:`state`."""

    peer: str
    mode: str
    n: int
    build_seconds: float
    settings: dict
    _sample: Callable[[int, int], object] = field(repr=False)
    _state: Callable[[], np.ndarray] = field(repr=False)
    _to_ints: Callable[[object], np.ndarray] = field(repr=False)

    def sample(self, shots: int, seed: int):
        """The full state, then ``shots`` samples in the peer's own format (the timed call)."""
        return self._sample(int(shots), int(seed))

    def state(self) -> np.ndarray:
        """The final state as complex128, index bit ``i`` = qubit ``i`` (global phase as the peer has it)."""
        return np.asarray(self._state(), dtype=np.complex128)

    def sample_ints(self, raw) -> np.ndarray:
        """What :meth:`sample` returned, as basis-state integers in our bit order."""
        return np.asarray(self._to_ints(raw), dtype=np.int64)


def _bits_to_ints(bits: np.ndarray) -> np.ndarray:
    """Rows of bits, column ``i`` = qubit ``i``, to integers."""
    bits = np.asarray(bits, dtype=np.int64)
    return bits @ (np.int64(1) << np.arange(bits.shape[1], dtype=np.int64))


def _phases(model: Ising, gammas, diag) -> list[np.ndarray]:
    e = diag - model.offset  # the constant is a global phase; the gate form leaves it out too
    return [np.exp(-1j * float(g) * e) for g in gammas]


def _terms(model: Ising):
    fields = [(i, float(v)) for i, v in enumerate(model.h) if v != 0]
    pairs = [(int(a), int(b), float(j)) for (a, b), j in zip(model.edges.tolist(), model.couplings.tolist()) if j != 0]
    return fields, pairs


# --- qulacs -----------------------------------------------------------------------


def _qulacs(model, gammas, betas, mode, diag, fusion, precision):
    from qulacs import QuantumCircuit, QuantumState
    from qulacs import gate as qg
    from qulacs.circuit import QuantumCircuitOptimizer

    n = model.n
    fields, pairs = _terms(model)
    c = QuantumCircuit(n)
    for i in range(n):
        c.add_H_gate(i)
    phases = _phases(model, gammas, diag) if mode == "diagonal" else None
    for layer, (g, b) in enumerate(zip(gammas, betas)):
        if mode == "diagonal":
            c.add_gate(qg.DiagonalMatrix(list(range(n)), phases[layer]))
        else:
            for i, hv in fields:
                c.add_gate(qg.RotZ(i, 2 * g * hv))  # RotZ(t) = exp(-i t Z / 2)
            for a, bb, jv in pairs:
                c.add_gate(qg.PauliRotation([a, bb], [3, 3], -2 * g * jv))  # PauliRotation(t) = exp(+i t P / 2)
        for i in range(n):
            c.add_gate(qg.RotX(i, 2 * b))
    if fusion:  # merges neighbouring gates into dense ones of up to `fusion` qubits (the n-qubit diagonal stays)
        QuantumCircuitOptimizer().optimize(c, int(fusion))
    def run():  # a fresh state per run, as ours and the other peers allocate theirs
        st = QuantumState(n)
        c.update_quantum_state(st)  # a new state is |0...0>
        return st

    def sample(shots, seed):
        return run().sampling(shots, seed)

    def state():
        return run().get_vector()

    return sample, state, np.asarray, {"fusion_block_size": fusion, "gates_after_fusion": c.get_gate_count()}


# --- qsim (qsimcirq) --------------------------------------------------------------


def _qsim(model, gammas, betas, mode, diag, fusion, precision):
    import cirq
    import qsimcirq

    if mode != "gates":
        raise ValueError(f"mode: qsim has only 'gates' (cirq.DiagonalGate is decomposed into O(2^n) gates), got {mode!r}")
    n = model.n
    fields, pairs = _terms(model)
    qs = cirq.LineQubit.range(n)
    ops = [cirq.H(q) for q in qs]
    for g, b in zip(gammas, betas):
        ops += [cirq.rz(2 * g * hv).on(qs[i]) for i, hv in fields]  # rz(t) = exp(-i t Z / 2)
        ops += [cirq.ZZPowGate(exponent=2 * g * jv / np.pi, global_shift=-0.5).on(qs[a], qs[bb]) for a, bb, jv in pairs]
        ops += [cirq.rx(2 * b).on(q) for q in qs]
    circuit = cirq.Circuit(ops)
    measured = circuit + cirq.Circuit(cirq.measure(*qs, key="m"))
    threads = os.cpu_count() or 1
    options = qsimcirq.QSimOptions(cpu_threads=threads, max_fused_gate_size=int(fusion))

    def sample(shots, seed):  # terminal measurements: one simulation, then qsim samples the final state
        return qsimcirq.QSimSimulator(options, seed=seed).run(measured, repetitions=shots).measurements["m"]

    def state():  # cirq's state order is big-endian in qubit_order: list qubit n-1 first
        return qsimcirq.QSimSimulator(options).simulate(circuit, qubit_order=qs[::-1]).final_state_vector

    return sample, state, _bits_to_ints, {"max_fused_gate_size": int(fusion), "cpu_threads": threads}


# --- PennyLane Lightning ----------------------------------------------------------


def _lightning(model, gammas, betas, mode, diag, fusion, precision):
    import pennylane as qml
    import scipy.sparse

    c_dtype = np.complex128 if precision == "double" else np.complex64
    n = model.n
    fields, pairs = _terms(model)
    wires = list(range(n))[::-1]  # wire label = qubit; the first wire is the most significant bit
    phases = None
    if mode == "diagonal":  # CSR diagonals sharing one index array (2^n non-zeros each)
        size = 1 << n
        idx = np.arange(size + 1, dtype=np.int32)
        phases = [scipy.sparse.csr_matrix((ph, idx[:size], idx), shape=(size, size)) for ph in _phases(model, gammas, diag)]

    def ops():
        for i in range(n):
            qml.Hadamard(wires=i)
        for layer, (g, b) in enumerate(zip(gammas, betas)):
            if mode == "diagonal":
                qml.QubitUnitary(phases[layer], wires=wires)  # sparse: Lightning's applySparseMatrix
            else:
                for i, hv in fields:
                    qml.RZ(2 * g * hv, wires=i)  # RZ(t) = exp(-i t Z / 2)
                for a, bb, jv in pairs:
                    qml.IsingZZ(2 * g * jv, wires=[a, bb])  # IsingZZ(t) = exp(-i t ZZ / 2)
            for i in range(n):
                qml.RX(2 * b, wires=i)

    dev = qml.device("lightning.qubit", wires=wires, c_dtype=c_dtype)

    @qml.qnode(dev)
    def state_node():
        ops()
        return qml.state()

    def sample(shots, seed):  # Lightning seeds its sampler per device; making one costs ~0.1 ms (lazy state)
        @qml.qnode(qml.device("lightning.qubit", wires=wires, c_dtype=c_dtype, seed=seed), shots=shots)
        def node():
            ops()
            return qml.sample()

        return node()

    def to_ints(raw):
        return _bits_to_ints(np.asarray(raw)[:, ::-1])  # columns follow `wires`: qubit n-1 first

    return sample, state_node, to_ints, {"c_dtype": np.dtype(c_dtype).name}


# --- qiskit-aer -------------------------------------------------------------------


def _aer(model, gammas, betas, mode, diag, fusion, precision):
    from qiskit import QuantumCircuit, transpile
    from qiskit.circuit.library import DiagonalGate
    from qiskit_aer import AerSimulator

    n = model.n
    if mode == "gates":
        qc = qaoa_circuit(model, gammas, betas)
    else:
        qc = QuantumCircuit(n)
        qc.h(range(n))
        for ph, b in zip(_phases(model, gammas, diag), betas):
            qc.append(DiagonalGate(ph.tolist()), range(n))
            for i in range(n):
                qc.rx(2 * float(b), i)
    sim = AerSimulator(method="statevector", precision=precision)  # fusion on, all cores: Aer's defaults
    measured = qc.copy()
    measured.measure_all()
    measured = transpile(measured, sim)
    with_state = qc.copy()
    with_state.save_statevector()
    with_state = transpile(with_state, sim)

    def sample(shots, seed):
        return sim.run(measured, shots=shots, seed_simulator=seed).result().get_counts()

    def state():
        return np.asarray(sim.run(with_state).result().get_statevector())

    def to_ints(counts):
        keys = np.array([count_key_to_bits(k) for k in counts], dtype=np.int64)
        return np.repeat(keys, np.array(list(counts.values()), dtype=np.int64))

    return sample, state, to_ints, {"fusion_enable": True}


_BUILDERS = {"qulacs": _qulacs, "qsim": _qsim, "lightning": _lightning, "aer": _aer}


def build(
    peer: str, model: Ising, gammas, betas, *, mode: str = "gates", precision: str | None = None, fusion: int | None = None, diag=None
) -> PeerRun:
    """Build ``peer``'s QAOA circuit for ``model`` at angles ``(gammas, betas)`` (our convention).

    Parameters
    ----------
    peer : str
        One of :data:`PEERS`.
    mode : {"gates", "diagonal"}
        The native gates, or the cost layer as one diagonal operator (:data:`MODES`).
    precision : {"double", "single"}, optional
        complex128 or complex64 (:data:`PRECISIONS`; the peer's default when None).
    fusion : int, optional
        The peer's fusion size (:data:`DEFAULT_FUSION` when None; ignored by Aer and Lightning).
    diag : (2^n,) float array, optional
        The energy of every basis state (:func:`rsbench.formulations.qubo.diagonal`),
        computed here when the diagonal form needs it and none is given.

    Raises
    ------
    ValueError
        Unknown peer, or a mode or precision the peer does not offer.
    ImportError
        The peer's library is missing (see :func:`availability`).
    """
    if peer not in PEERS:
        raise ValueError(f"peer: expected one of {sorted(PEERS)}, got {peer!r}")
    if mode not in MODES[peer]:
        raise ValueError(f"mode: {peer} offers {MODES[peer]}, got {mode!r}")
    precision = PRECISIONS[peer][0] if precision is None else precision
    if precision not in PRECISIONS[peer]:
        raise ValueError(f"precision: {peer} offers {PRECISIONS[peer]}, got {precision!r}")
    if not isinstance(model, Ising):
        raise TypeError(f"model: expected an Ising, got {type(model).__name__}")
    g = [float(x) for x in np.atleast_1d(gammas)]
    b = [float(x) for x in np.atleast_1d(betas)]
    if len(g) != len(b):
        raise ValueError(f"gammas, betas: expected the same length, got {len(g)} and {len(b)}")
    t0 = time.perf_counter()
    if mode == "diagonal" and diag is None:
        diag = diagonal(model)
    fusion = DEFAULT_FUSION.get(peer) if fusion is None else fusion
    sample, state, to_ints, settings = _BUILDERS[peer](model, g, b, mode, diag, fusion, precision)
    settings["precision"] = precision
    return PeerRun(peer, mode, model.n, time.perf_counter() - t0, settings, sample, state, to_ints)
