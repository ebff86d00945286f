"""Tests of the plan validator (formulations/validate.py): one hand-made plan per rule."""

import numpy as np
import pytest

from rsbench.formulations.plan import Cycle, EmptyLeg, Plan
from rsbench.formulations.validate import ValidationReport, validate
from rsbench.instances.checks import cycle_feasible
from rsbench.instances.errors import InstanceError
from rsbench.instances.model import Network, Params, Timetable, Trip

E = EmptyLeg

# A, B, H (maintenance); one day, P = 1440, M = 120
NET = Network(
    ("A", "B", "H"),
    [[0, 100, 200], [100, 0, 150], [200, 150, 0]],
    [[0, 60, 120], [60, 0, 90], [120, 90, 0]],
)
TRIPS = [
    Trip("t1", "A", "B", 300, 360, 100),
    Trip("t2", "B", "H", 400, 490, 150),
    Trip("t3", "H", "A", 700, 820, 200),
    Trip("t4", "A", "B", 900, 960, 100),
    Trip("t5", "B", "A", 1000, 1060, 100),
    Trip("t6", "B", "A", 350, 410, 100),   # departs before t1 arrives
    Trip("t7", "B", "A", 370, 430, 100),   # 10 min after t1 arrives
    Trip("t8", "H", "A", 550, 670, 200),   # 60 min after t2 arrives at H
    Trip("t9", "A", "H", 1250, 1370, 200),  # arrives 70 min before the end
    Trip("t10", "H", "A", 420, 540, 200),
    Trip("t11", "A", "B", 650, 710, 100),
]
TT = Timetable.from_trips(NET, TRIPS, days=1)
PARAMS = Params(maintenance_station="H")


def check(cycles, params=PARAMS, tt=TT) -> ValidationReport:
    return validate(Plan(tuple(cycles)), tt, params)


VALID = {
    "maintenance between trips": Cycle("A", ("t1", "t2", "t3"), 2),
    "empty legs around maintenance": Cycle("A", ("t4", E("B", "H"), E("H", "A")), 2),
    "empty leg then maintenance then trip": Cycle("A", ("t1", E("B", "H"), "t3"), 2),
    "maintenance then empty leg": Cycle("A", ("t1", "t2", E("H", "A"), "t4", E("B", "A")), 2),
    "maintenance at start": Cycle("H", ("t3", "t9"), 0),
    "start at H with empty leg": Cycle("H", (E("H", "A"), "t1", "t2"), 0),
    "maintenance at end": Cycle("H", ("t3", E("A", "H")), 2),
}


@pytest.mark.parametrize("name", list(VALID))
def test_valid_cycles(name):
    r = check([VALID[name]])
    assert r.valid, r.violations
    assert r.violations == [] and r.cycle_errors == {}


def test_metrics():
    r = check([VALID["maintenance between trips"], VALID["empty legs around maintenance"]])
    assert r.valid and not r.complete
    assert r.full_km == 100 + 150 + 200 + 100
    assert r.empty_km == 150 + 200
    assert r.trains == 2
    assert r.weight == 2 * r.full_km - r.empty_km
    assert set(r.missing_trips) == {"t5", "t6", "t7", "t8", "t9", "t10", "t11"}


def test_complete():
    tt = TT.subset([0, 1, 2])
    r = validate(Plan((Cycle("A", ("t1", "t2", "t3"), 2),)), tt, PARAMS)
    assert r.valid and r.complete and r.missing_trips == ()
    r = validate(Plan(()), tt, PARAMS)
    assert r.valid and not r.complete and r.missing_trips == ("t1", "t2", "t3")


