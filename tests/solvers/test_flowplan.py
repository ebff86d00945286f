"""Plans from the time-space model (:mod:`rsbench.solvers.flowplan`) against the validator and a pool ILP.

The reference optimum (``tests/oracles/pool_ilp.py``) is an ILP over the
full mode-2 pool that knows nothing of the time-space network.
"""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.pool import CyclePool
from rsbench.formulations.timespace import timespace_lp
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.solvers.construct import construct_plan
from rsbench.solvers.flowplan import FlowPlanOptions, decompose_flow, flow_plan, path_cycle, plan_flow
from tests.oracles.pool_ilp import pool_optimum

CASES = [(10, 4, 0, 1), (12, 4, 1, 1), (14, 5, 2, 1), (16, 4, 3, 1), (18, 5, 5, 1), (16, 4, 8, 2)]


def _two_depots(inst, rule):
    p = inst.params
    other = next(c for c in inst.timetable.network.codes if c != p.maintenance_station)
    return inst.replace(params=p.replace(maintenance_rule=rule, maintenance_stations=[p.maintenance_station, other],
                                         l_max_km=2500 if rule == "interval" else p.l_max_km))


def _checked(inst, plan, info):
    rep = validate(plan, inst.timetable, inst.params)
    assert rep.complete, rep.violations[:3]
    assert rep.empty_km == info.empty_km and rep.trains == info.trains
    assert 0 <= info.bound <= info.empty_km
    return rep


@pytest.mark.parametrize("n,k,seed,days", CASES)
def test_plan_is_the_pool_optimum(n, k, seed, days):
    inst = generate_sized(n, k, seed=seed, days=days)
    plan, info = flow_plan(inst, time_limit=30)
    _checked(inst, plan, info)
    opt = pool_optimum(inst)
    assert info.empty_km == opt
    assert info.bound == opt  # proven: the window MIP closed the gap


@pytest.mark.parametrize("rule", ["once", "interval"])
@pytest.mark.parametrize("seed", [2, 3])
def test_two_maintenance_stations_both_rules(rule, seed):
    inst = _two_depots(generate_sized(24, 5, seed=seed, days=2), rule)
    plan, info = flow_plan(inst, time_limit=30)
    _checked(inst, plan, info)
    opt = pool_optimum(inst)
    assert info.bound <= opt <= info.empty_km


def test_fleet_row_gives_the_pool_optimum_of_that_fleet():
    inst = generate_sized(18, 5, seed=5, days=1)  # plans of 8 and 9 trains (both 6,343 km), none of 7
    free, _ = flow_plan(inst, time_limit=30)
    m0 = len(free.cycles)
    checked = 0
    # (a fleet above m0 is met in the model by a train standing at the maintenance station, which is no
    # cycle: the plan then has fewer trains and says so, see the next test)
    for m in (m0 - 2, m0 - 1, m0):
        opt = pool_optimum(inst, fleet=m)
        plan, info = flow_plan(inst, time_limit=30, fleet=m)
        if opt is None:
            assert plan is None or not info.fleet_met
            continue
        assert plan is not None and info.fleet_met
        _checked(inst, plan, info)
        assert info.trains == m and info.empty_km == opt and info.bound <= opt
        checked += 1
    assert checked >= 2


def test_a_larger_fleet_than_needed_is_reported_unmet():
    inst = generate_sized(16, 4, seed=3, days=1)
    free, info0 = flow_plan(inst, time_limit=30)
    plan, info = flow_plan(inst, time_limit=30, fleet=info0.trains + 1)
    _checked(inst, plan, info)
    assert info.trains <= info0.trains + 1
    assert info.fleet_met == (info.trains == info0.trains + 1)


def test_same_seed_same_plan():
    inst = generate_sized(60, 5, seed=4, days=2)
    a, ia = flow_plan(inst, time_limit=30, seed=7)
    b, ib = flow_plan(inst, time_limit=30, seed=7)
    assert a == b and ia.empty_km == ib.empty_km


