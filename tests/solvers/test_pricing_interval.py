"""Pricing and column generation under the maintenance rule ``"interval"``, against the enumerated pool.

The reference is the full mode-2 pool of :func:`enumerate_cycles` (itself
checked against the brute-force and DFS oracles in
``tests/formulations``), and on the smallest cases the brute-force oracle
directly: exact pricing at random duals must reach the least reduced cost
over the pool, every priced column must be a pool cycle with the pool's
(canonical) maintenance stops and pass the validator, and column
generation's optimum must equal the partitioning ILP over the whole pool.
The instances have 1 to 3 maintenance stations and short ``l_max`` against
multi-day periods, so most cycles need several stops.
"""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.plan import Plan
from rsbench.formulations.pool import CyclePool
from rsbench.formulations.validate import validate
from rsbench.instances.checks import unserviceable_trips
from rsbench.solvers.pricing import (
    ArcRules,
    PricingNetwork,
    check_maintenance_rule,
    cycle_feasible,
    maintenance_stops,
    price,
    single_trip_columns,
)
from tests.oracles.brute_cycles import all_cycles, feasible
from tests.solvers.test_pricing import tiny_instance


def interval_instance(seed: int, n: int | None = None):
    """A seeded tiny instance of the rule "interval": 2-4 stations, 1-3 of them maintenance stations, 1-3 days."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(2, 5))
    codes = tuple("ABCDE"[: k - 1]) + ("H",)
    n_st = int(rng.integers(1, min(3, k) + 1))
    inst = tiny_instance(
        seed,
        n=int(rng.integers(5, 10)) if n is None else n,
        k=k,
        days=int(rng.integers(1, 4)),
        maintenance_rule="interval",
        l_max_km=int(rng.choice([250, 400, 600, 1000])),
        maintenance_minutes=int(rng.choice([60, 120, 300])),
        min_turnaround=int(rng.choice([0, 10, 30])),
    )
    return inst.replace(params=inst.params.replace(maintenance_stations=("H",) + codes[: n_st - 1]))


def _pool_rc(pool: CyclePool, pi: np.ndarray) -> np.ndarray:
    return pool.empty_km - np.array([pi[pool.trips_of(i)].sum() for i in range(len(pool))])


def _check_columns(inst, net, pool, cols, pi):
    keys = {pool.key(i): i for i in range(len(pool))}
    for c in cols:
        assert (c.start, c.legs) in keys, c
        j = keys[(c.start, c.legs)]
        assert c.stops == pool.stops_of(j)  # the enumerator's canonical stops
        assert c.maint_stop == c.stops[0]
        assert cycle_feasible(net, c.start, c.legs, c.stops)
        assert c.reduced_cost == pytest.approx(float(pool.empty_km[j]) - pi[pool.trips_of(j)].sum(), abs=1e-9)
    if cols:
        plan = CyclePool.from_cycles(inst.timetable, 2, [(c.start, c.legs, c.stops) for c in cols])
        for i in range(len(plan)):
            rep = validate(Plan((plan.cycle(i),)), inst.timetable, inst.params)
            assert rep.valid, rep.violations


SEEDS = range(24)


@pytest.mark.parametrize("seed", SEEDS)
def test_exact_pricing_equals_the_pool_minimum(seed):
    inst = interval_instance(seed)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    net = PricingNetwork.from_instance(inst)
    assert net.interval and net.cross_flag
    rng = np.random.default_rng(100 + seed)
    for _ in range(6):
        pi = rng.uniform(0, 300, inst.timetable.n_trips)
        res = price(net, pi, max_columns=10**6, eps=-1e18)  # every closed label is a candidate
        brute = _pool_rc(pool, pi).min() if len(pool) else np.inf
        assert res.exact
        assert res.min_rc == pytest.approx(brute, abs=1e-9)
        _check_columns(inst, net, pool, res.columns[:40], pi)


def test_plan_cap_is_above_every_plan():
    """colgen's ``plan_cap`` under "interval": each cycle has at most ``2 (trips + 1)`` empty legs (the cap's proof).

    Checked on every cycle of the pools, and the cap against the old one
    (``N l_max``), which some of these pools' plans exceed.
    """
    from rsbench.solvers.colgen import _plan_empty_km_cap

    above_old = False
    for seed in SEEDS:
        inst = interval_instance(seed)
        pool = enumerate_cycles(inst.timetable, inst.params, 2)
        longest = int(inst.network.km.max())
        assert np.all(pool.empty_km <= 2 * (pool.n_full.astype(np.int64) + 1) * longest)
        n = inst.timetable.n_trips
        assert _plan_empty_km_cap(inst) == 4 * n * longest
        # a plan of single-trip cycles, the costliest of each trip: beyond N l_max on some instances
        worst = {}
        for j in range(len(pool)):
            if pool.n_full[j] == 1:
                t = int(pool.trips_of(j)[0])
                worst[t] = max(worst.get(t, 0), int(pool.empty_km[j]))
        if len(worst) == n:
            assert sum(worst.values()) <= _plan_empty_km_cap(inst)
            above_old = above_old or sum(worst.values()) > n * inst.params.l_max_km
    assert above_old


def test_the_cases_need_the_rule():
    """The instances above are not "once" instances in disguise: most of their cycles have several stops."""
    multi = total = stations = 0
    for seed in SEEDS:
        inst = interval_instance(seed)
        pool = enumerate_cycles(inst.timetable, inst.params, 2)
        total += len(pool)
        multi += sum(len(pool.stops_of(j)) > 1 for j in range(len(pool)))
        stations = max(stations, len(inst.params.maintenance_stations))
    assert stations == 3
    assert multi > total // 2


BRUTE_SLOW = [pytest.param(s, n, marks=pytest.mark.slow) for n in (4, 5) for s in range(1 if n == 4 else 0, 6)]


@pytest.mark.parametrize("seed, n", [(0, 4)] + BRUTE_SLOW)
def test_pricing_agrees_with_the_brute_force_oracle(seed, n):
    """On 4-5 trips, the brute-force oracle (README rules read apart from the enumerator) as the reference."""
    inst = interval_instance(seed, n=n)
    cycles = all_cycles(inst)
    net = PricingNetwork.from_instance(inst)
    rng = np.random.default_rng(seed)
    for _ in range(5):
        pi = rng.uniform(0, 300, inst.timetable.n_trips)
        res = price(net, pi, max_columns=10**6, eps=-1e18)
        brute = min((sum(int(net.km[divmod(-1 - c, net.n_stations)]) for c in legs if c < 0)
                     - sum(pi[c] for c in legs if c >= 0) for (_, legs) in cycles), default=np.inf)
        assert res.min_rc == pytest.approx(brute, abs=1e-9)
        for c in res.columns:
            assert cycles[(c.start, c.legs)] == c.stops
            assert feasible(inst, c.start, c.legs, list(c.stops))
    for (s, legs), stops in list(cycles.items())[:200]:
        assert maintenance_stops(net, s, legs) == stops
        assert cycle_feasible(net, s, legs, stops)
        if len(stops) > 1:  # one stop fewer (the first dropped) is not the canonical list, or not feasible
            assert cycle_feasible(net, s, legs, stops[1:]) == feasible(inst, s, legs, list(stops[1:]))


@pytest.mark.parametrize("seed", range(8))
def test_negative_column_found_whenever_one_exists(seed):
    inst = interval_instance(seed)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    net = PricingNetwork.from_instance(inst)
    rng = np.random.default_rng(7 + seed)
    for _ in range(5):
        pi = rng.uniform(0, 250, inst.timetable.n_trips)
        res = price(net, pi, max_columns=30)
        brute = _pool_rc(pool, pi).min() if len(pool) else np.inf
        if brute < -1e-6:
            assert res.columns and res.columns[0].reduced_cost == pytest.approx(brute, abs=1e-9)
        else:
            assert not res.columns
        _check_columns(inst, net, pool, res.columns, pi)


@pytest.mark.parametrize("seed", range(8))
def test_single_trip_columns_are_the_cheapest_lone_cycles(seed):
    inst = interval_instance(seed)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    net = PricingNetwork.from_instance(inst)
    got = single_trip_columns(net)
    n = inst.timetable.n_trips
    best = [None] * n
    for j in range(len(pool)):
        tr = pool.trips_of(j)
        if len(tr) == 1 and (best[tr[0]] is None or pool.empty_km[j] < best[tr[0]]):
            best[int(tr[0])] = int(pool.empty_km[j])
    for t in range(n):
        if best[t] is None:
            assert got[t] is None
        else:
            assert got[t] is not None and got[t].trips == (t,) and got[t].empty_km == best[t]
    _check_columns(inst, net, pool, [c for c in got if c is not None], np.zeros(n))


@pytest.mark.parametrize("seed", range(4))
def test_arc_rules_are_respected(seed):
    """Forbidden and forced arcs under "interval": the minimum over the pool cycles that respect them."""
    inst = interval_instance(seed, n=8)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    net = PricingNetwork.from_instance(inst)
    n, k = net.n_trips, net.n_stations
    rng = np.random.default_rng(seed)
    multi = [j for j in range(len(pool)) if len(pool.trips_of(j)) >= 2]
    if not multi:
        pytest.skip("no cycle with two trips")
    tr = pool.trips_of(multi[0])
    arc = (int(tr[0]), int(tr[1]))
    for value in (0, 1):
        rules = ArcRules.from_decisions(n, k, net.pos, [(arc[0], arc[1], value)])
        pi = rng.uniform(0, 300, n)
        res = price(net, pi, max_columns=10**6, eps=-1e18, rules=rules)

        def ok(j):
            t = [int(x) for x in pool.trips_of(j)]
            arcs = set(zip([n + int(pool.start[j])] + t, t + [n + int(pool.start[j])]))
            if value == 0:
                return arc not in arcs
            a_in, b_in = arc[0] in t, arc[1] in t
            return arc in arcs or (not a_in and not b_in)

        rc = _pool_rc(pool, pi)
        brute = min((rc[j] for j in range(len(pool)) if ok(j)), default=np.inf)
        assert res.min_rc == pytest.approx(brute, abs=1e-9)


def test_once_with_several_stations_is_refused():
    inst = tiny_instance(0, k=3)
    params = inst.params.replace(maintenance_stations=("H", "A"))
    with pytest.raises(ValueError, match="maintenance_stations"):
        check_maintenance_rule(params)
    check_maintenance_rule(params.replace(maintenance_rule="interval"))  # supported


def _colgen_against_ilp(inst):
    from rsbench.solvers.colgen import run_colgen
    from rsbench.solvers.ilp import solve_pool
    from rsbench.solvers.result import Status

    if unserviceable_trips(inst):
        pytest.skip("a trip no cycle serves: no complete plan")
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    ref = solve_pool(pool, kind="partitioning")
    assert ref.status == Status.OPTIMAL
    res = run_colgen(inst, seed=0, threads=1)
    assert res.status == Status.OPTIMAL, res.termination
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.complete, rep.violations[:3]
    assert rep.empty_km == validate(ref.plan, inst.timetable, inst.params).empty_km
    assert res.bound == pytest.approx(rep.empty_km)


@pytest.mark.parametrize("seed", range(12))
def test_colgen_optimum_equals_the_partitioning_ilp_over_the_pool(seed):
    _colgen_against_ilp(interval_instance(seed, n=7))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(40))
def test_colgen_optimum_equals_the_ilp_on_larger_instances(seed):
    _colgen_against_ilp(interval_instance(1000 + seed, n=11))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(200, 400))
def test_exact_pricing_equals_the_pool_minimum_many(seed):
    test_exact_pricing_equals_the_pool_minimum(seed)
