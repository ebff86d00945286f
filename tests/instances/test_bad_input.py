"""Bad input: one file per case in tests/data/instances; each error names file, line or field.

For every case: the library raises InstanceError with the expected location
and words, `rsbench validate` exits 2, and `rsbench convert` exits 2 and
writes nothing (an existing output file is left untouched).
"""

from pathlib import Path

import pytest

from rsbench.cli import main
from rsbench.instances.errors import InstanceError
from rsbench.instances.io import load_instance, read_trips_csv
from rsbench.instances.networks import hub_network

DATA = Path(__file__).resolve().parents[1] / "data" / "instances"
CSV_OPTS = ["--stations", "KOE,FRA,HAM", "--days", "1"]

# file -> substrings the error message must contain (location first)
CASES = {
    "malformed.json": ["malformed.json:18:", "malformed JSON"],
    "malformed.csv": ["malformed.csv:3:", "expected 6 fields, got 5"],
    "missing_field.json": ["trips[1] (id 'b')", "missing field 'arrival'"],
    "unknown_station.json": ["trips[2]", "destination", "unknown station 'XYZ'", "expected one of KOE, FRA, HAM"],
    "arrival_before_departure.json": ["trips[1]", "trip 'b'", "arrival 650 is not after departure 700"],
    "outside_period.json": ["trips[3]", "trip 'd'", "arrival 1472 outside the period 0..1440"],
    "origin_equals_destination.json": ["trips[2]", "trip 'c'", "origin equals destination 'KOE'"],
    "duplicate_ids.json": ["trips[3]", "trip 'a'", "duplicate trip id (first at #0)"],
    "negative_km.json": ["trips[2] (id 'c').km", "expected a whole number >= 0, got -178"],
    "non_integer_minutes.json": ["trips[0] (id 'a').departure", "expected a whole number, got 300.5"],
    "non_integer_minutes.csv": ["non_integer_minutes.csv:4:", "arrival", "expected a whole number, got '10x2'"],
    "unserviceable.json": ["unserviceable.json", "no feasible cycle can service: late"],
    "empty_timetable.json": ["empty_timetable.json", "trips", "empty timetable"],
    "empty_timetable.csv": ["empty_timetable.csv", "no trips"],
    "unknown_maintenance_station.json": ["params.maintenance_stations", "unknown station 'XYZ'", "expected one of KOE, FRA, HAM"],
    "maintenance_station_mismatch.json": ["params.maintenance_station", "'KOE' differs from the first of maintenance_stations"],
    "bad_maintenance_rule.json": ["params.maintenance_rule", "expected one of 'once', 'interval', got 'weekly'"],
}


def _load(path: Path):
    if path.suffix == ".csv":
        return read_trips_csv(path, hub_network(("KOE", "FRA", "HAM")), 1)
    return load_instance(path)


def test_every_case_has_a_file_and_the_good_files_load():
    assert sorted(CASES) == sorted(p.name for p in DATA.iterdir() if not p.name.startswith("good."))
    assert _load(DATA / "good.json").timetable.n_trips == 4
    assert _load(DATA / "good.csv") == _load(DATA / "good.json").timetable


@pytest.mark.parametrize("name", sorted(CASES))
def test_library_error_names_the_place(name):
    path = DATA / name
    if name == "unserviceable.json":
        from rsbench.cmd_instances import load_checked_instance

        with pytest.raises(InstanceError) as exc:
            load_checked_instance(str(path))
    else:
        with pytest.raises(InstanceError) as exc:
            _load(path)
    msg = str(exc.value)
    assert str(path) in msg
    for part in CASES[name]:
        assert part in msg, (part, msg)


@pytest.mark.parametrize("name", sorted(CASES))
def test_cli_exits_2_and_writes_nothing(name, tmp_path, capsys):
    path = DATA / name
    opts = CSV_OPTS if name.endswith(".csv") else []
    plan = tmp_path / "plan.json"
    plan.write_text('{"format": "rsbench-plan", "version": 1, "cycles": []}')
    assert main(["validate", str(path), str(plan), *opts]) == 2
    err = capsys.readouterr().err
    assert CASES[name][-1] in err
    # convert: nothing written, an existing output untouched
    out_new = tmp_path / "new.json"
    assert main(["convert", str(path), "--out", str(out_new), *opts]) == 2
    assert not out_new.exists()
    out_old = tmp_path / "old.csv"
    out_old.write_text("keep me\n")
    assert main(["convert", str(path), "--out", str(out_old), *opts]) == 2
    assert out_old.read_text() == "keep me\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.csv", "plan.json"]


