"""`rsbench generate` and `rsbench validate` end to end."""

import json

import pytest

from rsbench.cli import main
from rsbench.formulations.plan import Cycle, EmptyLeg, Plan
from rsbench.instances.generator import generate, generate_sized
from rsbench.instances.io import load_instance, save_instance
from rsbench.instances.model import Instance, Params, Timetable, Trip
from rsbench.instances.networks import hub_network


def test_generate_preset_and_sized(tmp_path):
    out = tmp_path / "p.json"
    assert main(["generate", "--preset", "paper-190", "--seed", "3", "--out", str(out), "--quiet"]) == 0
    assert load_instance(out).timetable == generate("paper-190", 3).timetable
    out2 = tmp_path / "s.json"
    assert main(["generate", "--trips", "50", "--stations", "6", "--seed", "1", "--days", "1", "--out", str(out2), "--quiet"]) == 0
    assert load_instance(out2).timetable == generate_sized(50, 6, seed=1, days=1).timetable


@pytest.mark.parametrize(
    "args",
    [
        ["--preset", "nope"],
        ["--preset", "paper-190", "--trips", "10", "--stations", "3"],
        ["--trips", "10"],
        ["--stations", "3"],
        ["--trips", "1", "--stations", "3"],
        ["--trips", "10", "--stations", "14"],
        ["--trips", "11", "--stations", "2"],
        ["--trips", "10", "--stations", "3", "--days", "0"],
        ["--seed", "-1"],
        ["--preset", "paper-190", "--days", "3"],
    ],
)
def test_generate_refuses_bad_arguments(args, tmp_path, capsys):
    out = tmp_path / "x.json"
    out.write_text("old\n")
    assert main(["generate", *args, "--out", str(out)]) == 2
    assert out.read_text() == "old\n"
    assert "error" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.json"]


@pytest.fixture
def small(tmp_path):
    net = hub_network(("KOE", "FRA", "HAM"))
    trips = [
        Trip("a", "KOE", "HAM", 300, 544, 452),
        Trip("b", "HAM", "KOE", 700, 944, 452),
        Trip("c", "KOE", "FRA", 1000, 1072, 178),
        Trip("d", "FRA", "KOE", 1100, 1172, 178),
    ]
    inst = Instance("small", Timetable.from_trips(net, trips, 1), Params())
    path = tmp_path / "small.json"
    save_instance(inst, path)
    return path


def _plan(tmp_path, cycles, name="plan.json"):
    path = tmp_path / name
    Plan(tuple(cycles)).save(path, "small")
    return path


def test_validate_valid_complete(small, tmp_path, capsys):
    plan = _plan(tmp_path, [Cycle("KOE", ("a", "b", "c", "d"), 1)])
    assert main(["validate", str(small), str(plan)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("valid (complete): trains 1, full km 1260, empty km 0, weight 2520")
    assert main(["validate", str(small), str(plan), "--json"]) == 0
    obj = json.loads(capsys.readouterr().out)
    assert obj["valid"] and obj["complete"] and obj["weight"] == 2520 and obj["violations"] == []


def test_validate_valid_incomplete(small, tmp_path, capsys):
    plan = _plan(tmp_path, [Cycle("KOE", ("a", "b"), 1)])
    assert main(["validate", str(small), str(plan)]) == 0
    assert "valid (2 of 4 trip(s) not covered)" in capsys.readouterr().out


def test_validate_invalid_prints_every_violation(small, tmp_path, capsys):
    plan = _plan(tmp_path, [Cycle("KOE", ("a", "b", "c"), 0), Cycle("FRA", ("d", "zz"), 0)])
    assert main(["validate", str(small), str(plan)]) == 1
    out = capsys.readouterr().out
    assert out.startswith("INVALID")
    for part in ("cycle 0: stop 0 (start): maintenance at 'KOE'", "cycle 0: stop 3 (end): the last leg arrives at 'FRA'",
                 "cycle 1: leg 1 (trip 'zz'): unknown trip id"):
        assert part in out
    assert main(["validate", str(small), str(plan), "--json"]) == 1
    obj = json.loads(capsys.readouterr().out)
    assert not obj["valid"] and sorted(obj["cycle_errors"]) == ["0", "1"] and obj["unknown_trips"] == ["zz"]


def test_validate_bad_plan_file(small, tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "rsbench-plan", "version": 1, "cycles": [{"start": "KOE"}]}')
    assert main(["validate", str(small), str(bad)]) == 2
    assert "missing field 'maintenance_stop'" in capsys.readouterr().err
    assert main(["validate", str(small), str(tmp_path / "none.json")]) == 2
    assert main(["validate", str(small), str(bad), "--stations", "KOE", "--days", "1"]) == 2


def test_mode2_plan_validates(small, tmp_path):
    plan = _plan(tmp_path, [Cycle("KOE", ("a", EmptyLeg("HAM", "KOE"), "c", "d"), 1)])
    assert main(["validate", str(small), str(plan)]) == 0


def test_generate_with_parameter_flags(tmp_path, capsys):
    out = tmp_path / "w.json"
    args = ["generate", "--trips", "60", "--stations", "5", "--days", "7", "--maintenance-rule", "interval",
            "--maintenance-stations", "ham,MUC", "--l-max-km", "2500", "--out", str(out), "--quiet"]
    assert main(args) == 0
    inst = load_instance(out)
    assert inst.params == Params(maintenance_rule="interval", maintenance_stations=("HAM", "MUC"), l_max_km=2500)
    assert inst.timetable == generate_sized(60, 5, seed=0, days=7, params=inst.params).timetable
    for bad, message in (
        (["--maintenance-station", "KOE", "--maintenance-stations", "HAM,KOE"], "differs from the first"),
        (["--l-max-km", "0"], "--l-max-km: expected a whole number in 1.."),
        (["--maintenance-stations", "HAM,XYZ"], "'XYZ' is not among the hubs"),
    ):
        assert main(["generate", "--trips", "20", "--stations", "5", *bad, "--out", str(tmp_path / "x.json")]) == 2
        assert message in capsys.readouterr().err
    assert main(["generate", "--preset", "paper-190", "--maintenance-rule", "interval", "--out", str(tmp_path / "x.json")]) == 2
    assert not (tmp_path / "x.json").exists()
