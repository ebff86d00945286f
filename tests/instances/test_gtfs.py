"""GTFS import: hand-made fixture feeds, malformed feeds, and the real DB 2019 feed."""

from __future__ import annotations

import datetime as dt
import json
import shutil
from pathlib import Path

import pytest

from rsbench.cli import main
from rsbench.instances.checks import unserviceable_trips
from rsbench.instances.errors import InstanceError
from rsbench.instances.gtfs import (
    HUB_EVA,
    import_gtfs,
    import_gtfs_entry,
    map_stops,
    normalize_station_name,
    parse_dates,
)
from rsbench.instances.io import load_instance
from rsbench.instances.model import Params
from rsbench.instances.networks import HUB_NAMES, hub_network
from tests.gtfs_feeds import feeds_dir
from tests.oracles.gtfs_ref import reference_legs

REPO = Path(__file__).resolve().parents[2]
FIX = feeds_dir()  # our own feeds, written at test time (tests/gtfs_feeds.py)
MINI = FIX / "mini"
HUBS = "KOE,MUC,BER,FRA,HAM"
DATES = "2019-05-14,2019-05-15"
REAL = (REPO / ".." / "shared" / "data" / "gtfs" / "db-fv-2019").resolve()

#: the legs of the mini feed for 2019-05-14,15, worked out by hand from its
#: stop_times (see tests/gtfs_feeds.py): (id, o, d, dep, arr)
MINI_LEGS = [
    ("0513-ICE2-KOE-FRA", "KOE", "FRA", 180, 270),  # T6 of Monday, after midnight: 27:00 -> 28:30
    ("0514-T4-BER-HAM", "BER", "HAM", 370, 466),  # 06:10:30 rounded down, 07:45:10 up; no route name
    ("0514-ICE1-KOE-HAM", "KOE", "HAM", 420, 600),  # T7: lines out of order, Hannover is no hub
    ("0514-ICE1-KOE-FRA", "KOE", "FRA", 480, 550),  # T1: via Koeln Messe/Deutz (no hub)
    ("0514-ICE1-FRA-HAM", "FRA", "HAM", 555, 780),
    ("0514-ICE2-KOE-MUC", "KOE", "MUC", 720, 960),  # T8: the untimed Frankfurt call is skipped
    ("0514-ICE2-BER-HAM", "BER", "HAM", 1350, 1460),  # T2 from "Berlin Hbf (tief)" to 24:20
    ("0514-ICE2-HAM-KOE", "HAM", "KOE", 1380, 1615),
    ("0514-ICE2-KOE-FRA", "KOE", "FRA", 1620, 1710),
    ("0515-T4-BER-HAM", "BER", "HAM", 1810, 1906),
    ("0515-ICE1-KOE-HAM", "KOE", "HAM", 1860, 2040),
    ("0515-ICE1-KOE-FRA", "KOE", "FRA", 1920, 1990),
    ("0515-ICE1-FRA-HAM", "FRA", "HAM", 1995, 2220),
    ("0515-ICE2-KOE-MUC", "KOE", "MUC", 2160, 2400),
]


def _legs(inst):
    return [(t.id, t.origin, t.destination, t.departure, t.arrival) for t in inst.timetable.trips]


