"""QAOA angles and the QAOA subgraph solvers for divide-and-conquer.

Convention (as :mod:`rsbench.solvers.qaoa_sim`): the state is
``prod_l exp(-i beta_l sum X) exp(-i gamma_l H) |+>^n`` for the Ising form
``H = sum h_i Z_i + sum J_ij Z_i Z_j + c`` of the subgraph
(:mod:`rsbench.formulations.qubo`). All training works on the *normalised*
``H / s`` with ``s`` the largest ``|h_i|``, ``|J_ij|``
(:attr:`Ising.scale`); angles are reported both normalised and as the raw
``gamma = gamma_norm / s`` that the simulator and circuits use.

p = 1, analytic (Ozaeta, van Dam, McMahon 2022)
-----------------------------------------------
With ``<Z_i>`` and ``<Z_i Z_j>`` in closed form (see
:func:`p1_expectation`), the energy at fixed ``gamma`` is

.. math::

    E(\\beta) = c + A \\sin 2\\beta + \\tfrac{B}{2} \\sin 4\\beta
              + \\tfrac{C}{2} \\sin^2 2\\beta ,

so :func:`train_p1` scans ``gamma_norm`` on a grid in ``(0, gamma_max]``,
minimises ``E(beta)`` for each by a dense grid in ``2 beta`` plus a bounded
scalar refinement, and refines the best ``gamma`` the same way. Cost
``O(|E| k)`` per ``gamma``. ``(gamma, beta) -> (-gamma, -beta)`` conjugates
the state, so ``gamma > 0`` loses nothing.

p = 5, linear ramp (Montanez-Barrera et al. 2025)
-------------------------------------------------
For layers ``i = 0 .. p-1`` of the normalised H, with their mixer
``exp(+i beta X)``: ``beta_i = (1 - i/p) Delta_beta``,
``gamma_i = ((i + 1)/p) Delta_gamma``. In our convention this is
``betas = -beta_i``, ``gammas = gamma_i / s``. The defaults
:data:`DEFAULT_DELTAS` were fixed by the delta scan in
``bench/benchmarks/bench_qaoa.py`` (README "QAOA and IQM").

COBYLA
------
:func:`optimise_angles` minimises the statevector energy from any start
(scipy's COBYLA), for comparison with the two schedules.

Samplers
--------
Each solver draws ``shots`` samples (10,000 by default), prunes each to an
independent set (:mod:`rsbench.solvers.prune_batch`, the paper's procedure)
and returns the heaviest; ``info`` records ``shots``,
``fraction_independent`` (raw samples already independent),
``p_optimum`` (exact probability mass on the optimal independent sets, for
``k <= p_optimum_max_k``), the angles and the seconds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from ..formulations.qubo import Ising, bits_to_nodes, diagonal, ising
from ..formulations.subgraph import Subgraph, SubgraphSolution
from . import qaoa_sim
from .prune_batch import mask_weights, prune_masks

__all__ = [
    "DEFAULT_DELTAS",
    "DEFAULT_SHOTS",
    "p1_expectation",
    "p1_coefficients",
    "train_p1",
    "linear_ramp",
    "optimise_angles",
    "Angles",
    "QaoaConfig",
    "QaoaSolver",
    "make_qaoa_p1",
    "make_qaoa_p5",
    "optimum_mask",
    "solve_samples",
]

DEFAULT_SHOTS = 10_000
#: (Delta_beta, Delta_gamma) of the p=5 linear ramp on the normalised H.
DEFAULT_DELTAS = (0.3, 0.6)


# --- analytic p = 1 ----------------------------------------------------------


def p1_coefficients(model: Ising, gamma: float) -> tuple[float, float, float]:
    """``(A, B, C)`` with ``<H> = offset + A sin 2b + B/2 sin 4b + C/2 sin^2 2b`` at ``gamma``.

    From Ozaeta, van Dam, McMahon (2022), for ``|g, b> = exp(-i b X) exp(-i g H)|+>``::

        <Z_i>     = sin 2b sin(2g h_i) prod_{k != i} cos(2g J_ik)
        <Z_i Z_j> = sin 4b / 2 sin(2g J_ij) [cos(2g h_i) prod_{k != i,j} cos(2g J_ik)
                                           + cos(2g h_j) prod_{k != i,j} cos(2g J_jk)]
                  - sin^2 2b / 2 [cos(2g (h_i + h_j)) prod_{k != i,j} cos(2g (J_ik + J_jk))
                                - cos(2g (h_i - h_j)) prod_{k != i,j} cos(2g (J_ik - J_jk))]
    """
    h = model.h
    J = model.J
    g2 = 2.0 * gamma
    cj = np.cos(g2 * J)  # diagonal: cos 0 = 1
    a = np.sin(g2 * h) * np.prod(cj, axis=1)
    A = float(h @ a)
    if not model.edges.size:
        return A, 0.0, 0.0
    i, j = model.edges[:, 0], model.edges[:, 1]
    Je = model.couplings
    m = len(i)
    ar = np.arange(m)
    ri = cj[i].copy()
    ri[ar, j] = 1.0  # exclude k = j (k = i is cos 0 = 1 already)
    rj = cj[j].copy()
    rj[ar, i] = 1.0
    t1 = np.sin(g2 * Je) * (np.cos(g2 * h[i]) * ri.prod(axis=1) + np.cos(g2 * h[j]) * rj.prod(axis=1))
    sp = J[i] + J[j]
    sm = J[i] - J[j]
    for s_ in (sp, sm):  # exclude k = i and k = j
        s_[ar, i] = 0.0
        s_[ar, j] = 0.0
    t2 = np.cos(g2 * (h[i] + h[j])) * np.cos(g2 * sp).prod(axis=1) - np.cos(g2 * (h[i] - h[j])) * np.cos(
        g2 * sm
    ).prod(axis=1)
    return A, float(Je @ t1), float(-(Je @ t2))


def p1_expectation(model: Ising, gamma: float, beta: float) -> float:
    """Analytic ``<gamma, beta| H |gamma, beta>`` for one layer, offset included."""
    A, B, C = p1_coefficients(model, gamma)
    return model.offset + A * np.sin(2 * beta) + B / 2 * np.sin(4 * beta) + C / 2 * np.sin(2 * beta) ** 2


_THETA = np.linspace(-np.pi, np.pi, 721)


_SIN_T, _SIN_2T = np.sin(_THETA), np.sin(2 * _THETA)


def _best_beta(A: float, B: float, C: float, refine: bool = True) -> tuple[float, float]:
    """Minimise ``A sin t + B/2 sin 2t + C/2 sin^2 t`` over ``t = 2 beta``; returns (beta, value).

    A 721-point grid over ``t in [-pi, pi]``, then (if ``refine``) a bounded
    scalar search in the grid cell around the best point.
    """

    def f(t):
        return A * np.sin(t) + B / 2 * np.sin(2 * t) + C / 2 * np.sin(t) ** 2

    vals = A * _SIN_T + B / 2 * _SIN_2T + C / 2 * _SIN_T**2
    k = int(np.argmin(vals))
    if not refine:
        return float(_THETA[k]) / 2, float(vals[k])
    step = _THETA[1] - _THETA[0]
    r = minimize_scalar(f, bounds=(_THETA[k] - step, _THETA[k] + step), method="bounded", options={"xatol": 1e-10})
    t, v = (float(r.x), float(r.fun)) if r.fun <= vals[k] else (float(_THETA[k]), float(vals[k]))
    return t / 2, v


def train_p1(model: Ising, *, n_gamma: int = 240, gamma_max: float = np.pi) -> dict:
    """Analytic p=1 angles minimising ``<H>`` (module docstring).

    Returns
    -------
    dict with ``gammas``, ``betas`` (raw, length 1), ``gamma_norm``,
    ``energy`` (the analytic ``<H>``, offset included) and ``scale``.
    """
    if n_gamma < 2:
        raise ValueError(f"n_gamma: expected >= 2, got {n_gamma}")
    s = model.scale
    norm = model.scaled(1.0 / s)
    grid = np.linspace(gamma_max / n_gamma, gamma_max, n_gamma)

    def at(gn, refine=True):
        return _best_beta(*p1_coefficients(norm, gn), refine=refine)[1]

    vals = np.array([at(gn, False) for gn in grid])
    k = int(np.argmin(vals))
    step = grid[1] - grid[0]
    r = minimize_scalar(at, bounds=(max(grid[k] - step, 1e-9), grid[k] + step), method="bounded")
    gn = float(r.x) if r.fun <= vals[k] else float(grid[k])
    beta, v = _best_beta(*p1_coefficients(norm, gn))
    return {
        "gammas": np.array([gn / s]),
        "betas": np.array([beta]),
        "gamma_norm": np.array([gn]),
        "energy": float(v * s + model.offset),
        "scale": s,
    }


# --- linear ramp ----------------------------------------------------------------


def linear_ramp(model: Ising, p: int = 5, deltas: tuple[float, float] = DEFAULT_DELTAS) -> dict:
    """Linear-ramp angles for ``p`` layers (module docstring), in our convention.

    ``deltas = (Delta_beta, Delta_gamma)`` on the normalised Hamiltonian.

    >>> m = Ising(np.array([2.0, -1.0]), np.array([[0, 1]]), np.array([1.0]))
    >>> a = linear_ramp(m, p=2, deltas=(0.4, 1.0))
    >>> a["gamma_norm"].tolist(), a["gammas"].tolist(), a["betas"].tolist()
    ([0.5, 1.0], [0.25, 0.5], [-0.4, -0.2])
    """
    if int(p) != p or p < 1:
        raise ValueError(f"p: expected a positive integer, got {p!r}")
    db, dg = (float(x) for x in deltas)
    i = np.arange(p)
    beta_ramp = (1 - i / p) * db
    gamma_norm = (i + 1) / p * dg
    s = model.scale
    return {"gammas": gamma_norm / s, "betas": -beta_ramp, "gamma_norm": gamma_norm, "scale": s, "deltas": (db, dg)}


# --- COBYLA -------------------------------------------------------------------


def optimise_angles(model: Ising, gammas0, betas0, *, maxiter: int = 200, diag: np.ndarray | None = None) -> dict:
    """COBYLA on the statevector energy, starting at raw angles ``(gammas0, betas0)``.

    Optimises the normalised angles (``gamma * scale``) so the step sizes
    are comparable. Returns ``gammas``, ``betas``, ``energy``, ``evaluations``.
    """
    s = model.scale
    g0 = np.asarray(gammas0, dtype=float) * s
    b0 = np.asarray(betas0, dtype=float)
    p = len(g0)
    d = diagonal(model) if diag is None else diag
    state = qaoa_sim.evolve(model, g0 / s, b0)

    def f(x):
        qaoa_sim.evolve(model, x[:p] / s, x[p:], state=state)
        return float(np.dot(state.probabilities(), d))

    r = minimize(f, np.concatenate([g0, b0]), method="COBYLA", options={"maxiter": int(maxiter), "rhobeg": 0.1})
    return {"gammas": r.x[:p] / s, "betas": r.x[p:], "gamma_norm": r.x[:p], "energy": float(r.fun), "evaluations": int(r.nfev), "scale": s}


# --- samplers -------------------------------------------------------------------


def optimum_mask(sub: Subgraph, diag_or_none=None) -> np.ndarray:
    """Boolean mask over basis states: the optimal independent sets (brute force, 2^k).

    Uses a penalty ``lam = sum |w| + 1`` so every dependent state lies above
    every independent one and the minimum energy is ``-W*``.
    """
    lam = float(np.abs(sub.weights).sum() + 1)
    d = diagonal(sub, lam)
    return d == d.min()


def solve_samples(sub: Subgraph, states: np.ndarray) -> tuple[np.ndarray, dict]:
    """Prune sampled basis states (bit 0 = selected) and keep the heaviest independent set.

    Returns the local nodes and ``{"fraction_independent", "best_weight", "distinct_samples"}``.
    Ties between equal weights go to the smallest pruned mask value
    (deterministic for given samples).
    """
    k = sub.k
    full = (1 << k) - 1
    uniq, counts = np.unique(states, return_counts=True)
    sel = np.bitwise_xor(uniq, full)  # bit 0 = selected, so flip
    pruned, indep = prune_masks(sub, sel)
    w = mask_weights(sub, pruned)
    best_w = w.max()
    best = int(pruned[w == best_w].min())
    nodes = np.flatnonzero((best >> np.arange(k)) & 1)
    info = {
        "fraction_independent": float(counts[indep].sum() / counts.sum()),
        "best_weight": int(best_w),
        "distinct_samples": int(len(uniq)),
    }
    return nodes, info


@dataclass(frozen=True)
class Angles:
    """How angles are chosen: ``"analytic"`` (p=1 only), ``"ramp"``, or ``"cobyla"`` (from the ramp/analytic start)."""

    method: str = "ramp"
    deltas: tuple[float, float] = DEFAULT_DELTAS
    cobyla_maxiter: int = 200

    def __post_init__(self):
        if self.method not in ("analytic", "ramp", "cobyla"):
            raise ValueError(f"angles: expected 'analytic', 'ramp' or 'cobyla', got {self.method!r}")


@dataclass(frozen=True)
class QaoaConfig:
    """Options of the simulated QAOA subgraph solvers.

    Parameters
    ----------
    p : int
        Layers.
    angles : str
        ``"analytic"`` (p = 1), ``"ramp"`` or ``"cobyla"``.
    shots : int
        Samples per subgraph (paper: 10,000).
    lam : float, optional
        Edge penalty; default ``4 max |w|`` (:func:`rsbench.formulations.qubo.default_lambda`).
    deltas : (float, float)
        Linear-ramp ``(Delta_beta, Delta_gamma)``.
    cobyla_maxiter : int
    p_optimum_max_k : int
        Largest subgraph for which the exact optimum is brute-forced for ``p_optimum``.
    max_qubits : int
        Larger subgraphs are refused (memory: 16 B x 2^k for the state).
    """

    p: int = 1
    angles: str = "analytic"
    shots: int = DEFAULT_SHOTS
    lam: float | None = None
    deltas: tuple[float, float] = DEFAULT_DELTAS
    cobyla_maxiter: int = 200
    p_optimum_max_k: int = 20
    max_qubits: int = 26
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        if int(self.p) != self.p or self.p < 1:
            raise ValueError(f"p: expected a positive integer, got {self.p!r}")
        Angles(self.angles)
        if self.angles == "analytic" and self.p != 1:
            raise ValueError(f"angles='analytic' needs p=1, got p={self.p}")
        if int(self.shots) != self.shots or self.shots < 1:
            raise ValueError(f"shots: expected a positive integer, got {self.shots!r}")
        if self.lam is not None and not (np.isfinite(self.lam) and self.lam > 0):
            raise ValueError(f"lam: expected a positive number, got {self.lam!r}")
        if len(self.deltas) != 2:
            raise ValueError("deltas: expected (Delta_beta, Delta_gamma)")
        if not 1 <= self.max_qubits <= qaoa_sim.MAX_QUBITS:
            raise ValueError(f"max_qubits: expected 1..{qaoa_sim.MAX_QUBITS}, got {self.max_qubits}")


def choose_angles(model: Ising, cfg: QaoaConfig, diag: np.ndarray | None = None) -> dict:
    """Angles for ``model`` per ``cfg`` (raw gammas, betas and training details)."""
    if cfg.angles == "analytic":
        return train_p1(model)
    start = train_p1(model) if cfg.p == 1 else linear_ramp(model, cfg.p, cfg.deltas)
    if cfg.angles == "ramp":
        return start
    out = optimise_angles(model, start["gammas"], start["betas"], maxiter=cfg.cobyla_maxiter, diag=diag)
    out["start"] = {"gammas": start["gammas"].tolist(), "betas": start["betas"].tolist()}
    return out


def check_solver_call(sub, rng) -> None:
    """The arguments of a subgraph solver call: a Subgraph and a numpy Generator."""
    if not isinstance(sub, Subgraph):
        raise TypeError(f"sub: expected a Subgraph, got {type(sub).__name__}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy Generator, got {type(rng).__name__}")


class QaoaSolver:
    """Simulated QAOA subgraph solver: ``solver(sub, rng) -> SubgraphSolution``."""

    def __init__(self, config: QaoaConfig):
        self.config = config

    def __repr__(self) -> str:
        c = self.config
        return f"QaoaSolver(p={c.p}, angles={c.angles!r}, shots={c.shots})"

    def __call__(self, sub: Subgraph, rng: np.random.Generator) -> SubgraphSolution:
        check_solver_call(sub, rng)
        cfg = self.config
        t0 = time.perf_counter()
        k = sub.k
        base = {"solver": "qaoa", "p": cfg.p, "angles_method": cfg.angles, "shots": cfg.shots, "k": k}
        if k == 0:
            return SubgraphSolution(np.zeros(0, dtype=np.int64), {**base, "seconds": 0.0})
        if k > cfg.max_qubits:
            raise ValueError(f"subgraph: {k} nodes exceed max_qubits={cfg.max_qubits}")
        model = ising(sub, cfg.lam)
        need_diag = cfg.angles == "cobyla"
        diag = diagonal(model) if need_diag else None
        ang = choose_angles(model, cfg, diag)
        t1 = time.perf_counter()
        state = qaoa_sim.evolve(model, ang["gammas"], ang["betas"])
        probs = state.probabilities()
        del state
        t2 = time.perf_counter()
        states = qaoa_sim.sample(probs, cfg.shots, rng)
        nodes, pinfo = solve_samples(sub, states)
        t3 = time.perf_counter()
        p_opt = None
        opt_w = None
        if k <= cfg.p_optimum_max_k:
            om = optimum_mask(sub)
            p_opt = float(probs[om].sum())
            opt_w = int(sub.weight_of(bits_to_nodes(int(np.flatnonzero(om)[0]), k)))
        info = {
            **base,
            **pinfo,
            "p_optimum": p_opt,
            "optimum_weight": opt_w,
            "lam": float(model.lam),
            "gammas": [float(x) for x in ang["gammas"]],
            "betas": [float(x) for x in ang["betas"]],
            "gamma_norm": [float(x) for x in ang["gamma_norm"]],
            "scale": float(model.scale),
            "deltas": list(cfg.deltas) if cfg.angles == "ramp" else None,
            "seconds_angles": t1 - t0,
            "seconds_simulate": t2 - t1,
            "seconds_sample_prune": t3 - t2,
            "seconds": time.perf_counter() - t0,
        }
        return SubgraphSolution(nodes.astype(np.int64), info)


def make_qaoa_p1(**options) -> QaoaSolver:
    """QAOA p=1 with analytic angles (Ozaeta et al.); options as :class:`QaoaConfig`.

    >>> from rsbench.formulations.subgraph import Subgraph
    >>> solver = make_qaoa_p1(shots=200)
    >>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    >>> sol = solver(g, np.random.default_rng(0))
    >>> sol.nodes.tolist(), sol.info["optimum_weight"]
    ([0, 2], 6)
    """
    options.setdefault("p", 1)
    options.setdefault("angles", "analytic")
    return QaoaSolver(QaoaConfig(**options))


def make_qaoa_p5(**options) -> QaoaSolver:
    """QAOA p=5 with linear-ramp angles (Montanez-Barrera et al.); options as :class:`QaoaConfig`."""
    options.setdefault("p", 5)
    options.setdefault("angles", "ramp")
    return QaoaSolver(QaoaConfig(**options))