def test_the_interval_file_loads_and_needs_its_rule(tmp_path):
    """good.interval.json: 904 km round trips, l_max 700: two stops (HAM and KOE) serve them, one does not."""
    from rsbench.cmd_instances import load_checked_instance
    from rsbench.instances.checks import unserviceable_trips

    inst = load_checked_instance(str(DATA / "good.interval.json"))
    assert inst.params.maintenance_rule == "interval" and inst.params.maintenance_stations == ("HAM", "KOE")
    once = inst.replace(params=inst.params.replace(maintenance_rule="once"))
    assert unserviceable_trips(once) == ["a", "b"]
    assert main(["convert", str(DATA / "good.interval.json"), "--out", str(tmp_path / "i.json")]) == 0
    assert load_instance(tmp_path / "i.json") == inst


def test_good_files_convert(tmp_path):
    assert main(["convert", str(DATA / "good.csv"), *CSV_OPTS, "--out", str(tmp_path / "g.json")]) == 0
    assert load_instance(tmp_path / "g.json").timetable == load_instance(DATA / "good.json").timetable


# --- the documented ranges of the numeric fields (rsbench.instances.model, issue 17) --------------

import json  # noqa: E402

from rsbench.instances.generator import generate_sized  # noqa: E402
from rsbench.instances.io import instance_to_json  # noqa: E402
from rsbench.instances.model import MAX_DAYS, MAX_KM, MAX_L_MAX_KM, MAX_PERIOD, MAX_THRESHOLD  # noqa: E402


def _edited(tmp_path, edit) -> Path:
    obj = instance_to_json(generate_sized(20, 3, seed=1))
    edit(obj)
    path = tmp_path / "x.json"
    path.write_text(json.dumps(obj))
    return path


def _set_km(obj, v):
    obj["network"] = {"stations": ["KOE", "MUC", "BER"], "km": [[0, v, 600], [v, 0, 600], [600, 600, 0]],
                      "minutes": [[0, 300, 300], [300, 0, 300], [300, 300, 0]]}


@pytest.mark.parametrize("edit, words", [
    (lambda o: o.update(days=MAX_DAYS + 1), ["days", f"1..{MAX_DAYS}", f"got {MAX_DAYS + 1}"]),
    (lambda o: o.update(days=10**15), ["days", f"1..{MAX_DAYS}"]),
    (lambda o: o["trips"][3].update(km=MAX_KM + 1), ["trips[3]", "km", f"1..{MAX_KM}"]),
    (lambda o: o["trips"][0].update(km=9_999_999_999_999_999), ["trips[0]", "km", f"1..{MAX_KM}"]),
    (lambda o: o["params"].update(l_max_km=MAX_L_MAX_KM + 1), ["params.l_max_km", f"1..{MAX_L_MAX_KM}"]),
    (lambda o: o["params"].update(maintenance_minutes=MAX_PERIOD + 1), ["params.maintenance_minutes", f"0..{MAX_PERIOD}"]),
    (lambda o: o["params"].update(min_turnaround=10**16 - 1), ["params.min_turnaround", f"0..{MAX_PERIOD}"]),
    (lambda o: o["params"].update(threshold=MAX_THRESHOLD + 1), ["params.threshold", f"0..{MAX_THRESHOLD}"]),
    (lambda o: _set_km(o, MAX_KM + 1), ["network.km[KOE][MUC]", f"1..{MAX_KM}"]),
])
def test_numbers_outside_their_range_are_refused_on_load(tmp_path, edit, words):
    path = _edited(tmp_path, edit)
    with pytest.raises(InstanceError) as err:
        load_instance(path)
    for w in ["x.json", *words]:
        assert w in str(err.value)


def test_the_largest_values_in_range_load(tmp_path):
    def edit(o):
        o["params"].update(l_max_km=MAX_L_MAX_KM, threshold=MAX_THRESHOLD, maintenance_minutes=MAX_PERIOD)
        o["trips"][0].update(km=MAX_KM)
    inst = load_instance(_edited(tmp_path, edit))
    assert inst.params.l_max_km == MAX_L_MAX_KM and int(inst.timetable.km.max()) == MAX_KM


def test_the_generator_caps_days_before_allocating():
    with pytest.raises(InstanceError, match=rf"days: expected a whole number in 1\.\.{MAX_DAYS}, got 300000000"):
        generate_sized(100, 5, days=300_000_000)
    assert generate_sized(20, 3, seed=0, days=MAX_DAYS).timetable.days == MAX_DAYS