# the mini feed ---------------------------------------------------------------
def test_mini_legs_by_hand():
    inst, rep = import_gtfs(MINI, HUBS, DATES)
    assert _legs(inst) == MINI_LEGS
    net = hub_network(tuple(HUBS.split(",")))
    for t in inst.timetable.trips:
        assert t.km == net.km[net.index(t.origin), net.index(t.destination)]
    assert inst.timetable.days == 2 and inst.network == net
    assert rep.dropped == {
        "same_hub": 2,
        "missing_time": 2,
        "non_positive_duration": 0,
        "crosses_end": 2,
        "after_end": 2,
        "starts_before": 2,
    }
    assert rep.legs_by_date == {"2019-05-14": 8, "2019-05-15": 9}
    assert rep.previous_day == "2019-05-13" and rep.previous_day_legs == 1
    assert rep.trips_by_date == {"2019-05-13": 6, "2019-05-14": 6, "2019-05-15": 6}
    assert {d["id"]: d["reason"] for d in rep.dropped_legs} == {
        "0513-ICE2-BER-HAM": "starts_before",
        "0513-ICE2-HAM-KOE": "starts_before",
        "0515-IC3-MUC-FRA": "crosses_end",
        "0515-IC3-FRA-KOE": "after_end",
        "0515-ICE2-HAM-KOE": "crosses_end",
        "0515-ICE2-KOE-FRA": "after_end",
    }
    # kept = legs of the dates - period drops of the dates + previous-day legs
    assert rep.n_legs == 8 + 9 - 2 - 2 + 1 == inst.timetable.n_trips
    assert {s: v["rule"] for s, v in rep.stops.items()} == {
        "KHBF": "name",
        "MHBF": "name",
        "BERP": "name",
        "BERT": "parent_station",
        "BERX": "parent_station",
        "FHBF": "name",
        "HHBF": "name",
    }
    assert inst.meta["source"] == "gtfs" and inst.meta["import_report"]["n_legs"] == 14
    json.dumps(inst.meta)  # JSON-ready


def test_mini_without_previous_day_and_one_day():
    inst, rep = import_gtfs(MINI, HUBS, DATES, include_previous_day=False)
    assert _legs(inst) == MINI_LEGS[1:]
    assert rep.dropped["starts_before"] == 0 and rep.previous_day is None
    one, rep1 = import_gtfs(MINI, HUBS, ["2019-05-15"], include_previous_day=False)
    # day 2 alone becomes day 1: same legs shifted by one day, and the Tuesday
    # after-midnight legs of T6 and T3 now cross the end of a 1-day period
    assert [(o, d, a - 1440, b - 1440) for _, o, d, a, b in MINI_LEGS[9:]] == [
        (o, d, a, b) for _, o, d, a, b in _legs(one)
    ]
    assert rep1.dropped["crosses_end"] == 2 and rep1.dropped["after_end"] == 2


def test_mini_matches_the_reference():
    stop_hub = {"KHBF": "KOE", "MHBF": "MUC", "BERP": "BER", "BERT": "BER", "BERX": "BER", "FHBF": "FRA", "HHBF": "HAM"}
    for prev in (True, False):
        for dates in (DATES, "2019-05-13,2019-05-14,2019-05-15", "2019-05-15"):
            inst, rep = import_gtfs(MINI, HUBS, dates, include_previous_day=prev)
            kept, drops, per_date = reference_legs(MINI, stop_hub, list(parse_dates(dates)), prev)
            assert sorted((t.departure, t.arrival, t.origin, t.destination) for t in inst.timetable.trips) == kept
            assert {k: v for k, v in rep.dropped.items() if v} == dict(drops)
            assert rep.legs_by_date == per_date


def test_stop_map_overrides_and_exclusions():
    # Koeln Messe/Deutz counted as Koeln: T1 calls KOE, KOE, FRA -> one more same-hub pair
    # per day, and its KOE-FRA leg now departs from Deutz at 08:06
    inst, rep = import_gtfs(MINI, HUBS, DATES, stop_map={"DEUTZ": "KOE"})
    assert rep.dropped["same_hub"] == 4 and rep.stops["DEUTZ"]["rule"] == "stop_map"
    assert ("0514-ICE1-KOE-FRA", "KOE", "FRA", 486, 550) in _legs(inst)
    # excluding the parent station takes its children with it unless they match on their own
    inst, rep = import_gtfs(MINI, HUBS, DATES, stop_map={"BERP": ""})
    assert "BERP" not in rep.stops and "BERX" not in rep.stops
    assert rep.stops["BERT"]["rule"] == "name"
    # T4 now starts at Berlin Hbf from a call at BERP? no: BERP is excluded, so T4 has only HAM
    assert not any(i.startswith(("0514-T4", "0515-T4")) for i in inst.timetable.ids)


