"""Column generation against the ILP over the fully enumerated mode-2 pool."""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.plan import Plan
from rsbench.formulations.pool import CyclePool
from rsbench.solvers.ilp import solve_pool
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.instances.model import Instance, Network, Params, Timetable, Trip
from rsbench.solvers.colgen import ColgenOptions, run_colgen
from rsbench.solvers.registry import get_method
from rsbench.solvers.result import Status
from tests.solvers.test_pricing import tiny_instance

SMALL = [
    ("tiny-a", lambda: tiny_instance(21, n=10, k=3, l_max_km=2000)),
    ("tiny-b", lambda: tiny_instance(22, n=10, k=4, l_max_km=700, min_turnaround=10)),
    ("tiny-c", lambda: tiny_instance(23, n=9, k=3, maintenance_minutes=300, triangle=False)),
    ("sized-16x3", lambda: generate_sized(16, 3, seed=2)),
    ("sized-20x4", lambda: generate_sized(20, 4, seed=5)),
]


def _ilp_optimum(inst: Instance) -> tuple[float, int] | None:
    """(empty km, trains) of the partitioning ILP over the full mode-2 pool, or None if it has no plan."""
    pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
    res = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0)
    if res.status == Status.INFEASIBLE:
        return None
    assert res.status == Status.OPTIMAL
    return res.objective, res.raw["trains"]


def _objective_units(inst: Instance, best: tuple[float, int]) -> float:
    """The master objective ``E + T / (N + 1)`` of a plan of ``E`` empty km and ``T`` trains."""
    return best[0] + best[1] / (inst.timetable.n_trips + 1)


def _check_bounds(inst, res, best) -> None:
    """Every bound colgen reports is at most the optimum (in its own units)."""
    opt = _objective_units(inst, best)
    assert res.bound <= best[0]
    assert res.raw["root_bound"] <= opt + 1e-6
    assert res.raw["lagrangian_bound"] <= opt + 1e-6
    if res.raw["lp_bound"] is not None:  # None when the root was closed by its bound before the LP converged
        assert res.raw["root_bound"] <= res.raw["lp_bound"] + 1e-6 <= opt + 2e-6
    assert res.raw["combined_bound"] <= (inst.timetable.n_trips + 1) * best[0] + best[1]


@pytest.mark.parametrize("enum_cycles", [ColgenOptions().enum_cycles, 0], ids=["enumeration", "tree"])
@pytest.mark.parametrize("name,make", SMALL, ids=[n for n, _ in SMALL])
def test_colgen_optimum_equals_the_enumerated_ilp(name, make, enum_cycles):
    inst = make()
    want = _ilp_optimum(inst)
    res = run_colgen(inst, time_limit=60, gap=0.0, enum_cycles=enum_cycles)
    if want is None:
        assert res.status == Status.INFEASIBLE
        return
    assert res.status == Status.OPTIMAL, res.termination
    assert (res.objective, res.raw["trains"]) == want  # empty km, then trains
    assert res.bound == res.objective
    _check_bounds(inst, res, want)
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete, rep.violations
    assert rep.empty_km == res.objective == res.metrics["empty_km"]
    assert res.metrics["trains"] == len(res.plan.cycles) == res.raw["trains"]


@pytest.mark.parametrize("key", [(35, 4, 134), (43, 5, 144)], ids=["35x4-134", "43x5-144"])
def test_reduced_cost_enumeration_proves_what_the_tree_proves(key):
    """Root gaps of 17 % and 1.5 %: the tree closes them in 50-80 nodes, the enumeration's MIP right after the root."""
    inst = generate_sized(key[0], key[1], seed=key[2])
    tree = run_colgen(inst, time_limit=60, gap=0.0, enum_cycles=0)
    res = run_colgen(inst, time_limit=60, gap=0.0)
    assert tree.status == res.status == Status.OPTIMAL, (tree.termination, res.termination)
    assert tree.raw["nodes"] > 10 and res.raw["nodes"] == 1
    assert (res.objective, res.raw["trains"], res.bound) == (tree.objective, tree.raw["trains"], tree.bound)
    mips = [e for e in res.raw["log"] if e["phase"] == "enumeration-mip"]
    assert len(mips) == 1 and mips[0]["proven"] and 0 < mips[0]["kept"] <= 100 * key[0]
    enum = next(e for e in res.raw["log"] if e["phase"] == "enumeration")
    assert enum["cycles"] == enumerate_cycles(inst.timetable, inst.params, mode=2).n_cycles
    # the root's last duals: the enumeration's exact least reduced costs give the pricing's bound
    assert enum["lagrangian"] == pytest.approx(res.raw["root_bound"], rel=1e-9, abs=1e-6)
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete and (rep.empty_km, rep.trains) == (res.objective, res.raw["trains"])