# (cycles, params, substrings that must each appear in one violation, cycle index)
INVALID = {
    "unknown start": ([Cycle("X", ("t1", "t2", "t3"), 2)], PARAMS, ["start: unknown station 'X'"]),
    "no legs": ([Cycle("A", (), 0)], PARAMS, ["no legs"]),
    "only empty legs": ([Cycle("H", (E("H", "A"), ), 0)], PARAMS, ["only empty legs"]),
    "maintenance stop out of range": ([Cycle("A", ("t1", "t2", "t3"), 4)], PARAMS, ["maintenance_stop 4 out of range; expected a stop index 0..3"]),
    "chaining": ([Cycle("A", ("t1", "t3", "t4"), 0)], PARAMS, ["leg 1 (trip 't3'): departs from 'H', expected 'B' (where leg 0 arrives)"]),
    "wrong first station": ([Cycle("B", ("t1", "t2", "t3"), 2)], PARAMS, ["leg 0 (trip 't1'): departs from 'A', expected 'B' (the start station)"]),
    "no return": ([Cycle("A", ("t1", "t2"), 2)], PARAMS, ["stop 2 (end): the last leg arrives at 'H', expected the start station 'A'"]),
    "negative stop": ([Cycle("A", ("t1", "t6"), 0)], PARAMS, ["leg 1 (trip 't6'): stop 1 lasts -10 min", "expected >= 0"]),
    "turnaround": ([Cycle("A", ("t1", "t7"), 2)], Params(maintenance_station="H", min_turnaround=30), ["turnaround at stop 1 is 10 min; expected >= min_turnaround 30"]),
    "maintenance wrong station": ([Cycle("A", ("t1", "t2", "t3"), 1)], PARAMS, ["stop 1: maintenance at 'B', expected the maintenance station 'H'"]),
    "maintenance too short": ([Cycle("A", ("t1", "t2", "t8"), 2)], PARAMS, ["leg 2 (trip 't8'): maintenance at stop 2 lasts 60 min; expected >= 120"]),
    "end maintenance too short": ([Cycle("H", ("t3", "t9"), 2)], PARAMS, ["maintenance at stop 2 (end) lasts 70 min (from 1370 to 1440); expected >= 120"]),
    "end maintenance wrong station": ([Cycle("A", ("t1", "t2", "t3"), 3)], PARAMS, ["stop 3 (end): maintenance at 'A'"]),
    "after the period": ([Cycle("A", ("t9", E("H", "A")), 1)], PARAMS, ["the last leg arrives at 1610, after the end of the period; expected <= 1440"]),
    "l_max": ([Cycle("A", ("t1", "t2", "t3"), 2)], Params(maintenance_station="H", l_max_km=300), ["distance 450 km (full 450 + empty 0); expected <= l_max_km 300"]),
    "empty at stop 0 without maintenance": ([Cycle("H", (E("H", "A"), "t1", "t2"), 3)], PARAMS, ["leg 0 (empty H->A): not allowed here; at stop 0"]),
    "empty after empty": ([Cycle("A", ("t1", E("B", "H"), E("H", "A")), 0)], PARAMS, ["leg 2 (empty H->A): not allowed here; an empty leg may only follow"]),
    "empty same station": ([Cycle("A", ("t1", E("B", "B"), "t5"), 0)], PARAMS, ["leg 1 (empty B->B): origin equals destination"]),
    "empty unknown station": ([Cycle("A", ("t1", E("B", "Z")), 0)], PARAMS, ["leg 1 (empty B->Z): unknown station 'Z'"]),
    "empty wrong origin": ([Cycle("A", ("t1", E("A", "H"), "t3"), 2)], PARAMS, ["leg 1 (empty A->H): departs from 'A', expected 'B'"]),
    "unknown trip": ([Cycle("A", ("t1", "zz", "t3"), 2)], PARAMS, ["leg 1 (trip 'zz'): unknown trip id"]),
    "empty leg arrives after next departure": ([Cycle("A", ("t1", E("B", "H"), "t10"), 2)], PARAMS, ["leg 2 (trip 't10'): stop 2 lasts -30 min"]),
    "maintenance delays the empty leg": ([Cycle("A", ("t1", "t2", E("H", "A"), "t11", E("B", "A")), 2)], PARAMS, ["leg 3 (trip 't11'): stop 3 lasts -80 min (released at 730, trip departs at 650)"]),
}


@pytest.mark.parametrize("name", list(INVALID))
def test_invalid_cycles(name):
    cycles, params, expected = INVALID[name]
    r = check(cycles, params)
    assert not r.valid and not r.complete
    for text in expected:
        assert any(text in v for v in r.violations), (text, r.violations)
    assert all(v.startswith("cycle 0") for v in r.violations)
    assert r.cycle_errors[0] == r.violations


def test_unknown_trip_is_listed():
    r = check([Cycle("A", ("t1", "zz", "t3"), 2)])
    assert r.unknown_trips == ("zz",)


def test_duplicates_across_and_within_cycles():
    r = check([VALID["maintenance between trips"], Cycle("A", ("t1", "t2", "t3"), 2), Cycle("A", ("t4", "t5", "t4"), 0)])
    assert not r.valid
    assert set(r.duplicate_trips) == {"t1", "t2", "t3", "t4"}
    assert "trip 't1': in 2 places (cycles 0, 1); expected at most one" in r.violations
    assert "trip 't4': in 2 places (cycles 2, 2); expected at most one" in r.violations


