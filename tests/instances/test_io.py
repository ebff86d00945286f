"""I/O round trips (JSON, CSV) and hypothesis properties of the model and io."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rsbench.instances.errors import InstanceError
from rsbench.instances.generator import generate, generate_sized
from rsbench.instances.io import (
    instance_from_json,
    instance_to_json,
    load_instance,
    read_trips_csv,
    save_instance,
    write_trips_csv,
)
from rsbench.instances.model import Instance, Params, Timetable, Trip
from rsbench.instances.networks import hub_network

NET = hub_network(("KOE", "FRA", "HAM", "BER"))
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@st.composite
def trips_strategy(draw, max_trips=12):
    days = draw(st.integers(1, 3))
    period = days * 1440
    n = draw(st.integers(1, max_trips))
    trips = []
    for j in range(n):
        a = draw(st.integers(0, NET.n_stations - 1))
        b = draw(st.integers(0, NET.n_stations - 2))
        b = b + 1 if b >= a else b
        dep = draw(st.integers(0, period - 1))
        arr = draw(st.integers(dep + 1, period))
        km = draw(st.integers(1, 2000))
        tid = draw(st.sampled_from(["t", "trip-", "x_"])) + str(j)
        trips.append(Trip(tid, NET.codes[a], NET.codes[b], dep, arr, km))
    return trips, days


@pytest.mark.parametrize("make", [lambda: generate("paper-190", 1), lambda: generate_sized(333, 13, seed=4, days=3)])
def test_json_round_trip(make, tmp_path):
    inst = make()
    path = tmp_path / "i.json"
    save_instance(inst, path)
    back = load_instance(path)
    assert back == inst and back.meta == json.loads(json.dumps(inst.meta))
    assert back.timetable == inst.timetable and back.params == inst.params and back.network == inst.network


def test_csv_round_trip(tmp_path):
    inst = generate("paper-190", 2)
    path = tmp_path / "t.csv"
    write_trips_csv(inst.timetable, path)
    assert path.read_text().splitlines()[0] == "id,origin,destination,departure,arrival,km"
    assert read_trips_csv(path, inst.network, inst.timetable.days) == inst.timetable


def test_builtin_network_reference(tmp_path):
    obj = instance_to_json(generate_sized(10, 3, seed=0))
    obj["network"] = {"builtin": ["KOE", "MUC", "BER"]}
    inst = instance_from_json(obj, "x.json")
    assert inst.network == hub_network(3)
    obj["network"] = {"builtin": ["KOE", "NOPE"]}
    with pytest.raises(InstanceError, match="x.json: network.builtin"):
        instance_from_json(obj, "x.json")


@SETTINGS
@given(trips_strategy())
def test_any_valid_timetable_round_trips(tmp_path, data):
    trips, days = data
    tt = Timetable.from_trips(NET, trips, days)
    assert tt.trips == trips
    inst = Instance("h", tt, Params(maintenance_station="HAM", l_max_km=1234, min_turnaround=7))
    assert instance_from_json(json.loads(json.dumps(instance_to_json(inst)))) == inst
    path = tmp_path / "h.csv"
    write_trips_csv(tt, path)
    assert read_trips_csv(path, NET, days) == tt


@SETTINGS
@given(trips_strategy(), st.data())
def test_subset_and_trip_access(data, pick):
    trips, days = data
    tt = Timetable.from_trips(NET, trips, days)
    idx = pick.draw(st.lists(st.integers(0, tt.n_trips - 1), min_size=1, unique=True))
    sub = tt.subset(idx)
    assert sub.trips == [trips[i] for i in idx]
    assert all(sub.index_of(trips[i].id) == k for k, i in enumerate(idx))
    assert np.all(sub.arrival > sub.departure) and not sub.departure.flags.writeable


@SETTINGS
@given(trips_strategy(), st.data())
def test_a_broken_field_is_always_refused(data, pick):
    trips, days = data
    period = days * 1440
    i = pick.draw(st.integers(0, len(trips) - 1))
    t = trips[i]
    kind = pick.draw(st.sampled_from(["arrival", "period", "same", "km", "dup", "float"]))
    if kind == "arrival":
        bad = Trip(t.id, t.origin, t.destination, t.departure, pick.draw(st.integers(0, t.departure)), t.km)
    elif kind == "period":
        bad = Trip(t.id, t.origin, t.destination, t.departure, period + pick.draw(st.integers(1, 500)), t.km)
    elif kind == "same":
        bad = Trip(t.id, t.origin, t.origin, t.departure, t.arrival, t.km)
    elif kind == "km":
        bad = Trip(t.id, t.origin, t.destination, t.departure, t.arrival, -pick.draw(st.integers(0, 100)))
    elif kind == "float":
        bad = Trip(t.id, t.origin, t.destination, t.departure + 0.5, t.arrival, t.km)
    else:  # duplicate id: the trip takes the id of another (or trip 0 is appended again)
        other = trips[(i + 1) % len(trips)]
        bad = Trip(other.id, t.origin, t.destination, t.departure, t.arrival, t.km)
    trips = list(trips)
    if kind == "dup" and len(trips) == 1:
        trips.append(bad)
    else:
        trips[i] = bad
    with pytest.raises(InstanceError, match=f"trip {bad.id!r}"):
        Timetable.from_trips(NET, trips, days)


def test_params_validation():
    for field, value in (("maintenance_minutes", -1), ("l_max_km", 0), ("min_turnaround", 1.5), ("threshold", True)):
        with pytest.raises(InstanceError, match=f"params.{field}"):
            Params(**{field: value})
    with pytest.raises(InstanceError, match="params.maintenance_station"):
        Instance("x", generate_sized(10, 3).timetable, Params(maintenance_station="HAM"))


def test_atomic_write_gives_the_usual_file_mode(tmp_path):
    """Files written through the temp-file-and-rename path get 0666 & ~umask, not mkstemp's 0600."""
    import os

    from rsbench.instances.io import atomic_write_text

    mask = os.umask(0o022)
    try:
        p = tmp_path / "x.txt"
        atomic_write_text(p, "hi\n")
        assert p.read_text() == "hi\n"
        assert (p.stat().st_mode & 0o777) == 0o644
    finally:
        os.umask(mask)


