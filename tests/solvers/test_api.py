"""solve(): registry lookup, option checks, and validation of every plan."""

import pytest

from rsbench.formulations.plan import Plan
from rsbench.instances.generator import generate_sized
from rsbench.solvers import api, registry
from rsbench.solvers.api import method_options, solve
from rsbench.solvers.registry import Availability, SolverSpec, UnknownNameError
from rsbench.solvers.result import Result, Status


@pytest.fixture(scope="module")
def inst():
    return generate_sized(30, 5, seed=0)


@pytest.mark.parametrize("method", ["greedy", "dnc", "ilp-highs"])
def test_methods_return_validated_complete_plans(inst, method):
    res = solve(inst, method, seed=2)
    assert res.status == Status.FEASIBLE, res.termination
    m = res.metrics
    assert m["valid"] and m["complete"] and m["violations"] == []
    assert res.objective == m["empty_km"]
    assert m["trains"] == len(res.plan)
    assert m["weight"] == 2 * m["full_km"] - m["empty_km"]
    assert res.summary()["empty_km"] == m["empty_km"]


def test_unknown_names_and_options_list_the_valid_ones(inst):
    with pytest.raises(UnknownNameError, match="valid: greedy, dnc, ilp-highs, ilp-scip, ilp-cpsat, colgen"):
        solve(inst, "magic")
    with pytest.raises(ValueError, match="unknown option.*kk.*valid: k, select"):
        solve(inst, "dnc", kk=3)
    with pytest.raises(UnknownNameError, match="exact-clique"):
        solve(inst, "dnc", subgraph_solver="nope")
    with pytest.raises(UnknownNameError, match="full-trips"):
        solve(inst, "dnc", select="nope")
    with pytest.raises(ValueError, match="k: expected"):
        solve(inst, "dnc", k=0)
    with pytest.raises(ValueError, match="threshold"):
        solve(inst, "greedy", threshold=-2)
    with pytest.raises(ValueError, match="seed"):
        solve(inst, "greedy", seed=-1)
    assert "k" in method_options("dnc") and "seed" not in method_options("dnc")


def _fake_method(monkeypatch, run, check=None):
    spec = SolverSpec("fake", "solvers.api:_fake", "test", check=check)
    monkeypatch.setitem(registry.METHODS, "fake", spec)
    monkeypatch.setattr(api, "_fake", run, raising=False)


def test_an_invalid_plan_is_never_a_success(inst, monkeypatch):
    good = solve(inst, "greedy")
    broken = Plan(good.plan.cycles[1:])  # drops the trips of one cycle

    def run(instance, *, seed=0):
        return Result("fake", Status.FEASIBLE, plan=broken, objective=float(good.objective))

    _fake_method(monkeypatch, run)
    res = solve(inst, "fake")
    assert res.status == Status.ERROR
    assert "incomplete plan" in res.termination and res.raw["claimed_status"] == "feasible"

    twice = Plan(good.plan.cycles + good.plan.cycles[:1])

    def run2(instance, *, seed=0):
        return Result("fake", Status.OPTIMAL, plan=twice, objective=0.0)

    _fake_method(monkeypatch, run2)
    res = solve(inst, "fake")
    assert res.status == Status.ERROR and "invalid plan" in res.termination

    def run3(instance, *, seed=0):
        return Result("fake", Status.FEASIBLE, plan=good.plan, objective=float(good.objective) + 1)

    _fake_method(monkeypatch, run3)
    assert "validator finds" in solve(inst, "fake").termination


def test_unavailable_method_is_reported_not_run(inst, monkeypatch):
    def run(instance, *, seed=0):  # pragma: no cover - must not be called
        raise AssertionError("ran")

    _fake_method(monkeypatch, run, check="solvers.api:_fake_check")
    monkeypatch.setattr(api, "_fake_check", lambda: Availability(False, "no device"), raising=False)
    res = solve(inst, "fake")
    assert res.status == Status.UNAVAILABLE and res.termination == "no device"


def test_cli_solve_writes_plan_and_record(tmp_path, inst):
    import json

    from rsbench.cli import main
    from rsbench.formulations.plan import Plan
    from rsbench.formulations.validate import validate
    from rsbench.instances.io import save_instance

    f = tmp_path / "inst.json"
    save_instance(inst, f)
    out = tmp_path / "plan.json"
    assert main(["solve", str(f), "--method", "dnc", "--k", "5", "--out", str(out)]) == 0
    rep = validate(Plan.load(out), inst.timetable, inst.params)
    assert rep.complete
    rec = json.loads((tmp_path / "plan.record.json").read_text())
    assert rec["result"]["empty_km"] == rep.empty_km and rec["options"] == {"k": 5}
    assert rec["rounds"] and "subgraphs" in rec["rounds"][0]
    # bad input: exit 2, nothing written
    out2 = tmp_path / "other.json"
    assert main(["solve", str(f), "--method", "greedy", "--k", "3", "--out", str(out2)]) == 2
    assert main(["solve", str(f), "--method", "dnc", "--threshold", "-1", "--out", str(out2)]) == 2
    assert not out2.exists()
