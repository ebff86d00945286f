"""Cycle enumeration: exact against brute force and the DFS reference, budgets, properties."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rsbench.formulations.enumerate import EnumerationBudgetError, enumerate_cycles
from rsbench.formulations.plan import Cycle, EmptyLeg, Plan
from rsbench.formulations.validate import validate
from rsbench.instances.model import Network, Params, Timetable, Trip
from tests.oracles.brute import brute_enumerate, check_cycle, random_timetable
from tests.oracles.dfs import dfs_enumerate


def as_dict(pool):
    """``{(start, legs): m}`` of a pool, asserting that no key repeats."""
    out = {pool.key(i): int(pool.maint_stop[i]) for i in range(len(pool))}
    assert len(out) == len(pool), "a cycle was emitted twice"
    return out


# --- hand-made cases -------------------------------------------------------------------

NET = Network(("A", "B", "H"), [[0, 100, 200], [100, 0, 150], [200, 150, 0]], [[0, 60, 120], [60, 0, 90], [120, 90, 0]])


def tt_of(*trips, days=1):
    return Timetable.from_trips(NET, [Trip(f"t{i}", *t) for i, t in enumerate(trips)], days=days)


def cycles_of(tt, params, mode=1):
    pool = enumerate_cycles(tt, params, mode)
    return {pool.cycle(i) for i in range(len(pool))}


def test_start_maintenance_and_non_maximal_cycles():
    # H -> A -> H -> A -> H: the 2-trip prefixes are cycles too (not only maximal ones)
    tt = tt_of(("H", "A", 200, 320, 200), ("A", "H", 400, 520, 200), ("H", "A", 600, 720, 200), ("A", "H", 800, 920, 200))
    got = cycles_of(tt, Params(maintenance_station="H", l_max_km=10_000))
    assert got == {
        Cycle("H", ("t0", "t1"), 0),
        Cycle("H", ("t0", "t1", "t2", "t3"), 0),
        Cycle("H", ("t2", "t3"), 0),
        Cycle("H", ("t0", "t3"), 0),  # waits at A from 320 to 800
    }


def test_maintenance_in_the_final_stop_needs_M_minutes():
    P = 1440
    for arrival, expected in ((P - 120, {Cycle("H", ("t0", "t1"), 2)}), (P - 119, set())):
        tt = tt_of(("H", "A", 0, 60, 200), ("A", "H", arrival - 120, arrival, 200))
        assert cycles_of(tt, Params(maintenance_station="H")) == expected


def test_smallest_feasible_stop_is_reported():
    # A -> H -> A -> H -> A: maintenance possible at stop 1 only if the wait is long enough
    trips = [("A", "H", 0, 120, 200), ("H", "A", 200, 320, 200), ("A", "H", 400, 520, 200), ("H", "A", 700, 820, 200)]
    got = cycles_of(tt_of(*trips), Params(maintenance_station="H", maintenance_minutes=100, l_max_km=10_000))
    assert Cycle("A", ("t0", "t1", "t2", "t3"), 3) in got  # stop 1 lasts 80 < 100, stop 3 lasts 180
    got = cycles_of(tt_of(*trips), Params(maintenance_station="H", maintenance_minutes=80, l_max_km=10_000))
    assert Cycle("A", ("t0", "t1", "t2", "t3"), 1) in got


def test_turnaround_applies_between_scheduled_legs_only():
    tt = tt_of(("H", "A", 100, 160, 200), ("A", "H", 170, 230, 200))
    assert cycles_of(tt, Params(maintenance_station="H", maintenance_minutes=100, min_turnaround=10)) == {
        Cycle("H", ("t0", "t1"), 0)
    }
    assert cycles_of(tt, Params(maintenance_station="H", maintenance_minutes=100, min_turnaround=11)) == set()
    # no turnaround at stop 0 (maintenance 0..100, departure at 100 although turnaround is 150)
    # nor at the final stop (arrival 1390, 50 minutes before the end)
    tt0 = tt_of(("H", "A", 100, 160, 200), ("A", "H", 1330, 1390, 200))
    assert cycles_of(tt0, Params(maintenance_station="H", maintenance_minutes=100, min_turnaround=150)) == {
        Cycle("H", ("t0", "t1"), 0)
    }


def test_l_max_binds():
    tt = tt_of(("H", "A", 200, 320, 200), ("A", "H", 400, 520, 200))
    assert len(cycles_of(tt, Params(maintenance_station="H", l_max_km=400))) == 1
    assert len(cycles_of(tt, Params(maintenance_station="H", l_max_km=399))) == 0


def test_mode2_empty_leg_at_stop_0_after_start_maintenance():
    tt = tt_of(("A", "H", 500, 620, 200))
    params = Params(maintenance_station="H", maintenance_minutes=120)
    assert cycles_of(tt, params, 1) == set()
    # H: maintenance 0..120, empty H->A 120..240, trip A->H
    assert cycles_of(tt, params, 2) == {
        Cycle("H", (EmptyLeg("H", "A"), "t0"), 0),
        Cycle("A", ("t0", EmptyLeg("H", "A")), 1),  # maintenance at H after the trip, then home empty
    }
    # too late for the empty leg after maintenance at the start
    late = params.replace(maintenance_minutes=400)
    assert Cycle("H", (EmptyLeg("H", "A"), "t0"), 0) not in cycles_of(tt, late, 2)


def test_mode2_empty_maintenance_empty():
    # A -> B scheduled, empty B -> H, maintenance at H, empty H -> A
    tt = tt_of(("A", "B", 100, 160, 100))
    got = cycles_of(tt, Params(maintenance_station="H", maintenance_minutes=120), 2)
    # t0 then B -> A empty never passes H; H at start: the empty leg after maintenance arrives too late
    assert got == {Cycle("A", ("t0", EmptyLeg("B", "H"), EmptyLeg("H", "A")), 2)}


def test_pool_fields_are_consistent():
    for mode in (1, 2):
        tt, params = random_timetable(7, 20 if mode == 1 else 10, 3)
        pool = enumerate_cycles(tt, params, mode)
        assert len(pool) > 0
        km = tt.network.km
        K = tt.network.n_stations
        for i in range(len(pool)):
            legs = pool.legs_of(i)
            trips = legs[legs >= 0]
            assert np.array_equal(pool.trips_of(i), trips)
            assert pool.n_full[i] == len(trips)
            assert pool.full_km[i] == int(tt.km[trips].sum())
            empty = [(-1 - int(c)) for c in legs if c < 0]
            assert pool.empty_km[i] == sum(int(km[v // K, v % K]) for v in empty)
            assert pool.weight[i] == 2 * pool.full_km[i] - pool.empty_km[i]
            assert not check_cycle(tt, params, int(pool.start[i]), [int(c) for c in legs], int(pool.maint_stop[i]))


# --- exactness: enumerator == DFS reference == brute force ------------------------------


@lru_cache(maxsize=None)
def brute_case(seed: int, n: int, k: int, mode: int):
    tt, params = random_timetable(seed, n, k)
    return tt, params, brute_enumerate(tt, params, mode)


def mode1_case(seed):
    n, k = (4, 2) if seed % 3 == 0 else (5, 3)
    return brute_case(seed, n, k, 1)


def mode2_case(seed):
    return brute_case(100 + seed, 2 if seed % 2 else 3, 3, 2)


@pytest.mark.parametrize("seed", range(24))
def test_mode1_equals_brute_force_and_dfs(seed):
    tt, params, brute = mode1_case(seed)
    assert as_dict(enumerate_cycles(tt, params, 1)) == brute
    assert dfs_enumerate(tt, params, 1) == brute


@pytest.mark.parametrize("seed", range(8))
def test_mode2_equals_brute_force_and_dfs(seed):
    tt, params, brute = mode2_case(seed)
    assert as_dict(enumerate_cycles(tt, params, 2)) == brute
    assert dfs_enumerate(tt, params, 2) == brute


def test_brute_force_cases_are_not_trivial():
    """The random tiny cases above do contain cycles, with and without empty legs."""
    m1 = [mode1_case(s)[2] for s in range(24)]
    m2 = [mode2_case(s)[2] for s in range(8)]
    assert sum(len(m) for m in m1) >= 20 and sum(bool(m) for m in m1) >= 10
    assert sum(len(m) for m in m2) >= 20
    assert any(any(c < 0 for c in legs) for m in m2 for (_, legs) in m)
    assert any(any(mm > 0 for mm in m.values()) for m in m1)  # maintenance not only at stop 0


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("mode", [1, 2])
def test_equals_dfs_on_larger_random_timetables(seed, mode):
    n = 16 if mode == 1 else 9
    tt, params = random_timetable(1000 + seed, n, 3 + seed % 3)
    got = as_dict(enumerate_cycles(tt, params, mode))
    assert got == dfs_enumerate(tt, params, mode)


def test_equals_dfs_on_generated_instances():
    from rsbench.instances.generator import generate_sized

    inst = generate_sized(40, 4, seed=3)
    for mode in (1, 2):
        got = as_dict(enumerate_cycles(inst.timetable, inst.params, mode))
        assert len(got) > 0
        assert got == dfs_enumerate(inst.timetable, inst.params, mode)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(40))
def test_slow_brute_force_sweep_mode1(seed):
    tt, params = random_timetable(5000 + seed, 6 + (seed % 4 == 0), 3 + seed % 2)
    assert as_dict(enumerate_cycles(tt, params, 1)) == brute_enumerate(tt, params, 1)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(40))
def test_slow_brute_force_sweep_mode2(seed):
    tt, params = random_timetable(6000 + seed, 3 + (seed % 8 == 0), 3)
    assert as_dict(enumerate_cycles(tt, params, 2)) == brute_enumerate(tt, params, 2)


@pytest.mark.slow
def test_slow_paper_190_mode1_equals_dfs():
    from rsbench.instances.generator import generate

    inst = generate("paper-190", seed=0)
    got = as_dict(enumerate_cycles(inst.timetable, inst.params, 1))
    assert got == dfs_enumerate(inst.timetable, inst.params, 1)


# --- the validator agrees, and the reported stop is the smallest -------------------------


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("mode", [1, 2])
def test_every_cycle_is_valid_and_m_is_smallest(mode, seed):
    tt, params = random_timetable(seed, 20 if mode == 1 else 10, 3)
    pool = enumerate_cycles(tt, params, mode)
    assert len(pool) > 0
    report = validate(pool.to_plan(range(len(pool))), tt, params)
    assert report.cycle_errors == {}
    for i in range(len(pool)):
        c = pool.cycle(i)
        for m in range(c.maintenance_stop):
            r = validate(Plan((Cycle(c.start, c.legs, m),)), tt, params)
            assert not r.valid, f"cycle {i}: stop {m} is feasible too, smaller than {c.maintenance_stop}"


@pytest.mark.parametrize("seed", range(3))
def test_brute_force_checker_agrees_with_the_validator(seed):
    """The oracle's checker and the validator are independent readings of the same rules."""
    import itertools

    tt, params = random_timetable(300 + seed, 4, 3)
    K = tt.network.n_stations
    codes = tt.network.codes
    empties = [-1 - (a * K + b) for a in range(K) for b in range(K) if a != b]
    accepted = 0
    for r in range(1, 4):
        for legs in itertools.product(list(range(tt.n_trips)) + empties[:4], repeat=r):
            for start in range(K):
                for m in range(r + 1):
                    ok = not check_cycle(tt, params, start, list(legs), m)
                    plan_legs = tuple(
                        tt.ids[c] if c >= 0 else EmptyLeg(codes[(-1 - c) // K], codes[(-1 - c) % K]) for c in legs
                    )
                    report = validate(Plan((Cycle(codes[start], plan_legs, m),)), tt, params)
                    assert ok == (report.cycle_errors == {}), (start, legs, m, report.violations)
                    accepted += ok
    assert accepted > 0


# --- properties (hypothesis) ---------------------------------------------------------------

_settings = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_settings
@given(
    seed=st.integers(0, 10_000),
    mode=st.sampled_from([1, 2]),
    perm_seed=st.integers(0, 10_000),
)
def test_reordering_and_renaming_trips_changes_nothing(seed, mode, perm_seed):
    tt, params = random_timetable(seed, 12 if mode == 1 else 7, 3)
    rng = np.random.default_rng(perm_seed)
    perm = rng.permutation(tt.n_trips)
    new_ids = tuple(f"x{rng.integers(10**6)}-{j}" for j in range(tt.n_trips))
    tt2 = Timetable(
        tt.network, new_ids, tt.origin[perm], tt.destination[perm], tt.departure[perm], tt.arrival[perm], tt.km[perm], tt.days
    )
    rename = {tt.ids[perm[j]]: new_ids[j] for j in range(tt.n_trips)}

    def canon(pool, mapping):
        return {
            (c.start, tuple(mapping.get(leg, leg) if isinstance(leg, str) else leg for leg in c.legs), c.maintenance_stop)
            for c in (pool.cycle(i) for i in range(len(pool)))
        }

    p1, p2 = enumerate_cycles(tt, params, mode), enumerate_cycles(tt2, params, mode)
    assert len(p1) == len(p2)
    assert canon(p1, rename) == canon(p2, {})


@_settings
@given(seed=st.integers(0, 10_000), mode=st.sampled_from([1, 2]))
def test_every_enumerated_cycle_passes_the_validator(seed, mode):
    tt, params = random_timetable(seed, 12 if mode == 1 else 7, 4)
    pool = enumerate_cycles(tt, params, mode)
    report = validate(pool.to_plan(range(len(pool))), tt, params)
    assert report.cycle_errors == {}


# --- budgets, progress, bad input -------------------------------------------------------------


def test_cycle_budget():
    from rsbench.instances.generator import generate_sized

    inst = generate_sized(40, 4, seed=3)
    tt, params = inst.timetable, inst.params
    n = len(enumerate_cycles(tt, params, 1))
    assert n > 5
    assert len(enumerate_cycles(tt, params, 1, max_cycles=n)) == n
    with pytest.raises(EnumerationBudgetError, match=rf"budget of 5 cycles exceeded after 6 cycles found") as exc:
        enumerate_cycles(tt, params, 1, max_cycles=5)
    assert exc.value.found == 6


def test_time_budget():
    from rsbench.instances.generator import generate_sized

    inst = generate_sized(40, 4, seed=3)
    with pytest.raises(EnumerationBudgetError, match=r"budget of 1e-09 s exceeded after \d+ cycles found") as exc:
        enumerate_cycles(inst.timetable, inst.params, 2, max_seconds=1e-9)
    assert exc.value.found < len(enumerate_cycles(inst.timetable, inst.params, 2))


def test_progress_bar_goes_to_stderr(capsys):
    tt, params = random_timetable(7, 10, 3)
    enumerate_cycles(tt, params, 2, progress=True)
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "cycles (mode 2)" in captured.err


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"mode": 0}, "mode: expected 1 or 2"),
        ({"mode": True}, "mode: expected 1 or 2"),
        ({"max_cycles": 0}, "max_cycles: expected a positive whole number"),
        ({"max_cycles": 2.5}, "max_cycles: expected a positive whole number"),
        ({"max_seconds": -1}, "max_seconds: expected a positive number"),
        ({"max_seconds": float("inf")}, "max_seconds: expected a finite number"),
    ],
)
def test_bad_arguments(kwargs, message):
    tt, params = random_timetable(1, 4, 3)
    with pytest.raises(ValueError, match=message):
        enumerate_cycles(tt, params, **kwargs)


