"""Column generation against the ILP over the fully enumerated mode-2 pool."""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.enumerate import enumerate_cycles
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


def _ilp_optimum(inst: Instance) -> float | None:
    pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
    res = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0)
    if res.status == Status.INFEASIBLE:
        return None
    assert res.status == Status.OPTIMAL
    return res.objective


@pytest.mark.parametrize("name,make", SMALL, ids=[n for n, _ in SMALL])
def test_colgen_optimum_equals_the_enumerated_ilp(name, make):
    inst = make()
    want = _ilp_optimum(inst)
    res = run_colgen(inst, time_limit=60, gap=0.0)
    if want is None:
        assert res.status == Status.INFEASIBLE
        return
    assert res.status == Status.OPTIMAL, res.termination
    assert res.objective == want
    assert res.bound <= res.objective
    assert res.raw["lp_bound"] <= want + 1e-6  # the LP bound never exceeds the integer optimum
    assert res.raw["lagrangian_bound"] <= want + 1e-6
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete, rep.violations
    assert rep.empty_km == res.objective == res.metrics["empty_km"]
    assert res.metrics["trains"] == len(res.plan.cycles)


def test_lp_bound_below_integer_optimum_with_a_gap_left():
    """With the dive and the MIP off, the plan is any incumbent; the bound must stay below it."""
    inst = generate_sized(24, 4, seed=9)
    res = run_colgen(inst, time_limit=60, dive=False)
    assert res.status in (Status.OPTIMAL, Status.LIMIT)
    assert res.bound <= res.objective
    assert res.raw["lp_bound"] <= res.objective + 1e-6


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
    log = res.raw["log"]
    assert log and log[-1]["exact"] and log[-1]["added"] == 0  # the last round proves the LP optimum
    assert np.isfinite(res.raw["lagrangian_bound"])


def test_purging_the_master_keeps_the_optimum():
    inst = generate_sized(20, 4, seed=5)
    want = _ilp_optimum(inst)
    res = run_colgen(inst, time_limit=60, gap=0.0, max_lp_columns=30, smoothing=0.0)
    assert res.raw["purged"] > 0
    assert res.status == Status.OPTIMAL and res.objective == want
    assert res.raw["lp_bound"] <= want + 1e-6
