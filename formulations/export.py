r"""The packing and partitioning models over a pool as MPS and LP files.

The models are those of :mod:`rsbench.formulations.setpartition`, written
from :func:`~rsbench.formulations.setpartition.ilp_arrays` (nothing is
converted on the way):

- **packing**: ``max sum_j w_j x_j`` s.t. ``sum_{j in J(t)} x_j <= 1``;
- **partitioning**: ``min sum_j ((N+1) e_j + 1) x_j`` s.t.
  ``sum_{j in J(t)} x_j = 1``, the lexicographic (empty km, trains)
  objective: an optimum ``C*`` gives ``E* = floor(C* / (N+1))`` empty km and
  ``C* - (N+1) E*`` trains.

Names: column ``c<j>`` is cycle ``j`` of the pool (the sidecar pool file,
:mod:`rsbench.formulations.pool_file`, lists its start and legs), row
``t<i>`` is trip ``i`` (its id in the sidecar's instance), the objective row
is ``obj``. Trip ids are not used as names: GTFS ids contain ``-``, an
operator in the LP format. Packing leaves out the rows of trips in no cycle
(they constrain nothing); partitioning refuses a pool with such a trip.

Formats, chosen to be read alike by HiGHS, SCIP, Gurobi and CPLEX:

- ``"mps"`` (free MPS): whitespace-separated fields; ``"fixed-mps"``: the
  fields at the fixed columns 2-3, 5-12, 15-22, 25-36, 40-47, 50-61, so every
  name has at most 8 characters (refused above 10^7 columns). Both have
  integer markers (``MARKER 'MARKER' 'INTORG'`` / ``'INTEND'``) around the
  columns *and* explicit ``UP`` bounds of 1 (readers differ on the default
  upper bound of a marked integer column), and integer coefficients written
  as integers. MPS has no objective sense in its original definition, and the
  ``OBJSENSE`` section that extends it is refused by some readers (HiGHS's
  fixed-format parser among them), so **MPS files always minimise**: packing
  is written as ``min sum_j (-w_j) x_j``, whose optimum is minus the maximum
  weight (a comment line says so, and the sidecar's ``export.objective``).
- ``"lp"`` (CPLEX LP format): ``Maximize`` / ``Minimize``, ``Subject To``,
  ``Binaries``, ``End``; no line longer than 255 characters.

Examples
--------
>>> from rsbench.formulations.pool import CyclePool
>>> from rsbench.instances.model import Timetable
>>> from rsbench.instances.networks import hub_network
>>> tt = Timetable(hub_network(2), ("a", "b"), [0, 1], [1, 0], [0, 500], [400, 900], [500, 500], 1)
>>> pool = CyclePool.from_cycles(tt, 1, [(0, [0, 1], 0), (0, [0], 0)])
>>> print(lp_text(pool, "packing"))  # doctest: +NORMALIZE_WHITESPACE
\ rsbench packing model: 2 columns (c<j> = cycle j), 2 rows (t<i> = trip i), 3 nonzeros
Maximize
 obj: 2000 c0 + 1000 c1
Subject To
 t0: c0 + c1 <= 1
 t1: c0 <= 1
Binaries
 c0 c1
End
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from ..instances.io import atomic_write_text
from .pool import CyclePool
from .setpartition import _check_kind, _check_pool, ilp_arrays, uncovered_trip

__all__ = ["MODEL_FORMATS", "FIXED_MPS_MAX_COLUMNS", "OBJECTIVES", "ModelExport", "mps_text", "lp_text", "write_model"]

MODEL_FORMATS = ("mps", "fixed-mps", "lp")

#: fixed MPS names have at most 8 characters: ``c`` and 7 digits
FIXED_MPS_MAX_COLUMNS = 10**7

_LP_LINE = 255


@dataclass(frozen=True)
class ModelExport:
    """What :func:`write_model` wrote."""

    path: str
    kind: str
    format: str
    n_cols: int
    n_rows: int
    nnz: int
    sense: str
    objective: str


#: what the optimum of each file is, per (kind, format family)
OBJECTIVES = {
    ("packing", "mps"): "min -weight (optimum = -max weight)",
    ("packing", "lp"): "max weight",
    ("partitioning", "mps"): "min (N+1) empty_km + trains",
    ("partitioning", "lp"): "min (N+1) empty_km + trains",
}


def _num(v: float) -> str:
    """An integer coefficient as an integer, anything else in full precision."""
    return str(int(v)) if float(v).is_integer() else repr(float(v))


def _rows(pool: CyclePool, kind: str):
    """Trip rows as ``(t, cycles)``; packing skips trips in no cycle, partitioning refuses them."""
    if kind == "partitioning" and (t := uncovered_trip(pool)) is not None:
        raise ValueError(f"partitioning: trip {pool.timetable.ids[t]!r} is in no cycle of the pool, so the "
                         "model is infeasible (a mode-1 pool rarely covers every trip: use mode 2)")
    ptr, cycles = pool.trip_to_cycles()
    for t in range(pool.n_trips):
        if ptr[t + 1] > ptr[t]:
            yield t, cycles[ptr[t] : ptr[t + 1]]


def _check(pool: CyclePool, kind: str) -> None:
    _check_pool(pool)
    _check_kind(kind)
    if len(pool) == 0:
        raise ValueError("pool: no cycle to write (an empty pool has no model)")


def _comment(pool: CyclePool, kind: str) -> str:
    a_nnz = len(pool.trip_idx)
    n_rows = pool.n_trips if kind == "partitioning" else int(np.count_nonzero(np.bincount(
        pool.trip_idx, minlength=pool.n_trips)))
    return (f"rsbench {kind} model: {len(pool)} columns (c<j> = cycle j), {n_rows} rows (t<i> = trip i), "
            f"{a_nnz} nonzeros")


def mps_text(pool: CyclePool, kind: str, *, fixed: bool = False, name: str = "RSBENCH") -> str:
    """The model as MPS text (free, or ``fixed`` columns; see the module docstring)."""
    _check(pool, kind)
    if fixed and len(pool) > FIXED_MPS_MAX_COLUMNS:
        raise ValueError(f"fixed-mps: {len(pool)} columns need names longer than 8 characters "
                         f"(at most {FIXED_MPS_MAX_COLUMNS}); write free MPS instead")
    a = ilp_arrays(pool, kind)
    rows = list(_rows(pool, kind))
    kept = np.zeros(pool.n_trips, dtype=bool)
    kept[[t for t, _ in rows]] = True

    if fixed:
        def card(f1="", f2="", f3="", f4="", f5="", f6=""):
            line = f" {f1:<2} {f2:<8}  {f3:<8}  {f4:>12}"
            if f5:
                line += f"   {f5:<8}  {f6:>12}"
            return line.rstrip()
    else:
        def card(f1="", f2="", f3="", f4="", f5="", f6=""):
            return " " + " ".join(f for f in (f1, f2, f3, f4, f5, f6) if f)

    out = [f"* {_comment(pool, kind)}"]
    cost = a.cost
    if a.sense == "max":  # MPS minimises: packing as min -w (module docstring)
        cost = -cost
        out.append("* packing written as a minimisation of -weight: the optimum is minus the maximum weight")
    out += [f"NAME          {name if not fixed else name[:8]}", "ROWS", card("N", "obj")]
    sense = "L" if kind == "packing" else "E"
    out += [card(sense, f"t{t}") for t, _ in rows]
    out.append("COLUMNS")
    out.append(card("", "MARKER", "'MARKER'", "", "'INTORG'"))  # fields 2, 3 and 5
    for j in range(a.n_cols):
        col = f"c{j}"
        entries = [("obj", _num(cost[j]))] if cost[j] != 0 else []
        entries += [(f"t{t}", "1") for t in a.index[a.start[j] : a.start[j + 1]].tolist() if kept[t]]
        for q in range(0, len(entries), 2):
            pair = entries[q : q + 2]
            if len(pair) == 2:
                out.append(card("", col, pair[0][0], pair[0][1], pair[1][0], pair[1][1]))
            else:
                out.append(card("", col, pair[0][0], pair[0][1]))
    out.append(card("", "MARKER", "'MARKER'", "", "'INTEND'"))
    out.append("RHS")
    out += [card("", "RHS", f"t{t}", "1") for t, _ in rows]
    out.append("BOUNDS")
    out += [card("UP", "BND", f"c{j}", "1") for j in range(a.n_cols)]
    out.append("ENDATA")
    return "\n".join(out) + "\n"


def _wrap(head: str, terms: list[str], tail: str = "") -> list[str]:
    """``head term term ... tail`` split into lines of at most 255 characters (continuations indented)."""
    lines, cur = [], head
    for term in terms + ([tail] if tail else []):
        if len(cur) + 1 + len(term) > _LP_LINE:
            lines.append(cur)
            cur = "  " + term
        else:
            cur = f"{cur} {term}"
    lines.append(cur)
    return lines


def lp_text(pool: CyclePool, kind: str) -> str:
    """The model in CPLEX LP format (see the module docstring)."""
    _check(pool, kind)
    a = ilp_arrays(pool, kind)
    rows = list(_rows(pool, kind))
    out = [f"\\ {_comment(pool, kind)}", "Maximize" if a.sense == "max" else "Minimize"]
    terms = []
    for j in np.flatnonzero(a.cost != 0).tolist():
        c = a.cost[j]
        sign = "-" if c < 0 else "+"
        term = f"{_num(abs(c))} c{j}"
        terms.append(term if not terms and c > 0 else f"{sign} {term}")
    out += _wrap(" obj:", terms or ["0 c0"])
    out.append("Subject To")
    op = "<=" if kind == "packing" else "="
    for t, cols in rows:
        names = [f"c{j}" for j in cols.tolist()]
        terms = [names[0]] + [f"+ {n}" for n in names[1:]]
        out += _wrap(f" t{t}:", terms, f"{op} 1")
    out.append("Binaries")
    out += _wrap("", [f"c{j}" for j in range(a.n_cols)])
    out.append("End")
    return "\n".join(out) + "\n"


def write_model(path: str | os.PathLike, pool: CyclePool, kind: str, fmt: str = "mps") -> ModelExport:
    """Write the ``kind`` model over ``pool`` to ``path`` atomically, as ``fmt`` (:data:`MODEL_FORMATS`)."""
    if fmt not in MODEL_FORMATS:
        raise ValueError(f"format: expected one of {', '.join(MODEL_FORMATS)}, got {fmt!r}")
    text = lp_text(pool, kind) if fmt == "lp" else mps_text(pool, kind, fixed=fmt == "fixed-mps")
    atomic_write_text(path, text)
    n_rows = len(list(_rows(pool, kind)))
    family = "lp" if fmt == "lp" else "mps"
    sense = "max" if (kind, family) == ("packing", "lp") else "min"
    return ModelExport(str(path), kind, fmt, len(pool), n_rows, int(len(pool.trip_idx)), sense,
                       OBJECTIVES[kind, family])
