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

import types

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
_TILE = 64  # contiguous amplitudes per row of a high-group tile (measured: 64 beats 16 by 2x)


@numba.njit(cache=True, inline="always")
def _butterflies(ar, ai, br, bi, t, swap):  # pragma: no cover - compiled
    """exp(-i beta X) up to a scalar on the pairs (a[l], b[l]) of four 1-D views.

    With ``t = tan beta`` the rotation is ``cos(beta) (a - i t b, b - i t a)``;
    with ``t = -cot beta`` and ``swap`` it is ``-i sin(beta) (b - i t a, a - i t b)``.
    The scalar is left to the caller (:func:`_mixer_scalar`), so a pair costs
    four fused multiply-adds. Written over views indexed from 0 so that LLVM
    vectorises the loop.
    """
    if swap:
        for l in range(len(ar)):
            xr, xi, yr, yi = ar[l], ai[l], br[l], bi[l]
            ar[l] = yr + t * xi
            ai[l] = yi - t * xr
            br[l] = xr + t * yi
            bi[l] = xi - t * yr
    else:
        for l in range(len(ar)):
            xr, xi, yr, yi = ar[l], ai[l], br[l], bi[l]
            ar[l] = xr + t * yi
            ai[l] = xi - t * yr
            br[l] = yr + t * xi
            bi[l] = yi - t * xr


@numba.njit(cache=True, inline="always")
def _butterflies_strided(re, im, lo, hi, step, t, swap):  # pragma: no cover - compiled
    """:func:`_butterflies` on the pairs ``(i, i + step)`` of ``re/im[lo:hi]`` for small ``step``."""
    xre = re[lo:hi]
    xim = im[lo:hi]
    for i0 in range(0, hi - lo, 2 * step):
        for k in range(step):
            i = i0 + k
            j = i + step
            xr, xi, yr, yi = xre[i], xim[i], xre[j], xim[j]
            if swap:
                xre[i] = yr + t * xi
                xim[i] = yi - t * xr
                xre[j] = xr + t * yi
                xim[j] = xi - t * yr
            else:
                xre[i] = xr + t * yi
                xim[i] = xi - t * yr
                xre[j] = yr + t * xi
                xim[j] = yi - t * xr


def _mixer_scalar(beta: float, n: int) -> tuple[float, bool, complex]:
    """``(t, swap, factor)``: the butterfly parameter and the scalar ``factor`` of all n qubits.

    ``|cos beta| >= |sin beta|``: ``t = tan beta``, factor ``cos(beta)^n``;
    otherwise ``t = -cot beta``, swapped outputs, factor ``(-i sin beta)^n``.
    Either way ``|t| <= 1``, so no precision is lost.
    """
    c, s = np.cos(beta), np.sin(beta)
    if abs(c) >= abs(s):
        return s / c, False, complex(c) ** n
    return -c / s, True, (-1j * s) ** n


@numba.njit(cache=True, inline="always")
def _cmul_rows(xr, xi, fr, fi):  # pragma: no cover - compiled
    """x *= f elementwise on split complex views."""
    for v in range(len(xr)):
        a, b = xr[v], xi[v]
        xr[v] = a * fr[v] - b * fi[v]
        xi[v] = a * fi[v] + b * fr[v]


def phase_tables(L: np.ndarray, Q: np.ndarray, gamma: float, n: int) -> tuple[np.ndarray, ...]:
    """Per-layer phase tables of ``exp(-i gamma E)`` for the amplitude loop, split re/im.

    Returns ``(Ar, Ai, Pr, Pi)``: ``Ar + i Ai = exp(-i gamma (L_0[v] + Q_01[x1, v]))``
    of shape ``(r1, r0)`` (``r0`` values of chunk 0, ``r1`` of chunk 1), and
    ``Pr + i Pi`` of shape ``(2, r2, r0)`` holding ``exp(-i gamma Q_02)`` and
    ``exp(-i gamma Q_03)`` (``r2`` the values of chunks 2 and 3; a 1 x 1 dummy
    when ``n <= 16``). The per-row factor of the higher chunks is computed in
    the kernel from ``L`` and ``Q``. Costs ``r0 * (r1 + 2 r2)`` sines and cosines.
    """
    w = [max(0, min(8, n - 8 * c)) for c in range(4)]
    size = [1 << x if x else 1 for x in w]
    r0, r1 = size[0], size[1]
    x = gamma * (L[0][None, :r0] + Q[0][:r1, :r0])
    Ar, Ai = np.cos(x), -np.sin(x)
    if n > 16:
        r2 = size[2]
        y = gamma * Q[1:3, :r2, :r0]
        Pr, Pi = np.cos(y), -np.sin(y)
    else:
        Pr = Pi = np.ones((2, 1, 1))
    return Ar, Ai, Pr, Pi


