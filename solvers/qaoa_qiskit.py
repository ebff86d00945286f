"""The QAOA circuit in qiskit from native gates, run on qiskit-aer (the reference).

One layer ``exp(-i beta sum X) exp(-i gamma H)`` of
``H = sum_i h_i Z_i + sum_{i<j} J_ij Z_i Z_j + c`` is

- ``RZ(2 gamma h_i)`` on every qubit with a field (``RZ(t) = exp(-i t Z / 2)``),
- ``RZZ(2 gamma J_ij)`` on every coupled pair (``RZZ(t) = exp(-i t ZZ / 2)``),
- ``RX(2 beta)`` on every qubit (``RX(t) = exp(-i t X / 2)``),

after ``H`` gates that prepare ``|+>^n``. The constant ``c`` only adds a
global phase and is left out. No operator synthesis (``QAOAAnsatz``) is
involved, so transpiling is fast. Qubit ``i`` is node ``i``; qiskit's
statevector and count keys are little-endian (qubit 0 is the least
significant bit, the rightmost character of a key), as in
:mod:`rsbench.solvers.qaoa_sim`.

Examples
--------
>>> from rsbench.formulations.qubo import Ising
>>> m = Ising(np.array([0.5, -1.0]), np.array([[0, 1]]), np.array([2.0]))
>>> qc = qaoa_circuit(m, [0.1], [0.2])
>>> sorted(qc.count_ops().items())
[('h', 2), ('rx', 2), ('rz', 2), ('rzz', 1)]
"""

from __future__ import annotations

import time

import numpy as np

from ..formulations.qubo import Ising, count_key_to_bits

__all__ = ["qaoa_circuit", "aer_probabilities", "aer_counts", "aer_samples", "counts_to_array"]


def qaoa_circuit(model: Ising, gammas, betas, *, measure: bool = False, parametrized: bool = False):
    """The QAOA circuit of ``model`` with bound angles (or Parameters if ``parametrized``).

    Parameters
    ----------
    model : Ising
    gammas, betas : sequences of float, same length p
        Angles in the convention of :mod:`rsbench.solvers.qaoa_sim`.
    measure : bool
        Append ``measure_all`` (classical bit i = qubit i).
    parametrized : bool
        Use ``Parameter`` objects ``gamma[l]``, ``beta[l]`` instead of
        numbers; bind them (``assign_parameters``) before transpiling for
        hardware.
    """
    from qiskit import QuantumCircuit
    from qiskit.circuit import ParameterVector

    if not isinstance(model, Ising):
        raise TypeError(f"model: expected an Ising, got {type(model).__name__}")
    g = np.atleast_1d(np.asarray(gammas, dtype=np.float64))
    b = np.atleast_1d(np.asarray(betas, dtype=np.float64))
    if g.ndim != 1 or g.shape != b.shape:
        raise ValueError("gammas, betas: expected two 1-D arrays of the same length")
    p = len(g)
    if parametrized:
        gp, bp = ParameterVector("gamma", p), ParameterVector("beta", p)
    else:
        gp, bp = [float(x) for x in g], [float(x) for x in b]
    n = model.n
    qc = QuantumCircuit(n, name="qaoa")
    qc.h(range(n))
    for layer in range(p):
        for i, hv in enumerate(model.h):
            if hv != 0:
                qc.rz(2 * float(hv) * gp[layer], i)
        for (a, c), jv in zip(model.edges.tolist(), model.couplings.tolist()):
            if jv != 0:
                qc.rzz(2 * jv * gp[layer], a, c)
        for i in range(n):
            qc.rx(2 * bp[layer], i)
    if measure:
        qc.measure_all()
    return qc


def _aer(method: str = "statevector", seed: int | None = None):
    from qiskit_aer import AerSimulator

    opts = {"method": method}
    if seed is not None:
        opts["seed_simulator"] = int(seed)
    return AerSimulator(**opts)


def aer_probabilities(model: Ising, gammas, betas) -> np.ndarray:
    """Exact probabilities of every basis state from Aer's statevector (little-endian)."""
    import qiskit_aer  # noqa: F401  (registers QuantumCircuit.save_statevector)
    from qiskit import transpile

    qc = qaoa_circuit(model, gammas, betas)
    qc.save_statevector()
    sim = _aer()
    res = sim.run(transpile(qc, sim)).result()
    sv = np.asarray(res.get_statevector())
    return np.abs(sv) ** 2


def aer_counts(model: Ising, gammas, betas, shots: int, seed: int, *, timings: dict | None = None) -> dict:
    """Sampled counts ``{key: count}`` from Aer (statevector method), seeded.

    If ``timings`` is a dict, it receives ``build``, ``transpile`` and ``run`` seconds.
    """
    from qiskit import transpile

    t0 = time.perf_counter()
    qc = qaoa_circuit(model, gammas, betas, measure=True)
    t1 = time.perf_counter()
    sim = _aer(seed=seed)
    tc = transpile(qc, sim)
    t2 = time.perf_counter()
    counts = sim.run(tc, shots=int(shots)).result().get_counts()
    t3 = time.perf_counter()
    if timings is not None:
        timings.update(build=t1 - t0, transpile=t2 - t1, run=t3 - t2)
    return dict(counts)


def counts_to_array(counts: dict, n: int) -> np.ndarray:
    """Counts as a dense histogram over the 2^n basis states (index = little-endian integer)."""
    out = np.zeros(1 << n, dtype=np.int64)
    for key, c in counts.items():
        out[count_key_to_bits(key)] += int(c)
    return out


def aer_samples(model: Ising, gammas, betas, shots: int, seed: int) -> np.ndarray:
    """Aer's samples as basis-state integers (grouped, not in draw order)."""
    counts = aer_counts(model, gammas, betas, shots, seed)
    keys = np.array([count_key_to_bits(k) for k in counts], dtype=np.int64)
    return np.repeat(keys, np.array(list(counts.values()), dtype=np.int64))