def test_duplicate_base_ids_get_a_suffix(tmp_path):
    feed = tmp_path / "feed"
    shutil.copytree(MINI, feed)
    with (feed / "trips.txt").open("a") as fh:
        fh.write("r1,wd,T9,Hamburg\n")  # a second "ICE 1" trip KOE -> FRA
    with (feed / "stop_times.txt").open("a") as fh:
        fh.write("T9,15:00:00,15:00:00,KHBF,0\nT9,16:10:00,16:10:00,FHBF,1\n")
    inst, _ = import_gtfs(feed, HUBS, ["2019-05-14"], include_previous_day=False)
    ids = [i for i in inst.timetable.ids if i.startswith("0514-ICE1-KOE-FRA")]
    assert ids == ["0514-ICE1-KOE-FRA~T1.0", "0514-ICE1-KOE-FRA~T9.0"]


def test_names_and_eva():
    assert normalize_station_name("Berlin Hbf (tief)") == normalize_station_name("Berlin Hbf")
    assert normalize_station_name("München Hbf Gl.5-10") == normalize_station_name("Muenchen Hbf")
    assert normalize_station_name("Hamburg Hauptbahnhof") == "hamburghbf"
    assert normalize_station_name("Köln Messe/Deutz Gl.11-12") != normalize_station_name("Koeln Hbf")
    assert normalize_station_name("Frankfurt(M) Flughafen Fernbf") != normalize_station_name("Frankfurt(Main)Hbf")
    assert normalize_station_name("Frankfurt(Oder)") != normalize_station_name("Frankfurt(Main)Hbf")
    assert set(HUB_EVA) == set(HUB_NAMES)
    import pandas as pd

    stops = pd.DataFrame({"stop_id": ["8011160", "x"], "stop_name": ["Somewhere", "Berlin Hbf"]})
    assert map_stops(stops, ["BER"]) == {"8011160": ("BER", "eva"), "x": ("BER", "name")}
    assert map_stops(stops, ["BER"], use_eva=False, use_names=False) == {}
    assert map_stops(stops, ["BER"], {"x": "KOE"}) == {"8011160": ("BER", "eva")}  # KOE not a chosen hub


def test_params_and_name():
    inst, _ = import_gtfs(MINI, HUBS, DATES, params=Params(maintenance_station="FRA"), name="mini")
    assert inst.name == "mini" and inst.params.maintenance_station == "FRA"
    inst, _ = import_gtfs(MINI, HUBS, DATES)
    assert inst.name == "gtfs-mini-20190514-2d"
    with pytest.raises(InstanceError, match="maintenance_station"):
        import_gtfs(MINI, "KOE,FRA", DATES)  # HAM is not a hub of this network


def test_config_entry():
    inst, rep = import_gtfs_entry({"feed": "mini", "dates": ["2019-05-14", "2019-05-15"], "name": "m"}, base=FIX)
    ref, _ = import_gtfs(MINI, HUBS, DATES, name="m")
    assert inst == ref and inst.timetable == ref.timetable
    inst, _ = import_gtfs_entry(
        {"feed": "mini", "dates": DATES, "hubs": "KOE,FRA", "maintenance_station": "FRA",
         "include_previous_day": False, "stop_map": {"DEUTZ": "KOE"}},
        base=FIX,
    )
    assert inst.network.codes == ("KOE", "FRA") and inst.params.maintenance_station == "FRA"
    assert ("0514-ICE1-KOE-FRA", "KOE", "FRA", 486, 550) in _legs(inst)
    for bad, msg in (
        ({"dates": DATES}, "gtfs.feed: missing key"),
        ({"feed": "mini", "dates": DATES, "days": 2}, "gtfs.days: unknown key"),
        ({"feed": "mini", "dates": DATES, "include_previous_day": "yes"}, "gtfs.include_previous_day: expected true or false"),
    ):
        with pytest.raises(InstanceError, match=msg):
            import_gtfs_entry(bad, base=FIX)


