"""QAOA subgraph solver on IQM quantum computers, or offline on IQM's fake backends.

The circuit is :func:`rsbench.solvers.qaoa_qiskit.qaoa_circuit` with its
angles *bound* (parameterised circuits have failed to transpile for IQM
targets), transpiled to the backend's native gates and topology, and run
with ``shots``. Angles are the analytic p = 1 angles of
:func:`rsbench.solvers.qaoa.train_p1` (the paper's hardware runs were p = 1),
or the linear ramp for ``p > 1``. Samples are pruned and the heaviest
independent set is kept, exactly as for the simulated solvers.

Backends
--------
``"iqm"``
    Real hardware through ``iqm.qiskit_iqm.IQMProvider``: the server from
    ``IQM_SERVER_URL`` (base URL only), the computer from
    ``IQM_QUANTUM_COMPUTER`` (the paper used ``emerald``, 54 qubits), and
    the token from ``IQM_TOKEN`` or ``IQM_TOKENS_FILE`` (read by iqm-client
    itself; the token never enters a record or a log message).
    :func:`hardware_availability` says why it cannot run.
``"fake-garnet"``, ``"fake-apollo"``, ``"fake-aphrodite"``
    iqm-client's fake backends with their noise models (thermal relaxation
    and depolarising errors per gate, readout errors): Garnet and Apollo
    have 20 qubits; the 54-qubit Aphrodite is the **stand-in for Emerald**
    (same size and lattice family, not Emerald's calibration), and every
    record of it says so. Noisy simulation runs each shot as a trajectory,
    so time grows with ``shots x 2^k`` and with the circuit's CZ count:
    measured with 1000 shots on fake Garnet (README, "QAOA and IQM"), a
    5-node subgraph took 3.5 s, 8 nodes 4.8 s, 10 nodes 18 s and 12 nodes
    62 s. The defaults are ``shots=1000`` and at most ``max_qubits=10``
    nodes; ``k = 8`` is the recommended subgraph size for sweeps. For reproducibility the fake backends
    are run through the same Aer noisy simulator that
    ``IQMFakeBackend.run`` builds, but with ``seed_simulator`` taken from
    the solver's generator (``IQMFakeBackend.run`` does not pass a seed).

Each run records the backend, the calibration set id (hardware; ``None``
for fake backends), the transpiled depth, the two-qubit gate count, the
physical qubits used, the attempts, and the seconds of each stage.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import time
from dataclasses import dataclass

import numpy as np

from ..formulations.qubo import count_key_to_bits, ising
from ..formulations.subgraph import Subgraph, SubgraphSolution
from . import qaoa_sim
from .qaoa import check_solver_call, linear_ramp, optimum_mask, solve_samples, train_p1
from .qaoa_qiskit import qaoa_circuit
from .registry import Availability

__all__ = [
    "FAKE_BACKENDS",
    "BACKENDS",
    "IqmUnavailableError",
    "IqmConfig",
    "IqmQaoaSolver",
    "hardware_availability",
    "iqm_availability",
    "load_backend",
    "make_qaoa_iqm",
    "transpile_stats",
]

#: name -> (module, factory, label)
FAKE_BACKENDS: dict[str, tuple[str, str, str]] = {
    "fake-garnet": ("iqm.qiskit_iqm.fake_backends.fake_garnet", "IQMFakeGarnet", "IQM Garnet fake backend (noisy simulation)"),
    "fake-apollo": ("iqm.qiskit_iqm.fake_backends.fake_apollo", "IQMFakeApollo", "IQM Apollo fake backend (noisy simulation)"),
    "fake-aphrodite": (
        "iqm.qiskit_iqm.fake_backends.fake_aphrodite",
        "IQMFakeAphrodite",
        "IQM Aphrodite fake backend (noisy simulation), stand-in for Emerald",
    ),
}
BACKENDS = ("iqm", *FAKE_BACKENDS)


class IqmUnavailableError(RuntimeError):
    """The requested IQM backend cannot be used here (the message says why)."""


def _import_ok(module: str, *, load: bool = True) -> str | None:
    """None if ``module`` imports (or, with ``load=False``, is installed), else the reason."""
    try:
        if load:
            importlib.import_module(module)
        elif importlib.util.find_spec(module) is None:
            raise ImportError("not installed")
    except ImportError as exc:
        return f"{module} cannot be imported ({exc}); install iqm-client[qiskit]"
    return None


def hardware_availability() -> Availability:
    """Whether real IQM hardware can be used: the package and the environment variables.

    Never reveals a token: only whether one is configured.
    """
    err = _import_ok("iqm.qiskit_iqm", load=False)
    if err:
        return Availability(False, err)
    missing = []
    if not os.environ.get("IQM_SERVER_URL"):
        missing.append("IQM_SERVER_URL (the server's base URL)")
    if not os.environ.get("IQM_QUANTUM_COMPUTER"):
        missing.append("IQM_QUANTUM_COMPUTER (e.g. emerald)")
    tokens_file = os.environ.get("IQM_TOKENS_FILE")
    if not os.environ.get("IQM_TOKEN") and not (tokens_file and os.path.isfile(tokens_file)):
        missing.append("IQM_TOKEN or an existing IQM_TOKENS_FILE")
    if missing:
        return Availability(False, "IQM hardware needs " + ", ".join(missing) + "; none is set here")
    return Availability(True, "IQM hardware configured (server, computer and token set)")


def iqm_availability() -> Availability:
    """Registry check for ``qaoa-iqm``: available when iqm-client's qiskit adapter is installed.

    The reason always says whether hardware is usable as well, since
    ``backend="iqm"`` needs credentials that ``backend="fake-*"`` does not.
    """
    err = _import_ok("iqm.qiskit_iqm", load=False)  # cheap: the heavy import happens at first use
    if err:
        return Availability(False, err)
    hw = hardware_availability()
    fakes = ", ".join(FAKE_BACKENDS)
    return Availability(True, f"fake backends available offline ({fakes}); hardware: {hw.reason}")


def load_backend(name: str):
    """The qiskit backend object for ``name`` (one of :data:`BACKENDS`)."""
    if name in FAKE_BACKENDS:
        module, factory, _ = FAKE_BACKENDS[name]
        err = _import_ok(module)
        if err:
            raise IqmUnavailableError(err)
        return getattr(importlib.import_module(module), factory)()
    if name == "iqm":
        hw = hardware_availability()
        if not hw:
            raise IqmUnavailableError(f"backend 'iqm' unavailable: {hw.reason}")
        from iqm.qiskit_iqm import IQMProvider

        # url, computer and token come from the environment inside iqm-client
        provider = IQMProvider(os.environ["IQM_SERVER_URL"], quantum_computer=os.environ["IQM_QUANTUM_COMPUTER"])
        return provider.get_backend()
    raise ValueError(f"backend: expected one of {', '.join(BACKENDS)}, got {name!r}")


def transpile_stats(tc) -> dict:
    """Depth, two-qubit gate count, gate counts and physical qubits of a transpiled circuit."""
    used = set()
    two = 0
    for inst in tc.data:
        name = inst.operation.name
        if name == "barrier":
            continue
        qs = [tc.find_bit(q).index for q in inst.qubits]
        used.update(qs)
        if len(qs) == 2:
            two += 1
    return {
        "depth": int(tc.depth()),
        "two_qubit_gates": int(two),
        "gate_counts": {k: int(v) for k, v in tc.count_ops().items()},
        "physical_qubits": sorted(int(q) for q in used),
    }


def _scrub(msg: str) -> str:
    """Remove a configured token from an error message, should a library echo it."""
    tok = os.environ.get("IQM_TOKEN")
    return msg.replace(tok, "***") if tok else msg


def _calibration_set_id(result) -> str | None:
    try:
        er = result.results[0]
    except (AttributeError, IndexError):
        return None
    cid = getattr(er, "calibration_set_id", None)
    if cid is None:
        try:
            cid = er.to_dict().get("calibration_set_id")
        except Exception:  # pragma: no cover - defensive for odd result types
            cid = None
    return None if cid is None else str(cid)


@dataclass(frozen=True)
class IqmConfig:
    """Options of the IQM solver.

    Parameters
    ----------
    backend : str
        One of :data:`BACKENDS`.
    shots : int
        Default 1000 (fake backends: noisy simulation time grows with shots).
    p : int
        Layers; 1 uses the analytic angles, more the linear ramp.
    lam : float, optional
        Edge penalty (default ``4 max |w|``).
    optimization_level : int
        qiskit ``transpile`` level.
    timeout : float
        Seconds to wait for one hardware job.
    retries : int
        Extra attempts after a failed run.
    max_qubits : int or None
        Larger subgraphs are refused; default 10 for fake backends (noisy
        simulation time) and the device size for hardware.
    """

    backend: str = "fake-garnet"
    shots: int = 1000
    p: int = 1
    lam: float | None = None
    optimization_level: int = 1
    timeout: float = 900.0
    retries: int = 2
    max_qubits: int | None = None
    p_optimum_max_k: int = 20

    def __post_init__(self):
        if self.backend not in BACKENDS:
            raise ValueError(f"backend: expected one of {', '.join(BACKENDS)}, got {self.backend!r}")
        if int(self.shots) != self.shots or self.shots < 1:
            raise ValueError(f"shots: expected a positive integer, got {self.shots!r}")
        if int(self.p) != self.p or self.p < 1:
            raise ValueError(f"p: expected a positive integer, got {self.p!r}")
        if self.optimization_level not in (0, 1, 2, 3):
            raise ValueError(f"optimization_level: expected 0..3, got {self.optimization_level!r}")
        if self.timeout <= 0 or int(self.retries) != self.retries or self.retries < 0:
            raise ValueError("timeout: expected > 0; retries: expected an integer >= 0")


class IqmQaoaSolver:
    """``solver(sub, rng) -> SubgraphSolution`` running QAOA on an IQM backend."""

    def __init__(self, config: IqmConfig):
        self.config = config
        if config.backend == "iqm":
            hw = hardware_availability()
            if not hw:
                raise IqmUnavailableError(f"backend 'iqm' unavailable: {hw.reason}")
        self._backend = None
        self.label = "IQM hardware" if config.backend == "iqm" else FAKE_BACKENDS[config.backend][2]

    def __repr__(self) -> str:
        return f"IqmQaoaSolver(backend={self.config.backend!r}, shots={self.config.shots})"

    @property
    def backend(self):
        if self._backend is None:
            self._backend = load_backend(self.config.backend)
        return self._backend

    def _max_qubits(self) -> int:
        if self.config.max_qubits is not None:
            return int(self.config.max_qubits)
        return 10 if self.config.backend in FAKE_BACKENDS else int(self.backend.num_qubits)

    def _run(self, tc, shots: int, seed: int):
        cfg = self.config
        if cfg.backend in FAKE_BACKENDS:
            from iqm.qiskit_iqm.iqm_circuit_validation import validate_circuit
            from qiskit_aer import AerSimulator

            validate_circuit(tc, self.backend)
            sim = AerSimulator(noise_model=self.backend.noise_model, seed_simulator=seed)
            return sim.run(tc, shots=shots).result()
        return self.backend.run(tc, shots=shots).result(timeout=cfg.timeout)

    def __call__(self, sub: Subgraph, rng: np.random.Generator) -> SubgraphSolution:
        check_solver_call(sub, rng)
        from qiskit import transpile

        cfg = self.config
        t0 = time.perf_counter()
        k = sub.k
        base = {
            "solver": "qaoa-iqm",
            "backend": cfg.backend,
            "backend_label": self.label,
            "stand_in_for": "Emerald" if cfg.backend == "fake-aphrodite" else None,
            "p": cfg.p,
            "shots": cfg.shots,
            "k": k,
        }
        if k == 0:
            return SubgraphSolution(np.zeros(0, dtype=np.int64), {**base, "seconds": 0.0})
        if k > self._max_qubits():
            raise ValueError(
                f"subgraph: {k} nodes exceed max_qubits={self._max_qubits()} for backend {cfg.backend!r}"
                " (noisy simulation time grows with shots x 2^k; use a smaller subgraph size or set max_qubits)"
            )
        model = ising(sub, cfg.lam)
        ang = train_p1(model) if cfg.p == 1 else linear_ramp(model, cfg.p)
        qc = qaoa_circuit(model, ang["gammas"], ang["betas"], measure=True)  # bound before transpiling
        t1 = time.perf_counter()
        seed_t, seed_s = (int(x) for x in rng.integers(0, 2**31 - 1, size=2))
        tc = transpile(qc, self.backend, optimization_level=cfg.optimization_level, seed_transpiler=seed_t)
        stats = transpile_stats(tc)
        t2 = time.perf_counter()
        attempts = []
        result = None
        for attempt in range(cfg.retries + 1):
            try:
                result = self._run(tc, cfg.shots, seed_s + attempt)
                attempts.append("ok")
                break
            except Exception as exc:  # network, timeout, job failure: retry, keep the reason
                attempts.append(_scrub(f"{type(exc).__name__}: {exc}")[:500])
        if result is None:
            raise RuntimeError(f"IQM backend {cfg.backend!r} failed after {len(attempts)} attempts: {attempts[-1]}")
        t3 = time.perf_counter()
        counts = result.get_counts()
        keys = np.array([count_key_to_bits(key) for key in counts], dtype=np.int64)
        reps = np.array(list(counts.values()), dtype=np.int64)
        states = np.repeat(keys, reps)
        nodes, pinfo = solve_samples(sub, states)
        p_emp = p_ideal = opt_w = None
        if k <= cfg.p_optimum_max_k:
            om = optimum_mask(sub)
            p_emp = float(reps[om[keys]].sum() / reps.sum())
            p_ideal = float(qaoa_sim.evolve(model, ang["gammas"], ang["betas"]).probabilities()[om].sum())
            opt_w = int(sub.weight_of(np.flatnonzero(((int(np.flatnonzero(om)[0]) >> np.arange(k)) & 1) == 0)))
        info = {
            **base,
            **pinfo,
            **stats,
            "calibration_set_id": _calibration_set_id(result) if cfg.backend == "iqm" else None,
            "attempts": attempts,
            "p_optimum": p_emp,
            "p_optimum_ideal": p_ideal,
            "optimum_weight": opt_w,
            "lam": float(model.lam),
            "gammas": [float(x) for x in ang["gammas"]],
            "betas": [float(x) for x in ang["betas"]],
            "optimization_level": cfg.optimization_level,
            "seconds_build": t1 - t0,
            "seconds_transpile": t2 - t1,
            "seconds_run": t3 - t2,
            "seconds": time.perf_counter() - t0,
        }
        return SubgraphSolution(nodes.astype(np.int64), info)


def make_qaoa_iqm(backend: str = "fake-garnet", **options) -> IqmQaoaSolver:
    """QAOA on an IQM backend; ``backend="iqm"`` raises :class:`IqmUnavailableError` without credentials.

    Options as :class:`IqmConfig`.
    """
    return IqmQaoaSolver(IqmConfig(backend=backend, **options))