@pytest.mark.parametrize("seed", [0, 1])
def test_decomposition_round_trips(seed):
    # a plan -> its flow -> paths -> cycles: the same empty km, the same trips per cycle
    inst = generate_sized(80, 5, seed=seed, days=2)
    lp, a, g = timespace_lp(inst, homes=True)
    res = construct_plan(inst, time_limit=2)
    x = plan_flow(g, res.rows, inst.timetable.network.n_stations)
    assert x is not None
    r = a @ x
    assert (r >= np.asarray(lp.row_lower_) - 1e-9).all() and (r <= np.asarray(lp.row_upper_) + 1e-9).all()
    assert int(x @ g.cost) == res.empty_km
    tkm = np.asarray(inst.timetable.km)
    paths, _ = decompose_flow(g, x, tkm, None)
    rows = [path_cycle(g, p, inst.timetable.network.n_stations) for p in paths]
    # the paths may pair differently at shared nodes: the same trips once each, the same empty km and trains
    assert sorted(t for r in rows for t in r[1] if t >= 0) == list(range(inst.timetable.n_trips))
    assert len(rows) == len(res.rows)
    pool = CyclePool.from_cycles(inst.timetable, 2, rows)
    assert int(pool.empty_km.sum()) == res.empty_km
    assert plan_flow(g, rows, inst.timetable.network.n_stations) @ g.cost == res.empty_km
    plan, info = flow_plan(inst, time_limit=20)
    _checked(inst, plan, info)
    if info.repaired == 0 and info.added == 0:
        assert info.empty_km == info.flow_km


def test_tail_exchange_meets_the_km_limit():
    # paths that share a node: exchanging tails brings both under l_max
    inst = generate_sized(80, 5, seed=1, days=2)
    lp, a, g = timespace_lp(inst, homes=True)
    res = construct_plan(inst, time_limit=2)
    x = plan_flow(g, res.rows, inst.timetable.network.n_stations)
    tkm = np.asarray(inst.timetable.km)
    paths, _ = decompose_flow(g, x, tkm, None)
    km = [int(g.cost[p].sum() + tkm[g.trip[p][g.trip[p] >= 0]].sum()) for p in paths]
    lmax = int(np.median(km))  # a tighter limit than the plan was made for
    over0 = sum(v > lmax for v in km)
    exc0 = sum(max(0, v - lmax) for v in km)
    paths2, counts = decompose_flow(g, x, tkm, lmax)
    km2 = [int(g.cost[p].sum() + tkm[g.trip[p][g.trip[p] >= 0]].sum()) for p in paths2]
    assert counts["over_limit"] == over0
    assert sum(km2) == sum(km)  # same arcs, re-paired
    assert sum(max(0, v - lmax) for v in km2) <= exc0
    assert over0 > 0


def test_options_are_checked():
    inst = generate_sized(10, 4, seed=0, days=1)
    with pytest.raises(ValueError, match="unknown option"):
        flow_plan(inst, time_limt=3)
    with pytest.raises(ValueError, match="fleet_row"):
        FlowPlanOptions(fleet_row="ge")


def test_colgen_flow_start_is_an_incumbent_and_columns():
    from rsbench.solvers.colgen import run_colgen

    inst = generate_sized(60, 5, seed=4, days=2)
    base = run_colgen(inst, time_limit=30, threads=1)
    res = run_colgen(inst, time_limit=30, threads=1, flow=True, flow_min_trips=0)  # HiGHS ran before: threads reset
    flow = [e for e in res.raw["log"] if e.get("phase") == "flow"]
    assert len(flow) == 1 and flow[0]["status"] == "Optimal" and flow[0]["columns"] > 0
    assert flow[0]["empty_km"] == base.objective  # the flow MIP proves the optimum here
    assert res.status == base.status and res.objective == base.objective
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.complete and rep.empty_km == res.objective
