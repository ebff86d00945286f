r"""Set packing and set partitioning over a cycle pool: the model.

Let :math:`J` be the cycles of a :class:`~rsbench.formulations.pool.CyclePool`,
:math:`T` the trips of its timetable, :math:`J(t) = \{j : t \in j\}` the cycles
that contain trip :math:`t` (the incidence), :math:`w_j = 2\,\mathrm{full}_j
- \mathrm{empty}_j` the weight and :math:`e_j` the empty km of cycle
:math:`j`, :math:`N = |T|`.

**Packing** (``kind="packing"``, the paper's MWIS; ``sense="max"``)

.. math::  \max \sum_j w_j x_j \quad\text{s.t.}\quad
           \sum_{j \in J(t)} x_j \le 1 \;\; \forall t \in T,\; x \in \{0,1\}^J.

**Partitioning** (``kind="partitioning"``; ``sense="min"``): every trip is
covered exactly once, the empty km are minimised and, among plans with the
least empty km, the number of trains. Both are in one objective with a
tie-break weight:

.. math::  \min \sum_j \big((N+1)\,e_j + 1\big) x_j \quad\text{s.t.}\quad
           \sum_{j \in J(t)} x_j = 1 \;\; \forall t \in T,\; x \in \{0,1\}^J.

Every cycle has at least one trip, so an exact cover has
:math:`1 \le \text{trains} \le N` and the combined value is
:math:`C = (N+1) E + \text{trains}` with :math:`E` the empty km: ordering by
:math:`C` is exactly the lexicographic order of (empty km, trains), and
:math:`E = \lfloor C / (N+1) \rfloor`. A proven bound :math:`B \le C^*` gives
the empty-km bound :math:`\lceil (B - N) / (N+1) \rceil`.

The ``objective`` argument (:class:`~rsbench.formulations.objective.Objective`)
replaces these partitioning costs by those of another objective (fewest
trains, or a weighted cost), and the packing weights by the outer loop's
round weights of that objective; the default is the model above. A
``cardinality`` :math:`m` adds the fleet-size row :math:`\sum_j x_j = m`.

Two forms of the same model live here: :func:`ilp_arrays` (costs, row bounds
and the constraint matrix in column-wise CSC form, which *is* the pool's CSR
layout of cycle rows, so nothing is converted) and :func:`build_pyomo_model`,
the readable reference. The solver backends that take them (HiGHS, SCIP,
Pyomo) and return a :class:`~rsbench.solvers.result.Result` are in
:mod:`rsbench.solvers.ilp`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .objective import Objective
from .pool import CyclePool

__all__ = [
    "KINDS",
    "IlpArrays",
    "ilp_arrays",
    "model_costs",
    "uncovered_trip",
    "build_pyomo_model",
]


KINDS = ("packing", "partitioning")

# --------------------------------------------------------------------------
# model data
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class IlpArrays:
    """The model as arrays: ``cost`` per column, rows ``lo <= A x <= hi``.

    ``start`` / ``index`` are the column-wise (CSC) matrix of ``A`` (trips x
    cycles, all coefficients 1): column ``j`` has the rows
    ``index[start[j]:start[j+1]]``. ``sense`` is ``"max"`` or ``"min"``.
    ``cardinality`` ``m`` (None: no such row) is one more row
    ``sum_j x_j = m`` that the builders add after the trip rows.
    """

    kind: str
    sense: str
    cost: np.ndarray
    row_lower: np.ndarray
    row_upper: np.ndarray
    start: np.ndarray
    index: np.ndarray
    cardinality: int | None = None

    @property
    def n_cols(self) -> int:
        return len(self.cost)

    @property
    def n_rows(self) -> int:
        return len(self.row_lower)


def _check_kind(kind: str) -> str:
    if kind not in KINDS:
        raise ValueError(f"kind: expected one of {', '.join(KINDS)}, got {kind!r}")
    return kind


def _check_pool(pool) -> CyclePool:
    if not isinstance(pool, CyclePool):
        raise TypeError(f"pool: expected a CyclePool, got {type(pool).__name__}")
    return pool


def _check_cardinality(cardinality, kind: str) -> int | None:
    from ..instances.args import optional_whole

    m = optional_whole(cardinality, "cardinality", 1)
    if m is not None and kind != "partitioning":
        raise ValueError(f"cardinality: only for the partitioning model, got it with {kind!r}")
    return m


def model_costs(pool: CyclePool, kind: str, objective: Objective | None = None) -> np.ndarray:
    """The objective coefficient per column (packing: weights, maximised; partitioning: costs, minimised)."""
    obj = objective if objective is not None else Objective()
    if kind == "packing":
        return obj.packing_weights(pool)
    return obj.costs(pool.empty_km, pool.n_trips).cost


def ilp_arrays(pool: CyclePool, kind: str, objective: Objective | None = None,
               cardinality: int | None = None) -> IlpArrays:
    """Costs, row bounds and the CSC matrix of the packing / partitioning ILP.

    ``objective`` (default: empty km, ties by trains) and ``cardinality``
    (the fleet-size row ``sum_j x_j = m``) as in the module docstring.

    Examples
    --------
    >>> from rsbench.formulations.pool import CyclePool
    >>> from rsbench.instances.model import Timetable
    >>> from rsbench.instances.networks import hub_network
    >>> net = hub_network(2)
    >>> tt = Timetable(net, ("a", "b"), [0, 1], [1, 0], [0, 500], [400, 900], [500, 500], 1)
    >>> pool = CyclePool.from_cycles(tt, 1, [(0, [0, 1], 0), (0, [0], 0)])
    >>> a = ilp_arrays(pool, "partitioning")
    >>> a.cost.tolist(), a.start.tolist(), a.index.tolist()
    ([1.0, 1.0], [0, 2, 3], [0, 1, 0])
    """
    _check_pool(pool)
    _check_kind(kind)
    m = _check_cardinality(cardinality, kind)
    n_trips = pool.n_trips
    cost = model_costs(pool, kind, objective)
    if kind == "packing":
        lower = np.full(n_trips, -np.inf)
        sense = "max"
    else:
        lower = np.ones(n_trips)
        sense = "min"
    return IlpArrays(
        kind,
        sense,
        cost,
        lower,
        np.ones(n_trips),
        np.asarray(pool.trip_ptr, dtype=np.int64),
        np.asarray(pool.trip_idx, dtype=np.int64),
        m,
    )


def uncovered_trip(pool: CyclePool) -> int | None:
    """Index of the first trip that no cycle of the pool covers, or None."""
    counts = np.bincount(pool.trip_idx, minlength=pool.n_trips)
    missing = np.flatnonzero(counts == 0)
    return int(missing[0]) if len(missing) else None


# --------------------------------------------------------------------------
# builders
# --------------------------------------------------------------------------
def build_pyomo_model(pool: CyclePool, kind: str, objective: Objective | None = None,
                      cardinality: int | None = None):
    """The readable reference model as a Pyomo ``ConcreteModel``.

    Components: sets ``J`` (cycles) and ``T`` (trips), binary ``x[j]``,
    objective ``obj`` and one constraint ``cover[t]`` per trip (packing:
    ``<= 1``, trips in no cycle skipped; partitioning: ``== 1``, a trip in no
    cycle gives ``Constraint.Infeasible``); with ``cardinality`` ``m`` also
    ``fleet``: ``sum_j x[j] == m``.
    """
    import pyomo.environ as pyo

    _check_pool(pool)
    _check_kind(kind)
    card = _check_cardinality(cardinality, kind)
    n, n_trips = len(pool), pool.n_trips
    ptr, cycles = pool.trip_to_cycles()
    cycles_of = [cycles[ptr[t] : ptr[t + 1]].tolist() for t in range(n_trips)]
    m = pyo.ConcreteModel(name=f"rsbench-{kind}")
    m.J = pyo.RangeSet(0, n - 1)
    m.T = pyo.RangeSet(0, n_trips - 1)
    m.x = pyo.Var(m.J, domain=pyo.Binary)
    costs = model_costs(pool, kind, objective).tolist()
    if kind == "packing":
        w = costs
        m.obj = pyo.Objective(expr=sum(w[j] * m.x[j] for j in m.J), sense=pyo.maximize)

        def cover(m, t):
            if not cycles_of[t]:
                return pyo.Constraint.Skip
            return sum(m.x[j] for j in cycles_of[t]) <= 1

    else:
        c = costs
        m.obj = pyo.Objective(expr=sum(c[j] * m.x[j] for j in m.J), sense=pyo.minimize)

        def cover(m, t):
            if not cycles_of[t]:
                return pyo.Constraint.Infeasible
            return sum(m.x[j] for j in cycles_of[t]) == 1

    m.cover = pyo.Constraint(m.T, rule=cover)
    if card is not None:
        m.fleet = pyo.Constraint(expr=sum(m.x[j] for j in m.J) == card)
    return m