# --- the maintenance rule and several maintenance stations ------------------------------------


def test_maintenance_station_and_stations_are_one_thing():
    assert Params().maintenance_stations == ("HAM",) and Params().maintenance_rule == "once"
    assert Params(maintenance_station="KOE").maintenance_stations == ("KOE",)
    p = Params(maintenance_stations=["FRA", "HAM"])
    assert p.maintenance_station == "FRA" and p.maintenance_stations == ("FRA", "HAM")
    assert Params(maintenance_station="FRA", maintenance_stations=("FRA", "HAM")) == p
    assert p.replace(maintenance_station="KOE").maintenance_stations == ("KOE",)
    assert p.replace(maintenance_stations=("BER",)).maintenance_station == "BER"
    assert p.replace(l_max_km=9).maintenance_stations == ("FRA", "HAM")
    for kwargs, match in (
        ({"maintenance_station": "HAM", "maintenance_stations": ("FRA", "HAM")}, "differs from the first"),
        ({"maintenance_stations": ()}, "expected at least one station code"),
        ({"maintenance_stations": "HAM"}, "expected a list of station codes"),
        ({"maintenance_stations": ("HAM", "HAM")}, "duplicate station 'HAM'"),
        ({"maintenance_stations": ("HAM", 3)}, "expected station codes"),
        ({"maintenance_rule": "daily"}, "params.maintenance_rule"),
        ({"maintenance_station": ""}, "params.maintenance_station"),
    ):
        with pytest.raises(InstanceError, match=match):
            Params(**kwargs)


def test_every_maintenance_station_must_be_in_the_network():
    tt = generate_sized(10, 3).timetable  # KOE, MUC, BER
    assert Instance("x", tt, Params(maintenance_stations=("KOE", "BER"))).maintenance_indices == (0, 2)
    with pytest.raises(InstanceError, match="params.maintenance_stations: unknown station 'HAM'"):
        Instance("x", tt, Params(maintenance_stations=("KOE", "HAM")))


def test_rule_and_stations_round_trip_and_old_files_stay_as_they_were(tmp_path):
    inst = generate("paper-190", seed=0)
    obj = instance_to_json(inst)
    assert list(obj["params"]) == ["maintenance_station", "maintenance_minutes", "l_max_km", "min_turnaround", "threshold"]
    week = inst.replace(params=inst.params.replace(maintenance_rule="interval", maintenance_stations=("HAM", "MUC")))
    path = tmp_path / "w.json"
    save_instance(week, path)
    params = json.loads(path.read_text())["params"]
    assert params["maintenance_rule"] == "interval" and params["maintenance_stations"] == ["HAM", "MUC"]
    assert params["maintenance_station"] == "HAM"
    back = load_instance(path)
    assert back == week and back.params == week.params
    # a file without the new fields: the rule "once" at its one station
    assert instance_from_json(json.loads(json.dumps(obj))).params == inst.params
    # either field alone
    obj["params"] = {"maintenance_stations": ["MUC", "HAM"], "maintenance_rule": "interval"}
    assert instance_from_json(obj).params.maintenance_station == "MUC"
    obj["params"] = {"maintenance_station": None}
    with pytest.raises(InstanceError, match="params.maintenance_station: expected a value, got null"):
        instance_from_json(obj, "x.json")
