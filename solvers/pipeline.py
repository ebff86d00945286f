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
  (``fallback: "partitioning"``, ``backtracked``). When every cycle has been
  released and the partitioning over the whole mode-2 pool is infeasible,
  the instance has no complete plan at all: the run raises
  :class:`~rsbench.solvers.registry.InfeasibleError` (status
  ``infeasible`` through :func:`rsbench.solvers.api.solve`).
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

import sys
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..formulations.plan import Plan
from ..formulations.pool import CyclePool
import dataclasses

from ..instances.args import one_of, optional_seconds, optional_whole, seconds
from ..instances.errors import InstanceError
from ..instances.model import Instance
from .options import Options, make_options
from .result import Result, Status
from .stop import MaxRuntime, StoppingCriterion, from_time_limit

__all__ = [
    "DEFAULT_MAX_CYCLES",
    "DEFAULT_MAX_SECONDS",
    "LoopOptions",
    "outer_loop",
    "pipeline_result",
    "run_clock",
    "versions",
]

#: where the rounds' cycles come from (LoopOptions.pool)
POOL_SOURCES = ("enumerate", "priced")

#: default enumeration budgets per round (see "Mode-2 explosion")
DEFAULT_MAX_CYCLES = 2_000_000
DEFAULT_MAX_SECONDS = 120.0

#: after the grace, a round for the trips that cannot run alone enumerates at most
#: ``NEEDY_BATCH_FACTOR * needy + NEEDY_BATCH_MIN`` trips: them first, then by departure
NEEDY_BATCH_FACTOR = 4
NEEDY_BATCH_MIN = 32

#: ``mwis(pool, round_index) -> (selected cycle indices, info dict)``
MwisFn = Callable[[CyclePool, int], tuple[np.ndarray, dict]]


@dataclass(frozen=True)
class LoopOptions(Options):
    """Options of the outer loop, shared by every method built on it.

    Attributes
    ----------
    threshold : int or None
        Mode-switch threshold T: mode 2 once fewer trips are unserviced
        (None: ``instance.params.threshold``).
    max_cycles, max_seconds : int, float or None
        Enumeration budgets per round (None: unlimited); see "Mode-2
        explosion" in the module docstring.
    time_limit : float or None
        Wall seconds for the whole run (None: no limit). Each enumeration
        gets at most the time that is left. Once the limit has passed, every
        further round takes greedy MWIS (fast, and a complete cover of its
        pool), with its enumeration inside a grace of
        :func:`after_limit_grace` seconds in all; when the grace is spent,
        each remaining trip that can run alone takes its cheapest
        single-trip cycle (``fallback: "single trips"``), and only the trips
        that need a partner go on by greedy rounds. The run still ends with
        a complete plan, with status ``limit``; its rounds say
        ``after_limit``.
    pool : {"enumerate", "priced"}
        Where each round's cycles come from: ``"enumerate"`` (the paper's:
        mode-1, then mode-2 enumeration of the unserviced trips) or
        ``"priced"``: the columns column generation generates at the root
        (:func:`rsbench.solvers.colgen.priced_pool`, once per run, within
        ``pool_seconds`` and at most ``pool_columns`` of them); each round
        takes the priced cycles of unserviced trips only, and once none is
        left the rest goes on by mode-2 enumeration as usual. For timetables
        whose enumeration explodes (the real DB 2019 one passes 30 million
        mode-1 cycles).
    pool_seconds : float
        Wall seconds of the pricing for ``pool="priced"`` (within the run's
        ``time_limit``).
    pool_columns : int or None
        Cap on the priced pool (the columns of least reduced cost); None:
        every column generated.
    progress : bool
        Show each enumeration as a bar and each round as a line on stderr
        (not part of the run's options in records).
    """

    threshold: int | None = None
    max_cycles: int | None = DEFAULT_MAX_CYCLES
    max_seconds: float | None = DEFAULT_MAX_SECONDS
    time_limit: float | None = None
    pool: str = field(default="enumerate", metadata={"choices": POOL_SOURCES})
    pool_seconds: float = 120.0
    pool_columns: int | None = None
    progress: bool = field(default=False, metadata={"record": False})

    def __post_init__(self):
        optional_whole(self.threshold, "threshold", 0, hint="mode-switch trips")
        optional_whole(self.max_cycles, "max_cycles", 1)
        optional_seconds(self.max_seconds, "max_seconds")
        optional_seconds(self.time_limit, "time_limit", hint="whole run")
        one_of(self.pool, "pool", POOL_SOURCES)
        seconds(self.pool_seconds, "pool_seconds", hint="pricing for pool='priced'")
        optional_whole(self.pool_columns, "pool_columns", 1)


