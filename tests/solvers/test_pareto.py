"""Objective options and the fleet-size frontier against brute force over every exact cover."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rsbench.cli import main
from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.objective import Objective
from rsbench.formulations.plan import Plan
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.instances.io import save_instance
from rsbench.solvers.api import solve
from rsbench.solvers.ilp import backend_availability, solve_pool
from rsbench.solvers.pareto import fleet_frontier
from rsbench.solvers.result import Status
from tests.oracles.mwis_brute import random_pool
from tests.oracles.partitions import brute_best, brute_frontier


def _backend(solver):
    av = backend_availability(solver)
    return pytest.param(solver, marks=[] if av else [pytest.mark.skip(reason=av.reason)], id=solver)


DIRECT = [_backend(s) for s in ("highs", "scip", "cpsat")]

#: tiny instances whose frontier has two points, with their exact-cover counts (all enumerated)
FRONTIER_CASES = [(6, 4, 2, 2), (8, 4, 4, 1), (10, 5, 13, 1)]

OBJECTIVES = [Objective(), Objective("trains"), Objective("cost", train_cost=900, km_cost=1),
              Objective("cost", train_cost=1, km_cost=5)]


@pytest.fixture(scope="module")
def pools():
    """Random pools with the singletons in (so covers exist): 8 trips, 14-16 cycles."""
    return [random_pool(8, 14 + s % 3, seed=s, cover_all=True) for s in range(6)]


@pytest.mark.parametrize("solver", DIRECT)
def test_every_objective_matches_brute_force(pools, solver):
    for pool in pools:
        for obj in OBJECTIVES:
            key, covers = brute_best(pool, obj.name, obj.train_cost or 0, obj.km_cost or 0)
            r = solve_pool(pool, "partitioning", solver, objective=obj)
            assert r.status == Status.OPTIMAL, r.termination
            sel = tuple(sorted(r.raw["selected"].tolist()))
            assert sel in covers, (obj, key)
            t, e = r.raw["trains"], r.raw["empty_km"]
            assert (t, e) == (len(sel), int(pool.empty_km[list(sel)].sum()))
            assert r.objective == obj.value(t, e) == key[0]
            assert r.bound == r.objective
            assert r.raw["plan_objective"]["objective"] == obj.name


@pytest.mark.parametrize("solver", DIRECT)
def test_cardinality_row_matches_brute_force(pools, solver):
    for pool in pools[:3]:
        from tests.oracles.partitions import all_partitions

        least = {}
        for cover in all_partitions(pool):
            e = int(pool.empty_km[list(cover)].sum())
            least[len(cover)] = min(e, least.get(len(cover), e))
        for m in range(1, pool.n_trips + 1):
            r = solve_pool(pool, "partitioning", solver, cardinality=m)
            if m not in least:
                assert r.status == Status.INFEASIBLE, (m, r.termination)
                continue
            assert r.status == Status.OPTIMAL and r.raw["trains"] == m
            assert r.objective == least[m] == r.bound


def test_cardinality_is_for_partitioning_only(pools):
    with pytest.raises(ValueError, match="^cardinality: only for the partitioning model"):
        solve_pool(pools[0], "packing", cardinality=3)
    with pytest.raises(ValueError, match="^cardinality: expected"):
        solve_pool(pools[0], "partitioning", cardinality=0)


def test_cpsat_refuses_fractional_weights(pools):
    with pytest.raises(ValueError, match="^train_cost, km_cost: CP-SAT needs whole-number weights"):
        solve_pool(pools[0], "partitioning", "cpsat", objective=Objective("cost", train_cost=1.5, km_cost=1))


@pytest.mark.parametrize("case", FRONTIER_CASES, ids=lambda c: "x".join(map(str, c)))
def test_frontier_matches_brute_force(case):
    n, s, seed, days = case
    inst = generate_sized(n, s, seed=seed, days=days)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    want = brute_frontier(pool)
    f = fleet_frontier(inst)
    assert f.scope == "instance" and f.pool_size == len(pool)
    assert {p.trains: p.empty_km for p in f.points} == want and len(want) >= 2
    assert f.complete and f.monotone and all(p.proven and p.bound == p.empty_km for p in f.points)
    for p in f.points:
        rep = validate(p.plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete and rep.trains == p.trains and rep.empty_km == p.empty_km


def test_a_given_pool_gives_a_pool_only_frontier():
    inst = generate_sized(8, 4, seed=4, days=1)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    f = fleet_frontier(inst, pool)
    assert f.scope == "pool" and not f.complete and not any(p.proven for p in f.points)
    assert all(p.status == "optimal" and p.valid for p in f.points)


def test_monotone_check_reports_a_dominated_point():
    f = fleet_frontier(generate_sized(8, 4, seed=4, days=1))
    a, b = f.points
    assert f.monotone_text() == "monotone: yes (more trains never more empty km)"
    b.empty_km = a.empty_km + 5  # what a non-monotone instance would look like
    assert not f.monotone and f.violations == [(a.trains, a.empty_km, b.trains, b.empty_km)]
    assert "monotone: no" in f.monotone_text()
    b.empty_km = None
    assert f.monotone_text() == "monotone: not checked (1 point with a plan)"


def test_no_cover_gives_an_empty_frontier():
    inst = generate_sized(8, 3, seed=1)  # every trip serviceable, no complete plan
    f = fleet_frontier(inst)
    assert f.points == [] and f.ends["min-km"]["status"] == "infeasible" and not f.complete


# --------------------------------------------------------------------------- the methods' option
@pytest.fixture(scope="module")
def small():
    return generate_sized(14, 4, seed=3)


def test_method_objective_round_trips(small):
    default = solve(small, "ilp-highs")
    explicit = solve(small, "ilp-highs", objective="empty-km")
    assert default.plan == explicit.plan and default.objective == explicit.objective == default.metrics["empty_km"]
    assert default.metrics["objective_name"] == "empty-km"
    for kw in ({"objective": "trains"}, {"objective": "cost", "train_cost": 1000.0, "km_cost": 1.0}):
        r = solve(small, "ilp-highs", **kw)
        assert r.status.has_solution and r.metrics["valid"] and r.metrics["complete"], r.termination
        assert r.metrics["objective_name"] == kw["objective"]
        obj = Objective(kw["objective"], kw.get("train_cost"), kw.get("km_cost"))
        assert r.objective == obj.value(r.metrics["trains"], r.metrics["empty_km"])
    assert solve(small, "ilp-highs", objective="trains").metrics["trains"] == 4 < default.metrics["trains"] == 5


def test_judge_checks_the_named_objective(small, monkeypatch):
    from rsbench.solvers import registry
    from rsbench.solvers.registry import SolverSpec

    good = solve(small, "ilp-highs", objective="trains")

    def fake(instance, *, seed=0):
        from rsbench.solvers.result import Result

        return Result("fake", Status.FEASIBLE, plan=good.plan, objective=good.objective + 1,
                      raw={"plan_objective": Objective("trains").to_dict()})

    monkeypatch.setitem(registry.METHODS, "fake", SolverSpec("fake", fake, "test"))
    r = solve(small, "fake")
    assert r.status == Status.ERROR and "reported trains objective" in r.termination


@pytest.mark.parametrize("options,message", [
    (["objective=fleet"], "objective: expected one of empty-km, trains, cost"),
    (["objective=cost"], "train_cost: objective 'cost' needs"),
    (["objective=cost", "train_cost=-1", "km_cost=1"], "train_cost: expected a finite number >= 0"),
    (["objective=cost", "train_cost=0", "km_cost=0"], "not both 0"),
    (["train_cost=5"], "train_cost: only for objective 'cost'"),
])
def test_bad_objective_options_exit_2(tmp_path, capsys, options, message):
    path = tmp_path / "i.json"
    save_instance(generate_sized(8, 4, seed=4, days=1), path)
    argv = ["solve", str(path), "--method", "ilp-highs"] + [a for o in options for a in ("--option", o)]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_solve_cli_with_objective_trains(tmp_path, capsys):
    path = tmp_path / "i.json"
    save_instance(generate_sized(8, 4, seed=4, days=1), path)
    out = tmp_path / "plan.json"
    assert main(["solve", str(path), "--method", "ilp-highs", "--option", "objective=trains",
                 "--out", str(out), "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["options"] == {"objective": "trains"}
    assert rec["result"]["objective_name"] == "trains" and rec["result"]["objective"] == rec["result"]["trains"]
    record = json.loads((tmp_path / "plan.record.json").read_text())
    assert record["raw"]["plan_objective"]["objective"] == "trains"


# --------------------------------------------------------------------------- the command
def test_pareto_cli_end_to_end(tmp_path, capsys):
    inst = generate_sized(8, 4, seed=4, days=1)
    path, out = tmp_path / "i.json", tmp_path / "frontier.json"
    save_instance(inst, path)
    assert main(["pareto", str(path), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "monotone: yes" in text and "every point proven optimal" in text
    obj = json.loads(out.read_text())
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    assert {p["trains"]: p["empty_km"] for p in obj["points"]} == brute_frontier(pool)
    assert obj["scope"] == "instance" and obj["complete"] and obj["monotone"]
    for p in obj["points"]:
        plan = Plan.from_json(p["plan"])
        rep = validate(plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete and rep.trains == p["trains"] and rep.empty_km == p["empty_km"]
    # the output must not be the input; an enumeration budget gives no ILP frontier; a bad solver is bad input
    assert main(["pareto", str(path), "--out", str(path)]) == 2
    assert main(["pareto", str(path), "--max-cycles", "3", "--method", "ilp"]) == 1
    assert main(["pareto", str(path), "--solver", "gurobi"]) == 2
    assert "frontier" not in capsys.readouterr().out
    # ... and method auto falls back to branch-and-price, with the same frontier
    assert main(["pareto", str(path), "--max-cycles", "3", "--json"]) == 0
    out = capsys.readouterr()
    assert "branch-and-price instead" in out.err
    got = json.loads(out.out)
    assert got["method"] == "colgen" and {p["trains"]: p["empty_km"] for p in got["points"]} == brute_frontier(pool)


def test_pareto_cli_on_a_pool_file_is_pool_only(tmp_path, capsys):
    inst = generate_sized(8, 4, seed=4, days=1)
    path, pool_path = tmp_path / "i.json", tmp_path / "p.pool.json"
    save_instance(inst, path)
    assert main(["export", str(path), "--pool", "--mode", "2", "--out", str(pool_path)]) == 0
    capsys.readouterr()
    assert main(["pareto", str(pool_path), "--json"]) == 1  # optimal over the pool, not proven for the instance
    obj = json.loads(capsys.readouterr().out)
    assert obj["scope"] == "pool" and not obj["complete"] and len(obj["points"]) == 2
    assert all(p["status"] == "optimal" and not p["proven"] for p in obj["points"])


@pytest.mark.slow
@pytest.mark.parametrize("solver", DIRECT)
def test_frontier_of_24_trips_agrees_across_solvers(solver):
    """generate_sized(24, 5, seed=0): 3,381 mode-2 cycles, three points (6, 7, 8 trains)."""
    f = fleet_frontier(generate_sized(24, 5, seed=0), solver=solver)
    assert [(p.trains, p.empty_km) for p in f.points] == [(6, 2886), (7, 2588), (8, 2518)]
    assert f.complete and f.monotone


def test_a_limit_before_any_plan_is_marked_not_hidden():
    """A time limit too short for the larger fleets: those points say so, the run is not complete."""
    inst = generate_sized(24, 5, seed=0)
    f = fleet_frontier(inst, time_limit=0.01)
    assert not f.complete or all(p.status == "optimal" for p in f.points)
    for p in f.points:
        assert p.status in ("optimal", "limit", "no plan"), p.termination
        assert p.proven == (p.status == "optimal")
        if p.empty_km is None:
            assert p.bound is None and p.gap is None and not p.valid


@pytest.mark.parametrize("solver", [pytest.param(s, marks=[] if backend_availability(s, "pyomo") else
                                                 [pytest.mark.skip(reason=backend_availability(s, "pyomo").reason)])
                                    for s in ("highs", "scip")])
def test_pyomo_reference_model_takes_objective_and_cardinality(pools, solver):
    pool = pools[1]
    key, covers = brute_best(pool, "trains")
    r = solve_pool(pool, "partitioning", solver, "pyomo", objective=Objective("trains"))
    assert r.status == Status.OPTIMAL and tuple(sorted(r.raw["selected"].tolist())) in covers
    m = key[0] + 1
    direct = solve_pool(pool, "partitioning", solver, cardinality=m)
    via = solve_pool(pool, "partitioning", solver, "pyomo", cardinality=m)
    assert via.status == direct.status and via.objective == direct.objective and via.raw["trains"] == m