# bad input ---------------------------------------------------------------------
BAD = [
    ("bad_missing_file", r"bad_missing_file/stop_times\.txt: missing file"),
    ("bad_missing_column", r"bad_missing_column/stop_times\.txt:1: missing column 'departure_time'"),
    ("bad_time", r"bad_time/stop_times\.txt:18: departure_time: expected a time H:MM:SS, got '27:7x:00'"),
    ("bad_date", r"bad_date/calendar_dates\.txt:3: date: expected a date YYYYMMDD, got '2019-05-15'"),
    ("bad_sequence", r"bad_sequence/stop_times\.txt:22: stop_sequence: expected a whole number >= 0, got 'four'"),
    ("no_calendar", r"no_calendar: missing file; a GTFS feed needs calendar\.txt or calendar_dates\.txt"),
]


@pytest.mark.parametrize("feed,message", BAD, ids=[b[0] for b in BAD])
def test_malformed_feeds(feed, message, tmp_path, capsys):
    with pytest.raises(InstanceError, match=message):
        import_gtfs(FIX / feed, HUBS, DATES)
    out = tmp_path / "out.json"
    assert main(["import-gtfs", str(FIX / feed), "--dates", DATES, "--out", str(out)]) == 2
    assert not out.exists() and list(tmp_path.iterdir()) == []
    err = capsys.readouterr().err
    assert err.startswith("rsbench import-gtfs: error: ") and feed in err


def test_more_bad_input(tmp_path):
    with pytest.raises(InstanceError, match=r"no trips run on 2019-05-19 \(service days from calendar.txt and calendar_dates.txt"):
        import_gtfs(MINI, HUBS, "2019-05-18,2019-05-19")  # Saturday has T5, Sunday nothing
    with pytest.raises(InstanceError, match=r"no trips run on 2030-01-01"):
        import_gtfs(MINI, HUBS, "2030-01-01")
    with pytest.raises(InstanceError, match=r"dates: expected YYYY-MM-DD or YYYYMMDD, got '14\.05\.2019'"):
        import_gtfs(MINI, HUBS, "14.05.2019")
    with pytest.raises(InstanceError, match="dates: expected consecutive days"):
        import_gtfs(MINI, HUBS, "2019-05-15,2019-05-14")
    with pytest.raises(InstanceError, match="hubs: unknown hub 'XYZ'"):
        import_gtfs(MINI, "KOE,XYZ", DATES)
    with pytest.raises(InstanceError, match="hubs: duplicate hub 'KOE'"):
        import_gtfs(MINI, "KOE,KOE", DATES)
    with pytest.raises(InstanceError, match="not a folder"):
        import_gtfs(tmp_path / "nope", HUBS, DATES)
    with pytest.raises(InstanceError, match="no legs among the hubs STG,NUE"):
        import_gtfs(MINI, "STG,NUE", DATES, params=Params(maintenance_station="STG"))
    feed = tmp_path / "feed"
    shutil.copytree(MINI, feed)
    (feed / "stop_times.txt").write_text(
        (feed / "stop_times.txt").read_text().replace("T1,09:10:00,09:15:00,FHBF,2", "T1,09:10:00,09:15:00,FHBF,1")
    )
    with pytest.raises(InstanceError, match=r"stop_times\.txt:4: stop_sequence: trip 'T1' has stop_sequence 1 twice"):
        import_gtfs(feed, HUBS, DATES)
    (feed / "stop_times.txt").write_text((MINI / "stop_times.txt").read_text() + "T99,10:00:00,10:00:00,KHBF,0\n")
    with pytest.raises(InstanceError, match=r"stop_times\.txt:26: trip_id: 'T99' is not in trips\.txt"):
        import_gtfs(feed, HUBS, DATES)
    (feed / "stop_times.txt").write_text((MINI / "stop_times.txt").read_text() + "T1,10:00:00,10:00:00,NOWHERE,9\n")
    with pytest.raises(InstanceError, match=r"stop_times\.txt:26: stop_id: 'NOWHERE' is not in stops\.txt"):
        import_gtfs(feed, HUBS, DATES)
    (feed / "stops.txt").write_text((MINI / "stops.txt").read_text() + "KHBF,Koeln again,0,0,\n")
    with pytest.raises(InstanceError, match=r"stops\.txt:12: stop_id: duplicate stop id 'KHBF'"):
        import_gtfs(feed, HUBS, DATES)
    shutil.copy(MINI / "stops.txt", feed / "stops.txt")
    shutil.copy(MINI / "stop_times.txt", feed / "stop_times.txt")
    (feed / "calendar.txt").write_text("service_id,monday\nwd,1\n")
    with pytest.raises(InstanceError, match=r"calendar\.txt:1: missing column 'tuesday'"):
        import_gtfs(feed, HUBS, DATES)
    (feed / "calendar.txt").unlink()
    (feed / "calendar_dates.txt").write_text("service_id,date,exception_type\nwd,20190514,3\n")
    with pytest.raises(InstanceError, match=r"calendar_dates\.txt:2: exception_type: expected one of 1, 2, got '3'"):
        import_gtfs(feed, HUBS, DATES)
    out = tmp_path / "o.json"
    assert main(["import-gtfs", str(MINI), "--dates", DATES, "--out", str(out), "--stop-map", "oops"]) == 2
    assert not out.exists()