@pytest.mark.parametrize("kw", [dict(objective="trains"), dict(objective="cost", train_cost=300.0, km_cost=1.0),
                                dict(fleet_row="eq", fleet_delta=-1), dict(fleet_row="le", fleet_delta=-2)],
                         ids=["trains", "cost", "fleet-eq", "fleet-le"])
def test_reduced_cost_enumeration_under_other_objectives_and_a_fleet_row(kw):
    """The enumeration's filter and MIP use the chosen objective's costs and the fleet row's dual: same proof as the tree."""
    inst = generate_sized(35, 4, seed=134)
    kw = dict(kw)
    delta = kw.pop("fleet_delta", None)
    if delta is not None:
        kw["fleet"] = run_colgen(inst, time_limit=60, gap=0.0).raw["trains"] + delta
    tree = run_colgen(inst, time_limit=60, gap=0.0, enum_cycles=0, **kw)
    res = run_colgen(inst, time_limit=60, gap=0.0, **kw)
    assert tree.status == res.status == Status.OPTIMAL, (tree.termination, res.termination)
    assert (res.objective, res.raw["trains"], res.bound) == (tree.objective, tree.raw["trains"], tree.bound)
    mips = [e for e in res.raw["log"] if e["phase"] == "enumeration-mip"]
    assert mips and mips[-1]["proven"] and res.raw["nodes"] == 1  # the enumeration proved it, not the tree
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete and rep.trains == res.raw["trains"]


def test_reduced_cost_enumeration_over_its_budget_leaves_the_tree_to_close():
    inst = generate_sized(35, 4, seed=134)
    res = run_colgen(inst, time_limit=60, gap=0.0, enum_cycles=100)
    enum = [e for e in res.raw["log"] if e["phase"].startswith("enumeration")]
    assert len(enum) == 1 and enum[0]["over_budget"] and enum[0]["cycles"] > 100
    assert res.status == Status.OPTIMAL and res.raw["nodes"] > 10
    best = run_colgen(inst, time_limit=60, gap=0.0)
    assert (res.objective, res.raw["trains"]) == (best.objective, best.raw["trains"])


def test_lp_bound_below_integer_optimum_with_a_gap_left():
    """With the dive, the MIP and branching off, the plan is any incumbent; the bounds stay below the optimum."""
    inst = generate_sized(24, 4, seed=9)
    want = _ilp_optimum(inst)
    res = run_colgen(inst, time_limit=60, dive=False, branching=False, mip_rounds=10**6)
    assert res.status in (Status.OPTIMAL, Status.LIMIT)
    assert (res.objective, res.raw["trains"]) >= want
    _check_bounds(inst, res, want)


def test_same_seed_same_plan():
    inst = generate_sized(20, 4, seed=3)
    a = run_colgen(inst, seed=4, time_limit=60)
    b = run_colgen(inst, seed=4, time_limit=60)
    assert a.plan == b.plan and a.objective == b.objective and a.bound == b.bound


