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
from rsbench.solvers.flowplan import (FlowPlanOptions, close_path, decompose_flow, decompose_open, flow_network,
                                     flow_plan, path_cycle, plan_flow, polish_rows, rehome_paths, rows_empty_km)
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
    res = run_colgen(inst, time_limit=30, threads=1, flow=True, flow_min_trips=0,
                     flow_large_only=False)  # HiGHS ran before: threads reset
    flow = [e for e in res.raw["log"] if e.get("phase") == "flow"]
    assert len(flow) == 1 and flow[0]["status"] == "Optimal" and flow[0]["columns"] > 0
    assert flow[0]["empty_km"] == base.objective  # the flow MIP proves the optimum here
    assert res.status == base.status and res.objective == base.objective
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.complete and rep.empty_km == res.objective


# ---------------------------------------------------------------- the smaller networks (groups, one commodity)

NETWORKS = ["groups", "one"]


@pytest.mark.parametrize("network", NETWORKS)
@pytest.mark.parametrize("n,k,seed,days", [(14, 5, 2, 1), (18, 5, 5, 1), (24, 5, 1, 2)])
def test_smaller_networks_give_complete_valid_plans(network, n, k, seed, days):
    inst = generate_sized(n, k, seed=seed, days=days)
    plan, info = flow_plan(inst, time_limit=30, network=network)
    assert info.network == network
    _checked(inst, plan, info)
    opt = pool_optimum(inst)
    assert info.bound <= opt <= info.empty_km  # the smaller network's bound relaxes every plan


@pytest.mark.parametrize("network", NETWORKS)
@pytest.mark.parametrize("rule", ["once", "interval"])
def test_smaller_networks_two_maintenance_stations_both_rules(network, rule):
    inst = _two_depots(generate_sized(24, 5, seed=3, days=2), rule)
    plan, info = flow_plan(inst, time_limit=30, network=network)
    _checked(inst, plan, info)
    opt = pool_optimum(inst)
    assert info.bound <= opt <= info.empty_km


@pytest.mark.parametrize("n,k,seed,days", CASES[:4])
def test_smaller_bounds_are_below_the_exact_homes_bound(n, k, seed, days):
    # on these the homes bound is the pool optimum (test_plan_is_the_pool_optimum); the relaxations are below it
    inst = generate_sized(n, k, seed=seed, days=days)
    homes = flow_plan(inst, time_limit=30, network="homes")[1].bound
    assert homes == pool_optimum(inst)
    groups = flow_plan(inst, time_limit=30, network="groups")[1].bound
    one = flow_plan(inst, time_limit=30, network="one")[1].bound
    assert one <= homes and groups <= homes


@pytest.mark.parametrize("network", NETWORKS)
def test_smaller_networks_same_seed_same_plan(network):
    inst = generate_sized(40, 5, seed=4, days=2)
    a, ia = flow_plan(inst, time_limit=30, seed=5, network=network)
    b, ib = flow_plan(inst, time_limit=30, seed=5, network=network)
    assert a == b and ia.empty_km == ib.empty_km and ia.source == ib.source


