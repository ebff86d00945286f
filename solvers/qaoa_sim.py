"""A fast statevector simulator for QAOA on diagonal (Ising) Hamiltonians.

The state after ``p`` layers is

.. math::

    |\\gamma, \\beta\\rangle = \\prod_{l=1}^{p} e^{-i \\beta_l \\sum_k X_k}
        e^{-i \\gamma_l H} \\, |+\\rangle^{\\otimes n}

(Farhi et al.; the convention of Ozaeta et al. used by
:mod:`rsbench.solvers.qaoa`). In a circuit a layer is ``RZ(2 gamma h_i)`` on
each qubit, ``RZZ(2 gamma J_ij)`` on each coupled pair and ``RX(2 beta)`` on
each qubit (:mod:`rsbench.solvers.qaoa_qiskit`). Amplitude ``psi[b]`` belongs
to the basis state whose bit ``i`` is qubit ``i`` (qiskit's order).

How it is fast (QOKit's three ideas, plus one):

- **No diagonal in the loop.** ``H`` is quadratic, so
  ``E(b) = sum_c L_c[b_c] + sum_{c<d} Q_cd[b_d, b_c]`` over four 8-bit
  chunks of ``b`` (:func:`rsbench.formulations.qubo.diagonal_tables`). The
  phase ``exp(-i gamma E(b))`` is the product of the same tables
  exponentiated once per layer (at most 4 x 256 + 6 x 65536 complex
  exponentials), so the phase pass is a few cached multiplications per
  amplitude instead of one ``sincos`` each.
- **Fused phase and low mixer.** The phase and the mixer on qubits 0..9 are
  applied to one contiguous block of 1024 amplitudes while it sits in cache.
- **Cache-blocked mixer.** The remaining qubits are mixed 10 at a time: a
  tile of 2^10 rows x 16 contiguous amplitudes is copied to a local buffer,
  all 10 butterflies are applied there, and it is copied back. A layer is
  ``ceil(n / 10)`` passes over memory, not ``n``.
- **Sampling** by a cumulative sum and ``searchsorted`` on the seeded
  generator's uniforms (one pass, faster than ``rng.choice``).

The tiles run in parallel with numba ``prange`` (2 cores here). Memory is
one complex128 state (16 B x 2^n: 1 GiB at 26 qubits) plus the probabilities
when sampling (8 B x 2^n).

Examples
--------
>>> from rsbench.formulations.qubo import Ising
>>> m = Ising(np.array([1.0]), np.zeros((0, 2)), np.zeros(0))
>>> psi = simulate(m, [0.0], [np.pi / 4])   # exp(-i pi/4 X)|+> = e^{-i pi/4}|+>
>>> np.round(np.abs(psi) ** 2, 12).tolist()
[0.5, 0.5]
>>> sample_counts(np.array([0.25, 0.75]), 4, np.random.default_rng(0)).tolist()
[2, 2]
"""

from __future__ import annotations

import numba
import numpy as np

from ..formulations.qubo import Ising, diagonal, diagonal_tables

__all__ = [
    "MAX_QUBITS",
    "State",
    "evolve",
    "simulate",
    "probabilities",
    "expectation",
    "sample",
    "sample_counts",
    "phase_tables",
]

#: Largest qubit count accepted (2^30 complex128 = 16 GiB; 26 is tested).
MAX_QUBITS = 30

_LOW = 10  # qubits per mixer group
_TILE = 16  # contiguous amplitudes per row of a high-group tile


