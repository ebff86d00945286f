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

Training targets beyond <H>
---------------------------
With the paper's ``lambda = 4 max w`` the penalty dominates ``<H>``, so a
lower ``<H>`` mostly means smaller sets. ``objective=`` chooses what COBYLA
minimises instead, on the exact distribution ``|psi|^2`` (:class:`Target`):
``"cvar"``, the CVaR-alpha of the energy (Barkoutsos et al. 2020: the mean
of the lowest ``alpha`` of the probability mass), or ``"best"``, minus the
expected best final weight of ``best_of`` shots (the weight each basis state
keeps after pruning, :func:`final_weights`), as a fraction of the optimum.
Training starts at the analytic p = 1 angles or the ramp; each evaluation
costs one statevector, so it runs per subgraph only up to ``train_max_k``
qubits. ``angles="transfer"`` trains once, on the mean target over a few
divide-and-conquer subgraphs of paper-190 (:func:`transfer_angles`), and
reuses the normalised angles on every subgraph (``gamma = gamma_norm / s``).

Samplers
--------
Each solver draws ``shots`` samples (10,000 by default) and hands them to
:func:`rsbench.solvers.sampling.finish`: prune each to an independent set
(the paper's procedure), optionally complete it (``complete="greedy"``),
return the heaviest. ``info`` records ``shots``, ``fraction_independent``
(raw samples already independent), ``mean_weight``, ``p_optimum`` (exact
probability mass on the optimal independent sets, for ``k <=
p_optimum_max_k``), the angles, the training details and the seconds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from ..formulations.qubo import Ising, bits_to_nodes, default_lambda, diagonal, ising, selection_masks
from ..formulations.subgraph import Subgraph
from . import qaoa_sim
from .prune_batch import complete_masks, mask_weights, prune_masks
from .sampling import (
    COMPLETIONS,
    DEFAULT_SHOTS,
    MAX_SHOTS,
    SamplingSolver,
    build_options,
    check_solver_call,
    check_whole,
    finish,
)

__all__ = [
    "DEFAULT_DELTAS",
    "DEFAULT_SHOTS",
    "OBJECTIVES",
    "ANGLE_METHODS",
    "p1_expectation",
    "p1_coefficients",
    "train_p1",
    "linear_ramp",
    "optimise_angles",
    "Target",
    "final_weights",
    "train_angles",
    "transfer_angles",
    "choose_angles",
    "check_solver_call",
    "QaoaConfig",
    "P1_DEFAULTS",
    "P5_DEFAULTS",
    "QaoaSolver",
    "make_qaoa_p1",
    "make_qaoa_p5",
    "optimum_mask",
    "solve_samples",
]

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


# --- training targets beyond <H> ---------------------------------------------


def optimum_mask(sub: Subgraph) -> np.ndarray:
    """Boolean mask over basis states: the optimal independent sets (brute force, 2^k).

    Uses a penalty ``lam = sum |w| + 1`` so every dependent state lies above
    every independent one and the minimum energy is ``-W*``.
    """
    lam = float(np.abs(sub.weights).sum() + 1)
    d = diagonal(sub, lam)
    return d == d.min()


def final_weights(sub: Subgraph, complete: str = "none") -> np.ndarray:
    """Weight of every basis state after pruning (and completion, ties by index): ``W[b]``, 2^k int64.

    The table behind ``objective="best"``; ``O(2^k k^2)``.
    """
    states = np.arange(1 << sub.k, dtype=np.int64)
    final, _ = prune_masks(sub, selection_masks(states, sub.k))
    if complete == "greedy":
        final = complete_masks(sub, final, np.arange(sub.k))
    return mask_weights(sub, final)


class Target:
    """A training target on the exact distribution ``|psi|^2`` of one subgraph (lower is better).

    - ``"energy"``: ``<H> / s`` (``s`` = :attr:`Ising.scale`);
    - ``"cvar"``: ``CVaR_alpha / s``, the mean energy of the lowest
      ``alpha``-fraction of the probability mass (Barkoutsos et al. 2020);
      with energies sorted ascending, ``E_(1) <= E_(2) <= ...`` and their
      probabilities ``p_(j)``, the level ``J`` where the cumulative mass
      ``P_J`` first reaches ``alpha``:
      ``CVaR = (sum_{j<J} p_(j) E_(j) + (alpha - P_{J-1}) E_(J)) / alpha``;
    - ``"best"``: ``-E[max of m shots of W] / max W``, the expected best
      final weight of ``m = best_of`` shots (:func:`final_weights`, same
      formula as :func:`rsbench.solvers.sampling.expected_best_of`), as a
      fraction of the optimum.
    """

    def __init__(self, sub: Subgraph, model: Ising, objective: str, *, alpha: float = 0.1, best_of: int = 100,
                 complete: str = "none"):
        if objective not in OBJECTIVES:
            raise ValueError(f"objective: expected one of {', '.join(OBJECTIVES)}, got {objective!r}")
        self.objective, self.alpha, self.best_of = objective, float(alpha), int(best_of)
        if objective == "best":
            v = final_weights(sub, complete).astype(np.float64)
            v /= max(v.max(), 1.0)
            v = -v  # lower is better, like the energies
        else:
            v = diagonal(model) / model.scale
        if objective == "energy":
            self.values, self.order = v, None
        else:
            self.order = np.argsort(v, kind="stable")
            self.values = v[self.order]

    def __call__(self, probs: np.ndarray) -> float:
        if self.order is None:
            return float(np.dot(probs, self.values))
        p = probs[self.order]
        F = np.cumsum(p)
        if self.objective == "cvar":
            J = int(np.searchsorted(F, self.alpha))
            J = min(J, len(F) - 1)
            below = F[J - 1] if J else 0.0
            return float((np.dot(p[:J], self.values[:J]) + (self.alpha - below) * self.values[J]) / self.alpha)
        # "best": values are -W ascending, i.e. W descending; P(max >= W_j) = 1 - (1 - F_j)^m
        F[-1] = 1.0
        tail = 1.0 - (1.0 - np.concatenate([[0.0], F[:-1]])) ** self.best_of
        reach = 1.0 - (1.0 - F) ** self.best_of
        return float(np.dot(self.values, reach - tail))


def train_angles(problems, gamma_norm0, betas0, *, maxiter: int = 100) -> dict:
    """COBYLA on the mean of the targets of ``problems`` over shared *normalised* angles.

    ``problems`` is a list of ``(model, target)``; the raw angles of each are
    ``gamma_norm / model.scale`` and ``betas``. Returns ``gamma_norm``,
    ``betas``, ``objective`` (the mean target at the end), ``start_objective``
    and ``evaluations``.
    """
    g0 = np.asarray(gamma_norm0, dtype=float)
    b0 = np.asarray(betas0, dtype=float)
    p = len(g0)
    buffers = [None] * len(problems)

    def f(x):
        tot = 0.0
        for i, (model, target) in enumerate(problems):
            buffers[i] = qaoa_sim.evolve(model, x[:p] / model.scale, x[p:], state=buffers[i])
            tot += target(buffers[i].probabilities())
        return tot / len(problems)

    x0 = np.concatenate([g0, b0])
    f0 = f(x0)
    r = minimize(f, x0, method="COBYLA", options={"maxiter": int(maxiter), "rhobeg": 0.1})
    x, fx = (r.x, float(r.fun)) if r.fun <= f0 else (x0, f0)
    return {"gamma_norm": x[:p], "betas": x[p:], "objective": fx, "start_objective": f0, "evaluations": int(r.nfev)}


# --- options --------------------------------------------------------------------

#: training targets (:class:`Target`); "energy" is the paper's <H>
OBJECTIVES = ("energy", "cvar", "best")
ANGLE_METHODS = ("analytic", "ramp", "cobyla", "transfer")


@dataclass(frozen=True)
class QaoaConfig:
    """Options of the simulated QAOA subgraph solvers (defaults: :data:`P1_DEFAULTS`, :data:`P5_DEFAULTS`).

    Parameters
    ----------
    p : int
        Layers.
    angles : str
        ``"analytic"`` (p = 1, Ozaeta et al.), ``"ramp"`` (linear ramp),
        ``"cobyla"`` (COBYLA per subgraph from that start), or
        ``"transfer"`` (normalised angles trained once on the transfer set
        and reused on every subgraph; module docstring).
    objective : {"energy", "cvar", "best"}
        What training minimises (:class:`Target`). With ``"energy"`` the
        analytic / ramp angles need no training; ``"cvar"`` and ``"best"``
        train by COBYLA from them, per subgraph up to ``train_max_k`` nodes,
        or once with ``angles="transfer"``.
    alpha : float
        CVaR fraction, ``0 < alpha <= 1``.
    best_of : int
        ``m`` of the ``"best"`` target (expected best of ``m`` shots).
    train_maxiter : int
        COBYLA iterations for ``"cvar"``, ``"best"`` and ``"transfer"`` (and
        ``cobyla_maxiter`` for ``angles="cobyla"``).
    train_max_k : int
        Largest subgraph trained on its own statevector (2^k per evaluation);
        larger ones need ``angles="transfer"``.
    transfer_k, transfer_count, transfer_seed : int
        The transfer set: ``transfer_count`` subgraphs of ``transfer_k``
        nodes that divide-and-conquer hands out on paper-190 (first round,
        "full-trips", exact subgraph solver, tie seeds from ``transfer_seed``;
        :func:`rsbench.solvers.subgraph.dnc_subgraphs`).
    shots : int
        Samples per subgraph (paper: 10,000).
    lam, lam_factor : float, optional
        Edge penalty: ``lam`` absolute, or ``lam_factor * max |w|``; default
        ``4 max |w|`` (the paper's).
    complete : {"none", "greedy"}
        Greedy completion of each pruned sample (:mod:`rsbench.solvers.sampling`).
    deltas : (float, float)
        Linear-ramp ``(Delta_beta, Delta_gamma)``.
    p_optimum_max_k : int
        Largest subgraph for which the exact optimum is brute-forced for ``p_optimum``.
    max_qubits : int
        Larger subgraphs are refused (memory: 16 B x 2^k for the state).
    """

    p: int = 1
    angles: str = "analytic"
    objective: str = "energy"
    alpha: float = 0.1
    best_of: int = 100
    train_maxiter: int = 100
    train_max_k: int = 22
    transfer_k: int = 12
    transfer_count: int = 4
    transfer_seed: int = 1000
    shots: int = DEFAULT_SHOTS
    lam: float | None = None
    lam_factor: float | None = None
    complete: str = "none"
    deltas: tuple[float, float] = DEFAULT_DELTAS
    cobyla_maxiter: int = 200
    p_optimum_max_k: int = 20
    max_qubits: int = 26

    def __post_init__(self):
        check_whole("p", self.p)
        if self.angles not in ANGLE_METHODS:
            raise ValueError(f"angles: expected one of {', '.join(map(repr, ANGLE_METHODS))}, got {self.angles!r}")
        if self.angles == "analytic" and self.p != 1:
            raise ValueError(f"angles='analytic' needs p=1, got p={self.p}")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective: expected one of {', '.join(OBJECTIVES)}, got {self.objective!r}")
        if not (isinstance(self.alpha, (int, float)) and 0 < self.alpha <= 1):
            raise ValueError(f"alpha: expected 0 < alpha <= 1, got {self.alpha!r}")
        for name in ("best_of", "train_maxiter", "cobyla_maxiter", "transfer_count"):
            check_whole(name, getattr(self, name))
        check_whole("shots", self.shots, hi=MAX_SHOTS)
        check_whole("transfer_k", self.transfer_k, 2)
        check_whole("transfer_seed", self.transfer_seed, 0)
        check_whole("train_max_k", self.train_max_k, 1)
        check_whole("p_optimum_max_k", self.p_optimum_max_k, 0)
        if self.lam is not None and self.lam_factor is not None:
            raise ValueError("lam, lam_factor: give at most one")
        for name in ("lam", "lam_factor"):
            v = getattr(self, name)
            if v is not None and not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name}: expected a positive number, got {v!r}")
        if self.complete not in COMPLETIONS:
            raise ValueError(f"complete: expected one of {', '.join(COMPLETIONS)}, got {self.complete!r}")
        if len(self.deltas) != 2:
            raise ValueError("deltas: expected (Delta_beta, Delta_gamma)")
        if not 1 <= self.max_qubits <= qaoa_sim.MAX_QUBITS:
            raise ValueError(f"max_qubits: expected 1..{qaoa_sim.MAX_QUBITS}, got {self.max_qubits}")

    def penalty(self, sub: Subgraph) -> float | None:
        """The ``lam`` to build ``sub``'s Hamiltonian with (None: the default)."""
        if self.lam_factor is not None:
            return self.lam_factor * default_lambda(sub.weights) / 4
        return self.lam