def test_every_violation_is_reported():
    """Several broken cycles: each one's errors are reported, not only the first."""
    cycles = [INVALID[n][0][0] for n in ("chaining", "no return", "negative stop", "unknown trip")]
    r = check(cycles)
    assert sorted(r.cycle_errors) == [0, 1, 2, 3]
    assert len(r.violations) >= 4
    # one cycle with three independent problems
    r = check([Cycle("B", ("t1", "t6", E("A", "A")), 5)], Params(maintenance_station="H", l_max_km=100))
    texts = " | ".join(r.violations)
    for part in ("departs from 'A', expected 'B'", "stop 1 lasts -10", "origin equals destination",
                 "maintenance_stop 5 out of range", "distance 200 km"):
        assert part in texts, (part, texts)


def test_unknown_maintenance_station_is_bad_input():
    with pytest.raises(InstanceError, match="maintenance_station"):
        check([VALID["maintenance at start"]], Params(maintenance_station="ZZZ"))


def test_report_json():
    r = check([Cycle("A", ("t1", "zz", "t3"), 2)])
    obj = r.to_json()
    assert obj["valid"] is False and obj["unknown_trips"] == ["zz"] and "0" in obj["cycle_errors"]


def _random_cycle(rng, inst):
    tt = inst.timetable
    k = tt.network.n_stations
    legs, codes = [], []
    start = int(rng.integers(k))
    cur, t = start, 0
    for _ in range(int(rng.integers(1, 6))):
        if rng.random() < 0.3:
            b = int(rng.integers(k))
            legs.append(("E", cur, b))
            t += int(tt.network.minutes[cur, b]) + (120 if rng.random() < 0.5 else 0)
            cur = b
        else:
            later = (tt.origin == cur) & (tt.departure >= t)
            cands = np.flatnonzero(later) if rng.random() < 0.9 else np.arange(tt.n_trips)
            if cands.size == 0:
                break
            i = int(rng.choice(cands[: 3]))
            legs.append(("T", i))
            cur, t = int(tt.destination[i]), int(tt.arrival[i])
    if rng.random() < 0.5 and cur != start:
        legs.append(("E", cur, start))
    return start, legs, int(rng.integers(0, len(legs) + 2))


def test_agrees_with_the_independent_feasibility_check():
    """validate() and instances.checks.cycle_feasible are written apart; they must agree."""
    from rsbench.instances.generator import generate_sized

    rng = np.random.default_rng(0)
    n_valid = 0
    for seed in range(6):
        inst = generate_sized(12, 3, seed=seed, days=1)
        inst = inst.replace(params=inst.params.replace(l_max_km=int(rng.integers(600, 3000)), min_turnaround=int(rng.integers(0, 30))))
        tt, codes = inst.timetable, inst.network.codes
        for _ in range(400):
            start, legs, m = _random_cycle(rng, inst)
            if not legs:
                continue
            plan_legs = tuple(tt.ids[x[1]] if x[0] == "T" else E(codes[x[1]], codes[x[2]]) for x in legs)
            r = validate(Plan((Cycle(codes[start], plan_legs, m),)), tt, inst.params)
            ok = cycle_feasible(inst, start, legs, m)
            dup = len({x for x in plan_legs if isinstance(x, str)}) < sum(isinstance(x, str) for x in plan_legs)
            assert r.valid == (ok and not dup), (start, legs, m, r.violations)
            n_valid += r.valid
    assert n_valid > 20  # the comparison must exercise feasible cycles too


def test_every_enumerated_cycle_is_valid():
    enum = pytest.importorskip("rsbench.formulations.enumerate")
    from rsbench.instances.generator import generate_sized

    for mode in (1, 2):
        inst = generate_sized(14, 4, seed=3, days=1)
        pool = enum.enumerate_cycles(inst.timetable, inst.params, mode=mode)
        assert pool.n_cycles > 0
        for i in range(pool.n_cycles):
            r = validate(pool.to_plan([i]), inst.timetable, inst.params)
            assert r.valid, r.violations
            assert r.weight == int(pool.weight[i])


from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(4, 12), k=st.integers(2, 4), days=st.integers(1, 2),
       lmax=st.integers(500, 4000), tau=st.integers(0, 40), mm=st.sampled_from([60, 120, 300]))