def test_unknown_maintenance_station():
    tt, _ = random_timetable(1, 4, 3)
    with pytest.raises(ValueError, match="params.maintenance_station: unknown station 'XX'"):
        enumerate_cycles(tt, Params(maintenance_station="XX"))


# --- rsbench cycles ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def instance_file(tmp_path_factory):
    from rsbench.instances.generator import generate_sized
    from rsbench.instances.io import save_instance

    path = tmp_path_factory.mktemp("cycles") / "sized.json"
    save_instance(generate_sized(40, 4, seed=3), path)
    return path


def test_cli_cycles_json(instance_file, capsys):
    import json

    from rsbench.cli import main
    from rsbench.instances.io import load_instance

    assert main(["cycles", str(instance_file), "--mode", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    inst = load_instance(instance_file)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    assert out["cycles"] == len(pool)
    assert sum(out["by_trips"].values()) == len(pool) == sum(out["by_start"].values())
    assert out["by_trips"] == {str(k): int(v) for k, v in enumerate(np.bincount(pool.n_full)) if v}
    assert set(out["by_start"]) == set(inst.network.codes)
    assert out["pool_mb"] == round(pool.nbytes / 1e6, 3)
    assert out["seconds"] >= 0 and out["mode"] == 2


def test_cli_cycles_text_and_budget(instance_file, capsys):
    from rsbench.cli import main

    assert main(["cycles", str(instance_file)]) == 0
    text = capsys.readouterr().out
    assert "cycles in mode 1" in text and "by start station" in text and "MB" in text
    assert main(["cycles", str(instance_file), "--max-cycles", "3"]) == 1
    assert "budget of 3 cycles exceeded after 4 cycles found" in capsys.readouterr().err


@pytest.mark.parametrize(
    "content, args, message",
    [
        ("{", [], "malformed JSON"),
        (None, [], "cannot read"),
        ("ok", ["--max-cycles", "0"], "--max-cycles: expected a whole number >= 1"),
        ("ok", ["--max-seconds", "-2"], "--max-seconds: expected finite seconds > 0"),
    ],
)
def test_cli_cycles_bad_input_exits_2(tmp_path, instance_file, capsys, content, args, message):
    from rsbench.cli import main

    if content == "ok":
        path = instance_file
    else:
        path = tmp_path / "inst.json"
        if content is not None:
            path.write_text(content)
    assert main(["cycles", str(path), *args]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and captured.out == ""


# --- the rule "interval" and several maintenance stations -------------------------------------

from tests.oracles.brute import random_case  # noqa: E402


def stops_dict(pool):
    """``{(start, legs): stops}`` of a pool (every maintenance stop), asserting that no key repeats."""
    out = {pool.key(i): pool.stops_of(i) for i in range(len(pool))}
    assert len(out) == len(pool), "a cycle was emitted twice"
    return out


def oracle_value(pool, params):
    """The pool in the oracles' form: the stop under "once", the tuple of stops under "interval"."""
    return as_dict(pool) if params.maintenance_rule == "once" else stops_dict(pool)


RULES = [("once", 2), ("once", 3), ("interval", 1), ("interval", 2), ("interval", 3)]


@lru_cache(maxsize=None)
def rule_case(seed: int, mode: int, rule: str, n_maint: int):
    if mode == 1:
        n, k = (6, 3) if seed % 2 else (5, 3)
    else:
        n, k = (3, 3) if seed % 3 == 0 else (2, 3)
    tt, params = random_case(200 + seed, n, k, rule=rule, n_maint=n_maint)
    return tt, params, brute_enumerate(tt, params, mode)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("mode", [1, 2])
@pytest.mark.parametrize("rule, n_maint", RULES)
def test_rules_equal_brute_force_and_dfs(rule, n_maint, mode, seed):
    tt, params, brute = rule_case(seed, mode, rule, n_maint)
    pool = enumerate_cycles(tt, params, mode)
    assert oracle_value(pool, params) == brute
    assert dfs_enumerate(tt, params, mode) == brute


def test_rule_cases_are_not_trivial():
    """The cases above have cycles in both modes, and under "interval" many with several stops."""
    for mode in (1, 2):
        for rule, nm in RULES:
            found = [rule_case(s, mode, rule, nm)[2] for s in range(6)]
            assert sum(len(f) for f in found) >= 5, (mode, rule, nm)
    multi = sum(len(v) > 1 for s in range(6) for v in rule_case(s, 2, "interval", 2)[2].values())
    assert multi >= 10
    multi1 = sum(len(v) > 1 for s in range(6) for v in rule_case(s, 1, "interval", 3)[2].values())
    assert multi1 >= 3
    # stops at several stations, and at the start or the end of the period
    used = {tt.network.codes[([s] + [int(tt.destination[c]) if c >= 0 else (-1 - c) % 3 for c in legs])[x]]
            for seed in range(6) for tt, _, found in [rule_case(seed, 2, "interval", 3)]
            for (s, legs), stops in found.items() for x in stops}
    assert len(used) >= 2
    ends = [(x == 0 or x == len(legs)) for seed in range(6) for (_, legs), v in rule_case(seed, 2, "interval", 2)[2].items()
            for x in v]
    assert any(ends) and not all(ends)


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("mode", [1, 2])
def test_interval_equals_dfs_on_larger_random_timetables(seed, mode):
    n = 14 if mode == 1 else 8
    tt, params = random_case(1000 + seed, n, 3 + seed % 2, rule="interval", n_maint=1 + seed % 3, days=2)
    got = stops_dict(enumerate_cycles(tt, params, mode))
    assert got == dfs_enumerate(tt, params, mode)


def test_several_stations_once_equals_dfs_on_generated_instances():
    from rsbench.instances.generator import generate_sized

    inst = generate_sized(40, 4, seed=3)
    params = inst.params.replace(maintenance_stations=("KOE", "BER"))
    for mode in (1, 2):
        got = as_dict(enumerate_cycles(inst.timetable, params, mode))
        assert len(got) > len(enumerate_cycles(inst.timetable, inst.params.replace(maintenance_station="KOE"), mode))
        assert got == dfs_enumerate(inst.timetable, params, mode)


def test_interval_equals_dfs_on_a_generated_week():
    from rsbench.instances.generator import generate_sized

    inst = generate_sized(16, 4, seed=1, days=3)
    params = inst.params.replace(maintenance_rule="interval", maintenance_stations=("KOE", "BER"), l_max_km=1500)
    for mode in (1, 2):
        got = stops_dict(enumerate_cycles(inst.timetable, params, mode))
        assert sum(len(v) > 1 for v in got.values()) > 0
        assert got == dfs_enumerate(inst.timetable, params, mode)


# hand-made: A, B, H as in NET above; maintenance at H (and B where said)

def test_interval_needs_two_stops_and_takes_the_earliest():
    # H -> A -> H -> A -> H, 200 km each leg, long stops at H
    trips = [("H", "A", 200, 320, 200), ("A", "H", 400, 520, 200), ("H", "A", 700, 820, 200), ("A", "H", 900, 1020, 200)]
    tt = tt_of(*trips)
    once = Params(maintenance_station="H", l_max_km=400)
    full = Cycle("H", ("t0", "t1", "t2", "t3"), 0)
    assert full not in cycles_of(tt, once)
    got = cycles_of(tt, once.replace(maintenance_rule="interval"))
    # 800 km need two stops 400 km apart: (0, 2) and (2, 4) work, (0, 2) comes first
    assert Cycle("H", ("t0", "t1", "t2", "t3"), maintenance_stops=(0, 2)) in got
    assert Cycle("H", ("t0", "t1"), 0) in got  # one stop suffices: the smallest, as under "once"
    assert cycles_of(tt, once.replace(maintenance_rule="interval", l_max_km=399)) == set()


def test_interval_counts_around_the_end_of_the_period():
    # A -> H -> A -> H -> A: stops at H are 1 and 3; legs 3 and 0 form the stretch around the end
    trips = [("A", "H", 100, 220, 200), ("H", "A", 400, 520, 200), ("A", "H", 600, 720, 200), ("H", "A", 900, 1020, 200)]
    tt = tt_of(*trips)
    params = Params(maintenance_station="H", maintenance_rule="interval", l_max_km=400)
    assert Cycle("A", ("t0", "t1", "t2", "t3"), maintenance_stops=(1, 3)) in cycles_of(tt, params)
    # with t0 at 200 km more the stretch around the end (legs 3 and 0) is too long
    heavy = tt_of(("A", "H", 100, 220, 201), *trips[1:])
    assert not any(len(c.legs) == 4 for c in cycles_of(heavy, params))


def test_maintenance_at_either_station():
    # A -> B -> A: maintenance only at B (stop 1), allowed once B is a maintenance station
    tt = tt_of(("A", "B", 100, 160, 100), ("B", "A", 400, 460, 100))
    assert cycles_of(tt, Params(maintenance_station="H")) == set()
    assert cycles_of(tt, Params(maintenance_stations=("H", "B"))) == {Cycle("A", ("t0", "t1"), 1)}
    # mode 2: empty to the nearer maintenance station B, maintenance, home empty
    tt2 = tt_of(("A", "B", 100, 160, 100), ("B", "A", 170, 230, 100))
    got = cycles_of(tt2, Params(maintenance_stations=("H", "B")), 2)
    assert Cycle("A", ("t0", "t1", EmptyLeg("A", "B"), EmptyLeg("B", "A")), 3) in got


def test_never_three_empty_legs_in_a_row():
    # t0 A -> B; home by B -> H (maintenance) -> A is two empty legs; B -> H -> B -> A would be three
    # (each after a maintenance stop), which is not a cycle
    tt = tt_of(("A", "B", 100, 160, 100))
    params = Params(maintenance_stations=("H", "B"), maintenance_rule="interval", maintenance_minutes=30)
    E = EmptyLeg
    assert cycles_of(tt, params, 2) == {
        Cycle("A", ("t0", E("B", "A")), 1),
        Cycle("A", ("t0", E("B", "H"), E("H", "A")), 2),  # the stop between two empty legs is forced
        Cycle("B", (E("B", "A"), "t0"), 0),
        # two forced stops: an empty leg at stop 0, and the one between two empty legs
        Cycle("B", (E("B", "A"), "t0", E("B", "H"), E("H", "B")), maintenance_stops=(0, 3)),
    }
    three = Cycle("A", ("t0", E("B", "H"), E("H", "B"), E("B", "A")), maintenance_stops=(1, 2, 3))
    r = validate(Plan((three,)), tt, params)
    assert not r.valid and any("at most two empty legs in a row" in v for v in r.violations)


@_settings
@given(seed=st.integers(0, 10_000), mode=st.sampled_from([1, 2]), n_maint=st.integers(1, 3))
def test_interval_extends_once(seed, mode, n_maint):
    """A "once" cycle is an "interval" cycle with the same one stop, and the one-stop "interval" cycles are
    exactly the "once" cycles; every "interval" cycle validates with its stops, fewer stops never do."""
    tt, params = random_case(seed, 10 if mode == 1 else 6, 3, rule="once", n_maint=n_maint, days=2)
    once = as_dict(enumerate_cycles(tt, params, mode))
    interval_params = params.replace(maintenance_rule="interval")
    pool = enumerate_cycles(tt, interval_params, mode)
    got = stops_dict(pool)
    assert {k: v[0] for k, v in got.items() if len(v) == 1} == once
    report = validate(pool.to_plan(range(len(pool))), tt, interval_params)
    assert report.cycle_errors == {}
    for i in range(min(len(pool), 200)):
        c = pool.cycle(i)
        if len(c.maintenance_stops) > 1:  # no feasible list with fewer stops
            n_stops = len(c.legs) + 1
            for m in range(n_stops):
                assert not validate(Plan((Cycle(c.start, c.legs, m),)), tt, interval_params).valid


def test_interval_enumerated_pool_fields():
    tt, params = random_case(11, 8, 3, rule="interval", n_maint=2, days=2)
    pool = enumerate_cycles(tt, params, 2)
    assert len(pool) > 0 and pool.stop_ptr is not None
    for i in range(len(pool)):
        stops = pool.stops_of(i)
        assert stops[0] == pool.maint_stop[i] and list(stops) == sorted(set(stops))
        assert not check_cycle(tt, params, int(pool.start[i]), [int(c) for c in pool.legs_of(i)], stops)
    sub = pool.select([len(pool) - 1, 0])
    assert sub.stops_of(0) == pool.stops_of(len(pool) - 1) and sub.stops_of(1) == pool.stops_of(0)


def test_interval_budget_and_bad_station():
    tt, params = random_case(11, 8, 3, rule="interval", n_maint=2, days=2)
    n = len(enumerate_cycles(tt, params, 2))
    with pytest.raises(EnumerationBudgetError, match=rf"budget of {n - 1} cycles exceeded after {n} cycles found"):
        enumerate_cycles(tt, params, 2, max_cycles=n - 1)
    with pytest.raises(ValueError, match="params.maintenance_stations: unknown station 'XX'"):
        enumerate_cycles(tt, params.replace(maintenance_stations=(params.maintenance_station, "XX")))


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(30))
@pytest.mark.parametrize("rule, n_maint", RULES)
def test_slow_rules_brute_force_sweep(rule, n_maint, seed):
    for mode, n in ((1, 6 + (seed % 4 == 0)), (2, 3)):
        tt, params = random_case(7000 + seed, n, 3, rule=rule, n_maint=n_maint)
        pool = enumerate_cycles(tt, params, mode)
        assert oracle_value(pool, params) == brute_enumerate(tt, params, mode)
