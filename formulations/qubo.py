"""The MWIS of a subgraph as a QUBO / Ising model (paper, section III-B).

The paper's Hamiltonian on the ``k`` nodes of a :class:`Subgraph` is

.. math::

    H = -\\sum_i \\frac{w_i}{2} (z_i + 1)
        + \\lambda \\sum_{(i,j) \\in E} (z_i + 1)(z_j + 1),

with :math:`z_i` the Pauli-Z of qubit ``i``. With :math:`x_i = (z_i + 1)/2`
this is :math:`H = -\\sum_i w_i x_i + 4 \\lambda \\sum_E x_i x_j`, so on an
independent set ``x`` the energy is exactly ``-C(x)`` (minus its weight),
with no extra constant, and each edge inside the set costs ``4 lambda``.

Conventions (fixed here, tested end to end)
-------------------------------------------
- **Qubit order**: qubit ``i`` is local node ``i`` of the subgraph. A basis
  state is an integer ``b`` whose bit ``i`` is the measured value of qubit
  ``i`` (qiskit's little-endian order: in a qiskit count key such as
  ``"0110"`` the *rightmost* character is qubit 0).
- **Selected means |0>**: as in the paper, node ``i`` is selected when
  :math:`(z_i + 1)/2 = 1`, i.e. ``z_i = +1``, i.e. qubit ``i`` measured as
  ``0``. The all-zeros bitstring selects every node. (The QAOA distribution
  over node sets does not depend on this choice: flipping every qubit maps
  ``H(z)`` to ``H(-z)`` and commutes with the mixer and ``|+>^n``.)
- **Ising form**: :math:`H = \\sum_i h_i Z_i + \\sum_{i<j} J_{ij} Z_i Z_j + c`
  with :math:`h_i = -w_i/2 + \\lambda \\deg(i)`, :math:`J_{ij} = \\lambda`
  on edges, :math:`c = -\\sum_i w_i/2 + \\lambda |E|`.
- **Lambda**: the paper uses :math:`\\lambda = \\max_i 4 w_i`. Weights can be
  zero or negative in mode 2 (``w = 2 full - empty``), so the default is
  :math:`\\lambda = 4 \\max_i |w_i|` (the paper's value whenever the largest
  weight is also the largest in absolute value, e.g. always in mode 1), and
  1 for an all-zero subgraph. Any :math:`\\lambda > \\max_i w_i / 4` makes
  every ground state independent (dropping a node of a violated edge gains
  at least ``4 lambda - w_i > 0``).
- **QuadraticProgram**: :func:`to_quadratic_program` has one binary
  variable ``b{i}`` per qubit, *the measured bit*, so ``b_i = 0`` means
  selected. qiskit-optimization maps ``b_i = (1 - Z_i)/2``, hence its
  ``to_ising()`` operator *equals* :func:`to_sparse_pauli_op`'s and its
  offset equals ``Ising.offset``: the documented constant is zero.

Examples
--------
A path 0 - 1 - 2 with weights 3, 4, 3 (lambda = 16):

>>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
>>> m = ising(g)
>>> m.lam, m.h.tolist(), m.offset
(16, [14.5, 30.0, 14.5], 27.0)
>>> d = diagonal(m)
>>> int(np.argmin(d)), float(d.min())       # b = 0b010: nodes 0 and 2 selected
(2, -6.0)
>>> bits_to_nodes(2, 3).tolist()
[0, 2]
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .subgraph import Subgraph

__all__ = [
    "Ising",
    "default_lambda",
    "ising",
    "energy",
    "diagonal",
    "diagonal_tables",
    "MAX_DIAGONAL_QUBITS",
    "to_sparse_pauli_op",
    "to_quadratic_program",
    "selection_masks",
    "basis_states",
    "masks_to_nodes",
    "bits_to_nodes",
    "nodes_to_bits",
    "count_key_to_bits",
    "to_plan",
]

#: Largest qubit count for which :func:`diagonal` builds a dense array
#: (2^30 float64 = 8 GiB); the simulator itself is tested to 26.
MAX_DIAGONAL_QUBITS = 30


def default_lambda(weights) -> int:
    """``4 * max_i |w_i|`` (the paper's ``max_i 4 w_i`` for positive weights), or 1 if all are 0.

    >>> default_lambda([3, 10, 2]), default_lambda([-5, 2]), default_lambda([0, 0])
    (40, 20, 1)
    """
    w = np.asarray(weights, dtype=np.int64)
    m = int(np.abs(w).max()) if w.size else 0
    return 4 * m if m > 0 else 1


@dataclass(frozen=True, eq=False)
class Ising:
    """Diagonal Hamiltonian ``sum_i h_i Z_i + sum_e J_e Z_a Z_b + offset``.

    Parameters
    ----------
    h : (n,) float array
        Local fields.
    edges : (m, 2) int array
        Coupled pairs ``(a, b)`` with ``a < b``, each once.
    couplings : (m,) float array
        ``J`` of each pair.
    offset : float
        Constant, so that :func:`diagonal` is the energy itself.
    lam : float or None
        The penalty that built it (None for a hand-made model).
    """

    h: np.ndarray
    edges: np.ndarray
    couplings: np.ndarray
    offset: float = 0.0
    lam: float | None = None

    def __post_init__(self):
        h = np.asarray(self.h, dtype=np.float64)
        if h.ndim != 1:
            raise ValueError("Ising.h: expected a 1-D array")
        e = np.asarray(self.edges, dtype=np.int64).reshape(-1, 2)
        c = np.asarray(self.couplings, dtype=np.float64).reshape(-1)
        if len(c) != len(e):
            raise ValueError(f"Ising.couplings: expected {len(e)} values (one per edge), got {len(c)}")
        if e.size and (np.any(e[:, 0] >= e[:, 1]) or e.min() < 0 or e.max() >= len(h)):
            raise ValueError("Ising.edges: expected pairs (a, b) with 0 <= a < b < n")
        if e.size and len(np.unique(e, axis=0)) != len(e):
            raise ValueError("Ising.edges: duplicate pair")
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "edges", e)
        object.__setattr__(self, "couplings", c)
        object.__setattr__(self, "offset", float(self.offset))

    @property
    def n(self) -> int:
        return len(self.h)

    @property
    def J(self) -> np.ndarray:
        """Dense symmetric coupling matrix with zero diagonal."""
        j = np.zeros((self.n, self.n))
        if self.edges.size:
            j[self.edges[:, 0], self.edges[:, 1]] = self.couplings
            j[self.edges[:, 1], self.edges[:, 0]] = self.couplings
        return j

    @property
    def scale(self) -> float:
        """Largest absolute coefficient among ``h`` and ``J`` (1 if all zero)."""
        m = max(np.abs(self.h).max(initial=0.0), np.abs(self.couplings).max(initial=0.0))
        return float(m) if m > 0 else 1.0

    def scaled(self, factor: float) -> "Ising":
        """All coefficients and the offset multiplied by ``factor``."""
        return Ising(self.h * factor, self.edges, self.couplings * factor, self.offset * factor, self.lam)

    def energy_of_bits(self, b: int) -> float:
        """Energy of basis state ``b`` (bit i = qubit i, z_i = 1 - 2 b_i); slow, for tests."""
        z = 1.0 - 2.0 * ((int(b) >> np.arange(self.n)) & 1)
        e = float(self.offset + self.h @ z)
        if self.edges.size:
            e += float(self.couplings @ (z[self.edges[:, 0]] * z[self.edges[:, 1]]))
        return e


def _check_sub(sub) -> Subgraph:
    if not isinstance(sub, Subgraph):
        raise TypeError(f"expected a Subgraph, got {type(sub).__name__}")
    return sub


def ising(sub: Subgraph, lam: float | None = None) -> Ising:
    """The paper's Hamiltonian of ``sub`` in Ising form (module docstring).

    Parameters
    ----------
    sub : Subgraph
    lam : float, optional
        Penalty per edge, ``> 0``; default :func:`default_lambda`.
    """
    sub = _check_sub(sub)
    lam = default_lambda(sub.weights) if lam is None else lam
    if not np.isfinite(lam) or lam <= 0:
        raise ValueError(f"lam: expected a positive number, got {lam!r}")
    w = sub.weights.astype(np.float64)
    deg = sub.degree.astype(np.float64)
    h = -w / 2 + lam * deg
    offset = -w.sum() / 2 + lam * len(sub.edges)
    return Ising(h, sub.edges, np.full(len(sub.edges), float(lam)), offset, lam)


def energy(sub: Subgraph, selected, lam: float | None = None) -> float:
    """``-sum w_i x_i + 4 lam * (edges inside x)`` for a selection mask ``x``: the plain QUBO form."""
    sub = _check_sub(sub)
    lam = default_lambda(sub.weights) if lam is None else lam
    x = np.asarray(selected, dtype=bool)
    if x.shape != (sub.k,):
        raise ValueError(f"selected: expected a boolean mask of length {sub.k}")
    inside = int(np.sum(x[sub.edges[:, 0]] & x[sub.edges[:, 1]])) if sub.edges.size else 0
    return float(-sub.weights[x].sum() + 4 * lam * inside)


# --- the dense diagonal, by chunk tables -------------------------------------
#
# Split the qubits into 4 chunks of <= 8 bits (n <= 32). A quadratic function
# of the bits is E(b) = sum_c L_c[b_c] + sum_{c<d} Q_cd[b_d, b_c], where b_c is
# the 8-bit value of chunk c, L_c holds the fields and couplings inside chunk
# c (and the offset in L_0), Q_cd the couplings between chunks. The tables
# have 4 x 256 and 6 x 256 x 256 entries, so every diagonal entry is a handful
# of cached lookups and the dense array is written at memory speed.

_PAIRS = ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))


def _zvals(width: int) -> np.ndarray:
    """(256, width) matrix of z = 1 - 2 bit for every 8-bit value (rows >= 2^width unused)."""
    v = np.arange(256)[:, None]
    return 1.0 - 2.0 * ((v >> np.arange(width)[None, :]) & 1)


def diagonal_tables(model: Ising) -> tuple[np.ndarray, np.ndarray]:
    """Chunk tables ``(L, Q)`` of shapes (4, 256) and (6, 256, 256) for ``model``.

    ``Q[p][u, v]`` is the coupling energy between chunk ``d`` at value ``u``
    and chunk ``c`` at value ``v`` for the pair ``p = (c, d)`` in
    ``(0,1), (0,2), (0,3), (1,2), (1,3), (2,3)``.
    """
    n = model.n
    if n > 32:
        raise ValueError(f"model: at most 32 qubits for chunk tables, got {n}")
    L = np.zeros((4, 256))
    Q = np.zeros((6, 256, 256))
    z = _zvals(8)
    # each coupling once, J[a, b] with a < b; einsum (no BLAS: tiny products, and
    # BLAS thread pools stall on a loaded machine)
    J = np.triu(model.J, 1)
    L[0] += model.offset
    spans = [np.arange(8 * c, min(8 * c + 8, n)) for c in range(4)]
    for c, qs in enumerate(spans):
        if qs.size:
            zc = z[:, : qs.size]
            L[c] += np.einsum("vi,i->v", zc, model.h[qs]) + np.einsum("vi,ij,vj->v", zc, J[np.ix_(qs, qs)], zc)
    for p, (c, d) in enumerate(_PAIRS):
        qc, qd = spans[c], spans[d]
        if qc.size and qd.size:
            block = J[np.ix_(qc, qd)]  # (|c|, |d|), a in chunk c < b in chunk d
            if np.any(block):
                # u: chunk d, v: chunk c; two pairwise contractions (a three-operand einsum
                # would run as one 256 x 8 x 8 x 256 loop)
                zb = np.einsum("ub,ab->ua", z[:, : qd.size], block)
                Q[p] = np.einsum("ua,va->uv", zb, z[:, : qc.size])
    return L, Q


@numba.njit(parallel=True, cache=True)
def _diag_kernel(n, L, Q, out):  # pragma: no cover - compiled
    w0 = min(n, 8)
    R = 1 << w0
    rows = (1 << n) >> w0
    for hi in numba.prange(rows):
        x1 = hi & 255
        x2 = (hi >> 8) & 255
        x3 = (hi >> 16) & 255
        base = L[1, x1] + L[2, x2] + L[3, x3] + Q[3, x2, x1] + Q[4, x3, x1] + Q[5, x3, x2]
        o = hi * R
        for v in range(R):
            out[o + v] = base + L[0, v] + Q[0, x1, v] + Q[1, x2, v] + Q[2, x3, v]


def diagonal(model, lam: float | None = None) -> np.ndarray:
    """Energy of every basis state, ``out[b] = H(b)``, as float64 (2^n entries).

    ``model`` is an :class:`Ising` or a :class:`Subgraph` (then ``lam`` as in
    :func:`ising`). Index ``b`` is little-endian: bit ``i`` is qubit ``i``;
    for the MWIS, bit ``0`` means selected. Exact for integer weights (all
    values are half-integers well inside float64's exact range).
    """
    if isinstance(model, Subgraph):
        model = ising(model, lam)
    elif lam is not None:
        raise ValueError("lam: only meaningful with a Subgraph")
    if not isinstance(model, Ising):
        raise TypeError(f"model: expected an Ising or a Subgraph, got {type(model).__name__}")
    n = model.n
    if n > MAX_DIAGONAL_QUBITS:
        raise ValueError(f"model: at most {MAX_DIAGONAL_QUBITS} qubits for a dense diagonal, got {n}")
    L, Q = diagonal_tables(model)
    out = np.empty(1 << n)
    _diag_kernel(n, L, Q, out)
    return out


# --- qiskit objects ------------------------------------------------------------


def to_sparse_pauli_op(model, lam: float | None = None):
    """``(SparsePauliOp, offset)`` of the Ising form (offset not in the operator).

    Qubit ``i`` of the operator is node ``i`` (qiskit's Pauli labels read
    right to left: ``"IIZ"`` is Z on qubit 0).
    """
    from qiskit.quantum_info import SparsePauliOp

    m = ising(model, lam) if isinstance(model, Subgraph) else model
    terms = [("Z", [i], float(v)) for i, v in enumerate(m.h) if v != 0]
    terms += [("ZZ", [int(a), int(b)], float(v)) for (a, b), v in zip(m.edges, m.couplings) if v != 0]
    if not terms:
        terms = [("I", [0], 0.0)]
    return SparsePauliOp.from_sparse_list(terms, num_qubits=m.n).simplify(atol=0), m.offset


def to_quadratic_program(sub: Subgraph, lam: float | None = None, name: str = "mwis"):
    """qiskit-optimization ``QuadraticProgram`` of the paper's H over the measured bits.

    Variables ``b0 .. b{k-1}`` are the measured bits (``b_i = 0``: node ``i``
    selected, module docstring). Minimise
    ``-sum_i w_i (1 - b_i) + 4 lam sum_E (1 - b_i)(1 - b_j)``, which is H
    with ``z_i = 1 - 2 b_i``. Because qiskit-optimization substitutes
    ``b_i = (1 - Z_i)/2``, ``to_ising(qp)`` returns exactly
    :func:`to_sparse_pauli_op` and ``Ising.offset`` (tested).
    """
    from qiskit_optimization import QuadraticProgram

    sub = _check_sub(sub)
    m = ising(sub, lam)
    lam4 = 4.0 * m.lam
    qp = QuadraticProgram(name)
    for i in range(sub.k):
        qp.binary_var(f"b{i}")
    w = sub.weights.astype(np.float64)
    deg = sub.degree.astype(np.float64)
    constant = -w.sum() + lam4 * len(sub.edges)
    linear = {f"b{i}": float(w[i] - lam4 * deg[i]) for i in range(sub.k) if w[i] - lam4 * deg[i] != 0}
    quadratic = {(f"b{a}", f"b{b}"): lam4 for a, b in sub.edges.tolist()}
    qp.minimize(constant=float(constant), linear=linear, quadratic=quadratic)
    return qp


# --- bitstrings, node sets, plans --------------------------------------------
#
# Two encodings of a node set, one pair of conversions between them (in
# qiskit-optimization's convert / interpret style):
#
# - a *basis state* ``b`` (what a sampler measures): bit ``i`` is qubit ``i``,
#   and bit 0 means node ``i`` is selected (the paper's (z + 1)/2 = 1);
# - a *selection mask* ``m`` (what pruning and completion work on): bit ``i``
#   set means node ``i`` is selected.
#
# :func:`selection_masks` interprets basis states as masks, :func:`basis_states`
# converts masks back; both are ``x XOR (2^k - 1)``.


def _full(k: int) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k <= 63:
        raise ValueError(f"k: expected a whole number 0 <= k <= 63, got {k!r}")
    return (1 << int(k)) - 1


def _bit_array(x, k: int, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.int64)
    if a.size and (a.min() < 0 or (k < 63 and int(a.max()) >> k)):
        raise ValueError(f"{what}: expected integers in [0, 2^{k})")
    return a


def selection_masks(states, k: int) -> np.ndarray:
    """Interpret measured basis states (bit 0 = selected) as selection masks (bit 1 = selected).

    >>> selection_masks([0b000, 0b010], 3).tolist()   # all nodes; nodes 0 and 2
    [7, 5]
    """
    full = _full(k)
    return np.bitwise_xor(_bit_array(states, k, "states"), np.int64(full))


def basis_states(masks, k: int) -> np.ndarray:
    """Convert selection masks (bit 1 = selected) to the basis states that measure them.

    The inverse of :func:`selection_masks`.

    >>> basis_states([7, 5], 3).tolist()
    [0, 2]
    """
    full = _full(k)
    return np.bitwise_xor(_bit_array(masks, k, "masks"), np.int64(full))


def masks_to_nodes(mask: int, k: int) -> np.ndarray:
    """Local indices of the nodes a selection mask selects (its set bits), ascending.

    >>> masks_to_nodes(0b101, 3).tolist()
    [0, 2]
    """
    _full(k)
    m = int(mask)
    if m < 0 or m >> k:
        raise ValueError(f"mask: expected 0 <= mask < 2^{k}, got {m}")
    return np.flatnonzero((m >> np.arange(k)) & 1)


def bits_to_nodes(b: int, k: int) -> np.ndarray:
    """Local indices of the nodes selected by basis state ``b`` (bit 0 = selected)."""
    b = int(b)
    if not 0 <= k <= 63:
        raise ValueError(f"k: expected 0 <= k <= 63, got {k}")
    if b < 0 or b >> k:
        raise ValueError(f"b: expected 0 <= b < 2^{k}, got {b}")
    return masks_to_nodes(int(selection_masks(b, k)), k)


def nodes_to_bits(nodes, k: int) -> int:
    """Inverse of :func:`bits_to_nodes`: the basis state selecting exactly ``nodes``."""
    idx = np.asarray(nodes, dtype=np.int64)
    mask = int(np.bitwise_or.reduce(np.int64(1) << idx)) if idx.size else 0
    return int(basis_states(mask, k))


def count_key_to_bits(key: str) -> int:
    """A qiskit count key (``"0110"``, qubit 0 rightmost; spaces allowed) as an integer ``b``."""
    s = key.replace(" ", "")
    if s.startswith("0x"):
        return int(s, 16)
    if not s or set(s) - {"0", "1"}:
        raise ValueError(f"count key: expected a string of 0/1, got {key!r}")
    return int(s, 2)


def to_plan(pool, sub: Subgraph, b: int):
    """The Plan of the cycles that basis state ``b`` selects: ``pool.to_plan(sub.nodes[local])``."""
    local = bits_to_nodes(b, sub.k)
    return pool.to_plan(sub.nodes[local])