def test_property_enumerated_cycles_validate_and_mutations_agree(seed, n, k, days, lmax, tau, mm):
    """Every enumerated mode-2 cycle validates; a cycle with a leg dropped is judged
    exactly as the independent checks.cycle_feasible judges it."""
    enum = pytest.importorskip("rsbench.formulations.enumerate")
    from rsbench.formulations.pool import decode_empty
    from rsbench.instances.generator import generate_sized

    if n % 2 and k == 2:
        n += 1
    inst = generate_sized(n, k, seed=seed, days=days)
    inst = inst.replace(params=inst.params.replace(l_max_km=lmax, min_turnaround=tau, maintenance_minutes=mm))
    tt, codes = inst.timetable, inst.network.codes
    pool = enum.enumerate_cycles(tt, inst.params, mode=2, max_cycles=20_000)
    for i in range(min(pool.n_cycles, 300)):
        cyc = pool.cycle(i)
        r = validate(Plan((cyc,)), tt, inst.params)
        assert r.valid, r.violations
        assert r.full_km == int(pool.full_km[i]) and r.empty_km == int(pool.empty_km[i])
        legs = [("T", int(c)) if c >= 0 else ("E", *decode_empty(int(c), k)) for c in pool.legs_of(i)]
        if len(legs) > 1:
            j = i % len(legs)
            cut = legs[:j] + legs[j + 1:]
            plan_legs = tuple(tt.ids[x[1]] if x[0] == "T" else E(codes[x[1]], codes[x[2]]) for x in cut)
            for m in range(len(cut) + 1):
                ok = cycle_feasible(inst, int(pool.start[i]), cut, m)
                assert validate(Plan((Cycle(codes[int(pool.start[i])], plan_legs, m),)), tt, inst.params).valid == ok


# --- the rule "interval" and several maintenance stations -------------------------------------

INTERVAL = Params(maintenance_station="H", maintenance_rule="interval", l_max_km=300)
TWO = Params(maintenance_stations=("H", "B"))

VALID_RULES = {
    # t1 A->B 100, t2 B->H 150, t3 H->A 200: 450 km; stops 1 (B) and 2 (H) split them 100 | 150 | 200
    "interval, two stops": (Cycle("A", ("t1", "t2", "t3"), maintenance_stops=(1, 2)),
                            INTERVAL.replace(maintenance_stations=("H", "B"), maintenance_minutes=30)),
    "interval, one stop within l_max": (Cycle("A", ("t1", "t2", "t3"), 2), INTERVAL.replace(l_max_km=450)),
    # 400 km from stop 0 to stop 2, none from the end of the period around to its start
    "interval, stops at the start and the end": (Cycle("H", ("t3", E("A", "H")), maintenance_stops=(0, 2)), INTERVAL.replace(l_max_km=400)),
    "once, maintenance at the second station": (Cycle("A", ("t1", "t5"), 1), TWO),
    "interval, empty leg after the second station": (Cycle("A", ("t1", E("B", "A")), maintenance_stops=(1,)), TWO.replace(maintenance_rule="interval")),
}


@pytest.mark.parametrize("name", list(VALID_RULES))
def test_valid_cycles_under_the_rules(name):
    cycle, params = VALID_RULES[name]
    r = check([cycle], params)
    assert r.valid, r.violations


