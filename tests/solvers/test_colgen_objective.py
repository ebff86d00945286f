"""Column generation's objectives and fleet-size row against the ILP over the full mode-2 pool."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rsbench.cli import main
from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.objective import Objective
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.instances.io import save_instance
from rsbench.solvers.colgen import ColgenOptions, run_colgen, solve_colgen
from rsbench.solvers.ilp import solve_pool
from rsbench.solvers.pareto import colgen_frontier, fleet_frontier
from rsbench.solvers.result import Status
from tests.solvers.test_pricing import tiny_instance

CASES = [
    ("tiny-a", lambda: tiny_instance(21, n=10, k=3, l_max_km=2000)),
    ("sized-16x3", lambda: generate_sized(16, 3, seed=2)),
    ("sized-20x4", lambda: generate_sized(20, 4, seed=5)),
    ("sized-24x4", lambda: generate_sized(24, 4, seed=1)),
]

OBJECTIVES = [dict(), dict(objective="trains"), dict(objective="cost", train_cost=900, km_cost=1),
              dict(objective="cost", train_cost=1, km_cost=5), dict(objective="cost", train_cost=2.5, km_cost=0.5),
              dict(objective="cost", train_cost=3, km_cost=0)]


@pytest.fixture(scope="module", params=CASES, ids=[n for n, _ in CASES])
def case(request):
    """(instance, its full mode-2 pool) of a small instance with a complete plan."""
    inst = request.param[1]()
    return inst, enumerate_cycles(inst.timetable, inst.params, mode=2)


def _spec(fields: dict) -> Objective:
    return Objective(fields.get("objective", "empty-km"), fields.get("train_cost"), fields.get("km_cost"))


def _judged(res, inst):
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete, rep.violations
    assert (rep.trains, rep.empty_km) == (res.raw["trains"], res.raw["empty_km"])
    return rep


@pytest.mark.parametrize("fields", OBJECTIVES, ids=lambda f: "-".join(map(str, f.values())) or "default")
def test_each_objective_equals_the_ilp_over_the_full_pool(case, fields):
    inst, pool = case
    obj = _spec(fields)
    want = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, objective=obj)
    assert want.status == Status.OPTIMAL
    res = run_colgen(inst, time_limit=60, gap=0.0, **fields)
    assert res.status == Status.OPTIMAL, res.termination
    _judged(res, inst)
    # the objective's value and, where it has one, the tie-break too
    assert res.objective == want.objective == obj.value(res.raw["trains"], res.raw["empty_km"])
    assert res.bound == res.objective
    tie = {"trains": "trains", "empty-km": "empty_km", None: None}[obj.tie_break]
    if tie is not None:
        assert res.raw[tie] == want.raw[tie]
    assert res.raw["plan_objective"] == obj.to_dict()
    # the root's Lagrangian bound is a bound, in the LP's units C / scale
    c_opt = res.raw["combined"]
    assert res.raw["combined_bound"] == c_opt
    assert res.raw["root_bound"] <= res.raw["lagrangian_bound"] + 1e-6 or res.raw["root_bound"] <= c_opt


def test_default_objective_is_the_old_model(case):
    inst, _ = case
    a = run_colgen(inst, time_limit=60, gap=0.0)
    b = run_colgen(inst, time_limit=60, gap=0.0, objective="empty-km")
    assert a.plan == b.plan and a.raw["tau"] == 1.0 / (inst.timetable.n_trips + 1)
    assert a.raw["combined"] == (inst.timetable.n_trips + 1) * a.objective + a.raw["trains"]


def test_fleet_row_equals_the_cardinality_ilp(case):
    inst, pool = case
    n = inst.timetable.n_trips
    least = {}
    m_min = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, objective=Objective("trains")).raw["trains"]
    for m in range(max(1, m_min - 2), n + 1):  # two infeasible fleet sizes, then three feasible ones
        want = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, cardinality=m)
        eq = run_colgen(inst, time_limit=60, gap=0.0, fleet=m)
        le = run_colgen(inst, time_limit=60, gap=0.0, fleet=m, fleet_row="le")
        if want.status == Status.INFEASIBLE:
            assert eq.status == Status.INFEASIBLE, (m, eq.termination)
        else:
            assert want.status == Status.OPTIMAL
            least[m] = (int(want.objective), m)
            assert eq.status == Status.OPTIMAL, (m, eq.termination)
            assert (eq.objective, eq.raw["trains"]) == (want.objective, m) and eq.bound == eq.objective
            _judged(eq, inst)
            # the Lagrangian bound with the row is below the optimum (LP units E + tau T)
            assert eq.raw["root_bound"] <= eq.objective + m * eq.raw["tau"] + 1e-6
        best = min(least.values(), default=None)  # sum x <= m: the best plan of at most m trains
        if best is None:
            assert le.status == Status.INFEASIBLE, (m, le.termination)
        else:
            assert le.status == Status.OPTIMAL, (m, le.termination)
            assert (le.objective, le.raw["trains"]) == best
            _judged(le, inst)
        if len(least) >= 3:
            break


def test_the_fleet_row_with_another_objective(case):
    inst, pool = case
    want = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, objective=Objective("trains"))
    m = want.raw["trains"] + 1
    res = run_colgen(inst, time_limit=60, gap=0.0, objective="cost", train_cost=100, km_cost=1, fleet=m)
    card = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, cardinality=m)
    if card.status == Status.INFEASIBLE:
        assert res.status == Status.INFEASIBLE
        return
    assert res.status == Status.OPTIMAL and res.raw["trains"] == m
    assert res.objective == 100 * m + card.objective  # with m fixed, the cost is the empty km's


@pytest.mark.parametrize("fields,match", [
    (dict(objective="cost"), "^train_cost: objective 'cost' needs train_cost and km_cost"),
    (dict(objective="cost", train_cost=0, km_cost=0), "^train_cost, km_cost: expected weights not both 0"),
    (dict(objective="cost", train_cost=-1, km_cost=1), "^train_cost: expected a finite number >= 0"),
    (dict(objective="cost", train_cost=1, km_cost=float("nan")), "^km_cost: expected a finite number >= 0"),
    (dict(km_cost=2), "^km_cost: only for objective 'cost'"),
    (dict(objective="fleet"), "^objective: "),
    (dict(objective="trains", tie_break_trains=False), "^tie_break_trains: False is only for objective 'empty-km'"),
    (dict(fleet=0), "^fleet: expected None or a whole number >= 1, got 0"),
    (dict(fleet=3, fleet_row="ge"), "^fleet_row: "),
])
def test_bad_objective_options_are_refused(fields, match):
    with pytest.raises(ValueError, match=match):
        ColgenOptions(**fields)


def test_weights_that_pass_float_exactness_are_refused():
    with pytest.raises(ValueError, match="above 2\\*\\*53"):
        run_colgen(generate_sized(12, 3, seed=1), objective="cost", train_cost=1e15, km_cost=1)


def test_frontier_by_branch_and_price_equals_the_ilp_frontier():
    for n, k, seed, days in [(8, 4, 4, 1), (20, 4, 5, 2), (24, 4, 1, 2)]:
        inst = generate_sized(n, k, seed=seed, days=days)
        want = fleet_frontier(inst, method="ilp")
        got = fleet_frontier(inst, method="colgen")
        assert got.method == "colgen" and got.scope == "instance" and got.complete and got.monotone
        assert [(p.trains, p.empty_km) for p in got.points] == [(p.trains, p.empty_km) for p in want.points]
        assert len(got.points) >= 2
        for p in got.points:
            assert p.proven and p.valid and p.bound == p.empty_km
            rep = validate(p.plan, inst.timetable, inst.params)
            assert rep.valid and rep.complete and rep.trains == p.trains and rep.empty_km == p.empty_km


def test_frontier_points_share_one_column_store():
    inst = generate_sized(20, 4, seed=5, days=2)
    first, bp = solve_colgen(inst, ColgenOptions(gap=0.0))
    before = len(bp.store)
    again, bp2 = solve_colgen(inst, ColgenOptions(gap=0.0, fleet=first.raw["trains"] - 1), store=bp.store,
                              warm=bp.master.in_lp)
    assert bp2.store is bp.store and len(bp2.store) >= before
    assert set(bp.master.in_lp) <= set(bp2.master.lp_pos)  # the warm columns started in the new master LP
    assert again.status == Status.OPTIMAL and again.raw["trains"] == first.raw["trains"] - 1
    with pytest.raises(ValueError, match="^store: holds columns of"):
        solve_colgen(generate_sized(12, 3, seed=1), ColgenOptions(), store=bp.store)
    with pytest.raises(ValueError, match="^method: 'colgen' prices every mode-2 cycle"):
        fleet_frontier(inst, enumerate_cycles(inst.timetable, inst.params, 2), method="colgen")


def test_cli_solve_with_an_objective_and_pareto_by_colgen(tmp_path, capsys):
    inst = generate_sized(20, 4, seed=5, days=2)
    src = tmp_path / "s20.json"
    save_instance(inst, src)
    assert main(["solve", str(src), "--method", "colgen", "--option", "objective=trains", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["options"] == {"objective": "trains"} and out["result"]["status"] == "optimal"
    assert out["result"]["objective"] == 7 == out["result"]["trains"]  # the minimum fleet (the ILP's: above)
    out_file = tmp_path / "frontier.json"
    assert main(["pareto", str(src), "--method", "colgen", "--out", str(out_file)]) == 0
    printed = capsys.readouterr().out
    assert "colgen" in printed and "complete:  every point proven optimal" in printed
    f = json.loads(out_file.read_text())
    assert f["method"] == "colgen" and f["complete"] and [p["trains"] for p in f["points"]] == [7, 8]
    assert np.all([p["plan"] is not None for p in f["points"]])
