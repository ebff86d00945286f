"""The QAOA circuit in qiskit from native gates, run on qiskit-aer (the reference).

One layer ``exp(-i beta sum X) exp(-i gamma H)`` of
``H = sum_i h_i Z_i + sum_{i<j} J_ij Z_i Z_j + c`` is

- ``RZ(2 gamma h_i)`` on every qubit with a field (``RZ(t) = exp(-i t Z / 2)``),
- ``RZZ(2 gamma J_ij)`` on every coupled pair (``RZZ(t) = exp(-i t ZZ / 2)``),
- ``RX(2 beta)`` on every qubit (``RX(t) = exp(-i t X / 2)``),

after ``H`` gates that prepare ``|+>^n``. The constant ``c`` only adds a
global phase and is left out. No operator synthesis (``QAOAAnsatz``) is
involved, so transpiling is fast.

Routing for hardware
--------------------
:func:`swap_network_circuit` routes the circuit on a *line* of ``n``
qubits with qiskit's commuting-gate router (``Commuting2qGateRouter`` with
``SwapStrategy.from_line``, Weidenfeller et al. 2022): the couplings of one
layer commute, so they are applied while an odd-even transposition network
of SWAPs moves every pair of qubits next to each other once (at most
``n - 2`` SWAP layers per QAOA layer, and only as many as the couplings
present need). Each layer is routed from the positions the previous one
left (the nodes are tracked through the SWAPs here, not by the router,
whose layout bookkeeping across several blocks mislabels positions in
qiskit 2.1), and the measurement of node ``i`` reads its final position
into classical bit ``i``. :func:`line_path` picks the line
of physical qubits on a device's coupling map. Qubit ``i`` is node ``i``; qiskit's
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

__all__ = [
    "qaoa_circuit",
    "swap_network_circuit",
    "line_path",
    "measured_qubits",
    "aer_probabilities",
    "aer_counts",
    "aer_run_counts",
    "counts_to_array",
    "counts_to_samples",
]


def _check_angles(model, gammas, betas) -> tuple[np.ndarray, np.ndarray]:
    """``model`` an Ising, ``gammas`` and ``betas`` two 1-D float arrays of one length p."""
    if not isinstance(model, Ising):
        raise TypeError(f"model: expected an Ising, got {type(model).__name__}")
    g = np.atleast_1d(np.asarray(gammas, dtype=np.float64))
    b = np.atleast_1d(np.asarray(betas, dtype=np.float64))
    if g.ndim != 1 or g.shape != b.shape:
        raise ValueError("gammas, betas: expected two 1-D arrays of the same length")
    return g, b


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

    g, b = _check_angles(model, gammas, betas)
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


def _zz_operator(n: int, pairs):
    """``sum J_ij Z_i Z_j`` as a SparsePauliOp on ``n`` qubits."""
    from qiskit.quantum_info import SparsePauliOp

    return SparsePauliOp.from_sparse_list([("ZZ", [a, c], float(jv)) for (a, c), jv in pairs], num_qubits=n)


def swap_network_circuit(model: Ising, gammas, betas):
    """The measured QAOA circuit of ``model`` routed on a line of ``n`` qubits by a swap network.

    Every two-qubit gate acts on neighbours ``(j, j + 1)`` of the line (each
    SWAP written as three CNOTs); map line position ``j`` to physical qubit
    ``path[j]`` (``initial_layout=path``, see :func:`line_path`) and the
    circuit needs no further routing. A layer is ``RZ`` fields, the
    couplings as one ``PauliEvolutionGate`` of ``sum J_ij Z_i Z_j`` for time
    ``gamma`` (``exp(-i gamma J_ij ZZ) = RZZ(2 gamma J_ij)``) routed by
    qiskit's ``Commuting2qGateRouter``, then ``RX``, each on the position
    where its node is at that point. Classical bit ``i`` is node ``i``, so
    the measured distribution is that of :func:`qaoa_circuit`.

    Examples
    --------
    >>> from rsbench.formulations.qubo import Ising
    >>> tri = Ising(np.zeros(3), np.array([[0, 1], [0, 2], [1, 2]]), np.ones(3))
    >>> routed = swap_network_circuit(tri, [0.1], [0.2])
    >>> routed.count_ops()["cx"], all(abs(a - b) == 1 for a, b in
    ...     ([routed.find_bit(q).index for q in i.qubits] for i in routed.data if len(i.qubits) == 2))
    (3, True)
    """
    from qiskit import QuantumCircuit
    from qiskit.circuit.library import PauliEvolutionGate
    from qiskit.transpiler import PassManager
    from qiskit.transpiler.passes.routing.commuting_2q_gate_routing import (
        Commuting2qGateRouter,
        FindCommutingPauliEvolutions,
        SwapStrategy,
    )

    g, b = _check_angles(model, gammas, betas)
    n = model.n
    if n < 3:  # a line of 1 or 2 qubits already couples every pair
        return qaoa_circuit(model, g, b, measure=True)
    strategy = SwapStrategy.from_line(list(range(n)))
    # Colours order the couplings within a swap layer. In the first layer every edge has a
    # coupling and the even edges are swapped next, so they go last; from then on each layer's
    # new couplings sit on exactly the edges swapped next. Either way a coupling ends up right
    # before the SWAP on its pair, and transpiling at optimization_level 3 merges the two into
    # one 3-CZ block.
    colouring = {(j, j + 1): (j + 1) % 2 for j in range(n - 1)}
    pairs = [((a, c), jv) for (a, c), jv in zip(model.edges.tolist(), model.couplings.tolist()) if jv != 0]
    pos = list(range(n))  # pos[v]: the line position of node v
    qc = QuantumCircuit(n, n, name="qaoa")
    qc.h(range(n))
    for gamma, beta in zip(g.tolist(), b.tolist()):
        for v, hv in enumerate(model.h.tolist()):
            if hv != 0:
                qc.rz(2 * hv * gamma, pos[v])
        if pairs:
            block = QuantumCircuit(n)
            block.append(PauliEvolutionGate(_zz_operator(n, [((pos[a], pos[c]), jv) for (a, c), jv in pairs]), time=gamma), range(n))
            routed = PassManager([FindCommutingPauliEvolutions(), Commuting2qGateRouter(strategy, colouring)]).run(block)
            at = [pos.index(j) for j in range(n)]  # at[j]: the node at position j, through the SWAPs
            for inst in routed.data:
                if inst.operation.name == "swap":
                    j, k = (routed.find_bit(q).index for q in inst.qubits)
                    at[j], at[k] = at[k], at[j]
            # SWAPs as three CNOTs: at optimization_level >= 2 qiskit's ElidePermutations would
            # otherwise remove every SWAP as a relabelling, and SABRE would route all over again.
            qc.compose(routed.decompose(gates_to_decompose=["swap"]), range(n), inplace=True)
            pos = [at.index(v) for v in range(n)]
        for v in range(n):
            qc.rx(2 * beta, pos[v])
    qc.barrier()
    for v in range(n):
        qc.measure(pos[v], v)
    return qc


def line_path(coupling_map, n: int) -> list[int]:
    """A simple path of ``n`` physical qubits in ``coupling_map`` (a qiskit CouplingMap or edge list).

    Depth-first search from every start qubit, neighbours with fewer free
    neighbours first (Warnsdorff's rule), lowest index on ties, so the path
    is deterministic. Raises ValueError when the device has no such path.

    >>> line_path([(0, 1), (1, 2), (1, 3), (3, 4)], 4)
    [0, 1, 3, 4]
    """
    edges = coupling_map.get_edges() if hasattr(coupling_map, "get_edges") else coupling_map
    nbrs: dict[int, set[int]] = {}
    for a, b in edges:
        nbrs.setdefault(int(a), set()).add(int(b))
        nbrs.setdefault(int(b), set()).add(int(a))
    if n <= 1:
        return [min(nbrs)] if n == 1 and nbrs else list(range(n))
    budget = [200_000]  # DFS steps: square lattices find a path at once; refuse pathological maps

    def extend(path: list[int], used: set[int]) -> list[int] | None:
        if len(path) == n:
            return path
        budget[0] -= 1
        if budget[0] < 0:
            return None
        free = [q for q in nbrs[path[-1]] if q not in used]
        for q in sorted(free, key=lambda q: (len(nbrs[q] - used), q)):
            used.add(q)
            found = extend(path + [q], used)
            if found:
                return found
            used.discard(q)
        return None

    for start in sorted(nbrs, key=lambda q: (len(nbrs[q]), q)):
        found = extend([start], {start})
        if found:
            return found
    raise ValueError(f"coupling map: no path of {n} connected qubits (device has {len(nbrs)})")


def measured_qubits(tc) -> list[int]:
    """The physical qubit measured into each classical bit of a transpiled circuit (index = clbit)."""
    out: dict[int, int] = {}
    for inst in tc.data:
        if inst.operation.name == "measure":
            out[tc.find_bit(inst.clbits[0]).index] = tc.find_bit(inst.qubits[0]).index
    return [out[c] for c in range(len(out))]


def _aer(method: str = "statevector", seed: int | None = None, noise_model=None):
    from qiskit_aer import AerSimulator

    opts = {"method": method}
    if seed is not None:
        opts["seed_simulator"] = int(seed)
    if noise_model is not None:
        opts["noise_model"] = noise_model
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
    tc = transpile(qc, _aer())
    t2 = time.perf_counter()
    counts = aer_run_counts(tc, shots, seed)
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


def aer_run_counts(circuit, shots: int, seed: int, *, noise_model=None) -> dict:
    """Counts of an already built (and, with noise, transpiled) circuit on Aer, seeded.

    With ``noise_model`` (an Aer ``NoiseModel``, e.g. an IQM fake backend's)
    every shot is a noisy trajectory; the same seed gives the same counts.
    """
    sim = _aer(seed=seed, noise_model=noise_model)
    return dict(sim.run(circuit, shots=int(shots)).result().get_counts())


def counts_to_samples(counts: dict) -> np.ndarray:
    """Counts as basis-state integers, one per shot (grouped by key, not in draw order)."""
    keys = np.array([count_key_to_bits(k) for k in counts], dtype=np.int64)
    return np.repeat(keys, np.array([int(c) for c in counts.values()], dtype=np.int64))