INVALID_RULES = {
    "interval, a stretch too long": (
        [Cycle("A", ("t1", "t2", "t3"), maintenance_stops=(1, 2))],
        INTERVAL.replace(maintenance_stations=("H", "B"), maintenance_minutes=30, l_max_km=190),
        ["cycle 0: 300 km from the maintenance at stop 2 to the end of the period and from its start to the maintenance at stop 1 (the plan repeats); expected <= l_max_km 190"],
    ),
    "interval, between two stops": (
        [Cycle("H", ("t3", "t4", "t5", E("A", "H")), maintenance_stops=(0, 4))], INTERVAL.replace(l_max_km=350),
        ["cycle 0: 600 km from the maintenance at stop 0 to the one at stop 4; expected <= l_max_km 350"],
    ),
    "interval, one stop and too far": (
        [Cycle("A", ("t1", "t2", "t3"), 2)], INTERVAL,
        ["distance 450 km (full 450 + empty 0, with one maintenance stop); expected <= l_max_km 300"],
    ),
    "once, two stops": (
        [Cycle("A", ("t1", "t2", "t3"), maintenance_stops=(1, 2))], TWO,
        ["cycle 0: 2 maintenance stops [1, 2]; expected one under the rule 'once'"],
    ),
    "stops not ascending": (
        [Cycle("A", ("t1", "t2", "t3"), maintenance_stops=(2, 1))], INTERVAL,
        ["maintenance_stops [2, 1]: expected ascending stop indices without repeats"],
    ),
    "a stop out of range": (
        [Cycle("A", ("t1", "t2", "t3"), maintenance_stops=(2, 7))], INTERVAL,
        ["maintenance_stops [2, 7]: 7 out of range; expected stop indices 0..3"],
    ),
    "maintenance away from every station": (
        [Cycle("A", ("t1", "t2", "t3"), 3)], TWO,
        ["stop 3 (end): maintenance at 'A', expected a maintenance station (H, B)"],
    ),
    "interval, second stop too short": (
        [Cycle("A", ("t1", "t2", "t8"), maintenance_stops=(1, 2))], INTERVAL.replace(maintenance_stations=("H", "B"), l_max_km=1000),
        ["leg 2 (trip 't8'): maintenance at stop 2 lasts 60 min; expected >= 120"],
    ),
}


@pytest.mark.parametrize("name", list(INVALID_RULES))
def test_invalid_cycles_under_the_rules(name):
    cycles, params, expected = INVALID_RULES[name]
    r = check(cycles, params)
    assert not r.valid
    for text in expected:
        assert any(text in v for v in r.violations), (text, r.violations)


def test_unknown_second_maintenance_station_is_bad_input():
    with pytest.raises(InstanceError, match="params.maintenance_stations: unknown station 'ZZ'"):
        check([VALID["maintenance at start"]], Params(maintenance_stations=("H", "ZZ")))


def _random_stops(rng, n_legs, interval):
    if not interval or rng.random() < 0.3:
        return int(rng.integers(0, n_legs + 2))
    k = int(rng.integers(1, n_legs + 2))
    return tuple(sorted(rng.choice(n_legs + 1, size=min(k, n_legs + 1), replace=False).tolist()))


@pytest.mark.parametrize("rule", ["once", "interval"])
def test_rules_agree_with_the_independent_checks(rule):
    """validate(), checks.cycle_feasible, and the oracles' check_cycle and brute_cycles.feasible, four
    readings of the same rules, on random cycles with random stops and one to three maintenance stations."""
    from rsbench.formulations.pool import encode_empty
    from rsbench.instances.generator import generate_sized
    from rsbench.instances.model import Instance
    from tests.oracles import brute_cycles
    from tests.oracles.brute import check_cycle

    rng = np.random.default_rng(1 if rule == "once" else 2)
    n_valid = n_multi = 0
    for seed in range(6):
        inst = generate_sized(12, 3, seed=seed, days=2)
        codes = inst.network.codes
        stations = tuple(rng.choice(codes, size=1 + seed % 3, replace=False).tolist())
        params = inst.params.replace(l_max_km=int(rng.integers(400, 2500)), min_turnaround=int(rng.integers(0, 30)),
                                     maintenance_stations=stations, maintenance_rule=rule)
        inst = Instance(inst.name, inst.timetable, params)
        tt = inst.timetable
        for _ in range(300):
            start, legs, _m = _random_cycle(rng, inst)
            if not legs:
                continue
            m = _random_stops(rng, len(legs), rule == "interval")
            plan_legs = tuple(tt.ids[x[1]] if x[0] == "T" else E(codes[x[1]], codes[x[2]]) for x in legs)
            codes_ = [x[1] if x[0] == "T" else encode_empty(x[1], x[2], 3) for x in legs]
            stops = m if isinstance(m, tuple) else (m,)
            r = validate(Plan((Cycle(codes[start], plan_legs, maintenance_stops=stops),)), tt, params)
            dup = len({x for x in plan_legs if isinstance(x, str)}) < sum(isinstance(x, str) for x in plan_legs)
            ok = cycle_feasible(inst, start, legs, stops)
            assert r.valid == (ok and not dup), (start, legs, stops, r.violations)
            if not dup:
                assert (not check_cycle(tt, params, start, codes_, stops)) == ok, (start, legs, stops)
                assert brute_cycles.feasible(inst, start, codes_, stops) == ok, (start, legs, stops)
            n_valid += r.valid
            n_multi += r.valid and len(stops) > 1
    assert n_valid > 20
    assert rule == "once" or n_multi > 5