def phase_tables(
    L: np.ndarray, Q: np.ndarray, gamma: float, n: int, out: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Per-layer phase tables ``(A, P)`` for ``exp(-i gamma E)``, complex128.

    ``A[x1, v] = exp(-i gamma (L_0[v] + Q_01[x1, v]))`` (chunk 0 with chunk 1);
    ``P[p, u, v] = exp(-i gamma Q_p[u, v])``;
    ``P[0..5]`` are ``exp(-i gamma Q_p)`` for the pairs of
    :func:`~rsbench.formulations.qubo.diagonal_tables` and ``P[6..9]`` hold
    ``exp(-i gamma L_c)`` in row 0. Only the entries that exist for ``n``
    qubits are exponentiated and stored (shape ``(10, r1, r0)`` with ``r0``
    the chunk-0 values and ``r1`` the most values of a higher chunk); the
    rest stay 1. ``out`` is a buffer from an earlier call with the same
    ``n``, reused for ``P``.
    """
    w = [max(0, min(8, n - 8 * c)) for c in range(4)]
    size = [1 << x if x else 1 for x in w]
    r0, r1 = size[0], max(size[1:])  # columns: chunk-0 values; rows: values of the higher chunks
    A = np.exp(-1j * gamma * (L[0][None, :r0] + Q[0][:r1, :r0]))
    P = np.ones((10, r1, r0), dtype=np.complex128) if out is None or out.shape != (10, r1, r0) else out
    for p, (c, d) in enumerate(((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))):
        if w[c] and w[d]:
            P[p, : size[d], : size[c]] = np.exp(-1j * gamma * Q[p][: size[d], : size[c]])
    for c in range(4):
        if w[c]:
            P[6 + c, 0, : size[c]] = np.exp(-1j * gamma * L[c][: size[c]])
    return np.ascontiguousarray(A), P


@numba.njit(cache=True, inline="always")
def _butterflies(ar, ai, br, bi, c, s):  # pragma: no cover - compiled
    """exp(-i beta X) on the pairs (a[l], b[l]) of four equal-length 1-D views.

    Written over views indexed from 0 so that LLVM vectorises the loop.
    """
    for l in range(len(ar)):
        xr, xi, yr, yi = ar[l], ai[l], br[l], bi[l]
        ar[l] = c * xr + s * yi
        ai[l] = c * xi - s * yr
        br[l] = c * yr + s * xi
        bi[l] = c * yi - s * xr


@numba.njit(cache=True, inline="always")
def _cmul_rows(xr, xi, fr, fi):  # pragma: no cover - compiled
    """x *= f elementwise on split complex views."""
    for v in range(len(xr)):
        a, b = xr[v], xi[v]
        xr[v] = a * fr[v] - b * fi[v]
        xi[v] = a * fi[v] + b * fr[v]


@numba.njit(parallel=True, cache=True)
def _phase_low_mixer(re, im, n, Ar, Ai, Pr, Pi, P, c, s):  # pragma: no cover - compiled
    """psi[b] *= exp(-i gamma E(b)), then exp(-i beta X) on qubits 0..min(n,10)-1.

    The state is split into real and imaginary parts so every loop vectorises.
    ``Ar + i Ai`` is the chunk-0 x chunk-1 table, ``Pr + i Pi`` the
    chunk-0 x chunk-2 and chunk-0 x chunk-3 tables, ``P`` all tables
    (complex) for the per-row constant.
    """
    lb = min(n, _LOW)
    B = 1 << lb
    nblocks = (1 << n) >> lb
    w0 = min(n, 8)
    R = 1 << w0
    for blk in numba.prange(nblocks):
        o = blk * B
        fr = np.empty(R)
        fi = np.empty(R)
        for r0 in range(o, o + B, R):
            hi = r0 >> w0
            x1 = hi & 255
            x2 = (hi >> 8) & 255
            x3 = (hi >> 16) & 255
            base = P[7, 0, x1] * P[8, 0, x2] * P[9, 0, x3] * P[3, x2, x1] * P[4, x3, x1] * P[5, x3, x2]
            br, bi = base.real, base.imag
            ar_, ai_ = Ar[x1, :R], Ai[x1, :R]
            for v in range(R):
                fr[v] = br * ar_[v] - bi * ai_[v]
                fi[v] = br * ai_[v] + bi * ar_[v]
            if n > 16:
                _cmul_rows(fr, fi, Pr[0, x2, :R], Pi[0, x2, :R])
            if n > 24:
                _cmul_rows(fr, fi, Pr[1, x3, :R], Pi[1, x3, :R])
            _cmul_rows(re[r0 : r0 + R], im[r0 : r0 + R], fr, fi)
        for q in range(lb):
            step = 1 << q
            for i0 in range(o, o + B, 2 * step):
                j0 = i0 + step
                _butterflies(re[i0:j0], im[i0:j0], re[j0 : j0 + step], im[j0 : j0 + step], c, s)


@numba.njit(parallel=True, cache=True)
def _mixer_group(re, im, n, g0, gs, c, s):  # pragma: no cover - compiled
    """exp(-i beta X) on qubits g0 .. g0+gs-1 (g0 >= 10), one tile at a time."""
    rows = 1 << gs
    low = 1 << g0
    tl = min(_TILE, low)
    nlow = low // tl
    nouter = (1 << n) >> (g0 + gs)
    ntiles = nouter * nlow
    for t in numba.prange(ntiles):
        bre = np.empty((rows, tl))
        bim = np.empty((rows, tl))
        outer = t // nlow
        l0 = (t % nlow) * tl
        base = (outer << (g0 + gs)) + l0
        for r in range(rows):
            o = base + (r << g0)
            bre[r, :] = re[o : o + tl]
            bim[r, :] = im[o : o + tl]
        for j in range(gs):
            step = 1 << j
            for r0 in range(0, rows, 2 * step):
                for r in range(r0, r0 + step):
                    _butterflies(bre[r], bim[r], bre[r + step], bim[r + step], c, s)
        for r in range(rows):
            o = base + (r << g0)
            re[o : o + tl] = bre[r, :]
            im[o : o + tl] = bim[r, :]


@numba.njit(parallel=True, cache=True)
def _abs2(re, im, out):  # pragma: no cover - compiled
    for i in numba.prange(len(re)):
        out[i] = re[i] * re[i] + im[i] * im[i]


@numba.njit(parallel=True, cache=True)
def _abs2c(psi, out):  # pragma: no cover - compiled
    for i in numba.prange(len(psi)):
        out[i] = psi[i].real * psi[i].real + psi[i].imag * psi[i].imag


@numba.njit(parallel=True, cache=True)
def _combine(re, im, out):  # pragma: no cover - compiled
    for i in numba.prange(len(re)):
        out[i] = complex(re[i], im[i])


def _check_angles(gammas, betas) -> tuple[np.ndarray, np.ndarray]:
    g = np.atleast_1d(np.asarray(gammas, dtype=np.float64))
    b = np.atleast_1d(np.asarray(betas, dtype=np.float64))
    if g.ndim != 1 or g.shape != b.shape:
        raise ValueError(f"gammas, betas: expected two 1-D arrays of the same length, got {g.shape} and {b.shape}")
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(b))):
        raise ValueError("gammas, betas: expected finite angles")
    return g, b


class State:
    """A QAOA state held as split real and imaginary float64 arrays.

    Use :meth:`probabilities` (no complex copy) or :meth:`amplitudes`.
    """

    __slots__ = ("re", "im")

    def __init__(self, re: np.ndarray, im: np.ndarray):
        self.re, self.im = re, im

    @property
    def n(self) -> int:
        return int(len(self.re)).bit_length() - 1

    def probabilities(self) -> np.ndarray:
        """``|psi|^2`` as float64 (parallel)."""
        out = np.empty(len(self.re))
        _abs2(self.re, self.im, out)
        return out

    def amplitudes(self) -> np.ndarray:
        """The state as one complex128 array (a copy)."""
        out = np.empty(len(self.re), dtype=np.complex128)
        _combine(self.re, self.im, out)
        return out


def evolve(model: Ising, gammas, betas, *, state: State | None = None) -> State:
    """Final QAOA state of ``model`` as a :class:`State` (see :func:`simulate`).

    ``state`` is reused as the buffer when given (saves allocations in loops).
    """
    if not isinstance(model, Ising):
        raise TypeError(f"model: expected an Ising, got {type(model).__name__}")
    n = model.n
    if n < 1 or n > MAX_QUBITS:
        raise ValueError(f"model: expected 1 to {MAX_QUBITS} qubits, got {n}")
    g, b = _check_angles(gammas, betas)
    size = 1 << n
    if state is None or len(state.re) != size:
        state = State(np.empty(size), np.empty(size))
    re, im = state.re, state.im
    re[:] = 1.0 / np.sqrt(size)
    im[:] = 0.0
    L, Q = diagonal_tables(model)
    P = None
    for gamma, beta in zip(g, b):
        A, P = phase_tables(L, Q, gamma, n, P)
        P02 = P[1:3]
        c, s = np.cos(beta), np.sin(beta)
        _phase_low_mixer(re, im, n, A.real.copy(), A.imag.copy(), P02.real.copy(), P02.imag.copy(), P, c, s)
        g0 = _LOW
        while g0 < n:
            gs = min(_LOW, n - g0)
            _mixer_group(re, im, n, g0, gs, c, s)
            g0 += gs
    return state


def simulate(model: Ising, gammas, betas) -> np.ndarray:
    """Final QAOA state of ``model`` for layers ``(gammas[l], betas[l])`` (module docstring).

    Parameters
    ----------
    model : Ising
        The cost Hamiltonian, at most :data:`MAX_QUBITS` qubits.
    gammas, betas : sequences of float, same length ``p``
        Phase and mixer angles, ``exp(-i beta X) exp(-i gamma H)`` per layer.

    Returns
    -------
    psi : (2^n,) complex128
        Little-endian amplitudes, normalised. (:func:`evolve` avoids the
        complex copy when only probabilities are needed.)
    """
    return evolve(model, gammas, betas).amplitudes()


def probabilities(psi) -> np.ndarray:
    """``|psi|^2`` as float64 (parallel), from a :class:`State` or a complex array."""
    if isinstance(psi, State):
        return psi.probabilities()
    out = np.empty(len(psi))
    _abs2c(np.ascontiguousarray(psi, dtype=np.complex128), out)
    return out


def expectation(model_or_diag, psi_or_probs) -> float:
    """``<H> = sum_b |psi_b|^2 E(b)`` from an Ising (or its diagonal) and a state (or probabilities)."""
    d = diagonal(model_or_diag) if isinstance(model_or_diag, Ising) else np.asarray(model_or_diag)
    if isinstance(psi_or_probs, State) or psi_or_probs.dtype.kind == "c":
        p = probabilities(psi_or_probs)
    else:
        p = psi_or_probs
    return float(np.dot(p, d))


def sample(probs: np.ndarray, shots: int, rng: np.random.Generator) -> np.ndarray:
    """``shots`` basis states drawn from ``probs`` (int64, in draw order), seeded by ``rng``.

    Inverse-CDF sampling: ``searchsorted(cumsum(probs), u * total)`` for
    ``u = rng.random(shots)``; the same generator state gives the same samples.
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy Generator, got {type(rng).__name__}")
    if int(shots) != shots or shots < 1:
        raise ValueError(f"shots: expected a positive integer, got {shots!r}")
    cdf = np.cumsum(probs)
    u = rng.random(int(shots)) * cdf[-1]
    idx = np.searchsorted(cdf, u, side="right")
    return np.minimum(idx, len(cdf) - 1).astype(np.int64)


def sample_counts(probs: np.ndarray, shots: int, rng: np.random.Generator) -> np.ndarray:
    """Histogram (length ``len(probs)``) of :func:`sample`."""
    return np.bincount(sample(probs, shots, rng), minlength=len(probs))