def test_cli_writes_instance_and_report(tmp_path, capsys):
    out, rep = tmp_path / "mini.json", tmp_path / "rep.json"
    code = main(["import-gtfs", str(MINI), "--hubs", HUBS, "--dates", "20190514,20190515", "--out", str(out), "--report", str(rep)])
    assert code == 0
    inst, report = import_gtfs(MINI, HUBS, DATES)
    loaded = load_instance(out)
    assert loaded.timetable == inst.timetable and loaded.params == inst.params
    assert json.loads(rep.read_text()) == report.to_dict()
    err = capsys.readouterr().err
    assert "imported 14 legs" in err and "crosses_end 2" in err


# the real feed ------------------------------------------------------------------
#: legs per weekday between consecutive calls at the 5 Hbf, DB 2019 feed,
#: Tue 2019-05-14 (../shared/data/README.md)
README_PAIRS_0514 = {
    "KOE-FRA": 59, "BER-HAM": 44, "MUC-FRA": 39, "BER-FRA": 36, "MUC-BER": 35,
    "FRA-HAM": 34, "KOE-HAM": 30, "KOE-BER": 17, "MUC-HAM": 17, "KOE-MUC": 9,
}


@pytest.fixture(scope="module")
def real():
    if not (REAL / "stop_times.txt").is_file():
        pytest.skip(f"real DB 2019 GTFS feed not found at {REAL} (../shared/data is optional)")
    return import_gtfs(REAL, HUBS, DATES)


@pytest.mark.realdata
def test_real_feed_counts(real):
    inst, rep = real
    # The data README counts were measured on this very feed with the same leg
    # definition (consecutive calls at the 5 Hbf, per service date), so the
    # per-pair counts for 2019-05-14 must match exactly (tolerance 0).
    assert rep.pairs_by_date["2019-05-14"] == README_PAIRS_0514
    assert rep.legs_by_date["2019-05-14"] == 320
    # 2019-05-15 is another weekday of the same timetable: within 3 % of 320
    assert abs(rep.legs_by_date["2019-05-15"] - 320) <= 10
    # "about 640" for two days counts service dates; the period filter takes
    # off the night legs past the end of day 2 and adds Monday's after-midnight
    # legs; those are < 5 % of the volume (92 % of ICE legs depart 05-22 h),
    # hence 640 +- 5 %.
    assert 608 <= rep.n_legs <= 672
    d = rep.dropped
    assert rep.n_legs == sum(rep.legs_by_date.values()) - d["crosses_end"] - d["after_end"] + rep.previous_day_legs
    assert d["same_hub"] == 0 and d["missing_time"] == 0 and d["non_positive_duration"] == 0
    assert 0 < d["crosses_end"] + d["after_end"] <= 0.05 * 640
    assert set(rep.stops) == {"8000207", "8000261", "8098262", "8011160", "8098160", "8000105", "8002549"}


