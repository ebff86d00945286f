"""The packing and partitioning ILPs over a cycle pool, solved by HiGHS, SCIP or CP-SAT.

The models are :mod:`rsbench.formulations.setpartition`. Four ways to solve
the same model:

- :func:`build_highs`: ``Highs.passModel`` with the CSC matrix of
  :func:`~rsbench.formulations.setpartition.ilp_arrays`;
- :func:`build_scip`: one ``addMatrixVar`` for all columns with the costs as
  the objective, and one linear row per trip over the cycles of that trip;
- :func:`build_cpsat`: an OR-Tools CP-SAT ``CpModel`` with one Boolean per
  column, ``AddAtMostOne`` (packing) or ``AddExactlyOne`` (partitioning) per
  trip and the integer costs as the objective (CP-SAT needs integer
  coefficients; both objectives are integral);
- the Pyomo reference model
  (:func:`~rsbench.formulations.setpartition.build_pyomo_model`), solved
  through Pyomo's ``contrib.solver`` interfaces ``highs`` (highspy) and
  ``scip_direct`` (pyscipopt; no ``scip`` executable needed).

:func:`solve_pool` runs any of them and returns a
:class:`~rsbench.solvers.result.Result` whose ``objective`` is the empty km
(partitioning) or the total weight (packing); ``raw`` keeps the trains and
the values of the combined objective and its bound.

Presets (``HIGHS_PRESETS``, ``SCIP_PRESETS``, ``CPSAT_PRESETS``): named
native option sets. ``preset="auto"`` (:data:`AUTO_PRESET`) switches presolve
off for HiGHS and SCIP: on these set-packing rows presolve removes nothing,
and HiGHS then builds its clique table where its time limit is not checked
(README, "Solvers"; ``bench/benchmarks/bench_ilp.py`` measures every preset).
For CP-SAT partitioning it is ``"lp"`` (``linearization_level = 2``, the full
LP relaxation in its worker): with the default level one worker proved no
partitioning optimum of a 3,522-column mode-2 pool in 300 s, with the full
LP it took 1.6 s. For CP-SAT packing it is ``"default"``
(:data:`AUTO_PRESET_PACKING`): there ``"lp"`` made the same 7,601-branch
search on paper-190, so the solver's own default is kept (README, "Solvers").

CP-SAT's parallel portfolio (``num_workers > 1``) is not deterministic: the
same seed can give a different optimal selection among ties. So
``threads=None`` means one worker for CP-SAT (same seed, same plan); pass
``threads=N`` for the portfolio.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..formulations.objective import Objective
from ..formulations.pool import CyclePool
from ..formulations.setpartition import (
    IlpArrays,
    _check_kind,
    _check_pool,
    build_pyomo_model,
    ilp_arrays,
    uncovered_trip,
)
from ..instances.args import fraction, one_of, optional_seconds, optional_whole
from ._highs import new_highs
from .options import make_options
from .pipeline import LoopOptions, outer_loop, pipeline_result, run_clock
from .result import Result, Status

__all__ = [
    "SOLVERS",
    "VIAS",
    "HIGHS_PRESETS",
    "SCIP_PRESETS",
    "AUTO_PRESET",
    "AUTO_PRESET_PACKING",
    "HIGHS_PROBING_RULE_BIT",
    "build_highs",
    "build_scip",
    "build_cpsat",
    "CPSAT_PRESETS",
    "solve_pool",
    "stopped_by_limit",
    "IlpOptions",
    "scip_availability",
    "cpsat_availability",
    "backend_availability",
    "run_ilp_highs",
    "run_ilp_scip",
    "run_ilp_cpsat",
]

SOLVERS = ("highs", "scip", "cpsat")
VIAS = ("direct", "pyomo")

#: Bit of HiGHS's ``presolve_rule_off`` mask that switches presolve probing
#: off (HiGHS 1.16: "Rule 15 (set bit 15 = 32768): Probing").
HIGHS_PROBING_RULE_BIT = 15

#: Named HiGHS option sets. ``options`` given to :func:`solve_pool` are
#: applied after (and override) the preset. ``"auto"`` means ``AUTO_PRESET``.
HIGHS_PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "no-probing": {"presolve_rule_off": 1 << HIGHS_PROBING_RULE_BIT},
    "presolve-off": {"presolve": "off"},
}

#: The preset ``preset="auto"`` picks, per solver (see the module docstring).
AUTO_PRESET = {"highs": "presolve-off", "scip": "presolve-off", "cpsat": "lp"}

#: Where the packing model's automatic preset differs (see the module docstring).
AUTO_PRESET_PACKING = {"cpsat": "default"}

#: SCIP parameter sets, same role as ``HIGHS_PRESETS``.
SCIP_PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    # no presolving rounds: SCIP starts on the root LP at once
    "presolve-off": {"presolving/maxrounds": 0},
}

#: CP-SAT parameter sets (``SatParameters`` field names), same role as ``HIGHS_PRESETS``.
CPSAT_PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "presolve-off": {"cp_model_presolve": False},
    # the full LP relaxation in the (single) worker; the default level 1 keeps only some constraints
    "lp": {"linearization_level": 2},
}

_PRESETS = {"highs": HIGHS_PRESETS, "scip": SCIP_PRESETS, "cpsat": CPSAT_PRESETS}


def build_highs(pool: CyclePool, kind: str, arrays: IlpArrays | None = None):
    """A ``highspy.Highs`` holding the model, passed as one ``HighsLp``.

    Output is off (``output_flag=False``); set options on the returned object.
    """
    import highspy

    a = ilp_arrays(pool, kind) if arrays is None else arrays
    lp = highspy.HighsLp()
    lp.num_col_ = a.n_cols
    lp.num_row_ = a.n_rows
    lp.col_cost_ = a.cost
    lp.col_lower_ = np.zeros(a.n_cols)
    lp.col_upper_ = np.ones(a.n_cols)
    lp.row_lower_ = np.where(np.isfinite(a.row_lower), a.row_lower, -highspy.kHighsInf)
    lp.row_upper_ = a.row_upper
    lp.sense_ = highspy.ObjSense.kMaximize if a.sense == "max" else highspy.ObjSense.kMinimize
    mat = lp.a_matrix_
    mat.format_ = highspy.MatrixFormat.kColwise
    mat.num_col_ = a.n_cols
    mat.num_row_ = a.n_rows
    mat.start_ = a.start.astype(np.int32)
    mat.index_ = a.index.astype(np.int32)
    mat.value_ = np.ones(len(a.index))
    lp.integrality_ = np.full(a.n_cols, highspy.HighsVarType.kInteger)
    h = new_highs()
    status = h.passModel(lp)
    if status == highspy.HighsStatus.kError:
        raise RuntimeError(f"HiGHS passModel failed for the {kind} model ({a.n_cols} columns)")
    if a.cardinality is not None:  # the fleet-size row sum_j x_j = m
        m = float(a.cardinality)
        if h.addRow(m, m, a.n_cols, np.arange(a.n_cols, dtype=np.int32), np.ones(a.n_cols)) == highspy.HighsStatus.kError:
            raise RuntimeError(f"HiGHS addRow failed for the cardinality row ({a.n_cols} columns)")
    return h


def build_scip(pool: CyclePool, kind: str, arrays: IlpArrays | None = None):
    """A ``pyscipopt.Model`` holding the model and its ``MatrixVariable`` x.

    Returns ``(model, x)``. Output is hidden; set parameters on the model.
    """
    import pyscipopt as ps

    a = ilp_arrays(pool, kind) if arrays is None else arrays
    m = ps.Model(f"rsbench-{kind}")
    m.hideOutput()
    x = m.addMatrixVar((a.n_cols,), name="x", vtype="B", obj=a.cost)
    xs = x.tolist()
    ptr, cycles = pool.trip_to_cycles()
    for t in range(a.n_rows):
        cols = cycles[ptr[t] : ptr[t + 1]].tolist()
        expr = ps.quicksum(xs[j] for j in cols)
        if kind == "packing":
            if cols:
                m.addCons(expr <= 1, name=f"cover_{t}")
        else:
            if not cols:  # no cycle covers t: an empty row 0 == 1
                z = m.addVar(name=f"zero_{t}", vtype="C", lb=0.0, ub=0.0)
                expr = ps.quicksum([z])
            m.addCons(expr == 1, name=f"cover_{t}")
    if a.cardinality is not None:
        m.addCons(ps.quicksum(xs) == a.cardinality, name="fleet")
    m.setMaximize() if a.sense == "max" else m.setMinimize()
    return m, x


def build_cpsat(pool: CyclePool, kind: str, arrays: IlpArrays | None = None):
    """An OR-Tools ``CpModel`` holding the model and its Boolean variables.

    Returns ``(model, x)``: variable ``x[j]`` is column ``j`` (its proto
    index is ``j``). Packing rows are ``AddAtMostOne`` (trips in no cycle
    left out), partitioning rows ``AddExactlyOne`` (a trip in no cycle gives
    an empty, infeasible row). Costs must be integral, as they are for both
    models.
    """
    from ortools.sat.python import cp_model

    a = ilp_arrays(pool, kind) if arrays is None else arrays
    cost = np.rint(a.cost).astype(np.int64)
    if not np.array_equal(cost, a.cost):
        raise ValueError(f"cost: CP-SAT needs integer costs, the {kind} model has fractional ones "
                         "(objective 'cost' with fractional train_cost / km_cost)")
    m = cp_model.CpModel()
    m.name = f"rsbench-{kind}"
    x = [m.new_bool_var(f"c{j}") for j in range(a.n_cols)]
    ptr, cycles = pool.trip_to_cycles()
    for t in range(a.n_rows):
        cols = [x[j] for j in cycles[ptr[t] : ptr[t + 1]].tolist()]
        if kind == "packing":
            if cols:
                m.add_at_most_one(cols)
        else:
            m.add_exactly_one(cols)
    if a.cardinality is not None:
        m.add(cp_model.LinearExpr.sum(x) == a.cardinality)
    objective = cp_model.LinearExpr.weighted_sum(x, cost.tolist())
    m.maximize(objective) if a.sense == "max" else m.minimize(objective)
    return m, x


# --------------------------------------------------------------------------
# solving
# --------------------------------------------------------------------------
def _solver_version(solver: str) -> str:
    """``"HiGHS 1.16.0"``, ``"SCIP 10.0.0 (PySCIPOpt 6.3.0)"``, ``"CP-SAT (OR-Tools 9.15.6755)"``; the name if not importable."""
    try:
        if solver == "highs":
            return f"HiGHS {new_highs().version()}"
        if solver == "scip":
            import pyscipopt as ps

            return f"SCIP {ps.Model().version()} (PySCIPOpt {ps.__version__})"
        import ortools
        import ortools.sat.python.cp_model  # noqa: F401 - loaded here, before any clock starts

        return f"CP-SAT (OR-Tools {ortools.__version__})"
    except ImportError:
        return solver


_VERSIONS: dict[str, str] = {}


def _version(solver: str, via: str) -> str:
    if solver not in _VERSIONS:
        _VERSIONS[solver] = _solver_version(solver)
    v = _VERSIONS[solver]
    if via == "pyomo":
        import pyomo.version

        v += f" via Pyomo {pyomo.version.version}"
    return v


@dataclass
class _Raw:
    """What one backend run produced, before it is turned into a Result."""

    status: Status
    termination: str
    x: np.ndarray | None  # 0/1 per column, or None without incumbent
    objective: float | None  # solver's value of the ILP objective
    bound: float | None  # solver's proven bound on the ILP objective
    nodes: int | None
    native_gap: float | None
    build_seconds: float
    solve_seconds: float
    extra: dict


#: HiGHS ``random_seed`` and SCIP ``randomization/randomseedshift`` are in ``[0, 2**31)``: seeds are taken modulo
SOLVER_SEEDS = 2**31

#: native option names of the common options: (presets, time, gap, threads, seed)
_OPTION_NAMES = {
    "highs": ("HiGHS", "time_limit", "mip_rel_gap", "threads", "random_seed"),
    "scip": ("SCIP", "limits/time", "limits/gap", "lp/threads", "randomization/randomseedshift"),
    "cpsat": ("CP-SAT", "max_time_in_seconds", "relative_gap_limit", "num_workers", "random_seed"),
}


def _solver_options(solver, time_limit, mip_rel_gap, threads, seed, preset, options) -> dict:
    """The preset's native options, then the common ones, then ``options`` verbatim.

    CP-SAT without ``threads`` gets one worker (its portfolio is not deterministic).
    """
    presets = _PRESETS[solver]
    label, k_time, k_gap, k_threads, k_seed = _OPTION_NAMES[solver]
    if preset not in presets:
        raise ValueError(f"preset: expected one of {', '.join(presets)} for {label}, got {preset!r}")
    opts = dict(presets[preset])
    if time_limit is not None:
        opts[k_time] = float(time_limit)
    if mip_rel_gap is not None:
        opts[k_gap] = float(mip_rel_gap)
    if threads is not None:
        opts[k_threads] = int(threads)
    elif solver == "cpsat":
        opts[k_threads] = 1
    opts[k_seed] = int(seed) % SOLVER_SEEDS  # 31-bit seeds in every backend; a method's seed may go to 2**63
    opts.update(options or {})
    return opts


_HIGHS_LIMITS = {
    "kTimeLimit",
    "kIterationLimit",
    "kSolutionLimit",
    "kInterrupt",
    "kHighsInterrupt",
    "kObjectiveBound",
    "kObjectiveTarget",
    "kMemoryLimit",
}


def _map_status(name: str, has_sol: bool, optimal, infeasible, limits) -> Status:
    """A native status name as a Status; a limit without an incumbent is an ERROR (nothing to return)."""
    if name in optimal:
        return Status.OPTIMAL
    if name in infeasible:
        return Status.INFEASIBLE
    if name in limits:
        return Status.LIMIT if has_sol else Status.ERROR
    return Status.ERROR


def _map_highs(name: str, has_sol: bool) -> Status:
    return _map_status(name, has_sol, ("kOptimal",), ("kInfeasible", "kUnboundedOrInfeasible"), _HIGHS_LIMITS)


def _run_highs_direct(pool, kind, arrays, opts) -> _Raw:
    import highspy

    t0 = time.perf_counter()
    h = build_highs(pool, kind, arrays)
    build = time.perf_counter() - t0
    for k, v in opts.items():
        if h.setOptionValue(k, v) == highspy.HighsStatus.kError:
            raise ValueError(f"options: HiGHS rejected option {k!r} = {v!r}")
    if "threads" in opts:
        # HiGHS keeps one task scheduler per process, sized at its first run;
        # a different thread count later fails the run ("Not Set") unless reset
        highspy.Highs.resetGlobalScheduler(True)
    t0 = time.perf_counter()
    h.run()
    solve = time.perf_counter() - t0
    ms = h.getModelStatus()
    name = ms.name if hasattr(ms, "name") else str(ms).split(".")[-1]
    info = h.getInfo()
    has_sol = info.primal_solution_status == 2  # kSolutionStatusFeasible
    x = np.asarray(h.getSolution().col_value) if has_sol else None
    finite = lambda v: float(v) if v is not None and math.isfinite(v) else None  # noqa: E731
    return _Raw(
        _map_highs(name, has_sol),
        f"{name}: {h.modelStatusToString(ms)}",
        x,
        finite(info.objective_function_value) if has_sol else None,
        finite(info.mip_dual_bound),
        int(info.mip_node_count),
        finite(info.mip_gap) if has_sol else None,
        build,
        solve,
        {"native_status": name, "options": {k: v for k, v in opts.items()}},
    )


_SCIP_LIMITS = {
    "timelimit",
    "nodelimit",
    "totalnodelimit",
    "stallnodelimit",
    "memlimit",
    "sollimit",
    "bestsollimit",
    "restartlimit",
    "userinterrupt",
    "terminate",
    "primallimit",
    "duallimit",
}


def _map_scip(name: str, has_sol: bool) -> Status:
    # gaplimit: within the requested mip_rel_gap
    return _map_status(name, has_sol, ("optimal", "gaplimit"), ("infeasible", "inforunbd"), _SCIP_LIMITS)


def _run_scip_direct(pool, kind, arrays, opts) -> _Raw:
    t0 = time.perf_counter()
    m, x = build_scip(pool, kind, arrays)
    build = time.perf_counter() - t0
    for k, v in opts.items():
        try:
            m.setParam(k, v)
        except (KeyError, LookupError, TypeError, ValueError) as exc:
            raise ValueError(f"options: SCIP rejected parameter {k!r} = {v!r}: {exc}") from None
    t0 = time.perf_counter()
    m.optimize()
    solve = time.perf_counter() - t0
    name = m.getStatus()
    has_sol = m.getNSols() > 0
    xv = None
    obj = None
    if has_sol:
        sol = m.getBestSol()
        xv = np.array([sol[v] for v in x.tolist()], dtype=float)
        obj = float(m.getSolObjVal(sol))
    bound = m.getDualbound()
    bound = float(bound) if abs(bound) < m.infinity() else None
    return _Raw(
        _map_scip(name, has_sol),
        name,
        xv,
        obj,
        bound,
        int(m.getNTotalNodes()),
        float(m.getGap()) if has_sol else None,
        build,
        solve,
        {"native_status": name, "options": dict(opts)},
    )


#: CP-SAT statuses that mean a limit stopped it: FEASIBLE (with an incumbent), UNKNOWN (without)
_CPSAT_LIMITS = {"FEASIBLE", "UNKNOWN"}


def _map_cpsat(name: str, has_sol: bool) -> Status:
    # OPTIMAL also when relative_gap_limit is reached (SatParameters docs)
    return _map_status(name, has_sol, ("OPTIMAL",), ("INFEASIBLE",), _CPSAT_LIMITS)


def _run_cpsat_direct(pool, kind, arrays, opts) -> _Raw:
    from ortools.sat.python import cp_model

    t0 = time.perf_counter()
    m, x = build_cpsat(pool, kind, arrays)
    build = time.perf_counter() - t0
    solver = cp_model.CpSolver()
    for k, v in opts.items():
        try:
            setattr(solver.parameters, k, v)
        except (AttributeError, TypeError, ValueError) as exc:
            msg = str(exc).splitlines()[0]
            raise ValueError(f"options: CP-SAT rejected parameter {k!r} = {v!r}: {msg}") from None
    t0 = time.perf_counter()
    code = solver.solve(m)
    solve = time.perf_counter() - t0
    name = solver.status_name(code)
    has_sol = code in (cp_model.OPTIMAL, cp_model.FEASIBLE)
    xv = obj = gap = None
    if has_sol:
        xv = np.asarray(solver.response_proto.solution, dtype=float)[: len(x)]
        obj = float(solver.objective_value)
    bound = float(solver.best_objective_bound) if (has_sol or code == cp_model.OPTIMAL) else None
    if has_sol and bound is not None and math.isfinite(bound):
        gap = abs(obj - bound) / max(1.0, abs(obj))  # CP-SAT's own definition of the relative gap
    elif bound is not None and not math.isfinite(bound):
        bound = None
    termination = name if code != cp_model.MODEL_INVALID else f"{name}: {m.validate()}"
    return _Raw(
        _map_cpsat(name, has_sol),
        termination,
        xv,
        obj,
        bound,
        int(solver.num_branches),
        gap,
        build,
        solve,
        {"native_status": name, "options": dict(opts), "conflicts": int(solver.num_conflicts),
         "cpsat_wall_seconds": float(solver.wall_time)},
    )


def stopped_by_limit(raw: dict) -> bool:
    """Whether ``raw["native_status"]`` (a Result's raw output) is a limit of any backend, not a failure."""
    return raw.get("native_status") in (
        _HIGHS_LIMITS | _SCIP_LIMITS | _CPSAT_LIMITS | {"maxTimeLimit", "iterationLimit", "interrupted"})


def _map_pyomo(tc, has_sol: bool) -> Status:
    from pyomo.contrib.solver.common.results import TerminationCondition as TC

    if tc == TC.convergenceCriteriaSatisfied:
        return Status.OPTIMAL
    if tc in (TC.provenInfeasible, TC.locallyInfeasible, TC.infeasibleOrUnbounded):
        return Status.INFEASIBLE
    if tc in (TC.maxTimeLimit, TC.iterationLimit, TC.objectiveLimit, TC.interrupted, TC.minStepLength):
        return Status.LIMIT if has_sol else Status.ERROR
    return Status.ERROR


def _run_pyomo(pool, kind, solver, time_limit, mip_rel_gap, threads, native_opts, objective=None,
               cardinality=None) -> _Raw:
    from pyomo.common.errors import InfeasibleConstraintException
    from pyomo.contrib.solver.common.factory import SolverFactory
    from pyomo.contrib.solver.common.results import SolutionStatus

    t0 = time.perf_counter()
    model = build_pyomo_model(pool, kind, objective, cardinality)
    opt = SolverFactory("highs" if solver == "highs" else "scip_direct")
    if not opt.available():
        raise RuntimeError(f"Pyomo solver interface for {solver} is not available: {opt.available()}")
    build = time.perf_counter() - t0
    # the generic keywords are handled by Pyomo; everything else goes through solver_options
    generic = {"time_limit": time_limit, "rel_gap": mip_rel_gap, "threads": threads}
    skip = {"time_limit", "mip_rel_gap", "threads", "limits/time", "limits/gap", "lp/threads"}
    solver_options = {k: v for k, v in native_opts.items() if k not in skip}
    if solver == "highs" and threads is not None:
        import highspy

        highspy.Highs.resetGlobalScheduler(True)  # see _run_highs_direct
    t0 = time.perf_counter()
    try:
        res = opt.solve(
            model,
            load_solutions=False,
            raise_exception_on_nonoptimal_result=False,
            solver_options=solver_options,
            **{k: v for k, v in generic.items() if v is not None},
        )
    except InfeasibleConstraintException as exc:
        return _Raw(Status.INFEASIBLE, f"Pyomo: {exc}", None, None, None, 0, None, build, 0.0, {})
    wall = time.perf_counter() - t0
    # split the interface's wall time into translation (model -> solver) and the solver's own run
    native = res.timing_info.highs_time if solver == "highs" else res.timing_info.scip_time
    solve = min(float(native), wall) if native is not None else wall
    translate = wall - solve
    has_sol = res.solution_status in (SolutionStatus.feasible, SolutionStatus.optimal)
    x = None
    if has_sol:
        primals = res.solution_loader.get_vars()
        x = np.array([primals[model.x[j]] for j in range(len(pool))], dtype=float)
    ei = res.extra_info
    key = "mip_node_count" if solver == "highs" else "NNodes"
    nodes = ei[key] if key in ei else None
    finite = lambda v: float(v) if v is not None and math.isfinite(v) else None  # noqa: E731
    return _Raw(
        _map_pyomo(res.termination_condition, has_sol),
        f"{res.termination_condition.name} / {res.solution_status.name}",
        x,
        finite(res.incumbent_objective),
        finite(res.objective_bound),
        None if nodes is None else int(nodes),
        None,
        build + translate,
        solve,
        {
            "native_status": res.termination_condition.name,
            "options": dict(solver_options),
            "pyomo_model_seconds": build,
            "pyomo_translate_seconds": translate,
        },
    )


#: the package each backend needs beyond the core (HiGHS is core), and its extra
_BACKEND_PACKAGES = {"scip": ("pyscipopt",), "cpsat": ("ortools",), "pyomo": ("pyomo",)}


def _check_backend_objective(solver: str, objective: Objective) -> None:
    if solver == "cpsat" and not objective.integral:
        raise ValueError(f"train_cost, km_cost: CP-SAT needs whole-number weights, got "
                         f"{objective.train_cost:g} and {objective.km_cost:g}")


def backend_availability(solver: str, via: str = "direct"):
    """Whether ``solve_pool(..., solver, via)`` can run here; else the missing package and the pip command."""
    from .registry import requires

    modules = _BACKEND_PACKAGES.get(solver, ()) + (_BACKEND_PACKAGES["pyomo"] if via == "pyomo" else ())
    return requires(*modules, extra="ilp")


def solve_pool(
    pool: CyclePool,
    kind: str = "packing",
    solver: str = "highs",
    via: str = "direct",
    *,
    time_limit: float | None = None,
    mip_rel_gap: float | None = None,
    threads: int | None = None,
    seed: int = 0,
    preset: str = "auto",
    options: dict | None = None,
    objective: Objective | None = None,
    cardinality: int | None = None,
) -> Result:
    """Solve the packing or partitioning ILP over ``pool``.

    Parameters
    ----------
    pool : CyclePool
    kind : {"packing", "partitioning"}
        See the module docstring for both models.
    solver : {"highs", "scip", "cpsat"}
    via : {"direct", "pyomo"}
        Direct array builders, or the Pyomo reference model (HiGHS and SCIP only).
    time_limit : float, optional
        Seconds for the solver (model building is not counted).
    mip_rel_gap : float, optional
        Relative gap at which the solver may stop and claim optimality.
        None: the solver's default, except 0 for partitioning and for an
        ``objective`` other than the default with a tie-break (only a zero
        gap keeps the tie-break).
    threads : int, optional
        HiGHS ``threads`` / SCIP ``lp/threads`` / CP-SAT ``num_workers``
        (CP-SAT: 1 when None, see the module docstring).
    seed : int
        HiGHS ``random_seed`` / SCIP ``randomization/randomseedshift`` /
        CP-SAT ``random_seed`` (modulo ``2**31``, their range).
    preset : str
        A key of ``HIGHS_PRESETS``, ``SCIP_PRESETS`` or ``CPSAT_PRESETS``,
        or ``"auto"`` (``AUTO_PRESET[solver]``; for packing
        ``AUTO_PRESET_PACKING`` where it names the solver).
    options : dict, optional
        Native solver options, applied last.
    objective : Objective, optional
        What the model optimises (:mod:`rsbench.formulations.objective`;
        default: empty km, ties broken by trains).
    cardinality : int, optional
        Partitioning only: the fleet-size row ``sum_j x_j = m``.

    Returns
    -------
    Result
        ``solver`` is ``"ilp-<solver>"`` (``-pyomo`` appended via Pyomo),
        ``nodes`` are CP-SAT's branches (``conflicts`` beside them),
        ``sense`` ``"max"`` for packing (objective = total weight) and
        ``"min"`` for partitioning (objective = the value of ``objective``:
        empty km by default, else trains or the weighted cost, and ``bound``
        a proven bound on that value); ``plan`` is
        ``pool.to_plan(raw["selected"])``. Status: OPTIMAL; LIMIT (a limit
        stopped the solver, incumbent and bound kept); INFEASIBLE; ERROR (raw
        message kept in ``termination``; also a limit hit *before any
        incumbent*, since there is then no plan to return -- never for
        packing, whose empty selection is always an incumbent). ``raw`` holds
        ``selected``, ``nodes``, ``native_gap``, ``native_status``,
        ``build_seconds``, ``solve_seconds``, ``ilp_objective``, ``ilp_bound``
        (values of the ILP objective), ``options``, ``objective`` (name,
        weights and tie-break; key ``plan_objective``), ``cardinality``, and for partitioning
        ``trains`` and ``empty_km``; ``empty_incumbent`` is True when a packing stopped at a
        limit before the solver had an incumbent. UNAVAILABLE when the
        backend's package is missing (the reason names the pip command). Via Pyomo, ``build_seconds`` is the model construction
        (``pyomo_model_seconds``) plus the interface's translation into the
        solver (``pyomo_translate_seconds``, its wall time minus the solver's
        own run time), and ``solve_seconds`` the solver's own run time. Integral objectives round the bound to an integer
        (floor for max, ceil for min). ``seconds`` = build + solve.
    """
    _check_pool(pool)
    _check_kind(kind)
    if solver not in SOLVERS:
        raise ValueError(f"solver: expected one of {', '.join(SOLVERS)}, got {solver!r}")
    if via not in VIAS:
        raise ValueError(f"via: expected one of {', '.join(VIAS)}, got {via!r}")
    if via == "pyomo" and solver == "cpsat":
        raise ValueError("via: 'pyomo' is for highs and scip; CP-SAT runs 'direct' only")
    if time_limit is not None and not (time_limit > 0):
        raise ValueError(f"time_limit: expected seconds > 0 or None, got {time_limit!r}")
    if mip_rel_gap is not None and not (0 <= mip_rel_gap < 1):
        raise ValueError(f"mip_rel_gap: expected 0 <= gap < 1 or None, got {mip_rel_gap!r}")
    if threads is not None and (not isinstance(threads, (int, np.integer)) or threads < 1):
        raise ValueError(f"threads: expected a whole number >= 1 or None, got {threads!r}")
    if options is not None and not isinstance(options, dict):
        raise TypeError(f"options: expected a dict of native solver options, got {type(options).__name__}")
    objective = Objective() if objective is None else objective
    if not isinstance(objective, Objective):
        raise TypeError(f"objective: expected an Objective, got {type(objective).__name__}")
    arrays = ilp_arrays(pool, kind, objective, cardinality)  # refuses costs float64 cannot hold
    _check_backend_objective(solver, objective)
    if mip_rel_gap is None and (objective != Objective() or kind == "partitioning") \
            and objective.tie_break is not None:
        # a lexicographic cost tells ties apart by 1 in values of up to 2**53: only a zero gap keeps
        # the tie-break (HiGHS's default mip_rel_gap 1e-4 stops before it; SCIP's and CP-SAT's are 0).
        # Partitioning proves the optimum, so it takes a zero gap under every objective: with 1e-4,
        # generate_sized(12, 3, seed=2) ended "optimal" at 2,308 km with 5 trains where 4 reach it.
        mip_rel_gap = 0.0
    model = (objective, arrays)
    name = f"ilp-{solver}" + ("-pyomo" if via == "pyomo" else "")
    sense = "max" if kind == "packing" else "min"
    if not (avail := backend_availability(solver, via)):
        return Result(name, Status.UNAVAILABLE, termination=avail.reason, sense=sense,
                      raw={"selected": np.zeros(0, dtype=np.int64)})
    version = _version(solver, via)
    cpu0 = time.process_time()
    wall0 = time.perf_counter()
    if preset == "auto":
        preset = (AUTO_PRESET_PACKING if kind == "packing" else {}).get(solver, AUTO_PRESET[solver])
    opts = _solver_options(solver, time_limit, mip_rel_gap, threads, seed, preset, options)

    if kind == "partitioning" and (t := uncovered_trip(pool)) is not None:
        return Result(
            name,
            Status.INFEASIBLE,
            termination=f"trip {pool.timetable.ids[t]!r} is in no cycle of the pool",
            sense=sense,
            version=version,
            raw={"selected": np.zeros(0, dtype=np.int64), "options": opts},
        )
    if kind == "packing" and len(pool) == 0:  # nothing to choose: the empty plan is optimal
        raw = _Raw(Status.OPTIMAL, "empty pool", np.zeros(0), 0.0, 0.0, 0, 0.0, 0.0, 0.0, {"options": opts})
        raw.extra["preset"] = preset
        return _to_result(pool, kind, name, version, sense, raw, wall0, cpu0, model)
    try:
        if via == "pyomo":
            raw = _run_pyomo(pool, kind, solver, time_limit, mip_rel_gap, threads, opts, objective, cardinality)
        elif solver == "highs":
            raw = _run_highs_direct(pool, kind, arrays, opts)
        elif solver == "scip":
            raw = _run_scip_direct(pool, kind, arrays, opts)
        else:
            raw = _run_cpsat_direct(pool, kind, arrays, opts)
    except ValueError:
        raise
    except Exception as exc:  # a solver failure: keep the message
        return Result(
            name,
            Status.ERROR,
            termination=f"{type(exc).__name__}: {exc}",
            sense=sense,
            version=version,
            seconds=time.perf_counter() - wall0,
            cpu_seconds=time.process_time() - cpu0,
            raw={"selected": np.zeros(0, dtype=np.int64), "options": opts},
        )
    raw.extra["preset"] = preset
    return _to_result(pool, kind, name, version, sense, raw, wall0, cpu0, model)


def _to_result(pool, kind, name, version, sense, raw: _Raw, wall0, cpu0, model) -> Result:
    objective_spec, arrays = model
    n_trips = pool.n_trips
    status, x = raw.status, raw.x
    if x is None and kind == "packing" and status == Status.ERROR and stopped_by_limit(raw.extra):
        x, status = np.zeros(len(pool)), Status.LIMIT  # the empty packing is feasible
        raw.extra["empty_incumbent"] = True  # the solver itself had none
    selected = np.flatnonzero(x > 0.5) if x is not None else np.zeros(0, dtype=np.int64)
    out = {
        "selected": selected,
        "nodes": raw.nodes,
        "native_gap": raw.native_gap,
        "build_seconds": raw.build_seconds,
        "solve_seconds": raw.solve_seconds,
        "ilp_objective": raw.objective,
        "ilp_bound": raw.bound,
        "n_cols": len(pool),
        "n_rows": n_trips,
        "plan_objective": objective_spec.to_dict(),
        "cardinality": arrays.cardinality,
        **raw.extra,
    }
    objective = bound = None
    plan = None
    if status.has_solution:
        plan = pool.to_plan(selected)
        if kind == "packing":
            objective = float(arrays.cost[selected].sum())
            if raw.bound is not None:
                integral = objective_spec.integral
                bound = float(math.floor(raw.bound + 1e-6)) if integral else float(raw.bound)
        else:
            empty_km = int(pool.empty_km[selected].sum())
            objective = float(objective_spec.value(int(len(selected)), empty_km))
            out["trains"] = int(len(selected))
            out["empty_km"] = empty_km
            costs = objective_spec.costs(pool.empty_km, n_trips)
            bound = costs.value_bound(raw.bound)
        if status == Status.OPTIMAL:
            bound = objective if bound is None else bound
            if (sense == "max" and bound < objective) or (sense == "min" and bound > objective):
                bound = objective
    return Result(
        name,
        status,
        plan=plan,
        objective=objective,
        bound=bound,
        seconds=time.perf_counter() - wall0,
        version=version,
        termination=raw.termination,
        sense=sense,
        raw=out,
        cpu_seconds=time.process_time() - cpu0,
    )


# --------------------------------------------------------------------------- the methods
@dataclass(frozen=True)
class IlpOptions(LoopOptions):
    """Options of ``ilp-highs``, ``ilp-scip`` and ``ilp-cpsat``: the outer loop with the exact packing ILP per round.

    Attributes
    ----------
    round_time_limit : float or None
        Seconds for each round's ILP (None: none). A round whose ILP stops
        with the empty incumbent is finished by greedy (``fallback:
        "greedy"`` in the log). The run-level ``time_limit`` of
        :class:`LoopOptions` also caps each round at the time left.
    mip_rel_gap : float or None
        Relative gap at which the solver may stop and claim optimality.
    threads : int or None
        Solver threads (CP-SAT workers; one when None).
    preset : str
        A key of :data:`HIGHS_PRESETS` / :data:`SCIP_PRESETS` /
        :data:`CPSAT_PRESETS`, or ``"auto"`` (:data:`AUTO_PRESET`: presolve
        off for HiGHS and SCIP; CP-SAT's defaults, as the rounds solve packing).
    objective : {"empty-km", "trains", "cost"}
        What the plan should minimise (:mod:`rsbench.formulations.objective`).
        ``empty-km`` keeps the paper's round weight ``2 full - empty``; the
        others make each round's packing serve the most trips, then minimise
        that objective's cost. The result's ``objective`` is the plan's value
        of it (empty km, trains, or ``train_cost * trains + km_cost *
        empty_km``); the outer loop proves no bound.
    train_cost, km_cost : float or None
        The weights of ``objective="cost"`` (finite, >= 0, not both 0;
        refused with the other objectives).
    """

    round_time_limit: float | None = 120.0
    mip_rel_gap: float | None = None
    threads: int | None = None
    preset: str = "auto"
    objective: str = "empty-km"
    train_cost: float | None = None
    km_cost: float | None = None

    def __post_init__(self):
        super().__post_init__()
        self.objective_spec()  # checks objective, train_cost and km_cost
        optional_seconds(self.round_time_limit, "round_time_limit", hint="per round")
        if self.mip_rel_gap is not None:
            fraction(self.mip_rel_gap, "mip_rel_gap")
        optional_whole(self.threads, "threads", 1)
        one_of(self.preset, "preset", ("auto", *sorted(set().union(*_PRESETS.values()))))

    def objective_spec(self) -> Objective:
        """The :class:`~rsbench.formulations.objective.Objective` of these options."""
        return Objective(self.objective, self.train_cost, self.km_cost)


def scip_availability():
    """``ilp-scip`` needs pyscipopt (the ``[ilp]`` extra)."""
    from .registry import requires

    return requires("pyscipopt", extra="ilp")


def cpsat_availability():
    """``ilp-cpsat`` needs OR-Tools (the ``[ilp]`` extra)."""
    from .registry import requires

    return requires("ortools", extra="ilp")


def _run_ilp(name: str, solver: str, instance, seed: int, options, enumerate_fn, overrides) -> Result:
    opts = make_options(IlpOptions, options, overrides)
    objective = opts.objective_spec()
    _check_backend_objective(solver, objective)
    stop = run_clock(name, opts)
    t0, c0 = time.perf_counter(), time.process_time()
    statuses = []

    def mwis(pool, r):
        limit, left = opts.round_time_limit, stop.remaining()
        if left is not None:
            limit = max(min(limit, left) if limit is not None else left, 1.0)
        res = solve_pool(pool, kind="packing", solver=solver, time_limit=limit, mip_rel_gap=opts.mip_rel_gap,
                         threads=opts.threads, seed=seed, preset=opts.preset, objective=objective)
        if not res.status.has_solution:
            raise RuntimeError(f"round {r}: {res.solver} returned {res.status.value}: {res.termination}")
        statuses.append(res.status)
        return np.asarray(res.raw["selected"], dtype=np.int64), {
            "ilp_status": res.status.value,
            "ilp_objective": res.objective,
            "ilp_bound": res.bound,
            "ilp_gap": res.gap,
            "ilp_seconds": res.seconds,
            "ilp_version": res.version,
        }

    plan, rounds = outer_loop(instance, mwis, seed=seed, options=opts, enumerate_fn=enumerate_fn, stop=stop)
    res = pipeline_result(instance, name, plan, rounds, t0, c0, {"seed": seed, **opts.to_dict()})
    res.objective = float(objective.value(len(plan.cycles), res.objective))
    res.raw["plan_objective"] = objective.to_dict()
    if any(s != Status.OPTIMAL for s in statuses):
        res.termination += "; some round's ILP stopped at a limit (not optimal)"
    return res


def run_ilp_highs(instance, *, seed: int = 0, options: IlpOptions | None = None,
                  enumerate_fn: Callable | None = None, **overrides) -> Result:
    """Method ``ilp-highs``: the outer loop with the exact packing ILP (MWIS) per round in HiGHS."""
    return _run_ilp("ilp-highs", "highs", instance, seed, options, enumerate_fn, overrides)


def run_ilp_scip(instance, *, seed: int = 0, options: IlpOptions | None = None,
                 enumerate_fn: Callable | None = None, **overrides) -> Result:
    """Method ``ilp-scip``: the outer loop with the exact packing ILP (MWIS) per round in SCIP.

    SCIP may need 120 s or more per paper-sized round before its first
    incumbent (README, "Solvers"); a round without one falls back to greedy.
    """
    return _run_ilp("ilp-scip", "scip", instance, seed, options, enumerate_fn, overrides)


def run_ilp_cpsat(instance, *, seed: int = 0, options: IlpOptions | None = None,
                  enumerate_fn: Callable | None = None, **overrides) -> Result:
    """Method ``ilp-cpsat``: the outer loop with the exact packing ILP (MWIS) per round in CP-SAT.

    One CP-SAT worker unless ``threads`` is set (the portfolio is not deterministic).
    """
    return _run_ilp("ilp-cpsat", "cpsat", instance, seed, options, enumerate_fn, overrides)
