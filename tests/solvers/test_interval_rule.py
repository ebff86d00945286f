"""The pool-based methods plan instances of the rule ``"interval"`` with two maintenance stations.

Each method family that works through the enumerated pool (greedy, divide
and conquer, the outer loop with an exact MWIS, and the exact ILP over the
whole mode-2 pool) solves one small generated 3-day instance with
``maintenance_rule = "interval"`` at KOE and MUC, and its plan is judged by
the independent validator under the instance's parameters. The instance is
chosen so that the plans need the new rule: each is checked to be *invalid*
under the rule ``"once"`` at KOE alone, so a method that silently planned
under the old rule could not pass.

Column generation is checked under the rule in ``test_pricing_interval.py``.
"""

from __future__ import annotations

import pytest

from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.validate import validate
from rsbench.instances.checks import unserviceable_trips
from rsbench.instances.generator import generate_sized, sized_params
from rsbench.solvers.api import solve
from rsbench.solvers.result import Status

L_MAX = 2500


@pytest.fixture(scope="module")
def interval_instance():
    base = sized_params(4)  # KOE, MUC, BER, FRA; maintenance at KOE
    params = base.replace(maintenance_rule="interval", maintenance_stations=("KOE", "MUC"), l_max_km=L_MAX)
    inst = generate_sized(16, 4, seed=1, days=3, params=params)
    assert inst.params.maintenance_rule == "interval"
    assert inst.params.maintenance_stations == ("KOE", "MUC")
    assert unserviceable_trips(inst) == []
    return inst


@pytest.fixture(scope="module")
def interval_pool(interval_instance):
    return enumerate_cycles(interval_instance.timetable, interval_instance.params, 2)


def _once(inst):
    return inst.params.replace(maintenance_rule="once", maintenance_stations=("KOE",))


def _check_plan(inst, plan):
    rep = validate(plan, inst.timetable, inst.params)
    assert rep.valid, rep.violations[:5]
    assert rep.complete
    assert len(plan.cycles) >= 1
    # the plan relies on the rule "interval": under "once" at KOE alone it is not valid
    assert not validate(plan, inst.timetable, _once(inst)).valid
    return rep


@pytest.mark.parametrize(
    "method, options",
    [
        ("greedy", {}),
        ("dnc", {"k": 8, "subgraph_solver": "exact-ilp"}),
        ("ilp-highs", {}),
    ],
    ids=["greedy", "dnc", "ilp-highs"],
)
def test_outer_loop_methods_plan_interval_instances(interval_instance, method, options):
    res = solve(interval_instance, method, seed=0, **options)
    assert res.status in (Status.OPTIMAL, Status.FEASIBLE), res.termination
    rep = _check_plan(interval_instance, res.plan)
    assert res.metrics["empty_km"] == rep.empty_km
    assert res.metrics["trains"] == rep.trains


def test_exact_partitioning_over_the_interval_pool(interval_instance, interval_pool):
    """The exact ILP over the whole mode-2 pool: a valid plan, no worse than greedy's (whose cycles are in it)."""
    from rsbench.solvers.ilp import solve_pool

    inst = interval_instance
    pool = interval_pool
    assert pool.stop_ptr is not None  # the pool carries every maintenance stop of each cycle
    res = solve_pool(pool, "partitioning", "highs")
    assert res.status == Status.OPTIMAL, res.termination
    rep = _check_plan(inst, res.plan)
    greedy = validate(solve(inst, "greedy", seed=0).plan, inst.timetable, inst.params)
    assert rep.empty_km <= greedy.empty_km


def test_pool_file_keeps_every_maintenance_stop(interval_instance, interval_pool, tmp_path):
    """A stored interval pool reads back with the same stops per cycle (outside solvers' answers map onto it)."""
    from rsbench.formulations.pool_file import load_pool, save_pool

    inst = interval_instance
    pool = interval_pool.select(range(0, len(interval_pool), 25))  # every 25th cycle: a few hundred
    save_pool(tmp_path / "p.json", inst, pool)
    back = load_pool(tmp_path / "p.json").pool
    assert len(back) == len(pool)
    assert any(len(pool.stops_of(j)) > 1 for j in range(len(pool)))
    assert [back.stops_of(j) for j in range(len(back))] == [pool.stops_of(j) for j in range(len(pool))]