#: defaults of ``qaoa-p1`` (analytic angles) and ``qaoa-p5`` (linear ramp), written once
P1_DEFAULTS = QaoaConfig(p=1, angles="analytic")
P5_DEFAULTS = QaoaConfig(p=5, angles="ramp")


# --- angles ---------------------------------------------------------------------


def schedule_angles(model: Ising, cfg: QaoaConfig) -> dict:
    """The untrained start: analytic p = 1 angles, or the linear ramp."""
    return train_p1(model) if cfg.p == 1 else linear_ramp(model, cfg.p, cfg.deltas)


_TRANSFER: dict[tuple, dict] = {}


def transfer_angles(cfg: QaoaConfig) -> dict:
    """Normalised angles trained once on the transfer set for ``cfg`` (cached per process).

    Returns ``gamma_norm``, ``betas``, ``objective``, ``seconds`` (the training
    time, including drawing the set), ``cached`` and ``transfer_set`` (what
    it was trained on).
    """
    key = (cfg.p, cfg.objective, cfg.alpha, cfg.best_of, cfg.train_maxiter, cfg.transfer_k, cfg.transfer_count,
           cfg.transfer_seed, cfg.lam, cfg.lam_factor, cfg.complete, tuple(cfg.deltas))
    if key in _TRANSFER:
        return {**_TRANSFER[key], "cached": True}
    from .subgraph import dnc_subgraphs

    t0 = time.perf_counter()
    subs = dnc_subgraphs(cfg.transfer_k, cfg.transfer_count, seed=cfg.transfer_seed)
    problems, starts = [], []
    for sub in subs:
        model = ising(sub, cfg.penalty(sub))
        problems.append((model, Target(sub, model, cfg.objective, alpha=cfg.alpha, best_of=cfg.best_of,
                                       complete=cfg.complete)))
        starts.append(schedule_angles(model, cfg))
    g0 = np.mean([s["gamma_norm"] for s in starts], axis=0)
    b0 = np.mean([s["betas"] for s in starts], axis=0)
    r = train_angles(problems, g0, b0, maxiter=cfg.train_maxiter)
    out = {
        "gamma_norm": r["gamma_norm"],
        "betas": r["betas"],
        "objective": r["objective"],
        "seconds": time.perf_counter() - t0,
        "transfer_set": f"paper-190 seed 0, first-round dnc subgraphs, full-trips, k={cfg.transfer_k}, "
                        f"{len(subs)} subgraphs from tie seeds >= {cfg.transfer_seed}",
    }
    _TRANSFER[key] = out
    return {**out, "cached": False}


