"""QAOA subgraph solver on IQM quantum computers, or offline on IQM's fake backends.

The circuit is :func:`rsbench.solvers.qaoa_qiskit.qaoa_circuit` with its
angles *bound* (parameterised circuits have failed to transpile for IQM
targets), routed and transpiled to the backend's native gates (``r``, ``cz``,
``measure``) and topology, and run with ``shots``. Angles are the analytic
p = 1 angles of :func:`rsbench.solvers.qaoa.train_p1` (the paper's hardware
runs were p = 1), or the linear ramp for ``p > 1``. Samples are pruned and
the heaviest independent set is kept, exactly as for the simulated solvers.

Backends
--------
``"iqm"``
    Real hardware through ``iqm.qiskit_iqm.IQMProvider``: the server from
    ``IQM_SERVER_URL`` (base URL only), the computer from
    ``IQM_QUANTUM_COMPUTER`` (the paper used ``emerald``, 54 qubits), and
    the token from ``IQM_TOKEN`` or ``IQM_TOKENS_FILE`` (read by iqm-client
    itself; the token never enters a record or a message).
    :func:`hardware_availability` says why it cannot run. Connecting (loading
    the backend) and each job run inside the retry loop, each attempt
    bounded by ``timeout`` seconds; a server that cannot be reached raises
    :class:`IqmUnavailableError` with the reason.
``"fake-garnet"``, ``"fake-apollo"``, ``"fake-aphrodite"``
    iqm-client's fake backends with their noise models (thermal relaxation
    and depolarising errors per gate, readout errors): Garnet and Apollo
    have 20 qubits; the 54-qubit Aphrodite is the **stand-in for Emerald**
    (same size and lattice family, not Emerald's calibration), and every
    record of it says so. They run through the Aer noisy simulator that
    ``IQMFakeBackend.run`` builds, with ``seed_simulator`` from the solver's
    generator (``IQMFakeBackend.run`` passes no seed). Importing iqm-client's
    qiskit adapter builds every fake backend's noise model, so the fast
    tests use the next backend and run these behind the ``slow`` marker.
``"generic-9q"``
    A small offline stand-in without iqm-client: qiskit's ``GenericBackendV2``
    with IQM's native gates ``r``, ``cz``, ``measure`` on a 3 x 3 square
    lattice and seeded random noise (not an IQM calibration). It exercises
    the same transpile, noisy run and pruning path in well under a second.

Routing (``routing=``)
----------------------
``"swap-network"``
    The couplings of a layer commute, so they are routed on a line of
    physical qubits by a swap network
    (:func:`rsbench.solvers.qaoa_qiskit.swap_network_circuit`, qiskit's
    ``Commuting2qGateRouter``), then transpiled with that line as the
    initial layout.
``"sabre"``
    qiskit's preset pass manager alone (SABRE layout and routing).

The default is the one with the fewer two-qubit gates on near-clique
subgraphs of paper-190 (README, "QAOA and IQM"; ``python -m rsbench.iqm_scale``).

Records
-------
Every ``info`` has the backend and its label, the routing, the transpiled
depth, the two-qubit gate count (and the ideal ``2 |E| p`` without routing),
the gate counts, the physical qubits, the attempts (stage, outcome,
seconds), the seconds of each stage, and the QPU accounting:

- ``qpu_seconds``: the backend's own execution time, from the job timeline
  iqm-client returns (``execution_started`` to ``execution_ended``);
  ``None`` on fake and generic backends (nothing ran on a QPU) and on
  hardware when the timeline lacks those entries. Never 0 for unknown.
- ``job_ids``: the IQM server's job ids of every submitted attempt (empty
  on fake backends: nothing was submitted).
- ``submitted_at``, ``completed_at``: UTC ISO 8601 times on this machine
  around the run; ``timeline``: the server's timeline (hardware only).
- ``calibration_set_id`` (hardware; ``None`` on fake backends).
- ``gate_ns_per_shot`` (fake backends): the critical-path gate time of one
  shot with the error profile's durations (:func:`gate_time_per_shot`), a
  lower bound on a shot's QPU time; ``None`` elsewhere.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timezone

import numpy as np

from ..formulations.qubo import bits_to_nodes, ising
from ..formulations.subgraph import Subgraph, SubgraphSolution
from . import qaoa_sim
from .qaoa import check_solver_call, linear_ramp, optimum_mask, solve_samples, train_p1
from .qaoa_qiskit import aer_run_counts, counts_to_samples, line_path, qaoa_circuit, swap_network_circuit
from .registry import Availability
from .sampling import MAX_SHOTS, check_whole

try:  # the registry's run-time "cannot run here" exception, which solve() reports as unavailable
    from .registry import UnavailableError as _Unavailable
except ImportError:  # a registry without one: a plain RuntimeError until it has
    _Unavailable = RuntimeError

__all__ = [
    "FAKE_BACKENDS",
    "GENERIC_BACKEND",
    "BACKENDS",
    "ROUTINGS",
    "IqmUnavailableError",
    "IqmConfig",
    "IqmQaoaSolver",
    "hardware_availability",
    "iqm_availability",
    "load_backend",
    "make_qaoa_iqm",
    "transpile_qaoa",
    "transpile_stats",
    "qpu_seconds_from_timeline",
    "gate_time_per_shot",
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
GENERIC_BACKEND = "generic-9q"
_GENERIC_LABEL = (
    "qiskit GenericBackendV2 with IQM's native gates (r, cz, measure), 3 x 3 square lattice,"
    " seeded random noise (offline stand-in, not an IQM device)"
)
BACKENDS = ("iqm", *FAKE_BACKENDS, GENERIC_BACKEND)
ROUTINGS = ("swap-network", "sabre")
_ENV = ("IQM_SERVER_URL", "IQM_QUANTUM_COMPUTER", "IQM_TOKEN", "IQM_TOKENS_FILE")


class IqmUnavailableError(_Unavailable):
    """The requested IQM backend cannot be used here; ``reason`` (also the message) says why.

    Raised without credentials, and when the server cannot be reached within
    the retries and the timeout: the dedicated exception for callers (the
    registry, divide-and-conquer, a sweep) to report as status
    ``unavailable`` with ``reason``, rather than as an error.
    """

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def _import_ok(module: str, *, load: bool = True) -> str | None:
    """None if ``module`` imports (or, with ``load=False``, is installed), else the reason."""
    try:
        if load:
            importlib.import_module(module)
        elif importlib.util.find_spec(module) is None:
            raise ImportError("not installed")
    except ImportError as exc:
        return f"{module} cannot be imported ({exc}); pip install 'rsbench[iqm]'"
    return None


def hardware_availability() -> Availability:
    """Whether real IQM hardware can be used: the package and the environment variables.

    Looks only at the environment (no network, no import of iqm-client);
    never reveals a token, only whether one is configured.

    >>> import os
    >>> saved = {k: os.environ.pop(k) for k in _ENV if k in os.environ}
    >>> hardware_availability().reason
    'IQM hardware needs IQM_SERVER_URL (the server base URL), IQM_QUANTUM_COMPUTER (e.g. emerald), IQM_TOKEN or an existing IQM_TOKENS_FILE; not set here'
    >>> os.environ.update(saved)
    """
    err = _import_ok("iqm.qiskit_iqm", load=False)
    if err:
        return Availability(False, err)
    missing = []
    if not os.environ.get("IQM_SERVER_URL"):
        missing.append("IQM_SERVER_URL (the server base URL)")
    if not os.environ.get("IQM_QUANTUM_COMPUTER"):
        missing.append("IQM_QUANTUM_COMPUTER (e.g. emerald)")
    tokens_file = os.environ.get("IQM_TOKENS_FILE")
    if not os.environ.get("IQM_TOKEN") and not (tokens_file and os.path.isfile(tokens_file)):
        missing.append("IQM_TOKEN or an existing IQM_TOKENS_FILE")
    if missing:
        return Availability(False, "IQM hardware needs " + ", ".join(missing) + "; not set here")
    return Availability(True, "IQM hardware configured (server, computer and token set)")


def iqm_availability(backend: str | None = None, **_options) -> Availability:
    """Registry check for ``qaoa-iqm``, optionally for the solver options it will be built with.

    Without ``backend`` (or with a fake one): available when iqm-client's
    qiskit adapter is installed, and the reason says whether hardware is
    usable as well. With ``backend="iqm"``: :func:`hardware_availability`.
    ``"generic-9q"`` needs qiskit and qiskit-aer only. No network either way.
    """
    if backend == "iqm":
        hw = hardware_availability()
        return hw if hw else Availability(False, f"backend 'iqm' unavailable: {hw.reason}")
    if backend == GENERIC_BACKEND:
        err = _import_ok("qiskit_aer", load=False)
        return Availability(False, err) if err else Availability(True, _GENERIC_LABEL)
    err = _import_ok("iqm.qiskit_iqm", load=False)  # cheap: the heavy import happens at first use
    if err:
        return Availability(False, err)
    hw = hardware_availability()
    fakes = ", ".join(FAKE_BACKENDS)
    return Availability(True, f"fake backends available offline ({fakes}, {GENERIC_BACKEND}); hardware: {hw.reason}")


def _generic_backend():
    from qiskit.providers.fake_provider import GenericBackendV2
    from qiskit.transpiler import CouplingMap

    return GenericBackendV2(9, basis_gates=["r", "cz", "measure"], coupling_map=CouplingMap.from_grid(3, 3), seed=2019)


def load_backend(name: str):
    """The qiskit backend object for ``name`` (one of :data:`BACKENDS`).

    ``"iqm"`` connects to the server (network; see :class:`IqmQaoaSolver`
    for the bounded, retried call) and raises :class:`IqmUnavailableError`
    without credentials.
    """
    if name in FAKE_BACKENDS:
        module, factory, _ = FAKE_BACKENDS[name]
        err = _import_ok(module)
        if err:
            raise IqmUnavailableError(err)
        return getattr(importlib.import_module(module), factory)()
    if name == GENERIC_BACKEND:
        return _generic_backend()
    if name == "iqm":
        hw = hardware_availability()
        if not hw:
            raise IqmUnavailableError(f"backend 'iqm' unavailable: {hw.reason}")
        from iqm.qiskit_iqm import IQMProvider

        # url, computer and token come from the environment inside iqm-client
        provider = IQMProvider(os.environ["IQM_SERVER_URL"], quantum_computer=os.environ["IQM_QUANTUM_COMPUTER"])
        return provider.get_backend()
    raise ValueError(f"backend: expected one of {', '.join(BACKENDS)}, got {name!r}")


def transpile_qaoa(model, gammas, betas, backend, *, routing: str = "swap-network", optimization_level: int = 1, seed: int = 0):
    """The measured QAOA circuit of ``model``, routed per ``routing`` and transpiled for ``backend``.

    ``"swap-network"`` routes the couplings on a line of ``model.n`` physical
    qubits (:func:`~rsbench.solvers.qaoa_qiskit.line_path` of the backend's
    coupling map, the initial layout); ``"sabre"`` leaves layout and routing
    to qiskit's preset pass manager. Classical bit ``i`` is node ``i`` either way.
    """
    from qiskit import transpile

    if routing not in ROUTINGS:
        raise ValueError(f"routing: expected one of {', '.join(ROUTINGS)}, got {routing!r}")
    opts = {"optimization_level": int(optimization_level), "seed_transpiler": int(seed)}
    if routing == "sabre" or model.n < 3:
        return transpile(qaoa_circuit(model, gammas, betas, measure=True), backend, **opts)
    routed = swap_network_circuit(model, gammas, betas)
    return transpile(routed, backend, initial_layout=line_path(backend.coupling_map, model.n), **opts)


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


def gate_time_per_shot(tc, durations: dict[str, float]) -> float:
    """Critical-path time of the gates of one shot, in the units of ``durations`` (gate name -> time).

    Every instruction starts when all its qubits are free; gates missing from
    ``durations`` (measurement, barriers) take no time. A lower bound on the
    QPU time of a shot: readout, reset and the repetition delay are left out.
    """
    free = np.zeros(tc.num_qubits)
    for inst in tc.data:
        qs = [tc.find_bit(q).index for q in inst.qubits]
        start = free[qs].max() if qs else 0.0
        free[qs] = start + float(durations.get(inst.operation.name, 0.0))
    return float(free.max()) if tc.num_qubits else 0.0


def _status_and_time(entry) -> tuple[str, datetime]:
    if isinstance(entry, dict):
        status, ts = entry.get("status"), entry.get("timestamp")
    else:
        status, ts = getattr(entry, "status", None), getattr(entry, "timestamp", None)
    if isinstance(ts, str):
        ts = datetime.fromisoformat(ts.replace("Z", "+00:00"))
    if not isinstance(ts, datetime):
        raise ValueError(f"timeline entry: expected a status and a timestamp, got {entry!r}")
    return str(getattr(status, "value", status)), ts


def qpu_seconds_from_timeline(timeline) -> float | None:
    """QPU seconds of a job from iqm-client's timeline: first ``execution_started`` to last ``execution_ended``.

    ``timeline`` is what iqm-client puts into the qiskit Result
    (``result.timeline``: ``TimelineEntry`` objects, or dicts with
    ``status`` and ``timestamp``). ``None`` when either entry is missing:
    the time is unknown, never reported as 0.

    >>> qpu_seconds_from_timeline([
    ...     {"status": "execution_started", "timestamp": "2026-01-05T10:00:01.250+00:00"},
    ...     {"status": "execution_ended", "timestamp": "2026-01-05T10:00:03.000+00:00"}])
    1.75
    >>> qpu_seconds_from_timeline([{"status": "created", "timestamp": "2026-01-05T10:00:00+00:00"}]) is None
    True
    """
    starts, ends = [], []
    for entry in timeline or ():
        status, ts = _status_and_time(entry)
        if status == "execution_started":
            starts.append(ts)
        elif status == "execution_ended":
            ends.append(ts)
    if not starts or not ends:
        return None
    return float((max(ends) - min(starts)).total_seconds())


def _timeline_json(timeline) -> list[dict] | None:
    if timeline is None:
        return None
    out = []
    for entry in timeline:
        status, ts = _status_and_time(entry)
        source = entry.get("source") if isinstance(entry, dict) else getattr(entry, "source", None)
        out.append({"status": status, "source": None if source is None else str(source), "timestamp": ts.isoformat()})
    return out


def _utc_now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def _scrub(msg: str) -> str:
    """Remove a configured token (and the tokens file's content) from a message, should a library echo it."""
    secrets = [os.environ.get("IQM_TOKEN")]
    tokens_file = os.environ.get("IQM_TOKENS_FILE")
    if tokens_file and os.path.isfile(tokens_file):
        try:
            with open(tokens_file, encoding="utf-8") as fh:
                secrets.extend(w for w in fh.read().replace('"', " ").split() if len(w) >= 16)
        except (OSError, UnicodeDecodeError):
            pass
    for tok in secrets:
        if tok:
            msg = msg.replace(tok, "***")
    return msg


def _reason(exc: BaseException) -> str:
    return _scrub(f"{type(exc).__name__}: {exc}")[:500]


def _within(fn, timeout: float, what: str):
    """``fn()`` in a daemon thread; its result, its exception, or TimeoutError after ``timeout`` s.

    A call that hangs (a server that accepts but never answers) is left
    behind in its daemon thread, which ends with iqm-client's own request
    timeout and never keeps the process alive.
    """
    box: dict = {}

    def target():
        try:
            box["value"] = fn()
        except BaseException as exc:  # handed to the caller below
            box["error"] = exc

    th = threading.Thread(target=target, name=f"rsbench-iqm-{what}", daemon=True)
    th.start()
    th.join(timeout)
    if th.is_alive():
        raise TimeoutError(f"{what} did not finish within {timeout:g} s")
    if "error" in box:
        raise box["error"]
    return box["value"]


def _calibration_set_id(result) -> str | None:
    try:
        er = result.results[0]
    except (AttributeError, IndexError, TypeError):
        return None
    cid = getattr(er, "calibration_set_id", None)
    if cid is None and hasattr(er, "to_dict"):
        cid = er.to_dict().get("calibration_set_id")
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
        qiskit ``transpile`` level, 0 .. 3.
    routing : str
        One of :data:`ROUTINGS`.
    timeout : float
        Seconds one attempt may take: connecting to the server, or one
        hardware job (submission and wait).
    retries : int
        Extra attempts after a failed connection or job.
    max_qubits : int or None
        Larger subgraphs are refused; default 10 for fake backends (noisy
        simulation time), 9 for ``generic-9q`` and the device size for hardware.
    p_optimum_max_k : int
        Largest subgraph for which the optimum is brute-forced for ``p_optimum``.
    """

    backend: str = "fake-garnet"
    shots: int = 1000
    p: int = 1
    lam: float | None = None
    optimization_level: int = 3
    routing: str = "swap-network"
    timeout: float = 900.0
    retries: int = 2
    max_qubits: int | None = None
    p_optimum_max_k: int = 20

    def __post_init__(self):
        if self.backend not in BACKENDS:
            raise ValueError(f"backend: expected one of {', '.join(BACKENDS)}, got {self.backend!r}")
        check_whole("shots", self.shots, hi=MAX_SHOTS)
        check_whole("p", self.p)
        if self.lam is not None and not (np.isfinite(self.lam) and self.lam > 0):
            raise ValueError(f"lam: expected a positive number, got {self.lam!r}")
        if self.optimization_level not in (0, 1, 2, 3):
            raise ValueError(f"optimization_level: expected 0..3, got {self.optimization_level!r}")
        if self.routing not in ROUTINGS:
            raise ValueError(f"routing: expected one of {', '.join(ROUTINGS)}, got {self.routing!r}")
        if not (isinstance(self.timeout, (int, float)) and np.isfinite(self.timeout) and self.timeout > 0):
            raise ValueError(f"timeout: expected a finite number of seconds > 0, got {self.timeout!r}")
        if isinstance(self.retries, bool) or int(self.retries) != self.retries or self.retries < 0:
            raise ValueError(f"retries: expected an integer >= 0, got {self.retries!r}")
        if self.max_qubits is not None and (int(self.max_qubits) != self.max_qubits or self.max_qubits < 1):
            raise ValueError(f"max_qubits: expected a positive integer or None, got {self.max_qubits!r}")


class IqmQaoaSolver:
    """``solver(sub, rng) -> SubgraphSolution`` running QAOA on an IQM backend.

    Building the solver never touches the network; with ``backend="iqm"``
    and no credentials it raises :class:`IqmUnavailableError` naming the
    missing environment variables.
    """

    def __init__(self, config: IqmConfig):
        self.config = config
        if config.backend == "iqm":
            av = iqm_availability("iqm")
            if not av:
                raise IqmUnavailableError(av.reason)
        self._backend = None
        self._noise = None
        self.label = {"iqm": "IQM hardware", GENERIC_BACKEND: _GENERIC_LABEL}.get(config.backend) or FAKE_BACKENDS[config.backend][2]

    def __repr__(self) -> str:
        c = self.config
        return f"IqmQaoaSolver(backend={c.backend!r}, shots={c.shots}, routing={c.routing!r})"

    @property
    def hardware(self) -> bool:
        return self.config.backend == "iqm"

    def connect(self, attempts: list | None = None):
        """The backend, loaded once; for hardware inside the retry loop, each attempt bounded by ``timeout``.

        Raises :class:`IqmUnavailableError` with the last reason when every
        attempt failed. ``attempts`` (a list) receives one entry per attempt.
        """
        if self._backend is not None:
            return self._backend
        cfg = self.config
        attempts = [] if attempts is None else attempts
        if not self.hardware:
            self._backend = load_backend(cfg.backend)
            return self._backend
        err = _import_ok("iqm.qiskit_iqm")  # the import is not part of the timeout
        if err:
            raise IqmUnavailableError(err)
        last = ""
        for _ in range(cfg.retries + 1):
            t = time.perf_counter()
            try:
                self._backend = _within(lambda: load_backend("iqm"), cfg.timeout, "connecting to the IQM server")
                attempts.append({"stage": "connect", "outcome": "ok", "seconds": time.perf_counter() - t})
                return self._backend
            except IqmUnavailableError:
                raise
            except Exception as exc:  # refused, unreachable, timed out, refused credentials: retry, keep why
                last = _reason(exc)
                attempts.append({"stage": "connect", "outcome": last, "seconds": time.perf_counter() - t})
        raise IqmUnavailableError(
            f"IQM server {os.environ.get('IQM_SERVER_URL', '')!r} unreachable after {len(attempts)} attempt(s): {last}"
        )

    def _max_qubits(self, backend) -> int:
        if self.config.max_qubits is not None:
            return int(self.config.max_qubits)
        if self.config.backend in FAKE_BACKENDS:
            return 10
        return int(backend.num_qubits)

    def _noise_model(self, backend):
        if self._noise is None:
            if self.config.backend in FAKE_BACKENDS:
                self._noise = backend.noise_model
            else:
                from qiskit_aer.noise import NoiseModel

                self._noise = NoiseModel.from_backend(backend)
        return self._noise

    def _simulate(self, tc, backend, seed: int) -> dict:
        """Counts of a noisy simulation (fake and generic backends), with the run's fields."""
        if self.config.backend in FAKE_BACKENDS:
            from iqm.qiskit_iqm.iqm_circuit_validation import validate_circuit

            validate_circuit(tc, backend)
        submitted = _utc_now()
        counts = aer_run_counts(tc, self.config.shots, seed, noise_model=self._noise_model(backend))
        return {"counts": counts, "submitted_at": submitted, "completed_at": _utc_now(), "job_id": None}

    def _run_hardware(self, tc, backend) -> dict:
        """One job on the QPU: counts, job id, timeline, calibration set (bounded by ``timeout``)."""
        cfg = self.config
        box: dict = {"submitted_at": _utc_now(), "job_id": None}

        def go():
            job = backend.run(tc, shots=cfg.shots)
            box["job_id"] = str(job.job_id())
            return job.result(timeout=cfg.timeout)

        try:
            result = _within(go, cfg.timeout, "the IQM job")
        finally:
            box["completed_at"] = _utc_now()
        timeline = getattr(result, "timeline", None)
        return {
            **box,
            "counts": dict(result.get_counts()),
            "timeline": _timeline_json(timeline),
            "qpu_seconds": qpu_seconds_from_timeline(timeline),
            "calibration_set_id": _calibration_set_id(result),
        }

    def _execute(self, tc, backend, seed: int, attempts: list, job_ids: list) -> dict:
        cfg = self.config
        last = ""
        for attempt in range(cfg.retries + 1):
            t = time.perf_counter()
            try:
                run = self._run_hardware(tc, backend) if self.hardware else self._simulate(tc, backend, seed + attempt)
            except Exception as exc:  # network, timeout, job failure: retry, keep the reason
                last = _reason(exc)
                attempts.append({"stage": "run", "outcome": last, "seconds": time.perf_counter() - t})
                if self.hardware and isinstance(exc, (OSError, TimeoutError)) and attempt == cfg.retries:
                    raise IqmUnavailableError(f"IQM server unreachable during the job after {attempt + 1} attempt(s): {last}") from None
                continue
            if run.get("job_id"):
                job_ids.append(run["job_id"])
            attempts.append({"stage": "run", "outcome": "ok", "seconds": time.perf_counter() - t})
            return run
        raise RuntimeError(f"IQM backend {cfg.backend!r} failed after {cfg.retries + 1} attempt(s): {last}")

    def __call__(self, sub: Subgraph, rng: np.random.Generator) -> SubgraphSolution:
        check_solver_call(sub, rng)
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
            "routing": cfg.routing,
            "optimization_level": cfg.optimization_level,
            "qpu_seconds": None,
            "job_ids": [],
        }
        if k == 0:
            return SubgraphSolution(np.zeros(0, dtype=np.int64), {**base, "seconds": 0.0})
        attempts: list[dict] = []
        backend = self.connect(attempts)
        t_conn = time.perf_counter()
        if k > self._max_qubits(backend):
            raise ValueError(
                f"subgraph: {k} nodes exceed max_qubits={self._max_qubits(backend)} for backend {cfg.backend!r}"
                " (noisy simulation time grows with shots x 2^k; use a smaller subgraph size or set max_qubits)"
            )
        model = ising(sub, cfg.lam)
        ang = train_p1(model) if cfg.p == 1 else linear_ramp(model, cfg.p)
        t1 = time.perf_counter()
        seed_t, seed_s = (int(x) for x in rng.integers(0, 2**31 - 1, size=2))
        tc = transpile_qaoa(
            model, ang["gammas"], ang["betas"], backend,
            routing=cfg.routing, optimization_level=cfg.optimization_level, seed=seed_t,
        )
        stats = transpile_stats(tc)
        gate_ns = None
        if cfg.backend in FAKE_BACKENDS:  # the error profile's gate durations (ns), the only timing a fake has
            prof = backend.error_profile
            dur = {"r": prof.single_qubit_gate_durations.get("prx", 0.0), "cz": prof.two_qubit_gate_durations.get("cz", 0.0)}
            gate_ns = gate_time_per_shot(tc, dur)
        t2 = time.perf_counter()
        job_ids: list[str] = []
        run = self._execute(tc, backend, seed_s, attempts, job_ids)
        t3 = time.perf_counter()
        counts = run["counts"]
        states = counts_to_samples(counts)
        nodes, pinfo = solve_samples(sub, states)
        p_emp = p_ideal = opt_w = None
        if k <= cfg.p_optimum_max_k:
            om = optimum_mask(sub)
            p_emp = float(om[states].mean())
            p_ideal = float(qaoa_sim.evolve(model, ang["gammas"], ang["betas"]).probabilities()[om].sum())
            opt_w = int(sub.weight_of(bits_to_nodes(int(np.flatnonzero(om)[0]), k)))
        info = {
            **base,
            **pinfo,
            **stats,
            "ideal_two_qubit_gates": int(2 * cfg.p * np.count_nonzero(model.couplings)),
            "gate_ns_per_shot": gate_ns,
            "qpu_seconds": run.get("qpu_seconds"),
            "job_ids": job_ids,
            "submitted_at": run["submitted_at"],
            "completed_at": run["completed_at"],
            "timeline": run.get("timeline"),
            "calibration_set_id": run.get("calibration_set_id"),
            "attempts": attempts,
            "p_optimum": p_emp,
            "p_optimum_ideal": p_ideal,
            "optimum_weight": opt_w,
            "lam": float(model.lam),
            "gammas": [float(x) for x in ang["gammas"]],
            "betas": [float(x) for x in ang["betas"]],
            "seconds_connect": t_conn - t0,
            "seconds_build": t1 - t_conn,
            "seconds_transpile": t2 - t1,
            "seconds_run": t3 - t2,
            "seconds": time.perf_counter() - t0,
        }
        return SubgraphSolution(nodes.astype(np.int64), info)


def make_qaoa_iqm(backend: str = "fake-garnet", **options) -> IqmQaoaSolver:
    """QAOA on an IQM backend; options as :class:`IqmConfig`, unknown ones refused with the valid list.

    ``backend="iqm"`` without credentials raises :class:`IqmUnavailableError`
    (no network); an unreachable server raises it at the first call.
    """
    valid = [f for f in IqmConfig.__dataclass_fields__ if f != "backend"]
    bad = sorted(set(options) - set(valid))
    if bad:
        raise ValueError(f"qaoa-iqm: unknown option(s) {', '.join(bad)}; valid: backend, {', '.join(valid)}")
    return IqmQaoaSolver(IqmConfig(backend=backend, **options))
