"""The paper's outer loop (section III-A/B): enumerate, solve MWIS, repeat.

.. code-block:: text

    U <- all trips ; mode <- 1 ; plan <- {}
    while U is not empty:
        if mode == 1 and |U| < T: mode <- 2
        P <- enumerate_cycles(timetable restricted to U, mode)
        if P is empty:
            mode 1: mode <- 2 and repeat;   mode 2: error (no cycle can serve U)
        I <- MWIS(P)                 # greedy, divide-and-conquer or exact ILP
        plan <- plan u I ;  U <- U minus the trips of I

Once in mode 2 the loop stays there. Each round is logged in
``Result.raw["rounds"]``: mode, unserviced trips before the round, pool size,
enumeration and MWIS seconds, cycles chosen, trips serviced, weight, and the
method's own information (for divide-and-conquer, one entry per subgraph).

Three safeguards, each recorded in the round's log:

- **Unserviceable trips.** Before any work,
  :func:`rsbench.instances.checks.unserviceable_trips` names the trips no
  mode-2 cycle can contain; the run stops with an InstanceError naming them.
- **Stall.** A round whose MWIS services no trip (an exact solver leaves out
  cycles of weight <= 0, and a mode-2 pool may hold only such cycles; or an
  ILP hit its time limit with the empty incumbent) is finished by greedy
  (Algorithm 2 takes every node, whatever its weight): ``fallback: "greedy"``.
- **Stranded trips.** A round's choice can take the only partner trips with
  which some other trip could form a cycle (late trips on the last day that
  cannot return home alone). After each round the remaining trips are
  checked with ``unserviceable_trips`` on the timetable of the unserviced
  trips alone; while some are stranded, the chosen cycle whose release
  strands the fewest goes back (``released``, ``stranded`` in the log). The
  kept cycles leave every remaining trip serviceable, so the next round's
  pool covers all of them. If every cycle has to go back: in mode 1 the loop
  switches to mode 2 at once (``switch: "stranded"``; the trip needs a
  partner only an empty leg can reach); in mode 2 it takes the heaviest
  cycle through the first stranded trip that strands nobody
  (``fallback: "through-stranded"``). If there is none (each remaining trip
  is serviceable, but two need the same partner), the rest is covered
  exactly by set partitioning (HiGHS) over its mode-2 pool, releasing the
  most recently chosen cycles one by one until an exact cover exists
  (``fallback: "partitioning"``, ``backtracked``); the run fails with a
  RuntimeError only when not even that finds one.
- **Mode-2 explosion.** Mode-2 pools grow by about the number of stations per
  trip. The enumeration runs with budgets (``max_cycles``, ``max_seconds``);
  when a budget is exceeded, the round enumerates the first half of the
  unserviced trips (in departure order) instead, halving again until the
  pool fits; the other trips stay unserviced for the next rounds. Should a
  halved batch leave a trip stranded with no way out, the next rounds put
  that trip first into the batch (``retry: "stranded first"``). Every
  halving is logged (``batch``: trips enumerated, ``budget_hits``). This
  restricts which cycles exist in that round (they may combine only trips of
  the batch), so it can cost empty km; it never gives up a trip.
"""

from __future__ import annotations

import time
from typing import Callable

import numpy as np

from ..formulations.plan import Plan
from ..formulations.pool import CyclePool
from ..instances.errors import InstanceError
from ..instances.model import Instance
from .result import Result, Status

__all__ = [
    "DEFAULT_MAX_CYCLES",
    "DEFAULT_MAX_SECONDS",
    "outer_loop",
    "run_greedy",
    "run_dnc",
    "run_ilp_highs",
    "run_ilp_scip",
]

#: default enumeration budgets per round (see "Mode-2 explosion")
DEFAULT_MAX_CYCLES = 2_000_000
DEFAULT_MAX_SECONDS = 120.0

#: ``mwis(pool, round_index) -> (selected cycle indices, info dict)``
MwisFn = Callable[[CyclePool, int], tuple[np.ndarray, dict]]