def choose_angles(model: Ising, cfg: QaoaConfig, sub: Subgraph) -> dict:
    """Raw angles for ``model`` per ``cfg``, and training details."""
    if cfg.angles == "transfer":
        t = transfer_angles(cfg)
        s = model.scale
        return {"gammas": t["gamma_norm"] / s, "betas": t["betas"], "gamma_norm": t["gamma_norm"], "scale": s,
                "transfer_seconds": t["seconds"], "transfer_cached": t["cached"], "transfer_set": t["transfer_set"],
                "train_objective": t["objective"]}
    start = schedule_angles(model, cfg)
    if cfg.objective == "energy":
        if cfg.angles == "cobyla":
            out = optimise_angles(model, start["gammas"], start["betas"], maxiter=cfg.cobyla_maxiter)
            out["start"] = {"gammas": start["gammas"].tolist(), "betas": start["betas"].tolist()}
            return out
        return start
    if sub.k > cfg.train_max_k:
        raise ValueError(f"subgraph: {sub.k} nodes exceed train_max_k={cfg.train_max_k} for objective="
                         f"{cfg.objective!r}; use angles='transfer' or a larger train_max_k")
    target = Target(sub, model, cfg.objective, alpha=cfg.alpha, best_of=cfg.best_of, complete=cfg.complete)
    r = train_angles([(model, target)], start["gamma_norm"], start["betas"], maxiter=cfg.train_maxiter)
    s = model.scale
    return {"gammas": r["gamma_norm"] / s, "betas": r["betas"], "gamma_norm": r["gamma_norm"], "scale": s,
            "train_objective": r["objective"], "start_objective": r["start_objective"],
            "evaluations": r["evaluations"]}