def _phase_low_mixer_py(re, im, n, Ar, Ai, Pr, Pi, L, Q, gamma, kr, ki, t, swap):  # pragma: no cover - compiled
    """psi[b] *= exp(-i gamma E(b)), then exp(-i beta X) on qubits 0..min(n,10)-1.

    The state is split into real and imaginary parts so every loop vectorises.
    Rows of 2^min(n, 8) amplitudes share the chunks 1..3: the row factor is
    ``exp(-i gamma (L_1 + L_2 + L_3 + Q_12 + Q_13 + Q_23))`` (one sincos per
    row), times the pending scalar ``kr + i ki`` of the previous mixer.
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
            e = L[1, x1] + L[2, x2] + L[3, x3] + Q[3, x2, x1] + Q[4, x3, x1] + Q[5, x3, x2]
            er, ei = np.cos(gamma * e), -np.sin(gamma * e)
            br, bi = er * kr - ei * ki, er * ki + ei * kr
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
            if step < 16:  # short runs: index directly, views would cost more than the work
                _butterflies_strided(re, im, o, o + B, step, t, swap)
            else:
                for i0 in range(o, o + B, 2 * step):
                    j0 = i0 + step
                    _butterflies(re[i0:j0], im[i0:j0], re[j0 : j0 + step], im[j0 : j0 + step], t, swap)


def _mixer_group_py(re, im, n, g0, gs, t, swap, work):  # pragma: no cover - compiled
    """exp(-i beta X) on qubits g0 .. g0+gs-1 (g0 >= 10), one tile at a time.

    ``work`` has shape ``(nwork, 2, 2^gs, tile)``: one reusable buffer per
    parallel worker (fresh buffers per tile cost page faults).
    """
    rows = 1 << gs
    low = 1 << g0
    tl = work.shape[3]
    nlow = low // tl
    nouter = (1 << n) >> (g0 + gs)
    ntiles = nouter * nlow
    nwork = work.shape[0]
    for wk in numba.prange(nwork):
        bre = work[wk, 0]
        bim = work[wk, 1]
        for tile in range(wk, ntiles, nwork):
            outer = tile // nlow
            l0 = (tile % nlow) * tl
            base = (outer << (g0 + gs)) + l0
            for r in range(rows):
                o = base + (r << g0)
                bre[r, :] = re[o : o + tl]
                bim[r, :] = im[o : o + tl]
            for j in range(gs):
                step = 1 << j
                for r0 in range(0, rows, 2 * step):
                    for r in range(r0, r0 + step):
                        _butterflies(bre[r], bim[r], bre[r + step], bim[r + step], t, swap)
            for r in range(rows):
                o = base + (r << g0)
                re[o : o + tl] = bre[r, :]
                im[o : o + tl] = bim[r, :]


def _abs2_py(re, im, out):  # pragma: no cover - compiled
    for i in numba.prange(len(re)):
        out[i] = re[i] * re[i] + im[i] * im[i]


def _compile(func, parallel: bool):
    """njit ``func`` under its own name per variant.

    numba's on-disk cache is keyed by the function's qualified name and line,
    not by ``parallel``: two variants of one function would load each
    other's code (the serial one then launched threads, ~20 ms per call on a
    loaded machine). A renamed copy gets its own cache entry.
    """
    name = func.__name__.replace("_py", "_par" if parallel else "_ser")
    copy = types.FunctionType(func.__code__, func.__globals__, name, func.__defaults__, func.__closure__)
    copy.__qualname__ = name
    return numba.njit(parallel=parallel, cache=True)(copy)


_phase_low_mixer_par = _compile(_phase_low_mixer_py, True)
_phase_low_mixer_ser = _compile(_phase_low_mixer_py, False)
_mixer_group_par = _compile(_mixer_group_py, True)
_mixer_group_ser = _compile(_mixer_group_py, False)
_abs2_par = _compile(_abs2_py, True)
_abs2_ser = _compile(_abs2_py, False)

#: Below this many qubits the serial kernels are used: a parallel region costs
#: more to start (and far more on a loaded machine) than the work it splits
#: (measured at 16 qubits, p = 5, under load: serial 33 ms, parallel 98 ms).
PARALLEL_MIN_QUBITS = 18


def _abs2(re, im, out):
    (_abs2_par if len(re) >= 1 << PARALLEL_MIN_QUBITS else _abs2_ser)(re, im, out)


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

    __slots__ = ("re", "im", "factor")

    def __init__(self, re: np.ndarray, im: np.ndarray, factor: complex = 1.0):
        self.re, self.im = re, im
        self.factor = complex(factor)  #: the amplitudes are factor * (re + i im)

    @property
    def n(self) -> int:
        return int(len(self.re)).bit_length() - 1

    def probabilities(self) -> np.ndarray:
        """``|psi|^2`` as float64 (parallel)."""
        out = np.empty(len(self.re))
        _abs2(self.re, self.im, out)
        if self.factor != 1.0:
            out *= abs(self.factor) ** 2
        return out

    def amplitudes(self) -> np.ndarray:
        """The state as one complex128 array (a copy)."""
        out = np.empty(len(self.re), dtype=np.complex128)
        _combine(self.re, self.im, out)
        if self.factor != 1.0:
            out *= self.factor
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
    state.factor = 1.0 + 0.0j
    re, im = state.re, state.im
    re[:] = 1.0 / np.sqrt(size)
    im[:] = 0.0
    L, Q = diagonal_tables(model)
    par = n >= PARALLEL_MIN_QUBITS
    phase_low = _phase_low_mixer_par if par else _phase_low_mixer_ser
    mixer = _mixer_group_par if par else _mixer_group_ser
    works = {}
    pending = 1.0 + 0.0j  # scalar of the last mixer, folded into the next phase pass
    for gamma, beta in zip(g, b):
        Ar, Ai, Pr, Pi = phase_tables(L, Q, gamma, n)
        t, swap, factor = _mixer_scalar(float(beta), n)
        phase_low(re, im, n, Ar, Ai, Pr, Pi, L, Q, float(gamma), pending.real, pending.imag, t, swap)
        g0 = _LOW
        while g0 < n:
            gs = min(_LOW, n - g0)
            if gs not in works:
                nwork = max(1, numba.get_num_threads()) if par else 1
                works[gs] = np.empty((nwork, 2, 1 << gs, _TILE))
            mixer(re, im, n, g0, gs, t, swap, works[gs])
            g0 += gs
        pending = factor
    state.factor = pending  # applied lazily by probabilities() / amplitudes()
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