def test_auto_takes_the_largest_network_within_the_budget():
    inst = generate_sized(40, 5, seed=4, days=2)
    sizes = {name: flow_network(inst, name)[1].n_arcs for name in ("homes", "groups", "one")}
    assert sizes["one"] < sizes["groups"] < sizes["homes"]
    assert flow_network(inst, "auto", sizes["homes"])[0] == "homes"
    assert flow_network(inst, "auto", sizes["homes"] - 1)[0] == "groups"
    assert flow_network(inst, "auto", sizes["groups"] - 1)[0] == "one"
    with pytest.raises(ValueError, match="network"):
        FlowPlanOptions(network="two")


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rehoming_keeps_paths_time_valid(seed):
    # the construction plan's flow in the one-commodity network, cut into one-period paths and re-paired:
    # each path stays a walk of the network (so time-valid), the arcs are the flow's, and the validator
    # accepts every path that ends at its start except for the km limit
    inst = generate_sized(80, 6, seed=seed, days=2)
    tt, K = inst.timetable, inst.timetable.network.n_stations
    name, g, st, _ = flow_network(inst, "one")
    res = construct_plan(inst, time_limit=5)
    x = plan_flow(g, res.rows, K, st)
    assert x is not None and int(x @ g.cost) == res.empty_km
    tkm = np.asarray(tt.km)
    paths, starts, ends, counts = decompose_open(g, x, tkm, int(inst.params.l_max_km), st, seed=seed)
    assert counts["open"] <= counts["open_before"]
    wraps = {int(g.head[w]): int(st[w]) for w in np.flatnonzero(st >= 0)}
    y = np.zeros(g.n_arcs, dtype=np.int64)
    for p, s0, e0 in zip(paths, starts, ends):
        assert all(g.head[a] == g.tail[b] for a, b in zip(p[:-1], p[1:]))  # a walk
        assert wraps[int(g.tail[p[0]])] == s0
        np.add.at(y, p, 1)
    y[st >= 0] = x[st >= 0]
    assert (y == x).all()  # re-paired, not changed
    closed = [path_cycle(g, p, K, start=s0) for p, s0, e0 in zip(paths, starts, ends) if s0 == e0]
    assert closed
    rep = validate(CyclePool.from_cycles(tt, 2, closed).to_plan(range(len(closed))), tt, inst.params)
    assert all("l_max_km" in v for v in rep.violations if "cycle" in v)


def test_rehome_closes_two_crossed_paths():
    # p runs a -> b and q runs b -> a through a shared node: one re-pairing closes both
    inst = generate_sized(40, 5, seed=1, days=2)
    name, g, st, _ = flow_network(inst, "one")
    res = construct_plan(inst, time_limit=5)
    K = inst.timetable.network.n_stations
    tkm = np.asarray(inst.timetable.km)
    found = 0
    for r1 in res.rows:
        for r2 in res.rows:
            if r1[0] >= r2[0]:
                continue
            x1, x2 = plan_flow(g, [r1], K, st), plan_flow(g, [r2], K, st)
            p1, _ = decompose_flow(g, x1, tkm, None)
            p2, _ = decompose_flow(g, x2, tkm, None)
            shared = set(g.tail[p1[0][1:]]) & set(g.tail[p2[0][1:]])
            if not shared:
                continue
            v = min(shared)  # cross the two cycles' tails there: two open paths
            k1, k2 = list(g.tail[p1[0]]).index(v), list(g.tail[p2[0]]).index(v)
            paths = [p1[0][:k1] + p2[0][k2:], p2[0][:k2] + p1[0][k1:]]
            starts, ends = [r1[0], r2[0]], [r2[0], r1[0]]
            assert rehome_paths(g, tkm, paths, starts, ends, None) >= 1
            assert ends == starts
            assert sorted(paths[0] + paths[1]) == sorted(p1[0] + p2[0])  # the same arcs, re-paired
            assert all(g.head[a] == g.tail[b] for p in paths for a, b in zip(p[:-1], p[1:]))
            found += 1
            break
        if found:
            break
    assert found


def test_close_path_adds_or_redirects_the_last_empty_leg():
    from rsbench.formulations.pool import decode_empty

    K = 5
    row = (0, (3, 7), (0,))
    s, legs, stops = close_path(row, 2, K)
    assert s == 0 and legs[:2] == (3, 7) and decode_empty(legs[2], K) == (2, 0) and stops == (0,)
    from rsbench.formulations.pool import encode_empty
    s, legs, _ = close_path((0, (3, encode_empty(1, 2, K)), (0,)), 2, K)
    assert legs == (3, encode_empty(1, 0, K))
    s, legs, stops = close_path((0, (3, encode_empty(0, 2, K)), (2,)), 2, K)
    assert legs == (3,) and stops == (1,)
    assert close_path(row, 0, K) == row


