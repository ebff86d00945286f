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

How it is fast (QOKit's cache blocking and cached phase, and more):

- **No diagonal in the loop.** ``H`` is quadratic, so it splits at qubit 10
  (:func:`split_tables`): ``E(b) = E_lo[v] + E_hi[h] + sum_{i<10} F[h, i] z_i(v)``
  with ``v`` the low 10 bits and ``h`` the rest. A layer exponentiates
  ``E_lo`` once (1024 entries); inside a block of fixed ``h`` the field term
  is the outer product of two 32-entry tables. The phase is three complex
  multiplications per amplitude from tables in L1.
- **Two qubits per sweep.** ``exp(-i beta X)`` is ``cos(beta) (a - i tan(beta) b)``
  with the scalar carried to the next layer (four fused multiply-adds per
  pair); two qubits are applied per pass over a tile (four rows in
  registers), halving loads and stores.
- **Blocks and super-blocks.** Phase and the mixer on qubits 0..9 run on a
  block of 1024 amplitudes while it sits in L1; 32 such blocks form a
  super-block of 2^15 (512 KiB, in L2), mixed on qubits 10..14 before it is
  left. The remaining qubits go five at a time through in-place,
  C-contiguous 4-D views (tiles of 32 rows x 512 amplitudes). At 20 qubits
  a layer is two passes over memory.
- **Sampling** straight from the split state: 8-lane block sums, one sort of
  the seeded uniforms and one scan per block give the indices
  ``searchsorted(cumsum(p), u)`` would, without the cumulative-sum array.

Work is split over threads with numba ``prange`` in contiguous ranges (2
cores here); the arithmetic does not depend on the split, so one thread and
two give the same bits. Arrays start on page boundaries. Memory is the
state (16 B x 2^n: 1 GiB at 26 qubits), plus the probabilities only when
asked for (8 B x 2^n).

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

from ..formulations.qubo import Ising, diagonal

__all__ = [
    "MAX_QUBITS",
    "State",
    "evolve",
    "simulate",
    "probabilities",
    "expectation",
    "sample",
    "sample_counts",
    "split_tables",
]

#: Largest qubit count accepted (2^30 complex128 = 16 GiB; 26 is tested).
MAX_QUBITS = 30

_LOW = 10  # index bits of a block: the phase and the mixer on qubits 0..9 run while it is in L1
_SUPER = 15  # index bits of a super-block (2^15 x 16 B = 512 KiB, in L2): qubits 10..14 join the block pass
_GROUP = 5  # qubits per high mixer pass (2^5 rows of a tile)
_TILE = 512  # contiguous amplitudes per row of a high-pass tile (32 x 512 x 16 B = 256 KiB, in L2)
_SAMPLE_BLOCK = 4096  # amplitudes per block of the sampler (fixed, so results do not depend on threads)

_FM = {"contract"}  # fused multiply-add only: no reassociation, results stay exact to rounding


@numba.njit(cache=True, inline="always", fastmath=_FM)
def _bf(xr, xi, yr, yi, t, swap):  # pragma: no cover - compiled
    """exp(-i beta X) up to a scalar on one pair ``(x, y)`` of split complex amplitudes.

    With ``t = tan beta`` the rotation is ``cos(beta) (x - i t y, y - i t x)``;
    with ``t = -cot beta`` and ``swap`` it is ``-i sin(beta) (y - i t x, x - i t y)``.
    The scalar is left to the caller (:func:`_mixer_scalar`): four fused
    multiply-adds per pair.
    """
    if swap:
        return yr + t * xi, yi - t * xr, xr + t * yi, xi - t * yr
    return xr + t * yi, xi - t * yr, yr + t * xi, yi - t * xr


@numba.njit(cache=True, fastmath=_FM)
def _mix_tile(X, Y, o, c, nbits, t, swap):  # pragma: no cover - compiled
    """The mixer on the row bits of the tile ``X[o, :, c, :]`` of 4-D C-contiguous views.

    ``X``/``Y`` (real/imaginary) have shape ``(outer, 2^nbits, ncol, m)``; row
    bit ``j`` is one qubit, and a pair of rows is combined element by element
    over ``m`` contiguous amplitudes (the loop LLVM vectorises). Two qubits
    are applied per sweep (four rows held in registers), which halves the
    loads and stores of one qubit at a time.
    """
    rows = X.shape[1]
    m = X.shape[3]
    j = 0
    while j + 1 < nbits:
        s = 1 << j
        for r0 in range(0, rows, 4 * s):
            for r in range(r0, r0 + s):
                for l in range(m):
                    a0r, a0i = X[o, r, c, l], Y[o, r, c, l]
                    a1r, a1i = X[o, r + s, c, l], Y[o, r + s, c, l]
                    a2r, a2i = X[o, r + 2 * s, c, l], Y[o, r + 2 * s, c, l]
                    a3r, a3i = X[o, r + 3 * s, c, l], Y[o, r + 3 * s, c, l]
                    a0r, a0i, a1r, a1i = _bf(a0r, a0i, a1r, a1i, t, swap)
                    a2r, a2i, a3r, a3i = _bf(a2r, a2i, a3r, a3i, t, swap)
                    a0r, a0i, a2r, a2i = _bf(a0r, a0i, a2r, a2i, t, swap)
                    a1r, a1i, a3r, a3i = _bf(a1r, a1i, a3r, a3i, t, swap)
                    X[o, r, c, l], Y[o, r, c, l] = a0r, a0i
                    X[o, r + s, c, l], Y[o, r + s, c, l] = a1r, a1i
                    X[o, r + 2 * s, c, l], Y[o, r + 2 * s, c, l] = a2r, a2i
                    X[o, r + 3 * s, c, l], Y[o, r + 3 * s, c, l] = a3r, a3i
        j += 2
    if j < nbits:
        s = 1 << j
        for r0 in range(0, rows, 2 * s):
            for r in range(r0, r0 + s):
                for l in range(m):
                    X[o, r, c, l], Y[o, r, c, l], X[o, r + s, c, l], Y[o, r + s, c, l] = _bf(
                        X[o, r, c, l], Y[o, r, c, l], X[o, r + s, c, l], Y[o, r + s, c, l], t, swap
                    )


@numba.njit(cache=True, fastmath=_FM)
def _mix_low3(re, im, o, B, t, swap):  # pragma: no cover - compiled
    """The mixer on qubits 0, 1, 2: eight consecutive amplitudes held in registers."""
    for g in range(o, o + B, 8):
        a0r, a1r, a2r, a3r = re[g], re[g + 1], re[g + 2], re[g + 3]
        a4r, a5r, a6r, a7r = re[g + 4], re[g + 5], re[g + 6], re[g + 7]
        a0i, a1i, a2i, a3i = im[g], im[g + 1], im[g + 2], im[g + 3]
        a4i, a5i, a6i, a7i = im[g + 4], im[g + 5], im[g + 6], im[g + 7]
        a0r, a0i, a1r, a1i = _bf(a0r, a0i, a1r, a1i, t, swap)
        a2r, a2i, a3r, a3i = _bf(a2r, a2i, a3r, a3i, t, swap)
        a4r, a4i, a5r, a5i = _bf(a4r, a4i, a5r, a5i, t, swap)
        a6r, a6i, a7r, a7i = _bf(a6r, a6i, a7r, a7i, t, swap)
        a0r, a0i, a2r, a2i = _bf(a0r, a0i, a2r, a2i, t, swap)
        a1r, a1i, a3r, a3i = _bf(a1r, a1i, a3r, a3i, t, swap)
        a4r, a4i, a6r, a6i = _bf(a4r, a4i, a6r, a6i, t, swap)
        a5r, a5i, a7r, a7i = _bf(a5r, a5i, a7r, a7i, t, swap)
        a0r, a0i, a4r, a4i = _bf(a0r, a0i, a4r, a4i, t, swap)
        a1r, a1i, a5r, a5i = _bf(a1r, a1i, a5r, a5i, t, swap)
        a2r, a2i, a6r, a6i = _bf(a2r, a2i, a6r, a6i, t, swap)
        a3r, a3i, a7r, a7i = _bf(a3r, a3i, a7r, a7i, t, swap)
        re[g], re[g + 1], re[g + 2], re[g + 3] = a0r, a1r, a2r, a3r
        re[g + 4], re[g + 5], re[g + 6], re[g + 7] = a4r, a5r, a6r, a7r
        im[g], im[g + 1], im[g + 2], im[g + 3] = a0i, a1i, a2i, a3i
        im[g + 4], im[g + 5], im[g + 6], im[g + 7] = a4i, a5i, a6i, a7i


@numba.njit(cache=True, fastmath=_FM)
def _mix_q34(re, im, o, B, t, swap):  # pragma: no cover - compiled
    """The mixer on qubits 3 and 4: four runs of 8 at constant offsets (no runtime alias checks)."""
    for g in range(o, o + B, 32):
        for l in range(8):
            i = g + l
            a0r, a0i = re[i], im[i]
            a1r, a1i = re[i + 8], im[i + 8]
            a2r, a2i = re[i + 16], im[i + 16]
            a3r, a3i = re[i + 24], im[i + 24]
            a0r, a0i, a1r, a1i = _bf(a0r, a0i, a1r, a1i, t, swap)
            a2r, a2i, a3r, a3i = _bf(a2r, a2i, a3r, a3i, t, swap)
            a0r, a0i, a2r, a2i = _bf(a0r, a0i, a2r, a2i, t, swap)
            a1r, a1i, a3r, a3i = _bf(a1r, a1i, a3r, a3i, t, swap)
            re[i], im[i] = a0r, a0i
            re[i + 8], im[i + 8] = a1r, a1i
            re[i + 16], im[i + 16] = a2r, a2i
            re[i + 24], im[i + 24] = a3r, a3i


@numba.njit(cache=True, fastmath=_FM)
def _mix_strided(re, im, o, B, s, t, swap):  # pragma: no cover - compiled
    """The mixer on the qubit of stride ``s`` inside ``re/im[o:o+B]`` (tiny blocks only)."""
    for i0 in range(o, o + B, 2 * s):
        for k in range(s):
            i = i0 + k
            j = i + s
            re[i], im[i], re[j], im[j] = _bf(re[i], im[i], re[j], im[j], t, swap)


@numba.njit(cache=True)
def _doubling(outr, outi, cos, sin, c0r, c0i):  # pragma: no cover - compiled
    """``out[k] = c0 prod_i exp(-i th_i z_i(k))`` for every k < 2^len(cos) (z = 1 - 2 bit), by doubling.

    ``cos``, ``sin`` hold ``cos th_i``, ``sin th_i``.
    """
    outr[0], outi[0] = c0r, c0i
    size = 1
    for i in range(len(cos)):
        c, s = cos[i], sin[i]
        for k in range(size):
            xr, xi = outr[k], outi[k]
            outr[k + size], outi[k + size] = xr * c - xi * s, xr * s + xi * c  # bit 1: z = -1
            outr[k], outi[k] = xr * c + xi * s, xi * c - xr * s  # bit 0: z = +1
        size *= 2


@numba.njit(cache=True, fastmath=_FM)
def _block(re, im, h, lb, a, tr, ti, ce, se, cF, sF, kr, ki, t, swap, init, amp0, alr, ali, ber, bei):  # pragma: no cover - compiled
    """Block ``h`` of 2^lb amplitudes: the phase, then the mixer on qubits 0..lb-1 (see :func:`_layer_low_py`)."""
    b = lb - a
    C = 1 << a
    R = 1 << b
    B = 1 << lb
    o = h * B
    cr, ci = ce[h], -se[h]
    _doubling(alr, ali, cF[h, :a], sF[h, :a], 1.0, 0.0)
    _doubling(ber, bei, cF[h, a:], sF[h, a:], cr * kr - ci * ki, cr * ki + ci * kr)
    for w in range(R):
        gr, gi = ber[w], bei[w]
        p = o + w * C
        q = w * C
        xr_ = re[p : p + C]
        xi_ = im[p : p + C]
        tr_ = tr[q : q + C]
        ti_ = ti[q : q + C]
        for u in range(C):
            fr = tr_[u] * alr[u] - ti_[u] * ali[u]
            fi = tr_[u] * ali[u] + ti_[u] * alr[u]
            fr, fi = fr * gr - fi * gi, fr * gi + fi * gr
            xr, xi = (amp0, 0.0) if init else (xr_[u], xi_[u])  # |+>^n is not read, only written
            xr_[u] = xr * fr - xi * fi
            xi_[u] = xr * fi + xi * fr
    X = re[o : o + B]
    Y = im[o : o + B]
    _mix_tile(X.reshape(1, R, 1, C), Y.reshape(1, R, 1, C), 0, 0, b, t, swap)
    if C == 32:
        _mix_q34(re, im, o, B, t, swap)
        _mix_low3(re, im, o, B, t, swap)
    elif C >= 8:
        _mix_tile(X.reshape(1, B // 8, 1, 8), Y.reshape(1, B // 8, 1, 8), 0, 0, a - 3, t, swap)
        _mix_low3(re, im, o, B, t, swap)
    else:
        s = C >> 1
        while s >= 1:
            _mix_strided(re, im, o, B, s, t, swap)
            s >>= 1


def _layer_low_py(re, im, n, tr, ti, ce, se, cF, sF, kr, ki, t, swap, init, nwork):  # pragma: no cover - compiled
    """The phase and the mixer on qubits 0..min(n, 15)-1, one super-block of 2^15 amplitudes at a time.

    A super-block is 32 blocks of 2^10. Each block (index ``h``, the value of
    qubits 10..n-1) fixes ``E_hi[h]`` and the fields ``F[h, i]`` its qubits
    put on qubits ``i < 10``. With the block seen as a ``2^b x 2^a`` matrix
    (row bits ``w``, column bits ``u``) the phase is
    ``exp(-i gamma (E_lo[v] + E_hi[h] + sum_i F[h, i] z_i(v))) =
    T[v] * alpha_h[u] * beta_h[w]``: ``T = tr + i ti`` is the layer's table
    of ``exp(-i gamma E_lo)`` (2^10 entries), ``alpha`` and ``beta`` have
    2^a and 2^b entries built from ``a + b`` sines and cosines per block.
    Then the block's mixer: the row qubits (rows of ``2^a`` contiguous
    amplitudes), qubits 3..a-1 (rows of 8) and qubits 0..2 (registers), all
    while it is in L1. Once its 32 blocks are done, the super-block (in L2)
    is mixed on qubits 10..14 as 32 rows of 2^10. ``kr + i ki`` is the
    previous mixer's scalar; ``init`` starts from ``|+>^n`` without reading
    the state.
    """
    lb = min(n, _LOW)
    a = lb // 2
    amp0 = 1.0 / np.sqrt(1 << n)
    sb = min(n, _SUPER)
    nsub = 1 << (sb - lb)
    nsuper = (1 << n) >> sb
    X = re.reshape(nsuper, nsub, 1, 1 << lb)
    Y = im.reshape(nsuper, nsub, 1, 1 << lb)
    for wk in numba.prange(nwork):
        alr = np.empty(1 << a)
        ali = np.empty(1 << a)
        ber = np.empty(1 << (lb - a))
        bei = np.empty(1 << (lb - a))
        for sup in range(wk * nsuper // nwork, (wk + 1) * nsuper // nwork):
            for h in range(sup * nsub, (sup + 1) * nsub):
                _block(re, im, h, lb, a, tr, ti, ce, se, cF, sF, kr, ki, t, swap, init, amp0, alr, ali, ber, bei)
            if sb > lb:
                _mix_tile(X, Y, sup, 0, sb - lb, t, swap)


def _mixer_high_py(re, im, n, g0, gs, tl, t, swap, nwork):  # pragma: no cover - compiled
    """The mixer on qubits ``g0 .. g0+gs-1`` (``g0 >= 10``), in place, one tile at a time.

    The state is viewed as ``(outer, 2^gs, ncol, tl)``: a tile is 2^gs rows of
    ``tl`` contiguous amplitudes (whole cache lines and pages), mixed while
    it sits in L2. No copy: the view is C-contiguous, so the row loop
    vectorises.
    """
    rows = 1 << gs
    tl = min(tl, 1 << g0)
    ncol = (1 << g0) // tl
    nouter = (1 << n) >> (g0 + gs)
    X = re.reshape(nouter, rows, ncol, tl)
    Y = im.reshape(nouter, rows, ncol, tl)
    ntiles = nouter * ncol
    for wk in numba.prange(nwork):
        for tile in range(wk * ntiles // nwork, (wk + 1) * ntiles // nwork):
            _mix_tile(X, Y, tile // ncol, tile % ncol, gs, t, swap)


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
def _energy(x, q0, q1, h, J):  # pragma: no cover - compiled
    """Fields and couplings among qubits ``q0 .. q1-1`` at basis state ``x``."""
    e = 0.0
    for i in range(q0, q1):
        zi = 1.0 - 2.0 * ((x >> i) & 1)
        e += h[i] * zi
        for j in range(i + 1, q1):
            e += J[i, j] * zi * (1.0 - 2.0 * ((x >> j) & 1))
    return e


@numba.njit(cache=True, parallel=True)
def _split_kernel(n, lb, h, J, offset, e_lo, e_hi, F):  # pragma: no cover - compiled
    for v in range(len(e_lo)):
        e_lo[v] = _energy(v, 0, lb, h, J)
    for k in numba.prange(len(e_hi)):
        x = k << lb
        e_hi[k] = offset + _energy(x, lb, n, h, J)
        for i in range(lb):
            f = 0.0
            for j in range(lb, n):
                f += J[i, j] * (1.0 - 2.0 * ((x >> j) & 1))
            F[k, i] = f


def split_tables(model: Ising) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(E_lo, E_hi, F)``: the diagonal of ``model`` split at qubit ``lb = min(n, 10)``.

    ``E(b) = E_lo[b & (2^lb - 1)] + E_hi[b >> lb] + sum_{i < lb} F[b >> lb, i] z_i(b)``
    with ``z_i = 1 - 2 bit_i``: ``E_lo`` holds the fields and couplings among
    qubits ``< lb`` (2^lb values), ``E_hi`` those among the others plus the
    offset (2^(n - lb) values), ``F[h, i] = sum_{j >= lb} J_ij z_j(h)`` the
    couplings across. Computed directly from the formula (``O(2^n / 2^lb * n^2)``).
    """
    n = model.n
    lb = min(n, _LOW)
    e_lo = np.empty(1 << lb)
    e_hi = np.empty(1 << (n - lb))
    F = np.empty((1 << (n - lb), lb))
    _split_kernel(n, lb, model.h, model.J, model.offset, e_lo, e_hi, F)
    return e_lo, e_hi, F


def _abs2_py(re, im, out):  # pragma: no cover - compiled
    for i in numba.prange(len(re)):
        out[i] = re[i] * re[i] + im[i] * im[i]


@numba.njit(cache=True, inline="always")
def _w(a, b, squares, i):  # pragma: no cover - compiled
    return a[i] * a[i] + b[i] * b[i] if squares else a[i]


@numba.njit(cache=True, inline="always")
def _w8(a, b, squares, i):  # pragma: no cover - compiled
    """The sum of the 8 weights from ``i``, in a fixed pairwise order."""
    return ((_w(a, b, squares, i) + _w(a, b, squares, i + 1)) + (_w(a, b, squares, i + 2) + _w(a, b, squares, i + 3))) + (
        (_w(a, b, squares, i + 4) + _w(a, b, squares, i + 5)) + (_w(a, b, squares, i + 6) + _w(a, b, squares, i + 7))
    )


def _block_sums_py(a, b, squares, bs, out):  # pragma: no cover - compiled
    """``out[k]`` = the sum of block ``k`` (``bs`` entries) of ``a^2 + b^2`` (``squares``) or ``a``.

    Eight running sums (one per lane of a row of 8) combined in a fixed
    order: the result does not depend on the thread count.
    """
    for k in numba.prange(len(out)):
        x = a[k * bs : (k + 1) * bs].reshape(bs // 8, 8)
        y = b[k * bs : (k + 1) * bs].reshape(bs // 8, 8)
        acc = np.zeros(8)
        for r in range(bs // 8):
            for j in range(8):
                acc[j] += x[r, j] * x[r, j] + y[r, j] * y[r, j] if squares else x[r, j]
        out[k] = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))


def _scan_py(a, b, squares, bs, cum, us, first, out):  # pragma: no cover - compiled
    """Inverse CDF inside each block: ``out[j]`` = the first index whose running sum exceeds ``us[j]``.

    ``us`` is sorted and ``us[first[k]:first[k+1]]`` fall in block ``k``,
    whose running sum starts at ``cum[k-1]`` and advances 8 weights at a
    time until a draw falls inside. A draw that rounding leaves past the
    block's end gets its last index.
    """
    for k in numba.prange(len(first) - 1):
        j, e = first[k], first[k + 1]
        if j == e:
            continue
        run = cum[k - 1] if k > 0 else 0.0
        lo = k * bs
        for i0 in range(lo, lo + bs, 8):
            s8 = _w8(a, b, squares, i0)
            if us[j] < run + s8:
                for i in range(i0, i0 + 8):
                    run += _w(a, b, squares, i)
                    while j < e and us[j] < run:
                        out[j] = i
                        j += 1
                if j == e:
                    break
            else:
                run += s8
        while j < e:
            out[j] = lo + bs - 1
            j += 1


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
    return numba.njit(parallel=parallel, cache=True, fastmath=_FM)(copy)


_layer_low_par = _compile(_layer_low_py, True)
_layer_low_ser = _compile(_layer_low_py, False)
_mixer_high_par = _compile(_mixer_high_py, True)
_mixer_high_ser = _compile(_mixer_high_py, False)
_abs2_par = _compile(_abs2_py, True)
_abs2_ser = _compile(_abs2_py, False)
_block_sums_par = _compile(_block_sums_py, True)
_block_sums_ser = _compile(_block_sums_py, False)
_scan_par = _compile(_scan_py, True)
_scan_ser = _compile(_scan_py, False)

#: Below this many qubits the serial kernels are used: a parallel region costs
#: more to start (and far more on a loaded machine) than the work it splits
#: (measured at 16 qubits, p = 5, under load: serial 33 ms, parallel 98 ms).
PARALLEL_MIN_QUBITS = 18


def _abs2(re, im, out):
    (_abs2_par if len(re) >= 1 << PARALLEL_MIN_QUBITS else _abs2_ser)(re, im, out)


def _draw(a, b, squares: bool, shots, rng: np.random.Generator) -> np.ndarray:
    """Inverse-CDF draws from the weights ``a^2 + b^2`` (``squares``) or ``a``, in draw order.

    ``u = rng.random(shots) * total``; block sums locate each draw's block,
    one scan per block finds its index. Two passes over the weights
    instead of a cumulative-sum array; the same generator state gives the
    same samples.
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy Generator, got {type(rng).__name__}")
    if int(shots) != shots or shots < 1:
        raise ValueError(f"shots: expected a positive integer, got {shots!r}")
    size = len(a)
    bs = min(size, _SAMPLE_BLOCK)
    if size % bs or bs % 8:  # tiny or odd lengths: the obvious way
        w = a * a + b * b if squares else np.asarray(a, dtype=np.float64)
        cdf = np.cumsum(w)
        idx = np.searchsorted(cdf, rng.random(int(shots)) * cdf[-1], side="right")
        return np.minimum(idx, size - 1).astype(np.int64)
    par = size >= 1 << PARALLEL_MIN_QUBITS
    sums = np.empty(size // bs)
    (_block_sums_par if par else _block_sums_ser)(a, b, squares, bs, sums)
    cum = np.cumsum(sums)
    u = rng.random(int(shots)) * cum[-1]
    order = np.argsort(u)  # equal draws give equal indices, so how ties are ordered does not matter
    us = u[order]
    blk = np.minimum(np.searchsorted(cum, us, side="right"), len(cum) - 1)
    first = np.searchsorted(blk, np.arange(len(cum) + 1), side="left")
    idx = np.empty(len(us), dtype=np.int64)
    (_scan_par if par else _scan_ser)(a, b, squares, bs, cum, us, first, idx)
    out = np.empty_like(idx)
    out[order] = idx
    return out


@numba.njit(parallel=True, cache=True)
def _abs2c(psi, out):  # pragma: no cover - compiled
    for i in numba.prange(len(psi)):
        out[i] = psi[i].real * psi[i].real + psi[i].imag * psi[i].imag


@numba.njit(parallel=True, cache=True)
def _combine(re, im, out):  # pragma: no cover - compiled
    for i in numba.prange(len(re)):
        out[i] = complex(re[i], im[i])


def _aligned_empty(size: int, align: int = 4096) -> np.ndarray:
    """An uninitialised float64 array whose data starts on an ``align``-byte boundary.

    numpy's large arrays start 16 bytes into a page, so every other 32-byte
    vector load of a row straddles two cache lines and the two threads share
    the line at each tile boundary. (The A/B of aligned against numpy's
    arrays was within this host's noise; the alignment costs nothing.)
    """
    buf = np.empty(size + align // 8)
    off = (-buf.ctypes.data % align) // 8
    return buf[off : off + size]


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

    def sample(self, shots: int, rng: np.random.Generator) -> np.ndarray:
        """``shots`` basis states drawn from ``|psi|^2`` (as :func:`sample`, without the probability array)."""
        return _draw(self.re, self.im, True, shots, rng)


def evolve(model: Ising, gammas, betas, *, state: State | None = None) -> State:
    """Final QAOA state of ``model`` as a :class:`State` (see :func:`simulate`).

    ``state`` is reused as the buffer when given (saves allocations in loops).
    A layer is one pass over super-blocks of 2^15 amplitudes (phase and the
    mixer on qubits 0-14) and one in-place pass per 5 further qubits.
    """
    if not isinstance(model, Ising):
        raise TypeError(f"model: expected an Ising, got {type(model).__name__}")
    n = model.n
    if n < 1 or n > MAX_QUBITS:
        raise ValueError(f"model: expected 1 to {MAX_QUBITS} qubits, got {n}")
    g, b = _check_angles(gammas, betas)
    size = 1 << n
    if state is None or len(state.re) != size:
        state = State(_aligned_empty(size), _aligned_empty(size))
    re, im = state.re, state.im
    e_lo, e_hi, F = split_tables(model)
    par = n >= PARALLEL_MIN_QUBITS
    layer_low = _layer_low_par if par else _layer_low_ser
    mixer = _mixer_high_par if par else _mixer_high_ser
    nwork = max(1, numba.get_num_threads()) if par else 1
    pending = 1.0 + 0.0j  # scalar of the last mixer, folded into the next phase pass
    for layer, (gamma, beta) in enumerate(zip(g, b)):
        x, y, z = float(gamma) * e_lo, float(gamma) * e_hi, float(gamma) * F
        tr, ti = np.cos(x), -np.sin(x)
        t, swap, factor = _mixer_scalar(float(beta), n)
        layer_low(re, im, n, tr, ti, np.cos(y), np.sin(y), np.cos(z), np.sin(z), pending.real, pending.imag, t, swap, layer == 0, nwork)
        g0 = min(n, _SUPER)
        while g0 < n:
            gs = min(_GROUP, n - g0)
            mixer(re, im, n, g0, gs, _TILE, t, swap, nwork)
            g0 += gs
        pending = factor
    if len(g) == 0:  # no layer: |+>^n
        re[:] = 1.0 / np.sqrt(size)
        im[:] = 0.0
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

    Inverse-CDF sampling: index ``i`` for ``u = rng.random(shots) * sum(probs)``
    when the running sum of ``probs`` first exceeds ``u`` (what
    ``searchsorted(cumsum(probs), u, side="right")`` gives), found by block
    sums and one scan per block; the same generator state gives the same samples.
    """
    p = np.ascontiguousarray(probs, dtype=np.float64)
    return _draw(p, p, False, shots, rng)


def sample_counts(probs: np.ndarray, shots: int, rng: np.random.Generator) -> np.ndarray:
    """Histogram (length ``len(probs)``) of :func:`sample`."""
    return np.bincount(sample(probs, shots, rng), minlength=len(probs))