# --- samplers -------------------------------------------------------------------


def solve_samples(sub: Subgraph, states: np.ndarray, *, complete: str = "none",
                  rng: np.random.Generator | None = None) -> tuple[np.ndarray, dict]:
    """Prune (and complete) sampled basis states (bit 0 = selected) and keep the heaviest independent set.

    For solvers that measure basis states (``qaoa-iqm``): the states become
    selection masks (:func:`rsbench.formulations.qubo.selection_masks`), then
    :func:`rsbench.solvers.sampling.finish`. Returns the local nodes and
    ``{"fraction_independent", "best_weight", "mean_weight", "distinct_samples", "complete"}``.
    Ties between equal weights go to the smallest final mask (deterministic
    for given samples).
    """
    out = finish(sub, selection_masks(states, sub.k), complete=complete, rng=rng, ties="smallest-mask")
    return out.nodes, out.info()


class QaoaSolver(SamplingSolver):
    """Simulated QAOA subgraph solver: ``solver(sub, rng) -> SubgraphSolution``."""

    name = "qaoa"
    ties = "smallest-mask"

    def __repr__(self) -> str:
        c = self.options
        return f"QaoaSolver(p={c.p}, angles={c.angles!r}, objective={c.objective!r}, shots={c.shots})"

    @property
    def config(self) -> QaoaConfig:
        return self.options

    def sample(self, sub: Subgraph, rng: np.random.Generator) -> tuple[np.ndarray, dict]:
        cfg = self.options
        k = sub.k
        if k > cfg.max_qubits:
            raise ValueError(f"subgraph: {k} nodes exceed max_qubits={cfg.max_qubits}")
        t0 = time.perf_counter()
        model = ising(sub, cfg.penalty(sub))
        ang = choose_angles(model, cfg, sub)
        t1 = time.perf_counter()
        state = qaoa_sim.evolve(model, ang["gammas"], ang["betas"])
        probs = state.probabilities()
        del state
        t2 = time.perf_counter()
        states = qaoa_sim.sample(probs, cfg.shots, rng)
        p_opt = opt_w = None
        if k <= cfg.p_optimum_max_k:
            om = optimum_mask(sub)
            p_opt = float(probs[om].sum())
            opt_w = int(sub.weight_of(bits_to_nodes(int(np.flatnonzero(om)[0]), k)))
        info = {
            "p": cfg.p,
            "angles_method": cfg.angles,
            "objective": cfg.objective,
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
        }
        for key in ("train_objective", "start_objective", "evaluations", "transfer_seconds", "transfer_cached",
                    "transfer_set"):
            if key in ang:
                info[key] = ang[key]
        if cfg.objective == "cvar":
            info["alpha"] = cfg.alpha
        return selection_masks(states, k), info


def _make(defaults: QaoaConfig, options: QaoaConfig | None, overrides: dict, where: str) -> QaoaSolver:
    return QaoaSolver(build_options(QaoaConfig, defaults if options is None else options, overrides, where))


def make_qaoa_p1(options: QaoaConfig | None = None, **overrides) -> QaoaSolver:
    """QAOA p=1 with analytic angles (Ozaeta et al.); ``options`` (default :data:`P1_DEFAULTS`) with overrides.

    >>> from rsbench.formulations.subgraph import Subgraph
    >>> solver = make_qaoa_p1(shots=200)
    >>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    >>> sol = solver(g, np.random.default_rng(0))
    >>> sol.nodes.tolist(), sol.info["optimum_weight"]
    ([0, 2], 6)
    """
    return _make(P1_DEFAULTS, options, overrides, "qaoa-p1")


def make_qaoa_p5(options: QaoaConfig | None = None, **overrides) -> QaoaSolver:
    """QAOA p=5 with linear-ramp angles (Montanez-Barrera et al.); ``options`` (default :data:`P5_DEFAULTS`)."""
    return _make(P5_DEFAULTS, options, overrides, "qaoa-p5")