def after_limit_grace(time_limit: float) -> float:
    """Seconds of enumeration allowed in all after the run's time limit: a tenth of it, 1 to 60 s."""
    return min(60.0, max(1.0, 0.1 * float(time_limit)))


def _default_enumerate():
    from ..formulations.enumerate import enumerate_cycles

    return enumerate_cycles


def _enumerate_round(tt_all, unserviced, params, mode, enumerate_fn, loop: LoopOptions, priority, left=None,
                     cap=None, attempt_seconds=None):
    """Enumerate over ``unserviced`` (halving on budget errors). Returns
    ``(pool, batch_trip_indices, budget_hits, seconds)``; ``None`` instead of
    the pool when ``left()`` (seconds left of the run, or None) ran out.
    ``cap`` bounds the first batch (trips in priority, then departure order)
    and ``attempt_seconds`` each attempt's time budget (halving past it)."""
    from ..formulations.enumerate import EnumerationBudgetError

    enum = enumerate_fn or _default_enumerate()
    first = ~np.isin(unserviced, priority)  # False (priority trips) sorts first
    order = unserviced[np.lexsort((tt_all.departure[unserviced], first))]
    batch = first = order if cap is None else order[:cap]
    hits = []
    t0 = time.perf_counter()
    bar = {"progress": True} if loop.progress and enumerate_fn is None else {}
    while True:
        tt = tt_all.subset(np.sort(batch))
        budget, bound_by_run = loop.max_seconds, False
        if attempt_seconds is not None and (budget is None or attempt_seconds < budget):
            budget = attempt_seconds
        rest = None if left is None else left()
        if rest is not None and (budget is None or rest < budget):
            if rest <= 0:
                return None, np.sort(batch), hits, time.perf_counter() - t0
            budget, bound_by_run = rest, True
        try:
            pool = enum(tt, params, mode, max_cycles=loop.max_cycles, max_seconds=budget, **bar)
            return pool, np.sort(batch), hits, time.perf_counter() - t0
        except EnumerationBudgetError as exc:
            hits.append({"trips": int(len(batch)), "found": int(exc.found), "seconds": float(exc.seconds)})
            if bound_by_run and exc.max_seconds is not None and exc.seconds >= exc.max_seconds:
                return None, np.sort(batch), hits, time.perf_counter() - t0
            if len(batch) <= 1 and attempt_seconds is not None:
                attempt_seconds, batch = None, first  # down to one trip: again with the round's budget
                continue
            if len(batch) <= 1:
                exc.args = (f"mode-{mode} enumeration exceeded its budget (max_cycles={loop.max_cycles}, "
                            f"max_seconds={loop.max_seconds}) even for a single trip: {exc}",)
                raise
            if loop.progress:
                print(f"  mode-{mode} pool of {len(batch)} trips over budget ({exc}); halving", file=sys.stderr)
            batch = batch[: len(batch) // 2]


def outer_loop(
    instance: Instance,
    mwis: MwisFn,
    *,
    seed: int = 0,
    options: LoopOptions | None = None,
    enumerate_fn: Callable | None = None,
    check: bool = True,
    stop: StoppingCriterion | None = None,
    **overrides,
) -> tuple[Plan, list[dict]]:
    """Run the outer loop with ``mwis`` on every round's pool.

    Parameters
    ----------
    instance : Instance
    mwis : callable
        ``mwis(pool, round) -> (indices, info)``: an independent set of the
        pool's conflict graph (cycle indices) and a JSON-ready info dict.
    options : LoopOptions, optional
        Threshold and enumeration budgets (any subclass, such as a method's
        options); ``overrides`` replace its fields.
    enumerate_fn : callable, optional
        Replaces :func:`rsbench.formulations.enumerate.enumerate_cycles`
        (same signature; used by tests with a reference enumerator).
    check : bool
        Run :func:`~rsbench.instances.checks.unserviceable_trips` first.
    stop : StoppingCriterion, optional
        When it fires, the remaining rounds use greedy MWIS (default: from
        ``time_limit``, started now; a method passes its own to share it).

    Returns
    -------
    plan : Plan
        Complete: every trip in exactly one cycle (the caller validates it).
    rounds : list of dict
    """
    from .greedy import greedy_mwis

    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    loop = make_options(LoopOptions, options, overrides)
    stop = from_time_limit(loop.time_limit) if stop is None else stop
    params = instance.params
    T = params.threshold if loop.threshold is None else int(loop.threshold)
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
    grace = None  # after the limit: the enumeration's grace (MaxRuntime), then the trips that need a partner
    needy, alone, singles = None, {}, False
    priced = None
    if loop.pool == "priced":
        t_pool = time.perf_counter()
        priced = _priced_pool(instance, seed, loop, stop)
        pricing = {"pool_source": "priced", "priced_cycles": int(len(priced)),
                   "pricing_seconds": time.perf_counter() - t_pool}
    while unserviced.size:
        if mode == 1 and len(unserviced) < T:
            mode = 2
        late = stop()
        if late and grace is None:
            grace = MaxRuntime(after_limit_grace(loop.time_limit or 0.0))
        if late and grace() and not singles:
            # the grace is spent: trips that can run alone do so (once the ones that cannot are not
            # stranded by it); only the trips that need a partner go on by greedy rounds
            if needy is None:
                alone, needy = _alone_cycles(instance, unserviced, enumerate_fn)
            needy = needy[np.isin(needy, unserviced)]
            if len(needy) == 0 or not _stranded(instance, needy):
                keep = [t for t in unserviced.tolist() if t in alone]
                cycles.extend(alone[t] for t in keep)
                cycle_trips.extend(np.array([t], dtype=np.int64) for t in keep)
                rounds.append({"round": r, "mode": 2, "unserviced": int(len(unserviced)), "batch": 0,
                               "budget_hits": [], "pool": int(len(keep)), "enumerate_seconds": 0.0,
                               "cycles": int(len(keep)), "serviced": int(len(keep)), "weight": 0,
                               "mwis_seconds": 0.0, "after_limit": True, "fallback": "single trips",
                               "needy": int(len(needy))})
                unserviced = needy
                singles = True
                r += 1
                continue
            priority = np.union1d(priority, needy)
        left = None if (needy is not None or singles) else (grace.remaining if late else stop.remaining)
        # trips that need a partner, after the grace: a batch of them and the trips departing first
        cap = attempt = None
        if needy is not None and not singles:
            cap = NEEDY_BATCH_FACTOR * len(needy) + NEEDY_BATCH_MIN
            attempt = grace.max_runtime
        sub = None
        if priced is not None and not late:
            sub = _restrict(priced, tt_all, unserviced)
            if len(sub) == 0:  # the priced cycles are used up: the rest by mode-2 enumeration
                priced, sub = None, None
                mode = 2
        if sub is not None:
            pool, batch, hits, enum_s, mode = sub, unserviced, [], 0.0, 2
        else:
            pool, batch, hits, enum_s = _enumerate_round(
                tt_all, unserviced, params, mode, enumerate_fn, loop, priority, left, cap, attempt
            )
        entry = {
            "round": r,
            "mode": mode,
            "unserviced": int(len(unserviced)),
            "batch": int(len(batch)),
            "budget_hits": hits,
            "pool": 0 if pool is None else int(len(pool)),
            "enumerate_seconds": enum_s,
        }
        if sub is not None:
            entry["source"] = "priced"
        if r == 0 and loop.pool == "priced":
            entry.update(pricing)
        if pool is None:  # the run's time (or the grace after it) ran out inside the enumeration
            entry.update({"cycles": 0, "serviced": 0, "weight": 0, "mwis_seconds": 0.0,
                          "fallback": "enumeration stopped by the time limit"})
            if late:
                entry["after_limit"] = True
            rounds.append(entry)
            r += 1
            continue
        if len(pool) == 0:
            entry.update({"cycles": 0, "serviced": 0, "weight": 0, "mwis_seconds": 0.0})
            rounds.append(entry)
            r += 1
            if mode == 1:
                mode = 2
                continue
            raise RuntimeError(f"mode-2 enumeration found no cycle for the {len(batch)} unserviced trips")
        t0 = time.perf_counter()
        fallback = None
        if stop():
            idx, info = greedy_mwis(pool, seed=seed + r)
            info = {"picks": info["picks"]}
            entry["after_limit"] = True
            fallback = "time limit"
        else:
            idx, info = mwis(pool, r)
        idx = np.asarray(idx, dtype=np.int64)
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
            left = stop.remaining()
            tail, info_tail = _complete_by_partitioning(
                instance, unserviced, cycles, cycle_trips, enumerate_fn, loop,
                seconds=None if left is None else max(left, 0.0) + after_limit_grace(loop.time_limit or 0.0),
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
        if loop.progress:
            print(f"round {r}: mode {mode}, {entry['unserviced']} unserviced, pool {entry['pool']:,} "
                  f"({enum_s:.1f} s), {entry['cycles']} cycles serviced {entry['serviced']} trips "
                  f"({mwis_s:.1f} s)", file=sys.stderr)
        r += 1
    return Plan(tuple(cycles)), rounds


def _priced_pool(instance: Instance, seed: int, loop: LoopOptions, stop: StoppingCriterion) -> CyclePool:
    """The run's priced pool (mode 2, over the whole timetable), within the time left."""
    from .colgen import priced_pool

    budget = loop.pool_seconds
    left = stop.remaining()
    if left is not None:
        budget = max(min(budget, left), 1e-3)
    return priced_pool(instance, seed=seed, time_limit=budget, max_columns=loop.pool_columns)


def _restrict(pool: CyclePool, timetable, unserviced: np.ndarray) -> CyclePool:
    """The cycles of ``pool`` whose trips are all in ``unserviced`` (sorted), over its sub-timetable."""
    inside = np.zeros(pool.n_trips, dtype=bool)
    inside[unserviced] = True
    per_cycle = np.add.reduceat(inside[pool.trip_idx].astype(np.int64), pool.trip_ptr[:-1]) \
        if len(pool.trip_idx) else np.zeros(len(pool), dtype=np.int64)
    counts = np.diff(pool.trip_ptr)
    keep = np.flatnonzero((per_cycle == counts) & (counts > 0))
    sub = pool.select(keep)
    local = np.full(pool.n_trips, -1, dtype=np.int64)
    local[unserviced] = np.arange(len(unserviced))
    codes = sub.leg_code.astype(np.int64)
    codes = np.where(codes >= 0, local[np.maximum(codes, 0)], codes)
    return dataclasses.replace(
        sub,
        timetable=timetable.subset(unserviced),
        trip_idx=local[sub.trip_idx].astype(sub.trip_idx.dtype),
        leg_code=codes.astype(sub.leg_code.dtype),
    )


def _alone_cycles(instance: Instance, trips: np.ndarray, enumerate_fn) -> tuple[dict, np.ndarray]:
    """The cheapest single-trip cycle of each trip that has one, and the trips that have none.

    A trip has no single-trip cycle when it cannot run alone, e.g. when no
    empty trip may bring the train to its origin (an empty trip only follows
    a scheduled trip or the maintenance) or home again in time: then it
    needs a partner. Returns ``({trip index: Cycle}, needy trip indices)``.
    """
    enum = enumerate_fn or _default_enumerate()
    tt_all, alone, needy = instance.timetable, {}, []
    for t in np.asarray(trips, dtype=np.int64).tolist():
        pool = enum(tt_all.subset(np.array([t], dtype=np.int64)), instance.params, 2)
        if len(pool):
            best = int(np.lexsort((np.arange(len(pool)), pool.empty_km))[0])
            alone[t] = pool.to_plan(np.array([best], dtype=np.int64)).cycles[0]
        else:
            needy.append(t)
    return alone, np.asarray(needy, dtype=np.int64)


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


def _complete_by_partitioning(instance, unserviced, cycles, cycle_trips, enumerate_fn, loop: LoopOptions,
                              seconds: float | None = None):
    """Cover ``unserviced`` exactly: set partitioning over its mode-2 pool.

    When the trips have no exact cover (each one is serviceable, but two
    need the same partner), the most recently added cycles of the plan are
    released one by one (their trips join the set) until a cover exists.
    The enumeration here keeps the time budget but not the cycle budget
    (an exact cover needs every cycle). Returns ``((cycles, cycle_trips),
    info)``.

    ``seconds`` (the run's time left plus its grace, None without a time
    limit) bounds the partitioning MIPs. A MIP stopped by it without a
    cover is neither a proof of infeasibility nor a plan: the trips left
    then go to column generation (:func:`~rsbench.solvers.colgen.run_colgen`
    on their timetable, with the rest of ``seconds`` but at least one
    second), whose every limit ends with a complete plan.
    """
    from ..formulations.enumerate import EnumerationBudgetError
    from .ilp import solve_pool, stopped_by_limit

    enum = enumerate_fn or _default_enumerate()
    cycles, cycle_trips = list(cycles), list(cycle_trips)
    rest = np.sort(unserviced)
    backtracked = 0
    t0 = time.perf_counter()
    clock = None if seconds is None else MaxRuntime(max(float(seconds), 0.0))
    while True:
        tt = instance.timetable.subset(rest)
        try:
            pool = enum(tt, instance.params, 2, max_cycles=None, max_seconds=loop.max_seconds)
        except EnumerationBudgetError as exc:
            raise RuntimeError(
                f"completing {len(rest)} trips by set partitioning: the mode-2 enumeration exceeded "
                f"its time budget ({exc.found} cycles found); no complete plan found"
            ) from exc
        limit = None if clock is None else max(clock.remaining(), 0.5)
        res = solve_pool(pool, kind="partitioning", solver="highs", time_limit=limit)
        infeasible = res.status == Status.INFEASIBLE
        if clock is not None and not res.status.has_solution and stopped_by_limit(res.raw):
            done = _complete_by_colgen(instance, rest, cycles, cycle_trips, clock, backtracked, t0, len(pool))
            if done is not None:
                return done
            infeasible = True  # column generation proved that these trips have no exact cover
        if not res.status.has_solution and not cycles and infeasible:
            from .registry import InfeasibleError

            raise InfeasibleError(
                f"no complete plan exists: set partitioning over all {len(pool)} mode-2 cycles of the "
                f"{len(rest)} trips is infeasible ({res.termination}); every trip is in some cycle, "
                f"but no set of disjoint cycles covers them all"
            )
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


def _complete_by_colgen(instance, rest, cycles, cycle_trips, clock, backtracked, t0, pool_size):
    """:func:`_complete_by_partitioning`'s fallback: column generation over the trips ``rest``.

    Returns ``((cycles, cycle_trips), info)``, or None when column
    generation proves that ``rest`` has no exact cover (the caller then
    releases a cycle).
    """
    from .colgen import run_colgen

    sub = Instance(f"{instance.name}-rest", instance.timetable.subset(rest), instance.params)
    res = run_colgen(sub, time_limit=max(clock.remaining(), 1.0), threads=1)
    if res.status == Status.INFEASIBLE:
        return None
    if res.plan is None:
        raise RuntimeError(f"completing {len(rest)} trips: the partitioning MIP stopped at its time limit "
                           f"without a cover, and column generation ended {res.status.value} without a plan")
    tt = instance.timetable
    for c in res.plan.cycles:
        cycles.append(c)
        cycle_trips.append(np.array([tt.index_of(t) for t in c.trip_ids], dtype=np.int64))
    info = {
        "partition_trips": int(len(rest)),
        "partition_pool": int(pool_size),
        "partition_status": "limit",
        "completion": f"colgen ({res.status.value})",
        "backtracked": backtracked,
        "partition_seconds": time.perf_counter() - t0,
    }
    return (cycles, cycle_trips), info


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


# --------------------------------------------------------------------------- results
def run_clock(method: str, options: LoopOptions) -> StoppingCriterion:
    """The run's stopping criterion from ``options.time_limit``, started after warm-up.

    With a time limit, the method's kernels are compiled (or loaded) and its
    modules imported first (:func:`rsbench.solvers.warmup.warm_up`), so the
    limit never counts JIT compilation.
    """
    if options.time_limit is not None:
        from .warmup import warm_up

        warm_up(method, options.to_dict())
    return from_time_limit(options.time_limit)


def versions() -> str:
    """Versions of rsbench and of the libraries the outer loop runs on."""
    from importlib import metadata

    import networkx
    import numba

    try:
        rs_version = metadata.version("rsbench")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a bare checkout
        rs_version = "unknown"
    return f"rsbench {rs_version}; numba {numba.__version__}; networkx {networkx.__version__}"


def _plan_empty_km(instance: Instance, plan: Plan) -> int:
    net = instance.network
    return sum(
        int(net.km[net.index(e.origin), net.index(e.destination)]) for c in plan.cycles for e in c.empty_legs
    )


def pipeline_result(instance, name: str, plan: Plan, rounds: list[dict], t0: float, c0: float, options: dict,
                    version: str | None = None) -> Result:
    """The Result of a method built on :func:`outer_loop`.

    Status FEASIBLE, or LIMIT when some round ran after the time limit (the
    plan is complete either way); the caller may refine the termination.
    """
    empty_km = _plan_empty_km(instance, plan)
    late = [r["round"] for r in rounds if r.get("after_limit")]
    termination = "every trip serviced"
    if late:
        termination += f"; time limit reached before round {late[0]}, later rounds by greedy MWIS"
        single = [r for r in rounds if r.get("fallback") == "single trips"]
        if single:
            termination += f" and {single[0]['cycles']} single-trip cycles"
    return Result(
        name,
        Status.LIMIT if late else Status.FEASIBLE,
        plan=plan,
        objective=float(empty_km),
        seconds=time.perf_counter() - t0,
        version=versions() if version is None else version,
        termination=termination,
        sense="min",
        raw={"rounds": rounds, "options": options, "n_rounds": len(rounds)},
        cpu_seconds=time.process_time() - c0,
    )
