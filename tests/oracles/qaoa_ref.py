"""The obvious QAOA statevector: dense diagonal phase, then ``exp(-i beta X)`` qubit by qubit.

It shares nothing with :mod:`rsbench.solvers.qaoa_sim` (no split tables, no
blocking, no folded scalars) and is meant for ``n <= ~25`` (it holds the
dense diagonal and a few complex copies of the state).
"""

from __future__ import annotations

import numpy as np

from rsbench.formulations import qubo


def random_ising(rng: np.random.Generator, n: int, p: float = 0.4) -> qubo.Ising:
    """Gaussian fields, offset and couplings on a G(n, p) pair set, seeded by ``rng``."""
    pairs = np.array([(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < p], dtype=np.int64)
    pairs = pairs.reshape(-1, 2)
    return qubo.Ising(rng.normal(size=n), pairs, rng.normal(size=len(pairs)), rng.normal())


def energies(model: qubo.Ising) -> np.ndarray:
    """``E(b) = offset + sum_i h_i z_i + sum_(i,j) J_ij z_i z_j``, ``z_i = 1 - 2 bit_i(b)``, for every b."""
    n = model.n
    e = np.empty(2**n)
    step = min(2**n, 2**18)
    for lo in range(0, 2**n, step):  # the energy formula, in blocks to bound memory
        z = 1.0 - 2.0 * ((np.arange(lo, lo + step)[:, None] >> np.arange(n)[None, :]) & 1)
        eb = model.offset + z @ model.h
        if model.edges.size:
            eb = eb + np.sum(model.couplings * z[:, model.edges[:, 0]] * z[:, model.edges[:, 1]], axis=1)
        e[lo : lo + step] = eb
    return e


def reference_state(model: qubo.Ising, gammas, betas) -> np.ndarray:
    """``prod_l exp(-i beta_l sum X) exp(-i gamma_l H) |+>^n``, index bit i = qubit i."""
    n = model.n
    e = energies(model)
    psi = np.full(2**n, 2 ** (-n / 2), dtype=complex)
    for g, b in zip(gammas, betas):
        psi = psi * np.exp(-1j * g * e)
        u = np.array([[np.cos(b), -1j * np.sin(b)], [-1j * np.sin(b), np.cos(b)]])
        for q in range(n):
            t = psi.reshape(2 ** (n - q - 1), 2, 2**q)
            psi = np.einsum("ab,xbq->xaq", u, t).reshape(-1)
    return psi