@pytest.mark.realdata
def test_real_feed_mapping_by_names_alone_and_reference(real):
    inst, rep = real
    by_name, rep2 = import_gtfs(REAL, HUBS, DATES, use_eva=False)
    assert by_name.timetable == inst.timetable and {s: v["rule"] for s, v in rep2.stops.items()} == {
        s: "name" for s in rep.stops
    }
    stop_hub = {s: v["hub"] for s, v in rep.stops.items()}
    kept, drops, per_date = reference_legs(REAL, stop_hub, list(parse_dates(DATES)))
    assert sorted((t.departure, t.arrival, t.origin, t.destination) for t in inst.timetable.trips) == kept
    assert {k: v for k, v in rep.dropped.items() if v} == dict(drops)
    assert rep.legs_by_date == per_date


@pytest.mark.realdata
def test_real_instance_is_valid(real, tmp_path):
    inst, _ = real
    out = tmp_path / "db.json"
    assert main(["import-gtfs", str(REAL), "--dates", DATES, "--out", str(out), "-q"]) == 0
    loaded = load_instance(out)  # re-validates every trip
    assert loaded.timetable == inst.timetable
    tt = loaded.timetable
    assert tt.departure.min() >= 0 and tt.arrival.max() <= tt.period
    assert unserviceable_trips(loaded) == []


# any number of days, the parameters, overnight stabling ---------------------------------


def test_date_ranges():
    assert parse_dates("2019-05-14..2019-05-16") == parse_dates("2019-05-14,2019-05-15,2019-05-16")
    assert parse_dates(["20190513", "2019-05-14..20190515"])[-1] == dt.date(2019, 5, 15)
    assert len(parse_dates("2019-05-14..2019-06-12")) == 30
    with pytest.raises(InstanceError, match="range '2019-05-16..2019-05-14' ends before it starts"):
        parse_dates("2019-05-16..2019-05-14")
    with pytest.raises(InstanceError, match="expected YYYY-MM-DD or YYYYMMDD, got 'x'"):
        parse_dates("x..2019-05-14")
    one, _ = import_gtfs(MINI, HUBS, "2019-05-14..2019-05-15")
    two, _ = import_gtfs(MINI, HUBS, DATES)
    assert one.timetable == two.timetable


#: mini feed, worked out by hand (README of the fixture): last call at a hub at or after 21:00, first
#: call at a hub at or before 07:00, per service date
MINI_STABLING = {
    "2019-05-14": {"HAM": (1, 0), "FRA": (1, 0), "BER": (0, 1), "KOE": (0, 1)},  # T2, T6 end late; T4, T7 start early
    "2019-05-15": {"KOE": (1, 1), "FRA": (1, 0), "BER": (0, 1)},  # T3 ends late at KOE; T2 does not run
}


def test_stabling_counts_by_hand_and_reference():
    from tests.oracles.gtfs_ref import reference_stabling

    _, rep = import_gtfs(MINI, HUBS, DATES)
    got = {d: {h: (c["late_ends"], c["early_starts"]) for h, c in v.items() if c["late_ends"] or c["early_starts"]}
           for d, v in rep.stabling.items()}
    assert got == MINI_STABLING
    stop_hub = {s: v["hub"] for s, v in rep.stops.items()}
    assert reference_stabling(MINI, stop_hub, list(parse_dates(DATES))) == MINI_STABLING
    assert list(rep.stabling["2019-05-15"])[0] == "KOE"  # ordered by min(late, early)
    assert "overnight stabling 2019-05-14" in rep.summary() and rep.to_dict()["stabling"] == rep.stabling


