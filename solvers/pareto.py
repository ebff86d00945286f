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
previous one's LP columns. The scope is the instance's: a point proven
optimal by branch-and-price is optimal over every cycle. ``method="auto"``
(the default) takes the ILP when the full mode-2 pool enumerates within
``max_cycles`` / ``max_seconds`` and column generation otherwise.
"""

from __future__ import annotations

import time
import dataclasses
from dataclasses import dataclass, field

from ..formulations.objective import Objective
from ..formulations.plan import Plan
from ..formulations.pool import CyclePool
from ..instances.args import fraction, one_of, optional_seconds, optional_whole
from ..instances.model import Instance
from .ilp import SOLVERS, solve_pool, stopped_by_limit
from .options import Options, make_options
from .pipeline import DEFAULT_MAX_CYCLES, DEFAULT_MAX_SECONDS
from .result import Result, Status, relative_gap

__all__ = ["ParetoOptions", "FrontierPoint", "Frontier", "fleet_frontier", "colgen_frontier", "mode2_pool"]

SCOPES = ("instance", "pool")
METHODS = ("auto", "ilp", "colgen")
#: seconds per column-generation solve when ``time_limit`` is None
COLGEN_SECONDS = 600.0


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
    best = None
    for p in frontier.points:
        if p.empty_km is None:
            continue
        p.dominated = best is not None and p.empty_km >= best
        best = p.empty_km if best is None else min(best, p.empty_km)
    frontier.seconds = time.perf_counter() - t0
    return frontier


def colgen_frontier(instance: Instance, *, options: ParetoOptions | None = None, progress=None,
                    **overrides) -> Frontier:
    """:func:`fleet_frontier` by branch-and-price over every mode-2 cycle (module docstring).

    ``time_limit`` is per solve (None: ``COLGEN_SECONDS``), ``threads`` the
    pricing threads (None: 1); every solve has ``gap=0``, so a point is
    ``optimal`` only when proven. ``pool_size`` is the number of columns
    generated over all solves. ``progress``: called with one line of text
    after each solve.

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
    state = {"store": None, "warm": ()}

    def run(**fields) -> Result:
        res, bp = solve_colgen(instance, dataclasses.replace(base, **fields), opts.seed, store=state["store"],
                               warm=state["warm"])
        state["store"], state["warm"] = bp.store, tuple(bp.master.in_lp)
        if progress is not None:
            what = ", ".join(f"{k}={v}" for k, v in fields.items()) or "objective=empty-km"
            progress(f"{what}: {res.status.value}, {res.raw.get('empty_km')} km, {res.raw.get('trains')} trains, "
                     f"{res.seconds:.1f} s, {len(bp.store)} columns")
        return res

    by_km = run()
    by_trains = run(objective="trains")
    frontier = Frontier([], "instance", 0, instance.timetable.n_trips, None, None, "colgen", _version(), 0.0, {},
                        method="colgen")
    # each point starts from the LP columns of the solve before it (the ends, then its smaller neighbour)
    frontier = _fill(frontier, by_trains, by_km, lambda m: run(fleet=m), instance, t0)
    frontier.pool_size = len(state["store"]) if state["store"] is not None else 0
    return frontier


def _lo(by_trains: Result) -> int:
    """The least fleet size :func:`_fill` takes from the min-fleet end."""
    return int(by_trains.objective if by_trains.status == Status.OPTIMAL else max(1, by_trains.bound or 1))