def test_infeasible_trip_is_reported():
    net = Network(("A", "H"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    # the second trip arrives at the very end of the period away from home: no cycle can take it
    trips = [Trip("ok", "H", "A", 300, 360, 100), Trip("late", "H", "A", 1300, 1440, 100)]
    inst = Instance("bad", Timetable.from_trips(net, trips, 1), Params(maintenance_station="H"))
    res = run_colgen(inst, time_limit=30)
    assert res.status == Status.INFEASIBLE
    assert "'late'" in res.termination


def test_registered_and_options_checked():
    assert get_method("colgen").load() is run_colgen
    with pytest.raises(ValueError, match="gap"):
        ColgenOptions(gap=1.5)
    with pytest.raises(ValueError, match="time_limit"):
        run_colgen(generate_sized(8, 2, seed=0), time_limit=0)
    with pytest.raises(TypeError, match="instance"):
        run_colgen("paper-190")


def test_result_carries_bound_gap_and_round_log():
    inst = generate_sized(20, 3, seed=1)
    res = run_colgen(inst, time_limit=60)
    assert res.gap is not None and res.gap <= 1e-3
    rounds = [e for e in res.raw["log"] if e["phase"] == "root"]
    assert rounds and all(e["exact"] for e in rounds)
    assert np.isfinite(res.raw["lagrangian_bound"])
    # the root bound is the best of the exact rounds' Lagrangian bounds, the probes and the transportation bound
    tau = 1.0 / (inst.timetable.n_trips + 1)
    found = [e["lagrangian"] for e in rounds] + [e["probe"] for e in rounds if "probe" in e]
    found += [e["empty_km"] + tau for e in res.raw["log"] if e["phase"] == "transport"]
    assert max(found) == res.raw["root_bound"]


def _pool_lp(inst: Instance) -> float:
    """The partitioning LP over the full mode-2 pool, costs ``e_j + 1/(N+1)``, by scipy's HiGHS (independent)."""
    from scipy.optimize import linprog
    from scipy.sparse import csc_matrix

    pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
    n = inst.timetable.n_trips
    a = csc_matrix((np.ones(len(pool.trip_idx)), pool.trip_idx, pool.trip_ptr), shape=(n, pool.n_cycles))
    res = linprog(pool.empty_km + 1.0 / (n + 1), A_eq=a, b_eq=np.ones(n), bounds=(0, None), method="highs")
    assert res.status == 0
    return float(res.fun)


@pytest.mark.parametrize("name,make", SMALL[:4], ids=[n for n, _ in SMALL[:4]])
def test_scaled_dual_probe_is_below_the_pool_lp(name, make):
    """The probe of the first (overshooting) LP duals: at least their own Lagrangian bound, at most the LP."""
    from rsbench.solvers.colgen import BranchAndPrice
    from rsbench.solvers.pricing import price

    inst = make()
    bp = BranchAndPrice(inst, ColgenOptions(), 0)
    bp.offer(bp.trivial_plan(), "trivial")
    pi = bp.master.solve().duals
    at_one = bp.lagrangian(pi, price(bp.net, pi, max_columns=1, col_cost=bp.tau).station_min_rc)
    value, duals = bp.scaled_bound(pi, bp.no_rules, steps=6)
    assert 0.0 <= value and at_one <= value <= _pool_lp(inst) + 1e-7
    assert value == pytest.approx(bp.lagrangian(duals, price(bp.net, duals, max_columns=1,
                                                             col_cost=bp.tau).station_min_rc))


def test_purging_the_master_keeps_the_optimum():
    inst = generate_sized(20, 4, seed=5)
    want = _ilp_optimum(inst)
    res = run_colgen(inst, time_limit=60, gap=0.0, max_lp_columns=30, smoothing=0.0)
    assert res.raw["purged"] > 0
    assert res.status == Status.OPTIMAL and (res.objective, res.raw["trains"]) == want
    _check_bounds(inst, res, want)


def test_once_with_several_maintenance_stations_refused():
    """The pricing has the rule "once" at one station only: colgen refuses more, naming the field."""
    inst = generate_sized(10, 3, seed=0)
    home = inst.params.maintenance_station
    other = next(c for c in inst.timetable.network.codes if c != home)
    bad = inst.replace(params=inst.params.replace(maintenance_stations=(home, other)))
    with pytest.raises(ValueError, match="maintenance_stations"):
        run_colgen(bad, time_limit=5)


def test_interval_rule_with_two_stations_is_planned():
    """The rule "interval" at two stations, l_max 1500 km over 2 days: the optimum of the ILP over the pool.

    The plan needs the rule: under "once" at the first station alone it is
    not valid.
    """
    inst = generate_sized(10, 3, seed=3)
    home = inst.params.maintenance_station
    other = next(c for c in inst.timetable.network.codes if c != home)
    params = inst.params.replace(maintenance_rule="interval", maintenance_stations=(home, other), l_max_km=1500)
    inst = inst.replace(params=params)
    want = solve_pool(enumerate_cycles(inst.timetable, params, 2), "partitioning").objective
    res = run_colgen(inst, time_limit=30)
    assert res.status == Status.OPTIMAL, res.termination
    rep = validate(res.plan, inst.timetable, params)
    assert rep.valid and rep.complete, rep.violations[:3]
    assert rep.empty_km == res.objective == want
    once = params.replace(maintenance_rule="once", maintenance_stations=(home,))
    assert not validate(res.plan, inst.timetable, once).valid


def test_maintenance_guard_reads_fields_that_params_may_not_have_yet():
    from types import SimpleNamespace

    from rsbench.solvers.pricing import check_maintenance_rule

    check_maintenance_rule(SimpleNamespace(maintenance_station="H"))  # before the fields exist: the paper's rule
    check_maintenance_rule(SimpleNamespace(maintenance_station="H", maintenance_rule="once",
                                           maintenance_stations=["H"]))
    check_maintenance_rule(SimpleNamespace(maintenance_station="H", maintenance_rule="interval"))
    check_maintenance_rule(SimpleNamespace(maintenance_station="H", maintenance_rule="interval",
                                           maintenance_stations=["H", "A"]))
    with pytest.raises(ValueError, match="maintenance_rule"):
        check_maintenance_rule(SimpleNamespace(maintenance_station="H", maintenance_rule="weekly"))
    with pytest.raises(ValueError, match="maintenance_stations"):
        check_maintenance_rule(SimpleNamespace(maintenance_station="H", maintenance_stations=["H", "A"]))


@pytest.mark.parametrize("time_limit", [0.01, 0.3, 1.5])
def test_every_limit_returns_a_complete_plan_and_a_valid_bound(time_limit):
    """paper-190 (optimum 6,927 empty km, 47 trains) under limits far below what a proof needs."""
    from rsbench.instances.generator import generate

    inst = generate("paper-190", seed=0)
    res = run_colgen(inst, time_limit=time_limit)
    assert res.status in (Status.LIMIT, Status.OPTIMAL), res.termination
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete, rep.violations[:3]
    assert rep.empty_km == res.objective and rep.trains == res.raw["trains"]
    assert 0 <= res.bound <= 6927 <= res.objective
    assert res.raw["lagrangian_bound"] <= 6927 + 47 / 191 + 1e-6


def test_trivial_plan_of_single_trip_cycles_is_valid():
    """The first incumbent: each trip alone where the semantics allow it, a short cycle for the rest."""
    from rsbench.instances.generator import generate
    from rsbench.solvers.colgen import BranchAndPrice

    for inst in (generate("paper-190", seed=0), generate_sized(30, 5, seed=1), tiny_instance(23, n=9, k=3)):
        bp = BranchAndPrice(inst, ColgenOptions(), seed=0)
        ids = bp.trivial_plan()
        assert ids is not None
        cols = [bp.store.columns[int(j)] for j in ids]
        assert sorted(t for c in cols for t in c.trips) == list(range(inst.timetable.n_trips))
        multi = [c for c in cols if len(c.trips) > 1]
        assert len(multi) <= int(bp.no_single.sum())  # each longer cycle takes a trip that cannot go alone
        assert all(bp.no_single[list(c.trips)].any() for c in multi)
        assert all(c == bp.single[c.trips[0]] for c in cols if len(c.trips) == 1)

        pool = CyclePool.from_cycles(inst.timetable, 2, [(c.start, c.legs, c.maint_stop) for c in cols])
        rep = validate(pool.to_plan(range(len(cols))), inst.timetable, inst.params)
        assert rep.valid and rep.complete, rep.violations[:3]
        assert rep.empty_km == sum(c.empty_km for c in cols)


def test_no_numba_compilation_after_the_warm_up():
    """The time limit never counts JIT: after ``warm_up`` runs (branching, dive, label caps) compile nothing.

    In a fresh interpreter, so that no other test has compiled the kernels
    already; numba's disk cache may load them, which is what warm_up is for.
    """
    import json
    import subprocess
    import sys

    code = """
import json, sys
import numba
from numba.core.registry import CPUDispatcher
import rsbench.solvers.pricing as P
from rsbench.solvers.colgen import run_colgen
from rsbench.instances.generator import generate_sized

def sigs():
    out = {}
    for name, mod in list(sys.modules.items()):
        if name.startswith("rsbench"):
            for k, f in vars(mod).items():
                if isinstance(f, CPUDispatcher):
                    out[name + "." + k] = len(f.signatures)
    return out

from rsbench.formulations.enumerate import warm_up as enumeration_warm_up

P.warm_up()
enumeration_warm_up(("once",))  # run_colgen does both before its clock starts
inst = generate_sized(40, 5, seed=0)
before = sigs()
res = run_colgen(inst, time_limit=60, gap=0.0, enum_cycles=0)  # the tree alone
nodes = res.raw["nodes"]
res = run_colgen(generate_sized(12, 3, seed=1), time_limit=60, heuristic_labels=2, dive=False)
res = run_colgen(inst, time_limit=60, gap=0.0)  # the reduced-cost enumeration after the root
enumerated = any(e["phase"] == "enumeration-mip" for e in res.raw["log"])
after = sigs()
new = {k: [before.get(k, 0), v] for k, v in after.items() if v != before.get(k, 0)}
print(json.dumps({"new": new, "nodes": nodes, "kernels": sum(1 for v in before.values() if v),
                  "enumerated": enumerated}))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    assert got["nodes"] > 1 and got["kernels"] >= 5  # the tree was searched, the pricing kernels were loaded
    assert got["enumerated"]  # and the reduced-cost enumeration ran
    assert got["new"] == {}, f"compiled inside the clock: {got['new']}"


def test_tie_break_fewest_trains_proven():
    """Issue 12.5: ``generate --trips 40 --stations 5 --seed 3`` has 5,966 empty km with 14 trains at best
    (the exact ILP over the full mode-2 pool; the slow test re-derives it); colgen proves both."""
    inst = generate_sized(40, 5, seed=3)
    res = run_colgen(inst, time_limit=60, gap=0.0)
    assert res.status == Status.OPTIMAL, res.termination
    assert (res.objective, res.raw["trains"]) == (5966, 14)
    assert res.bound == 5966 and res.raw["trains_bound"] == 14
    assert res.raw["combined"] == res.raw["combined_bound"] == 41 * 5966 + 14
    off = run_colgen(inst, time_limit=60, gap=0.0, tie_break_trains=False)  # empty km only: same km, trains free
    assert off.status == Status.OPTIMAL and off.objective == 5966 and "trains_bound" not in off.raw


def test_priced_pool_holds_feasible_distinct_cycles_and_a_complete_plan():
    from rsbench.solvers.colgen import priced_pool

    inst = generate_sized(30, 4, seed=2)
    pool = priced_pool(inst, time_limit=30)
    assert pool.mode == 2 and pool.n_cycles > inst.timetable.n_trips
    cycles = pool.to_plan(range(pool.n_cycles)).cycles
    for cyc in cycles:  # each cycle alone: valid (only incomplete)
        rep = validate(Plan((cyc,)), inst.timetable, inst.params)
        assert rep.valid, rep.violations[:3]
    assert len({(c.start, c.legs) for c in cycles}) == pool.n_cycles  # once each
    best = _ilp_optimum(inst)
    got = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0)
    assert got.status == Status.OPTIMAL and (got.objective, got.raw["trains"]) >= best
    small = priced_pool(inst, time_limit=30, max_columns=40)
    assert small.n_cycles == 40


@pytest.mark.parametrize("name,make", SMALL[3:], ids=[n for n, _ in SMALL[3:]])
def test_dual_box_keeps_the_optimum(name, make):
    """Boxstep (artificial cost a quarter of the incumbent's km per trip, raised x4) proves the same optimum."""
    inst = make()
    want = _ilp_optimum(inst)
    res = run_colgen(inst, time_limit=60, gap=0.0, dual_box=0.25)
    assert res.raw["art_raises"] >= 1  # the box bound the duals at least once
    assert res.status == Status.OPTIMAL and (res.objective, res.raw["trains"]) == want
    _check_bounds(inst, res, want)
    with pytest.raises(ValueError, match="dual_box"):
        ColgenOptions(dual_box=-1.0)


def test_transport_bound_switch_and_log():
    inst = tiny_instance(3, n=9, k=4)
    on = run_colgen(inst, time_limit=30)
    off = run_colgen(inst, time_limit=30, transport=False, probe_rounds=0)
    assert [e["phase"] for e in on.raw["log"]].count("transport") == 1
    assert "transport" not in [e["phase"] for e in off.raw["log"]]
    assert (on.objective, on.raw["trains"]) == (off.objective, off.raw["trains"])


def _unbalanced(count: int):
    """Tiny instances whose transportation bound is positive (the transport duals are not 0)."""
    from rsbench.formulations.bounds import transport_bound

    out = []
    for seed in range(40):
        inst = tiny_instance(seed, n=9, k=4, triangle=seed % 2 == 0)
        if transport_bound(inst.timetable) > 0:
            out.append(inst)
        if len(out) == count:
            return out
    raise AssertionError("too few unbalanced tiny instances")


@pytest.mark.parametrize("kw", [{}, dict(objective="cost", train_cost=300.0, km_cost=2.0), dict(fleet=6)],
                         ids=["empty-km", "cost", "fleet"])
def test_transport_center_prices_no_column_negative(kw):
    """At the root's transportation center exact pricing finds no negative column; its bound is km_cost E_lb."""
    from rsbench.formulations.bounds import transport_bound
    from rsbench.solvers.colgen import BranchAndPrice
    from rsbench.solvers.pricing import price

    for inst in _unbalanced(4):
        bp = BranchAndPrice(inst, ColgenOptions(transport_center=True, **kw), 0)
        y, lb = bp.transport_center()
        assert lb == pytest.approx(bp.km_cost * transport_bound(inst.timetable)) and lb > 0
        res = price(bp.net, y[: bp.n], max_columns=50, km_cost=bp.km_cost, col_cost=bp.col_cost(y), eps=-bp.tau / 2)
        # eps = -tau/2: every column of reduced cost below tau/2 is returned; the proof says none is below tau
        assert not res.columns and np.all(res.station_min_rc >= bp.tau - 1e-9)
        # and tight somewhere: some cycle has empty km = its duals (whole numbers), priced without the train cost
        more = price(bp.net, y[: bp.n] + 0.5 * bp.km_cost, max_columns=5, km_cost=bp.km_cost, col_cost=0.0)
        assert more.columns
    bp = BranchAndPrice(generate_sized(20, 4, seed=5), ColgenOptions(transport_center=True, **kw), 0)  # E_lb = 0
    assert bp.transport_center() == (None, -np.inf)


@pytest.mark.parametrize("kw", [dict(transport_box=0.0), dict(transport_center=True),
                                dict(transport_warm=True), dict(partial_pricing=3),
                                dict(transport_box=2.0, transport_center=False, transport_warm=False),
                                dict(root_lp="ipm", transport_box=2.0)],
                         ids=["neither", "center", "warm", "partial", "box", "ipm-box"])
def test_root_variants_keep_the_optimum(kw):
    """The transportation center, warm start and box, partial pricing and the root's IPM each prove the ILP's optimum."""
    boxed = 0
    for inst in _unbalanced(3) + [generate_sized(20, 4, seed=5)]:
        want = _ilp_optimum(inst)
        res = run_colgen(inst, time_limit=60, gap=0.0, **kw)
        assert res.status == Status.OPTIMAL and (res.objective, res.raw["trains"]) == want, res.termination
        boxed += any(e["phase"] == "transport-box" for e in res.raw["log"])
        _check_bounds(inst, res, want)
        rep = validate(res.plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete
    assert boxed == (3 if kw.get("transport_box", ColgenOptions().transport_box) > 0 else 0)  # not the balanced one


def test_partial_pricing_prices_fewer_stations_and_bounds_only_after_full_rounds():
    inst = generate_sized(60, 6, seed=4)
    res = run_colgen(inst, time_limit=60, gap=0.0, partial_pricing=5, enum_cycles=0)
    roots = [e for e in res.raw["log"] if e["phase"] == "root"]
    partial = [e for e in roots if "stations" in e]
    assert partial and all(e["stations"] < 6 and "lagrangian" not in e and not e["exact"] for e in partial)
    assert roots[-1]["exact"]  # the root's convergence claim comes from a full round
    with pytest.raises(ValueError, match="partial_pricing"):
        ColgenOptions(partial_pricing=-1)
    with pytest.raises(ValueError, match="root_lp"):
        ColgenOptions(root_lp="barrier")
    with pytest.raises(ValueError, match="transport_box"):
        ColgenOptions(transport_box=-1.0)


def test_probe_from_the_transport_duals_is_between_the_transport_bound_and_the_pool_lp():
    from rsbench.solvers.colgen import BranchAndPrice
    from rsbench.solvers.pricing import price

    lifted = 0
    for inst in _unbalanced(4):
        bp = BranchAndPrice(inst, ColgenOptions(), 0)
        bp.offer(bp.trivial_plan(), "trivial")
        pi = bp.master.solve().duals
        y0, l0 = bp.transport_point()
        value, duals = bp.scaled_bound(pi, bp.no_rules, steps=6, origin=y0, at_zero=l0)
        assert l0 <= value <= _pool_lp(inst) + 1e-7
        assert value == pytest.approx(bp.lagrangian(duals, price(bp.net, duals, max_columns=1,
                                                                 col_cost=bp.tau).station_min_rc))
        lifted += value > l0 + 1e-6
    assert lifted >= 1, lifted  # the segment search lifts the bound past the transportation bound somewhere