def test_parameters_from_the_command_line_and_the_entry(tmp_path, capsys):
    out = tmp_path / "m.json"
    args = ["import-gtfs", str(MINI), "--hubs", HUBS, "--dates", "2019-05-14..2019-05-15", "--out", str(out), "-q",
            "--maintenance-rule", "interval", "--maintenance-stations", "HAM,KOE", "--l-max-km", "3000"]
    assert main(args) == 0
    want = Params(maintenance_rule="interval", maintenance_stations=("HAM", "KOE"), l_max_km=3000)
    assert load_instance(out).params == want
    assert main(["import-gtfs", str(MINI), "--dates", DATES, "--out", str(out), "--maintenance-station", "FRA", "-q"]) == 0
    assert load_instance(out).params == Params(maintenance_station="FRA")
    assert main(["import-gtfs", str(MINI), "--dates", DATES, "--out", str(tmp_path / "x.json"),
                 "--maintenance-stations", "HAM,XYZ"]) == 2
    assert "params.maintenance_stations: unknown station 'XYZ'" in capsys.readouterr().err
    assert not (tmp_path / "x.json").exists()
    inst, _ = import_gtfs_entry({"feed": "mini", "dates": "2019-05-14..2019-05-15", "maintenance_rule": "interval",
                                 "maintenance_stations": "HAM,KOE", "l_max_km": 3000}, base=FIX)
    assert inst.params == want
    with pytest.raises(InstanceError, match="gtfs.maintenance_rule: expected one of"):
        import_gtfs_entry({"feed": "mini", "dates": DATES, "maintenance_rule": "weekly"}, base=FIX)


#: the multi-day DB 2019 instances of the scale ladder (README "GTFS import"): days -> legs imported
LADDER = {3: 943, 4: 1273, 7: 2237}


@pytest.fixture(scope="module")
def real_week():
    if not (REAL / "stop_times.txt").is_file():
        pytest.skip(f"real DB 2019 GTFS feed not found at {REAL} (../shared/data is optional)")
    params = Params(maintenance_rule="interval", maintenance_stations=("HAM", "MUC"))
    return {n: import_gtfs(REAL, HUBS, f"2019-05-14..2019-05-{13 + n}", params=params) for n in (3,)}


@pytest.mark.realdata
def test_real_second_maintenance_station_and_three_days(real_week):
    inst, rep = real_week[3]
    # the hub where the most trains stand overnight on 2019-05-14: MUC (12 end there after 21:00, 18 start
    # before 07:00); HAM, the paper's station, has one and none
    first = next(iter(rep.stabling["2019-05-14"]))
    assert first == "MUC" and rep.stabling["2019-05-14"]["MUC"] == {"late_ends": 12, "early_starts": 18}
    assert rep.stabling["2019-05-14"]["HAM"] == {"late_ends": 1, "early_starts": 0}
    stop_hub = {s: v["hub"] for s, v in rep.stops.items()}
    from tests.oracles.gtfs_ref import reference_stabling

    ref = reference_stabling(REAL, stop_hub, list(parse_dates("2019-05-14..2019-05-16")))
    assert {d: {h: (c["late_ends"], c["early_starts"]) for h, c in v.items() if c["late_ends"] or c["early_starts"]}
            for d, v in rep.stabling.items()} == ref
    assert inst.timetable.n_trips == LADDER[3] and unserviceable_trips(inst) == []


@pytest.mark.realdata
@pytest.mark.slow
@pytest.mark.parametrize("days", sorted(LADDER))
def test_slow_real_ladder_instances(days):
    """Each multi-day instance imports, every trip is serviceable, and sampled cycles of both modes validate."""
    import numpy as np

    from rsbench.formulations.enumerate import enumerate_cycles
    from rsbench.formulations.validate import validate

    if not (REAL / "stop_times.txt").is_file():
        pytest.skip(f"real DB 2019 GTFS feed not found at {REAL}")
    params = Params(maintenance_rule="interval", maintenance_stations=("HAM", "MUC"))
    inst, rep = import_gtfs(REAL, HUBS, f"2019-05-14..2019-05-{13 + days}", params=params)
    assert inst.timetable.n_trips == LADDER[days] and unserviceable_trips(inst) == []
    tt = inst.timetable
    rng = np.random.default_rng(days)
    several = 0
    for mode, size in ((1, 60), (2, 12)):
        sub = tt.subset(np.sort(rng.choice(tt.n_trips, size=size, replace=False)))
        pool = enumerate_cycles(sub, params, mode, max_cycles=2_000_000)
        assert len(pool) > 0
        take = rng.choice(len(pool), size=min(len(pool), 3000), replace=False)
        assert validate(pool.to_plan(take), tt, params).cycle_errors == {}
        several += sum(len(pool.stops_of(int(i))) > 1 for i in take)
    assert several > 0