def test_colgen_flow_start_on_the_grouped_network_reuses_its_bound():
    from rsbench.solvers.colgen import run_colgen

    inst = generate_sized(60, 5, seed=4, days=2)
    budget = flow_network(inst, "groups")[1].n_arcs  # the homes network is over it, the grouped one within
    skip = run_colgen(inst, time_limit=30, threads=1, flow=True, flow_min_trips=0)  # homes fits: no flow start
    assert not [e for e in skip.raw["log"] if e.get("phase") == "flow"]
    res = run_colgen(inst, time_limit=30, threads=1, flow=True, flow_min_trips=0, timespace_min_trips=0,
                     timespace_max_arcs=budget)
    flow = [e for e in res.raw["log"] if e.get("phase") == "flow"]
    assert len(flow) == 1 and flow[0]["columns"] > 0 and flow[0]["bound"] > 0
    ts = [e for e in res.raw["log"] if e.get("phase") == "timespace" and e.get("homes") == "depots"]
    assert ts and ts[0]["status"] == "flow_start's" and ts[0]["empty_km"] == flow[0]["bound"]
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.complete and rep.empty_km == res.objective and res.bound <= res.objective
    assert res.objective == skip.objective  # both optimal here


def test_colgen_flow_start_is_skipped_where_the_plan_meets_the_transportation_bound():
    """A-B shuttles: the construction start's plan has 0 empty km, the transportation bound; no flow MIP follows."""
    from rsbench.instances.model import Instance, Network, Params, Timetable, Trip
    from rsbench.solvers.colgen import run_colgen

    net = Network(("A", "B"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    trips, t = [], 150
    for r in range(4):
        trips += [Trip(f"o{r}", "A", "B", t, t + 60, 100), Trip(f"r{r}", "B", "A", t + 70, t + 130, 100)]
        t += 140
    inst = Instance("line", Timetable.from_trips(net, trips, days=1),
                    Params(maintenance_station="A", maintenance_minutes=120, l_max_km=4000))
    res = run_colgen(inst, time_limit=30, threads=1, flow_min_trips=0, flow_large_only=False, construct_min_trips=0)
    phases = [e.get("phase") for e in res.raw["log"]]
    assert "construct" in phases and "flow" not in phases
    assert res.status.value == "optimal" and res.objective == 0
    # the same instance with a plan above the bound (no construction start): the flow start runs
    res = run_colgen(inst, time_limit=30, threads=1, flow_min_trips=0, flow_large_only=False, construct=False)
    assert "flow" in [e.get("phase") for e in res.raw["log"]] and res.objective == 0


# ---------------------------------------------------------------- polishing decoded plans (re-matching)


def _plan_km(inst, rows):
    tt = inst.timetable
    rep = validate(CyclePool.from_cycles(tt, 2, rows).to_plan(range(len(rows))), tt, inst.params)
    assert rep.complete, rep.violations[:3]
    return rep.empty_km, rep.trains


@pytest.mark.parametrize("n,k,seed,days", [(14, 5, 2, 1), (16, 4, 8, 2), (40, 5, 4, 2)])
def test_rows_empty_km_is_the_validators(n, k, seed, days):
    inst = generate_sized(n, k, seed=seed, days=days)
    rows = construct_plan(inst, rounds=0, successors=1, empty_successors=0).rows
    assert rows_empty_km(inst, rows) == _plan_km(inst, rows)[0]
    assert rows_empty_km(inst, []) == 0


@pytest.mark.parametrize("n,k,seed,days", [(12, 4, 1, 1), (16, 4, 3, 1), (16, 4, 8, 2), (30, 5, 2, 2)])
def test_polish_improves_a_poor_plan_to_no_better_than_the_pool_optimum(n, k, seed, days):
    # a poor plan (chains of one successor, no re-matching): polished, it is valid, better, never below the optimum
    inst = generate_sized(n, k, seed=seed, days=days)
    rows = construct_plan(inst, rounds=0, successors=1, empty_successors=0).rows
    km0, t0 = _plan_km(inst, rows)
    new, counts = polish_rows(inst, rows, seed=3)
    km1, t1 = _plan_km(inst, new)
    assert (km1, t1) < (km0, t0) and km1 < km0
    assert counts["before"] == km0 and counts["after"] == km1 and counts["trains"] == t1 == len(new)
    assert km1 >= pool_optimum(inst)
    assert polish_rows(inst, rows, seed=3)[0] == new  # the same seed, the same plan


def test_polish_keeps_an_optimal_plan_as_it_is():
    inst = generate_sized(16, 4, seed=8, days=2)
    plan, info = flow_plan(inst, time_limit=30, network="homes", polish_seconds=0)
    assert info.empty_km == pool_optimum(inst) and "polished" not in info.decode_km
    new, counts = polish_rows(inst, info.cycles, seed=0)
    assert new == list(info.cycles) and counts["after"] == counts["before"] == info.empty_km


def test_polish_undoes_crossed_tails():
    # two cycles of an optimal plan with their tails exchanged at a cut time (each re-costed as the cheapest
    # cycle over its trips, construct.segment_cycle): the plan costs more; polishing finds the way back
    from rsbench.solvers.construct import _Data, segment_cycle

    inst = generate_sized(40, 5, seed=4, days=2)
    plan, info = flow_plan(inst, time_limit=30, network="homes", polish_seconds=0)
    opt = pool_optimum(inst)
    assert info.empty_km == opt
    D = _Data(inst)
    rows = list(info.cycles)
    trips = [[c for c in r[1] if c >= 0] for r in rows]
    found = 0
    for t1 in range(60, D.period, 60):
        for i in range(len(rows)):
            for j in range(i + 1, len(rows)):
                hi = [t for t in trips[i] if D.t_dep[t] < t1]
                hj = [t for t in trips[j] if D.t_dep[t] < t1]
                ti, tj = trips[i][len(hi):], trips[j][len(hj):]
                if not (hi and hj and ti and tj):
                    continue
                a, b = segment_cycle(D, hi + tj), segment_cycle(D, hj + ti)
                if a is None or b is None:
                    continue
                crossed = [r for z, r in enumerate(rows) if z not in (i, j)] + [a[1:], b[1:]]
                km, _ = _plan_km(inst, crossed)
                if km <= opt:
                    continue
                new, _ = polish_rows(inst, crossed, seed=0)
                assert _plan_km(inst, new)[0] == opt
                found += 1
                if found >= 3:
                    return
    assert found


@pytest.mark.parametrize("seed", [0, 1])
def test_lost_trips_are_absorbed_by_the_re_matching(seed):
    # a plan missing two cycles, their trips given as lost: a complete valid plan, no train more than before
    # (the fallback that released every cycle near an uncovered trip made 1,831 cycles of 200 on db-13hub-2d)
    from rsbench.solvers.flowplan import _improve

    inst = generate_sized(60, 5, seed=seed, days=2)
    rows = construct_plan(inst, time_limit=5).rows
    km0, t0 = _plan_km(inst, rows)
    lost = [t for r in rows[:2] for t in r[1] if t >= 0]
    new, complete, counts = _improve(inst, rows[2:], lost, seed=seed, rounds=1)
    assert complete and counts["sweeps"] == 1
    km1, t1 = _plan_km(inst, new)
    assert t1 <= t0 and sorted(t for r in new for t in r[1] if t >= 0) == list(range(inst.timetable.n_trips))


@pytest.mark.parametrize("network", NETWORKS)
def test_decode_km_accounts_for_every_step(network):
    inst = generate_sized(40, 5, seed=4, days=2)
    plan, info = flow_plan(inst, time_limit=30, seed=1, network=network)
    _checked(inst, plan, info)
    d = info.decode_km
    assert d["flow"] == info.flow_km >= info.bound
    steps = {e["phase"]: e for e in info.log if e["phase"] in ("decompose", "repair")}
    assert steps["decompose"]["closing_km"] == d["closed"] - d["flow"]
    assert steps["repair"]["repair_km"] == d["repaired"] - d["closed"]
    assert d["polished"] <= d["repaired"]
    assert info.empty_km == min(v for k, v in d.items() if k not in ("flow", "closed", "repaired"))
    assert d[info.source] >= info.empty_km


@pytest.mark.parametrize("seed", [2, 3])
def test_polish_under_the_interval_rule_is_valid_and_never_worse(seed):
    # under "interval" the cheapest cycle over a row's trips is a heuristic's: rows cheaper as they are stay
    inst = _two_depots(generate_sized(24, 5, seed=seed, days=2), "interval")
    rows = construct_plan(inst, rounds=0, successors=1, empty_successors=0).rows
    km0, t0 = _plan_km(inst, rows)
    new, counts = polish_rows(inst, rows, seed=0)
    km1, t1 = _plan_km(inst, new)
    assert (km1, t1) <= (km0, t0) and counts["after"] == km1
    assert km1 >= pool_optimum(inst)