def _check_options(threshold, max_cycles, max_seconds) -> None:
    if threshold is not None and (
        isinstance(threshold, bool) or not isinstance(threshold, (int, np.integer)) or threshold < 0
    ):
        raise ValueError(f"threshold: expected a whole number >= 0 (mode-switch trips), got {threshold!r}")
    if max_cycles is not None and (
        isinstance(max_cycles, bool) or not isinstance(max_cycles, (int, np.integer)) or max_cycles < 1
    ):
        raise ValueError(f"max_cycles: expected a whole number >= 1, got {max_cycles!r}")
    if max_seconds is not None and not (isinstance(max_seconds, (int, float)) and max_seconds > 0):
        raise ValueError(f"max_seconds: expected seconds > 0, got {max_seconds!r}")


def _default_enumerate():
    from ..formulations.enumerate import enumerate_cycles

    return enumerate_cycles


def _enumerate_round(tt_all, unserviced, params, mode, enumerate_fn, max_cycles, max_seconds, priority):
    """Enumerate over ``unserviced`` (halving on budget errors). Returns
    ``(pool, batch_trip_indices, budget_hits, seconds)``."""
    from ..formulations.enumerate import EnumerationBudgetError

    enum = enumerate_fn or _default_enumerate()
    first = ~np.isin(unserviced, priority)  # False (priority trips) sorts first
    order = unserviced[np.lexsort((tt_all.departure[unserviced], first))]
    batch = order
    hits = []
    t0 = time.perf_counter()
    while True:
        tt = tt_all.subset(np.sort(batch))
        try:
            pool = enum(tt, params, mode, max_cycles=max_cycles, max_seconds=max_seconds)
            return pool, np.sort(batch), hits, time.perf_counter() - t0
        except EnumerationBudgetError as exc:
            hits.append({"trips": int(len(batch)), "found": int(exc.found), "seconds": float(exc.seconds)})
            if len(batch) <= 1:
                raise RuntimeError(
                    f"mode-{mode} enumeration exceeded its budget (max_cycles={max_cycles}, "
                    f"max_seconds={max_seconds}) even for a single trip"
                ) from exc
            batch = batch[: len(batch) // 2]


def outer_loop(
    instance: Instance,
    mwis: MwisFn,
    *,
    seed: int = 0,
    threshold: int | None = None,
    max_cycles: int | None = DEFAULT_MAX_CYCLES,
    max_seconds: float | None = DEFAULT_MAX_SECONDS,
    enumerate_fn: Callable | None = None,
    check: bool = True,
) -> tuple[Plan, list[dict]]:
    """Run the outer loop with ``mwis`` on every round's pool.

    Parameters
    ----------
    instance : Instance
    mwis : callable
        ``mwis(pool, round) -> (indices, info)``: an independent set of the
        pool's conflict graph (cycle indices) and a JSON-ready info dict.
    threshold : int, optional
        Mode-switch threshold T (default ``instance.params.threshold``).
    max_cycles, max_seconds :
        Enumeration budgets per round (None: unlimited).
    enumerate_fn : callable, optional
        Replaces :func:`rsbench.formulations.enumerate.enumerate_cycles`
        (same signature; used by tests with a reference enumerator).
    check : bool
        Run :func:`~rsbench.instances.checks.unserviceable_trips` first.

    Returns
    -------
    plan : Plan
        Complete: every trip in exactly one cycle (the caller validates it).
    rounds : list of dict
    """
    from .greedy import greedy_mwis

    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    _check_options(threshold, max_cycles, max_seconds)
    params = instance.params
    T = params.threshold if threshold is None else int(threshold)
    tt_all = instance.timetable
    if check:
        from ..instances.checks import unserviceable_trips

        bad = unserviceable_trips(instance)
        if bad:
            shown = ", ".join(bad[:20]) + (f" and {len(bad) - 20} more" if len(bad) > 20 else "")
            raise InstanceError(f"{len(bad)} trip(s) cannot be serviced by any cycle: {shown}")
    unserviced = np.arange(tt_all.n_trips, dtype=np.int64)
    mode = 1
    priority = np.zeros(0, dtype=np.int64)  # trips that go first into a halved batch
    cycles = []
    cycle_trips: list[np.ndarray] = []  # global trip indices of each cycle of the plan
    rounds: list[dict] = []
    r = 0
    while unserviced.size:
        if mode == 1 and len(unserviced) < T:
            mode = 2
        pool, batch, hits, enum_s = _enumerate_round(
            tt_all, unserviced, params, mode, enumerate_fn, max_cycles, max_seconds, priority
        )
        entry = {
            "round": r,
            "mode": mode,
            "unserviced": int(len(unserviced)),
            "batch": int(len(batch)),
            "budget_hits": hits,
            "pool": int(len(pool)),
            "enumerate_seconds": enum_s,
        }
        if len(pool) == 0:
            entry.update({"cycles": 0, "serviced": 0, "weight": 0, "mwis_seconds": 0.0})
            rounds.append(entry)
            r += 1
            if mode == 1:
                mode = 2
                continue
            raise RuntimeError(f"mode-2 enumeration found no cycle for the {len(batch)} unserviced trips")
        t0 = time.perf_counter()
        idx, info = mwis(pool, r)
        idx = np.asarray(idx, dtype=np.int64)
        fallback = None
        if not idx.size:
            idx, _ = greedy_mwis(pool, seed=seed)
            fallback = "greedy"
        mwis_s = time.perf_counter() - t0
        trips_local = np.concatenate([pool.trips_of(int(i)) for i in idx])
        if len(np.unique(trips_local)) != len(trips_local):
            raise RuntimeError(f"round {r}: the MWIS solver returned cycles that share a trip")
        idx, released, stranded0 = _repair(instance, pool, batch, unserviced, idx, check)
        if not idx.size and mode == 1:
            # every mode-1 choice strands a trip that needs a mode-2 partner: switch now
            entry.update({"cycles": 0, "serviced": 0, "weight": 0, "mwis_seconds": mwis_s})
            entry.update({"released": released, "stranded": stranded0, "switch": "stranded"})
            rounds.append(entry)
            r += 1
            mode = 2
            continue
        if not idx.size:
            idx = _through_stranded(instance, pool, batch, unserviced, stranded0)
            fallback = "through-stranded"
        if not idx.size:
            want = np.array([tt_all.index_of(t) for t in stranded0], dtype=np.int64)
            if len(batch) < len(unserviced) and not np.isin(want, priority).all():
                # the halved batch lacked the stranded trips' partners: put them first next time
                priority = np.union1d(priority, want)
                entry.update({"cycles": 0, "serviced": 0, "weight": 0, "mwis_seconds": mwis_s})
                entry.update({"released": released, "stranded": stranded0, "retry": "stranded first"})
                rounds.append(entry)
                r += 1
                continue
            # no cycle can be kept: finish exactly by set partitioning, backtracking if needed
            tail, info_tail = _complete_by_partitioning(
                instance, unserviced, cycles, cycle_trips, enumerate_fn, max_cycles, max_seconds
            )
            entry.update({"cycles": 0, "serviced": 0, "weight": 0, "mwis_seconds": mwis_s})
            entry.update({"released": released, "stranded": stranded0, "fallback": "partitioning", **info_tail})
            rounds.append(entry)
            cycles, cycle_trips = tail
            unserviced = np.zeros(0, dtype=np.int64)
            break
        trips_local = np.concatenate([pool.trips_of(int(i)) for i in idx])
        served = batch[trips_local]
        cycles.extend(pool.to_plan(idx).cycles)
        cycle_trips.extend(batch[pool.trips_of(int(i))] for i in idx)
        unserviced = np.setdiff1d(unserviced, served)
        entry.update(
            {
                "released": released,
                "stranded": stranded0,
                "cycles": int(len(idx)),
                "serviced": int(len(served)),
                "weight": int(pool.weight[idx].sum()),
                "empty_km": int(pool.empty_km[idx].sum()),
                "mwis_seconds": mwis_s,
                "fallback": fallback,
                **info,
            }
        )
        rounds.append(entry)
        r += 1
    return Plan(tuple(cycles)), rounds


def _stranded(instance: Instance, rest: np.ndarray) -> list[str]:
    """Ids of trips in ``rest`` that no mode-2 cycle over ``rest`` alone can service."""
    from ..instances.checks import unserviceable_trips

    if not rest.size:
        return []
    return unserviceable_trips(instance.replace(timetable=instance.timetable.subset(rest)))


def _repair(instance, pool, batch, unserviced, idx, check: bool):
    """Release chosen cycles until no remaining trip is stranded.

    A trip is *stranded* when no cycle over the still unserviced trips can
    contain it (it needed a partner trip that this round's choice took). The
    cycle whose release leaves the fewest stranded trips goes back (ties: the
    lighter one, then the lower index), until none is stranded. Returns the
    kept indices, the number released and the ids stranded at first.
    """
    if not check:
        return idx, 0, []
    served = batch[np.concatenate([pool.trips_of(int(i)) for i in idx])]
    rest = np.setdiff1d(unserviced, served)
    stranded = _stranded(instance, rest)
    first = list(stranded)
    keep = [int(i) for i in idx]
    released = 0
    while stranded and keep:
        best = None
        for c in keep:
            trial = np.union1d(rest, batch[pool.trips_of(c)])
            n = len(_stranded(instance, trial))
            key = (n, int(pool.weight[c]), c)
            if best is None or key < best[0]:
                best = (key, c, trial)
        (n, _, _), c, rest = best
        keep.remove(c)
        released += 1
        stranded = _stranded(instance, rest) if n else []
    return np.asarray(keep, dtype=np.int64), released, first


def _complete_by_partitioning(instance, unserviced, cycles, cycle_trips, enumerate_fn, max_cycles, max_seconds):
    """Cover ``unserviced`` exactly: set partitioning over its mode-2 pool.

    When the trips have no exact cover (each one is serviceable, but two
    need the same partner), the most recently added cycles of the plan are
    released one by one (their trips join the set) until a cover exists.
    The enumeration here keeps the time budget but not the cycle budget
    (an exact cover needs every cycle). Returns ``((cycles, cycle_trips),
    info)``.
    """
    from ..formulations.enumerate import EnumerationBudgetError
    from .ilp import solve_pool

    enum = enumerate_fn or _default_enumerate()
    cycles, cycle_trips = list(cycles), list(cycle_trips)
    rest = np.sort(unserviced)
    backtracked = 0
    t0 = time.perf_counter()
    while True:
        tt = instance.timetable.subset(rest)
        try:
            pool = enum(tt, instance.params, 2, max_cycles=None, max_seconds=max_seconds)
        except EnumerationBudgetError as exc:
            raise RuntimeError(
                f"completing {len(rest)} trips by set partitioning: the mode-2 enumeration exceeded "
                f"its time budget ({exc.found} cycles found); no complete plan found"
            ) from exc
        res = solve_pool(pool, kind="partitioning", solver="highs")
        if res.status.has_solution:
            sel = np.asarray(res.raw["selected"], dtype=np.int64)
            cycles.extend(pool.to_plan(sel).cycles)
            cycle_trips.extend(rest[pool.trips_of(int(i))] for i in sel)
            info = {
                "partition_trips": int(len(rest)),
                "partition_pool": int(len(pool)),
                "partition_status": res.status.value,
                "backtracked": backtracked,
                "partition_seconds": time.perf_counter() - t0,
            }
            return (cycles, cycle_trips), info
        if not cycles:
            raise RuntimeError(f"no exact cover of the {len(rest)} remaining trips exists; no complete plan found")
        cycles.pop()
        rest = np.union1d(rest, cycle_trips.pop())
        backtracked += 1


def _through_stranded(instance, pool, batch, unserviced, stranded, max_tries: int = 500) -> np.ndarray:
    """One cycle through the first stranded trip that strands nobody, or none.

    Tried in the order of decreasing weight (then index), at most
    ``max_tries`` cycles.
    """
    tid = instance.timetable.index_of(stranded[0])
    local = int(np.flatnonzero(batch == tid)[0]) if np.any(batch == tid) else -1
    if local < 0:
        return np.zeros(0, dtype=np.int64)
    ptr, cyc = pool.trip_to_cycles()
    cands = cyc[ptr[local] : ptr[local + 1]]
    cands = cands[np.lexsort((cands, -pool.weight[cands]))][:max_tries]
    for c in cands.tolist():
        rest = np.setdiff1d(unserviced, batch[pool.trips_of(c)])
        if not _stranded(instance, rest):
            return np.array([c], dtype=np.int64)
    return np.zeros(0, dtype=np.int64)


# --------------------------------------------------------------------------- methods
def _versions() -> str:
    import networkx
    import numba

    from .. import __version__ as rs_version

    return f"rsbench {rs_version}; numba {numba.__version__}; networkx {networkx.__version__}"


def _plan_empty_km(instance: Instance, plan: Plan) -> int:
    net = instance.network
    return sum(
        int(net.km[net.index(e.origin), net.index(e.destination)]) for c in plan.cycles for e in c.empty_legs
    )


def _result(instance, name, plan: Plan, rounds: list[dict], t0: float, c0: float, version: str, options: dict) -> Result:
    empty_km = _plan_empty_km(instance, plan)
    return Result(
        name,
        Status.FEASIBLE,
        plan=plan,
        objective=float(empty_km),
        seconds=time.perf_counter() - t0,
        version=version,
        termination="every trip serviced",
        sense="min",
        raw={"rounds": rounds, "options": options, "n_rounds": len(rounds)},
        cpu_seconds=time.process_time() - c0,
    )


def run_greedy(
    instance: Instance,
    *,
    seed: int = 0,
    threshold: int | None = None,
    max_cycles: int | None = DEFAULT_MAX_CYCLES,
    max_seconds: float | None = DEFAULT_MAX_SECONDS,
    enumerate_fn: Callable | None = None,
) -> Result:
    """Outer loop with greedy MWIS (Algorithm 2) in every round."""
    from .greedy import greedy_mwis

    opts = {"threshold": threshold, "max_cycles": max_cycles, "max_seconds": max_seconds}
    t0, c0 = time.perf_counter(), time.process_time()

    def mwis(pool, r):
        picks, info = greedy_mwis(pool, seed=seed + r)
        return picks, {"picks": info["picks"]}

    plan, rounds = outer_loop(instance, mwis, seed=seed, enumerate_fn=enumerate_fn, **opts)
    return _result(instance, "greedy", plan, rounds, t0, c0, _versions(), {"seed": seed, **opts})


def run_dnc(
    instance: Instance,
    *,
    seed: int = 0,
    k: int = 20,
    select: str = "full-trips",
    subgraph_solver: str = "exact-clique",
    solver_options: dict | None = None,
    threshold: int | None = None,
    max_cycles: int | None = DEFAULT_MAX_CYCLES,
    max_seconds: float | None = DEFAULT_MAX_SECONDS,
    enumerate_fn: Callable | None = None,
) -> Result:
    """Outer loop with divide-and-conquer MWIS (Algorithm 1) in every round.

    ``k``: subgraph size; ``select``: a strategy of
    :data:`rsbench.solvers.dnc.SELECTORS`; ``subgraph_solver``: a name of
    :data:`rsbench.solvers.registry.SUBGRAPH_SOLVERS`, built once with
    ``solver_options``.
    """
    from .dnc import SELECTORS, _check_k, dnc_mwis, make_subgraph_solver
    from .registry import UnknownNameError

    k = _check_k(k)
    if select not in SELECTORS:
        raise UnknownNameError(f"unknown selection strategy {select!r}; valid: {', '.join(SELECTORS)}")
    _check_options(threshold, max_cycles, max_seconds)
    solver = make_subgraph_solver(subgraph_solver, **(solver_options or {}))
    opts = {"threshold": threshold, "max_cycles": max_cycles, "max_seconds": max_seconds}
    t0, c0 = time.perf_counter(), time.process_time()
    qpu = [0.0]

    def mwis(pool, r):
        picks, info = dnc_mwis(pool, k=k, select=select, solver=solver, seed=seed + r)
        subs = info["subgraphs"]
        qpu[0] += sum(float(s.get("solver_qpu_seconds") or 0.0) for s in subs)  # None: unknown (see iqm.py)
        out = {
            "iterations": info["iterations"],
            "subgraph_solve_seconds": float(sum(s["solve_seconds"] for s in subs)),
            "subgraphs": subs,
        }
        fr = [s["solver_fraction_independent"] for s in subs if "solver_fraction_independent" in s]
        if fr:
            out["mean_fraction_independent"] = float(np.mean(fr))
        return picks, out

    plan, rounds = outer_loop(instance, mwis, seed=seed, enumerate_fn=enumerate_fn, **opts)
    all_opts = {
        "seed": seed,
        "k": k,
        "select": select,
        "subgraph_solver": subgraph_solver,
        "solver_options": solver_options or {},
        **opts,
    }
    res = _result(instance, "dnc", plan, rounds, t0, c0, _versions(), all_opts)
    res.qpu_seconds = qpu[0]
    return res


def _run_ilp(
    name: str,
    solver: str,
    instance: Instance,
    *,
    seed: int,
    time_limit: float | None,
    mip_rel_gap: float | None,
    threads: int | None,
    preset: str,
    threshold,
    max_cycles,
    max_seconds,
    enumerate_fn,
) -> Result:
    from .ilp import solve_pool

    if time_limit is not None and not (isinstance(time_limit, (int, float)) and time_limit > 0):
        raise ValueError(f"time_limit: expected seconds > 0 per round, got {time_limit!r}")
    opts = {"threshold": threshold, "max_cycles": max_cycles, "max_seconds": max_seconds}
    t0, c0 = time.perf_counter(), time.process_time()
    statuses = []

    def mwis(pool, r):
        res = solve_pool(
            pool,
            kind="packing",
            solver=solver,
            time_limit=time_limit,
            mip_rel_gap=mip_rel_gap,
            threads=threads,
            seed=seed,
            preset=preset,
        )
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

    plan, rounds = outer_loop(instance, mwis, seed=seed, enumerate_fn=enumerate_fn, **opts)
    all_opts = {
        "seed": seed,
        "time_limit": time_limit,
        "mip_rel_gap": mip_rel_gap,
        "threads": threads,
        "preset": preset,
        **opts,
    }
    res = _result(instance, name, plan, rounds, t0, c0, _versions(), all_opts)
    if any(s != Status.OPTIMAL for s in statuses):
        res.termination = "every trip serviced; some round's ILP stopped at a limit (not optimal)"
    return res


def run_ilp_highs(
    instance: Instance,
    *,
    seed: int = 0,
    time_limit: float | None = 120.0,
    mip_rel_gap: float | None = None,
    threads: int | None = None,
    preset: str = "auto",
    threshold: int | None = None,
    max_cycles: int | None = DEFAULT_MAX_CYCLES,
    max_seconds: float | None = DEFAULT_MAX_SECONDS,
    enumerate_fn: Callable | None = None,
) -> Result:
    """Outer loop with the exact packing ILP (MWIS) per round in HiGHS.

    ``time_limit`` is per round; ``preset`` a key of
    :data:`rsbench.solvers.ilp.HIGHS_PRESETS` or ``"auto"``
    (presolve off for HiGHS). Measured on the paper-190 mode-1 pool (74,442
    columns) with a 30 s limit: the default preset ran 382 s and the
    ``no-probing`` one 153 s, both ending with the empty incumbent, while
    ``presolve-off`` stopped after 30.5 s with weight 22,818 (bound 143,334;
    greedy reaches 125,324). A round whose ILP returns the empty set is
    finished by greedy (``fallback: "greedy"`` in the log).
    """
    return _run_ilp(
        "ilp-highs",
        "highs",
        instance,
        seed=seed,
        time_limit=time_limit,
        mip_rel_gap=mip_rel_gap,
        threads=threads,
        preset=preset,
        threshold=threshold,
        max_cycles=max_cycles,
        max_seconds=max_seconds,
        enumerate_fn=enumerate_fn,
    )


def run_ilp_scip(
    instance: Instance,
    *,
    seed: int = 0,
    time_limit: float | None = 120.0,
    mip_rel_gap: float | None = None,
    threads: int | None = None,
    preset: str = "auto",
    threshold: int | None = None,
    max_cycles: int | None = DEFAULT_MAX_CYCLES,
    max_seconds: float | None = DEFAULT_MAX_SECONDS,
    enumerate_fn: Callable | None = None,
) -> Result:
    """Outer loop with the exact packing ILP (MWIS) per round in SCIP.

    Measured on the paper-190 mode-1 pool with a 30 s limit: SCIP had no
    incumbent yet (the round then falls back to greedy); give it 120 s or more.
    """
    return _run_ilp(
        "ilp-scip",
        "scip",
        instance,
        seed=seed,
        time_limit=time_limit,
        mip_rel_gap=mip_rel_gap,
        threads=threads,
        preset=preset,
        threshold=threshold,
        max_cycles=max_cycles,
        max_seconds=max_seconds,
        enumerate_fn=enumerate_fn,
    )
