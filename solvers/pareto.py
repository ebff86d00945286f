r"""The fleet-size frontier: the least empty km for every number of trains.

Over a cycle pool :math:`J` (with :math:`N` trips), for each fleet size
:math:`m` from the minimum fleet :math:`m_{\min}` to the fleet
:math:`m_{E}` of the empty-km optimum (the fewest trains among the plans
with the least empty km):

.. math::  E(m) = \min \sum_j e_j x_j \quad\text{s.t.}\quad
           \sum_{j \in J(t)} x_j = 1 \;\; \forall t,\qquad
           \sum_j x_j = m,\qquad x \in \{0,1\}^J.

The cardinality row is an **equality**: each point is the best plan with
exactly :math:`m` trains, a plan an operator can run with that fleet. With
``<= m`` the values would be non-increasing by construction (each model
relaxes the one before), so checking monotonicity would check nothing; with
``= m`` it is a property of the instance that :func:`fleet_frontier` checks
and reports (:attr:`Frontier.monotone`; a point with more trains and more km
than a smaller fleet is *dominated*, :attr:`Frontier.pareto` leaves it out).

The two ends come from the lexicographic objectives of
:mod:`rsbench.formulations.objective`: ``trains`` (minimum fleet, ties by
empty km) gives :math:`m_{\min}` and :math:`E(m_{\min})` at once, and
``empty-km`` (ties by trains) gives :math:`m_E` and :math:`E(m_E) = E^*`;
each end is reused as its point when it is proven optimal, and solved with
the cardinality row otherwise. Every point's plan is judged by
:func:`rsbench.formulations.validate.validate` (valid, complete, the claimed
empty km and exactly :math:`m` trains).

Scope: over the *full* mode-2 pool the frontier is the instance's (mode-2
enumeration lists every feasible cycle, so every plan is a partition of it);
over any other pool (a pool file) it is the pool's only, and the points say
so (``scope = "pool"``).

Branch-and-price
----------------
Where the full mode-2 pool is too big to enumerate (paper-190 and DB 2019
pass 20 million cycles), ``method="colgen"`` solves the same models over
every mode-2 cycle without listing them (:func:`colgen_frontier`): the ends
by column generation with ``objective="empty-km"`` and ``"trains"``, each
point with the master's fleet-size row ``sum_j x_j = m`` (its dual priced as
a column cost, :meth:`~rsbench.solvers.colgen.BranchAndPrice.lagrangian`),
all with ``gap=0``. One column store serves every solve (a column is a
feasible cycle whatever ``m``), and each solve starts its master LP from the
previous one's LP columns. Two more proofs come cheap: the least chain
cover of the trips bounds the fleet from below (:func:`fleet_lower_bound`),
and each solve's root LP duals bound the plans of every fleet size at once
(:class:`FleetCut`); the steps and why each is sound are in
:func:`colgen_frontier`. The scope is the instance's: a point proven
optimal by branch-and-price is optimal over every cycle. ``method="auto"``
(the default) takes the ILP when the full mode-2 pool enumerates within
``max_cycles`` / ``max_seconds`` and column generation otherwise.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..formulations.objective import Objective
from ..formulations.plan import Plan
from ..formulations.pool import CyclePool
from ..instances.args import fraction, one_of, optional_seconds, optional_whole
from ..instances.model import Instance
from .ilp import SOLVERS, solve_pool, stopped_by_limit
from .options import Options, make_options
from .pipeline import DEFAULT_MAX_CYCLES, DEFAULT_MAX_SECONDS
from .result import Result, Status, relative_gap

__all__ = ["ParetoOptions", "FrontierPoint", "Frontier", "FleetCut", "fleet_frontier", "colgen_frontier",
           "fleet_lower_bound", "km_floor", "mode2_pool"]

SCOPES = ("instance", "pool")
METHODS = ("auto", "ilp", "colgen")
#: seconds per column-generation solve when ``time_limit`` is None
COLGEN_SECONDS = 600.0
#: the order of the points after the empty-km end: "up" from the fleet bound, "down" from the end
ORDER = "up"
#: seconds of the min-fleet end (``objective="trains"``) at most; the fleet-size rows take over after it
TRAINS_SECONDS = 10.0
#: seconds of each recombination MIP over the kept covers' columns (:func:`_recombine`)
RECOMBINE_SECONDS = 10.0


@dataclass(frozen=True)
class ParetoOptions(Options):
    """Options of :func:`fleet_frontier`.

    Attributes
    ----------
    solver : {"highs", "scip", "cpsat"}
    time_limit : float or None
        Seconds per ILP solve (each end and each point); None: none.
    mip_rel_gap : float or None
        Relative gap at which a solve may stop and claim optimality (default
        0: the lexicographic ends need it, and HiGHS's own default 1e-4 can
        stop a combined value of ``(N+1) E + T`` before its tie-break).
    threads : int or None
        Solver threads (CP-SAT: one worker when None).
    preset : str
        As :func:`~rsbench.solvers.ilp.solve_pool`'s.
    max_cycles, max_seconds : int, float or None
        Budgets of the mode-2 enumeration (:func:`mode2_pool`).
    seed : int
        The solvers' seed.
    method : {"auto", "ilp", "colgen"}
        The ILP over the full mode-2 pool, branch-and-price over every
        mode-2 cycle (module docstring), or ``auto``: the ILP when the pool
        enumerates within the budgets, branch-and-price otherwise. With
        ``colgen``, ``time_limit`` is per point (None: ``COLGEN_SECONDS``),
        ``threads`` the pricing threads (None: 1) and ``solver`` unused.
    end_time_limit : float or None
        With ``colgen``: seconds of the empty-km end (None: ``time_limit``),
        whose fleet bounds the points from above and whose bound bounds
        them all from below.
    total_limit : float or None
        With ``colgen``: wall seconds for the whole frontier (None: none);
        each solve gets at most what is left, and a point whose solve would
        start after it is listed unsolved (``no plan``, not proven).
    flow_seconds : float or None
        With ``colgen``: seconds per fleet size for the time-space flow MIP
        (:func:`~rsbench.solvers.flowplan.flow_plan` with ``fleet=m``),
        tried from the least fleet upward before the cardinality solves,
        until its plan meets the empty-km end's bound (None: off).
    """

    solver: str = "highs"
    time_limit: float | None = None
    mip_rel_gap: float | None = 0.0
    threads: int | None = None
    preset: str = "auto"
    max_cycles: int | None = DEFAULT_MAX_CYCLES
    max_seconds: float | None = DEFAULT_MAX_SECONDS
    seed: int = 0
    method: str = "auto"
    end_time_limit: float | None = None
    total_limit: float | None = None
    flow_seconds: float | None = None

    def __post_init__(self):
        one_of(self.solver, "solver", SOLVERS)
        optional_seconds(self.time_limit, "time_limit", hint="per solve")
        if self.mip_rel_gap is not None:
            fraction(self.mip_rel_gap, "mip_rel_gap")
        optional_whole(self.threads, "threads", 1)
        optional_whole(self.max_cycles, "max_cycles", 1)
        optional_seconds(self.max_seconds, "max_seconds")
        optional_whole(self.seed, "seed", 0, 2**63 - 1)
        one_of(self.method, "method", METHODS)
        optional_seconds(self.end_time_limit, "end_time_limit", hint="the empty-km end")
        optional_seconds(self.total_limit, "total_limit", hint="the whole frontier")
        optional_seconds(self.flow_seconds, "flow_seconds", hint="per fleet size")


@dataclass
class FrontierPoint:
    """One fleet size: the best plan found with exactly ``trains`` trains.

    ``status`` is the solve's (``optimal``, ``limit``, ``infeasible``,
    ``error``, or ``no plan``: a limit before the first incumbent); ``empty_km`` the plan's (validator's figure), ``bound`` a
    proven lower bound on :math:`E(m)` over the pool, ``gap`` their relative
    gap; ``proven`` is True when the point is optimal *for the instance*
    (optimal, and the pool is the full mode-2 pool); ``source`` says which
    solve gave it (``"min-fleet"``, ``"min-km"`` or ``"cardinality"``).
    """

    trains: int
    status: str
    empty_km: int | None = None
    bound: float | None = None
    seconds: float = 0.0
    source: str = "cardinality"
    proven: bool = False
    valid: bool = False
    dominated: bool = False
    plan: Plan | None = field(default=None, repr=False)
    termination: str = ""

    @property
    def gap(self) -> float | None:
        return relative_gap(None if self.empty_km is None else float(self.empty_km), self.bound)

    def to_dict(self, plan: bool = False, name: str | None = None) -> dict:
        out = {"trains": self.trains, "status": self.status, "empty_km": self.empty_km, "bound": self.bound,
               "gap": self.gap, "proven": self.proven, "valid": self.valid, "dominated": self.dominated,
               "source": self.source, "seconds": self.seconds, "termination": self.termination}
        if plan:
            out["plan"] = None if self.plan is None else self.plan.to_json(name)
        return out


@dataclass
class Frontier:
    """The frontier of one pool: its points in order of fleet size, and what was checked."""

    points: list[FrontierPoint]
    scope: str
    pool_size: int
    n_trips: int
    min_fleet: int | None
    fleet_at_min_km: int | None
    solver: str
    version: str
    seconds: float
    ends: dict
    method: str = "ilp"

    @property
    def complete(self) -> bool:
        """Every point proven optimal for the instance (and judged valid)."""
        return bool(self.points) and all(p.proven and p.valid for p in self.points)

    @property
    def monotone(self) -> bool:
        """More trains never more empty km, over consecutive points that have a plan."""
        return not self.violations

    @property
    def violations(self) -> list[tuple[int, int, int, int]]:
        """``(m, E(m), m', E(m'))`` for each consecutive pair with a plan where ``E(m') > E(m)``."""
        have = [p for p in self.points if p.empty_km is not None]
        return [(a.trains, a.empty_km, b.trains, b.empty_km) for a, b in zip(have, have[1:])
                if b.empty_km > a.empty_km]

    @property
    def pareto(self) -> list[FrontierPoint]:
        """The points no smaller fleet matches or beats in empty km."""
        return [p for p in self.points if p.empty_km is not None and not p.dominated]

    def monotone_text(self) -> str:
        """One line saying whether the frontier is monotone, and where not."""
        have = sum(p.empty_km is not None for p in self.points)
        if have < 2:
            return f"monotone: not checked ({have} point{'s' * (have != 1)} with a plan)"
        over = "" if have == len(self.points) else f", over the {have} of {len(self.points)} points with a plan"
        if self.monotone:
            return f"monotone: yes (more trains never more empty km{over})"
        steps = "; ".join(f"{a} trains {ea} km -> {b} trains {eb} km" for a, ea, b, eb in self.violations)
        return f"monotone: no ({steps}; those points are dominated{over})"

    def to_dict(self, plans: bool = True, name: str | None = None) -> dict:
        from .result import jsonable

        return jsonable({
            "scope": self.scope, "pool_size": self.pool_size, "n_trips": self.n_trips,
            "min_fleet": self.min_fleet, "fleet_at_min_km": self.fleet_at_min_km,
            "complete": self.complete, "monotone": self.monotone,
            "monotone_violations": [list(v) for v in self.violations],
            "cardinality_row": "sum_j x_j = m (equality)", "method": self.method,
            "solver": self.solver, "version": self.version, "seconds": self.seconds, "ends": self.ends,
            "points": [p.to_dict(plans, name) for p in self.points],
        })


def mode2_pool(instance: Instance, max_cycles: int | None = DEFAULT_MAX_CYCLES,
               max_seconds: float | None = DEFAULT_MAX_SECONDS) -> CyclePool:
    """Every mode-2 cycle of ``instance`` (raises EnumerationBudgetError when a budget stops it)."""
    from ..formulations.enumerate import enumerate_cycles

    return enumerate_cycles(instance.timetable, instance.params, 2, max_cycles=max_cycles, max_seconds=max_seconds)


def fleet_lower_bound(instance: Instance) -> int:
    r"""Fewest trains of any complete plan, by the least chain cover of the trips (km limit and maintenance ignored).

    Let ``G`` be the graph on the trips with an arc ``i -> j`` when a train
    arriving from ``i`` can still leave on ``j``: :math:`a_i + \delta(d_i,
    o_j) \le s_j`, with :math:`a_i` the arrival, :math:`s_j` the departure
    and :math:`\delta` the shortest-path travel minutes between the stations
    (0 at the same station; Floyd-Warshall over ``network.minutes``). The
    trips of one cycle, in their order, are a path of ``G``: the train stays
    (at least ``min_turnaround >= 0`` minutes) or goes by empty legs, each
    taking at least :math:`\delta` in all (through the maintenance station
    or not). ``G`` is acyclic (:math:`s_j \ge a_i > s_i`), and a complete
    plan of ``T`` cycles covers the trips by ``T`` vertex-disjoint paths,
    so (König: a least path cover of a DAG has ``N - nu`` paths, ``nu`` a
    maximum matching of the bipartite graph of the arcs, out-copy to
    in-copy)

    .. math::  T \;\ge\; N - \nu(G).

    Every fleet size below it has no plan.

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> fleet_lower_bound(generate_sized(8, 4, seed=4, days=1))
    4
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import maximum_bipartite_matching

    from ..formulations.bounds import shortest_km

    tt = instance.timetable
    n = tt.n_trips
    if n == 0:
        return 0
    delta = shortest_km(tt.network.minutes)  # Floyd-Warshall: any square matrix, diagonal 0
    rows, cols = [], []
    for i in range(n):
        j = np.flatnonzero(tt.arrival[i] + delta[tt.destination[i], tt.origin] <= tt.departure)
        rows.append(np.full(len(j), i))
        cols.append(j)
    r, c = np.concatenate(rows), np.concatenate(cols)
    graph = csr_matrix((np.ones(len(r), dtype=np.int8), (r, c)), shape=(n, n))
    match = maximum_bipartite_matching(graph, perm_type="column")
    return int(n - np.count_nonzero(match >= 0))


@dataclass(frozen=True)
class FleetCut:
    r"""A Lagrangian lower bound on the empty km of a plan of exactly ``m`` trains, for every ``m`` at once.

    From duals :math:`\pi` (one per trip) and :math:`\mu` (of a fleet-size
    row; 0 without one) and, per start station ``s``, the least reduced cost
    :math:`r_s` of any mode-2 cycle from ``s`` (exact pricing, no branching
    rules), with column cost :math:`c_j = \kappa e_j + \tau` and
    :math:`\bar c_j = c_j - \mu - \sum_{t \in j} \pi_t \ge r_{s(j)}`. A
    complete plan ``x`` of exactly ``m`` cycles, ``n_s`` of them from ``s``
    (:math:`n_s \le U_s`, :attr:`caps`), has

    .. math::  \kappa E + \tau m = \sum_j c_j x_j = \sum_t \pi_t + \mu m + \sum_j \bar c_j x_j
               \ge \sum_t \pi_t + \mu m + G(m), \qquad
               G(m) = \min_{n \le U,\ \sum_s n_s \le m} \sum_s n_s \min(0, r_s),

    ``G`` filled greedily, most negative :math:`r_s` first. Nothing here
    asks :math:`\mu` for a sign or ``m`` to be the fleet size the duals came
    from: ``sum x = m`` holds exactly for the plans of point ``m``, so
    :meth:`bound` is valid at *every* fleet size, and one pricing bounds
    the whole frontier (the LP duals of the solve at ``m'`` usually bound
    best near ``m'``). It bounds the plans of *exactly* ``m`` trains only.
    """

    pi_sum: float
    mu: float
    rc: np.ndarray  #: the negative least reduced costs per station, ascending
    caps: np.ndarray  #: the matching ``U_s``
    tau: float
    km_cost: float
    source: str = ""

    @classmethod
    def from_duals(cls, bp, y: np.ndarray, source: str = "") -> "FleetCut":
        """Price ``y`` (trip duals, then ``mu`` when ``bp`` has a fleet row) exactly once over every cycle."""
        from .pricing import price

        n = bp.n
        mu = float(y[n]) if len(y) > n else 0.0
        res = price(bp.net, y[:n], max_columns=1, km_cost=bp.km_cost, col_cost=bp.tau - mu, rules=bp.no_rules,
                    threads=bp.threads)
        r = np.minimum(np.asarray(res.station_min_rc, dtype=np.float64), 0.0)
        order = np.argsort(r, kind="stable")
        keep = order[r[order] < 0]
        return cls(float(np.sum(y[:n])), mu, r[keep], np.asarray(bp.caps, dtype=np.float64)[keep], float(bp.tau),
                   float(bp.km_cost), source)

    def bound(self, m: int) -> float:
        """The lower bound on ``E`` (km, not rounded) of the plans of exactly ``m`` trains."""
        g, left = 0.0, float(m)
        for r, cap in zip(self.rc, self.caps):
            if left <= 0:
                break
            take = min(cap, left)
            g += take * r
            left -= take
        return (self.pi_sum + self.mu * m + g - self.tau * m) / self.km_cost


def km_floor(bound: float) -> float:
    """The least whole number of empty km not below ``bound`` (a float tolerance of 1e-6)."""
    return float(math.ceil(bound - 1e-6 - 1e-12 * abs(bound)))


def _judge(point: FrontierPoint, res: Result, instance: Instance, scope: str) -> FrontierPoint:
    from ..formulations.validate import validate

    point.status, point.termination, point.seconds = res.status.value, res.termination, res.seconds
    if res.status == Status.ERROR and stopped_by_limit(res.raw):
        point.status = "no plan"  # a limit stopped the solver before its first incumbent
    if not res.status.has_solution or res.plan is None:
        return point
    rep = validate(res.plan, instance.timetable, instance.params)
    point.plan = res.plan
    point.empty_km = int(rep.empty_km)
    point.valid = bool(rep.valid and rep.complete and rep.trains == point.trains
                       and int(res.raw["empty_km"]) == rep.empty_km)
    if not point.valid:
        point.status = Status.ERROR.value
        point.termination = (f"plan rejected: valid {rep.valid}, complete {rep.complete}, "
                             f"trains {rep.trains} (expected {point.trains}), empty km {rep.empty_km} "
                             f"(claimed {res.raw['empty_km']})")
        return point
    if res.status == Status.OPTIMAL:
        point.bound = float(point.empty_km)
    elif res.bound is not None:  # a cardinality solve stopped at a limit: its empty-km bound
        point.bound = res.bound
    point.proven = res.status == Status.OPTIMAL and scope == "instance"
    return point


def fleet_frontier(instance: Instance, pool: CyclePool | None = None, *, scope: str | None = None,
                   options: ParetoOptions | None = None, **overrides) -> Frontier:
    """The least empty km for every fleet size from the minimum fleet to that of the empty-km optimum.

    Parameters
    ----------
    instance : Instance
    pool : CyclePool, optional
        The cycles to choose from; None: the full mode-2 pool
        (:func:`mode2_pool`, raising EnumerationBudgetError over budget).
    scope : {"instance", "pool"}, optional
        Whether ``pool`` holds every feasible cycle (then proven points are
        the instance's optima). Default: ``"instance"`` when the pool is
        enumerated here, ``"pool"`` when one is given.
    options : ParetoOptions, optional
    **overrides
        Fields of :class:`ParetoOptions`.

    Returns
    -------
    Frontier
        Empty (no points) when the pool has no exact cover; the ends'
        results are in ``ends``.

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> f = fleet_frontier(generate_sized(8, 4, seed=4, days=1))
    >>> [(p.trains, p.empty_km, p.status) for p in f.points]
    [(4, 3997, 'optimal'), (5, 3848, 'optimal')]
    >>> f.complete, f.monotone
    (True, True)
    """
    opts = make_options(ParetoOptions, options, overrides)
    t0 = time.perf_counter()
    if pool is None:
        if opts.method == "colgen":
            return colgen_frontier(instance, options=opts)
        from ..formulations.enumerate import EnumerationBudgetError

        try:
            pool = mode2_pool(instance, opts.max_cycles, opts.max_seconds)
        except EnumerationBudgetError:
            if opts.method == "ilp":
                raise
            return colgen_frontier(instance, options=opts)  # auto: the pool is too big to enumerate
        scope = scope or "instance"
    elif opts.method == "colgen":
        raise ValueError("method: 'colgen' prices every mode-2 cycle and takes no pool; expected pool=None")
    scope = one_of(scope or "pool", "scope", SCOPES)
    if pool.timetable.ids != instance.timetable.ids:
        raise ValueError("pool: its timetable is not the instance's")
    solve = dict(kind="partitioning", solver=opts.solver, time_limit=opts.time_limit,
                 mip_rel_gap=opts.mip_rel_gap, threads=opts.threads, seed=opts.seed, preset=opts.preset)
    by_trains = solve_pool(pool, objective=Objective("trains"), **solve)
    by_km = solve_pool(pool, objective=Objective("empty-km"), **solve)
    frontier = Frontier([], scope, len(pool), pool.n_trips, None, None, opts.solver, by_km.version, 0.0, {})
    return _fill(frontier, by_trains, by_km, lambda m: solve_pool(pool, cardinality=m, **solve), instance, t0)


def _ends(by_trains: Result, by_km: Result) -> dict:
    return {name: {"status": "no plan" if r.status == Status.ERROR and stopped_by_limit(r.raw) else r.status.value,
                   "objective": r.objective, "bound": r.bound,
                   "trains": r.raw.get("trains"), "empty_km": r.raw.get("empty_km"), "seconds": r.seconds,
                   "termination": r.termination}
            for name, r in (("min-fleet", by_trains), ("min-km", by_km))}


def _fill(frontier: Frontier, by_trains: Result, by_km: Result, point, instance: Instance, t0: float) -> Frontier:
    """The points from the ends' results and ``point(m)`` (the Result of one fleet size), judged and marked."""
    scope = frontier.scope
    frontier.ends = _ends(by_trains, by_km)
    if not (by_trains.status.has_solution and by_km.status.has_solution):
        frontier.seconds = time.perf_counter() - t0
        return frontier
    # the fleet range: from the proven minimum (or its bound) to the empty-km optimum's fleet
    lo, hi = _lo(by_trains), int(by_km.raw["trains"])
    frontier.min_fleet, frontier.fleet_at_min_km = lo, hi
    for m in range(lo, max(lo, hi) + 1):
        if m == lo and by_trains.status == Status.OPTIMAL:
            p = _judge(FrontierPoint(m, "", source="min-fleet"), by_trains, instance, scope)
        elif m == hi and by_km.status == Status.OPTIMAL:
            p = _judge(FrontierPoint(m, "", source="min-km"), by_km, instance, scope)
        else:
            p = _judge(FrontierPoint(m, ""), point(m), instance, scope)
        frontier.points.append(p)
    _mark_dominated(frontier.points)
    frontier.seconds = time.perf_counter() - t0
    return frontier


def colgen_frontier(instance: Instance, *, options: ParetoOptions | None = None, progress=None,
                    **overrides) -> Frontier:
    r""":func:`fleet_frontier` by branch-and-price over every mode-2 cycle (module docstring).

    ``time_limit`` is per solve (None: ``COLGEN_SECONDS``), ``threads`` the
    pricing threads (None: 1); every solve has ``gap=0``. ``pool_size`` is
    the number of columns generated over all solves. ``progress``: called
    with one line of text after each solve.

    The order and the proofs (:math:`E(m)` the least empty km with exactly
    ``m`` trains, :math:`E^*` the least without a fleet row, :math:`m_E` the
    fewest trains at :math:`E^*`):

    1. the empty-km end (``objective="empty-km"``): :math:`E^*`, :math:`m_E`
       and a bound :math:`\underline E^* \le E^*`, which bounds every point
       (:math:`E(m) \ge E^*`: a plan of ``m`` trains is a plan);
    2. the fleet lower bound :math:`m_{lb}` (:func:`fleet_lower_bound`): no
       plan has fewer trains, so no point below it is solved;
    3. the min-fleet end (``objective="trains"``) within
       :data:`TRAINS_SECONDS`: proven optimal, it is the point of the
       minimum fleet and no plan has fewer trains; otherwise the points
       start at :math:`m_{lb}`;
    4. the points upward (:data:`ORDER`) to :math:`m_E - 1` (or to the
       first ``m`` whose plan has :math:`\underline E^*` km: then
       :math:`E(m) = E^*` and :math:`m_E \le m`, so the frontier ends at
       ``m``, proven when every point below it is), each by
       branch-and-price with the row ``sum x = m`` from the previous solve's
       columns; a cover of any train count that any solve is offered is kept
       (the best per count) and starts the solve of its point, and a point
       whose kept cover already meets the bounds of step 5 is not solved;
    5. after every empty-km solve, a :class:`FleetCut` from its root LP
       duals bounds every fleet size; a point's bound is the largest of its
       own solve's, :math:`\underline E^*` and every cut's at ``m`` (rounded
       up to whole km), and a point whose plan meets it is proven optimal,
       whichever solve found the plan or the bound. A point is never bounded
       by the *optimum of another point*: :math:`E(m+1)` does not bound
       :math:`E(m)` (with exactly ``m`` trains the values need not be
       monotone, :attr:`Frontier.monotone`; that implication holds for the
       row ``<=`` only, whose value is :math:`\min_{m' \le m} E(m')`); only
       bounds on plans of exactly ``m`` trains or on all plans are used;
    6. a MIP per unproven point over the union of the kept covers' columns
       (:func:`_recombine`, a heuristic) may give it a plan;
    7. the minimum fleet is the least ``m`` with a plan; it is proven when
       every size below it down to the bound of steps 2-3 is proven to have
       no plan (those sizes are then dropped).

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> f = colgen_frontier(generate_sized(8, 4, seed=4, days=1))
    >>> [(p.trains, p.empty_km, p.status) for p in f.points]
    [(4, 3997, 'optimal'), (5, 3848, 'optimal')]
    >>> f.complete, f.method
    (True, 'colgen')
    """
    from .colgen import ColgenOptions, _check_instance, _version, solve_colgen

    opts = make_options(ParetoOptions, options, overrides)
    _check_instance(instance)
    t0 = time.perf_counter()
    base = ColgenOptions(time_limit=opts.time_limit or COLGEN_SECONDS, gap=0.0, threads=opts.threads or 1)
    side: dict[int, tuple[int, np.ndarray, str]] = {}  # trains -> (empty km, store ids, source): best cover seen
    cuts: list[FleetCut] = []
    state = {"store": None, "warm": ()}
    lp_cols: set[int] = set()  # every column in a master LP at the end of a solve (store ids)
    make = _recorder(side)

    def left() -> float:
        return math.inf if opts.total_limit is None else opts.total_limit - (time.perf_counter() - t0)

    def run(**fields) -> Result:
        m = fields.get("fleet")
        if left() < math.inf:
            fields["time_limit"] = max(min(fields.get("time_limit", base.time_limit), left()), 0.5)
        res, bp = solve_colgen(instance, dataclasses.replace(base, **fields), opts.seed, store=state["store"],
                               warm=state["warm"], start=side[m][1] if m in side else None, make=make)
        state["store"], state["warm"] = bp.store, tuple(bp.master.in_lp)
        lp_cols.update(int(j) for j in bp.master.in_lp)
        what = ", ".join(f"{k}={v}" for k, v in fields.items()) or "objective=empty-km"
        if bp.root_lp is not None and bp.converged_root and fields.get("objective", "empty-km") == "empty-km":
            cuts.append(FleetCut.from_duals(bp, bp.root_duals(), f"the root LP duals of the solve {what}"))
        if progress is not None:
            progress(f"{what}: {res.status.value}, {res.raw.get('empty_km')} km, {res.raw.get('trains')} trains, "
                     f"{res.seconds:.1f} s, {len(bp.store)} columns")
        return res

    by_km = run(**({} if opts.end_time_limit is None else {"time_limit": opts.end_time_limit}))
    frontier = Frontier([], "instance", 0, instance.timetable.n_trips, None, None, "colgen", _version(), 0.0, {},
                        method="colgen")
    lo = chain = fleet_lower_bound(instance)
    ends = {"min-km": _ends(by_km, by_km)["min-km"]}
    frontier.ends = ends
    if not by_km.status.has_solution:
        ends["min-fleet"] = _fleet_end(None, chain, lo, False)
        frontier.seconds = time.perf_counter() - t0
        return frontier
    e_lb = float(by_km.bound) if by_km.bound is not None else 0.0  # bounds E(m) at every m
    hi = int(by_km.raw["trains"])
    points = {hi: _judge(FrontierPoint(hi, "", source="min-km"), by_km, instance, "instance")}
    if opts.flow_seconds and lo < hi:
        _flow_points(points, instance, lo, hi, e_lb, opts, left, progress)
    if lo < hi and not (lo in points and points[lo].proven):
        # the min-fleet end, within a short limit (it stalls where a column's cost dwarfs the duals); not needed
        # where the flow MIP proved the chain cover's fleet size (no plan has fewer trains)
        by_trains = run(objective="trains", time_limit=min(base.time_limit, TRAINS_SECONDS))
        ends["min-fleet-solve"] = _ends(by_trains, by_km)["min-fleet"]
        if by_trains.status == Status.OPTIMAL:
            # optimal in trains: no plan has fewer, so the sizes from the chain cover to it have none
            lo = int(by_trains.objective)
            points[lo] = _judge(FrontierPoint(lo, "", source="min-fleet"), by_trains, instance, "instance")
    order = range(lo, hi) if ORDER == "up" else range(hi - 1, lo - 1, -1)
    at_bound = [m for m, p in points.items() if m < hi and p.valid and p.empty_km <= km_floor(e_lb)]
    if at_bound:  # a flow point at every plan's bound: E(m) = E*, the frontier ends there (step 4)
        order = range(lo, min(at_bound))
    for m in (m for m in order if m not in points):
        if m in side and side[m][0] <= km_floor(max([e_lb] + [c.bound(m) for c in cuts])):
            points[m] = FrontierPoint(m, "", source="cover")  # proven by the bounds alone: no solve
        elif left() <= 0:
            points[m] = FrontierPoint(m, "no plan", termination="not solved: total_limit reached")
        else:
            points[m] = _judge(FrontierPoint(m, ""), run(fleet=m), instance, "instance")
        if ORDER == "up" and points[m].empty_km is not None and points[m].empty_km <= km_floor(e_lb):
            break  # a plan of m trains at the bound of every plan: E(m) = E*, so m_E <= m (step 4)
    store = state["store"]
    if store is not None and len(side) > 1:
        _recombine(points, side, store, left, opts.seed, lp_cols)
    for m, p in points.items():
        _tighten(p, m, side, store, cuts, e_lb, instance)
    at_star = [m for m in sorted(points) if points[m].empty_km is not None and points[m].empty_km <= km_floor(e_lb)]
    if at_star and at_star[0] < hi:  # the empty-km end's fleet was not the fewest at E*: the frontier ends there
        hi = at_star[0]
        for m in [m for m in points if m > hi]:
            del points[m]
    have = [m for m in sorted(points) if points[m].empty_km is not None]
    low = have[0] if have else None
    below = [points[m] for m in sorted(points) if low is None or m < low]
    # no plan has fewer than lo trains (the chain cover, or the trains end proven optimal); the sizes from lo
    # below the least plan's must each be proven to have none
    proven_low = low is not None and all(p.status == Status.INFEASIBLE.value for p in below)
    if proven_low:
        for p in below:
            del points[p.trains]
    frontier.points = [points[m] for m in sorted(points)]
    frontier.min_fleet, frontier.fleet_at_min_km = (low if proven_low else lo), hi
    ends["min-fleet"] = _fleet_end(points.get(low) if low is not None else None, chain, lo, proven_low)
    _mark_dominated(frontier.points)
    frontier.pool_size = len(store) if store is not None else 0
    frontier.seconds = time.perf_counter() - t0
    return frontier


def _flow_points(points: dict, instance: Instance, lo: int, hi: int, e_lb: float, opts, left, progress) -> None:
    r"""Points ``m = lo, lo + 1, ...`` from the time-space flow MIP with ``fleet=m``, until one meets ``E^*``'s bound.

    Each plan is judged by the validator (:func:`_judge`: exactly ``m`` trains); its bound is the
    larger of the empty-km end's (every plan) and the flow MIP's (every plan of at most ``m``
    trains, so of exactly ``m``), and the point is proven when its plan meets it. A plan at the
    empty-km end's bound ends the sweep: :math:`E(m) = E^*`, and the frontier ends at ``m``.
    """
    from .flowplan import flow_plan

    for m in range(lo, hi):
        if m in points or left() <= 0:
            continue
        t = time.perf_counter()
        plan, info = flow_plan(instance, seed=opts.seed, time_limit=max(min(opts.flow_seconds, left()), 0.5),
                               threads=opts.threads or 1, fleet=m)
        secs = time.perf_counter() - t
        if plan is None or info.trains != m:
            if progress is not None:
                progress(f"flow fleet={m}: no plan of {m} trains ({info.status}), {secs:.1f} s")
            continue
        bound = km_floor(max(e_lb, float(info.bound or 0)))
        e = int(info.empty_km)
        res = Result("flow", Status.OPTIMAL if e <= bound else Status.LIMIT, objective=float(e),
                     bound=float(min(bound, e)), plan=plan, seconds=secs)
        res.raw.update(empty_km=e, trains=m)
        res.termination = (f"time-space flow MIP with fleet {m}: {e} km against the bound {bound:.0f} "
                           f"(the empty-km end's and the flow MIP's)")
        points[m] = _judge(FrontierPoint(m, "", source="flow"), res, instance, "instance")
        if progress is not None:
            progress(f"flow fleet={m}: {points[m].status}, {e} km, bound {bound:.0f}, {secs:.1f} s")
        if points[m].valid and e <= km_floor(e_lb):
            break


def _recorder(side: dict):
    """A :class:`~rsbench.solvers.colgen.BranchAndPrice` that keeps, per train count, the best cover it is offered.

    ``side[T] = (empty km, store ids, source)``; the cover is checked to be
    exact and its km recomputed from the store (the offer itself goes on
    unchanged: the run's incumbent must still meet its fleet row).
    """
    from .colgen import BranchAndPrice
    from .master import is_exact_cover

    class CoverRecorder(BranchAndPrice):
        def offer(self, ids, source: str) -> bool:
            if ids is not None:
                u = np.unique(np.asarray(ids, dtype=np.int64))
                if len(u) and is_exact_cover(self.store, u, self.n):
                    t, e = int(len(u)), int(self.store.empty_km[u].sum())
                    if t not in side or e < side[t][0]:
                        side[t] = (e, u, source)
            return super().offer(ids, source)

    return CoverRecorder


def _recombine(points: dict, side: dict, store, left, seed: int, extra=()) -> None:
    """For each point without a proven plan: the cheapest cover of exactly ``m`` trains by the kept covers' columns.

    The union of every cover kept in ``side`` (any train count) and the
    store ids ``extra`` (the solves' final master LP columns) is a small
    pool in which covers of other sizes often recombine (a cycle of one plan
    and two of another); a MIP per point with the row ``sum x = m``
    (:func:`~rsbench.solvers.master.cover_mip`, at most
    :data:`RECOMBINE_SECONDS` each and what ``left()`` allows) offers what
    it finds to ``side``, exact covers only, km recomputed. A heuristic: no
    bound is read from it.
    """
    from .master import cover_mip, is_exact_cover

    ids = np.unique(np.concatenate([v[1] for v in side.values()] + [np.fromiter(extra, dtype=np.int64)]))
    for m in sorted(points):
        p = points[m]
        if p.proven or left() <= 0.5:
            continue
        # cost e_j: with exactly m columns a column cost tau adds the same tau m to every cover
        sel = cover_mip(store, ids, store.n, 0.0, min(RECOMBINE_SECONDS, left()), seed, fleet=m, fleet_row="eq")
        if sel is not None and len(sel) == m and is_exact_cover(store, sel, store.n):
            e = int(store.empty_km[sel].sum())
            if m not in side or e < side[m][0]:
                side[m] = (e, np.asarray(sel, dtype=np.int64), "recombination")


def _cover_result(store, ids, instance: Instance, bound: float, why: str, source: str = "") -> Result:
    """A Result for the cover ``ids`` (store ids), OPTIMAL when its km meets ``bound`` (LIMIT otherwise)."""
    from .colgen import _metrics, _version

    cols = [store.columns[int(j)] for j in ids]
    pool = CyclePool.from_cycles(instance.timetable, 2, [(c.start, c.legs, c.stops) for c in cols])
    e = int(store.empty_km[np.asarray(ids, dtype=np.int64)].sum())
    proven = bound >= e
    res = Result("colgen", Status.OPTIMAL if proven else Status.LIMIT, version=_version(), objective=float(e),
                 bound=float(min(bound, e)), plan=pool.to_plan(range(len(cols))))
    res.metrics = _metrics(res.plan, instance)
    res.raw.update(empty_km=e, trains=len(cols))
    res.termination = (f"proven by {why}" if proven else f"a kept cover ({source}); bound from {why}")
    return res


def _tighten(p: FrontierPoint, m: int, side: dict, store, cuts: list, e_lb: float, instance: Instance) -> None:
    """Point ``m`` with the best cover of ``m`` trains seen and the best bound on plans of exactly ``m`` trains.

    Sound bounds only (:func:`colgen_frontier`, step 4): the point's own, the
    empty-km end's (every plan) and each :class:`FleetCut` at ``m``.
    """
    cands = [(e_lb, "the empty-km end's bound (every plan)")] + [(c.bound(m), f"a fleet cut from {c.source}")
                                                                 for c in cuts]
    if p.bound is not None:
        cands.append((p.bound, "its own solve"))
    b, why = max(cands, key=lambda bw: bw[0])
    b = km_floor(b)
    if m in side and (p.empty_km is None or side[m][0] < p.empty_km or (not p.proven and side[m][0] <= b)):
        seconds = p.seconds
        q = _judge(FrontierPoint(m, "", source=side[m][2] if p.empty_km is None or side[m][0] < p.empty_km
                                 else p.source), _cover_result(store, side[m][1], instance, b, why, side[m][2]), instance,
                   "instance")
        if q.valid:
            q.seconds = seconds
            p.__dict__.update(q.__dict__)
    if p.valid and p.empty_km is not None and not p.proven and b >= p.empty_km:
        p.status, p.proven, p.bound = Status.OPTIMAL.value, True, float(p.empty_km)
        p.termination = f"{p.termination}; closed by {why}"
    elif p.bound is None or b > p.bound:  # without a plan: a bound on E(m) should a plan of m trains exist
        p.bound = b if p.empty_km is None else min(b, float(p.empty_km))


def _fleet_end(point: FrontierPoint | None, chain: int, lo: int, proven: bool) -> dict:
    """The min-fleet end: the least fleet with a plan (``point``), proven when no plan has fewer trains.

    ``chain`` is :func:`fleet_lower_bound`; ``lo >= chain`` the least fleet
    size not excluded before the points were solved (the trains end when it
    was proven optimal); ``proven``: every size from ``lo`` to the point's
    was proven to have no plan.
    """
    why = f"no plan has fewer than {chain} trains (chain cover)"
    if lo > chain:
        why += f"; none fewer than {lo} (objective trains, proven)"
    if point is None:
        return {"status": "no plan", "objective": None, "bound": float(lo), "trains": None, "empty_km": None,
                "seconds": 0.0, "termination": f"no plan found; {why}"}
    if point.trains > lo:
        why += (f"; every size from {lo} to {point.trains - 1} proven to have none" if proven
                else f"; the sizes from {lo} to {point.trains - 1} not proven to have none")
    return {"status": "optimal" if proven else "limit", "objective": float(point.trains),
            "bound": float(point.trains if proven else lo), "trains": point.trains, "empty_km": point.empty_km,
            "seconds": point.seconds, "termination": f"a plan of {point.trains} trains; {why}"}


def _mark_dominated(points: list[FrontierPoint]) -> None:
    """Mark each point that a smaller fleet matches or beats in empty km."""
    best = None
    for p in points:
        if p.empty_km is None:
            continue
        p.dominated = best is not None and p.empty_km >= best
        best = p.empty_km if best is None else min(best, p.empty_km)


def _lo(by_trains: Result) -> int:
    """The least fleet size :func:`_fill` takes from the min-fleet end."""
    return int(by_trains.objective if by_trains.status == Status.OPTIMAL else max(1, by_trains.bound or 1))
