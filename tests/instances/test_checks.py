"""Tests of instances/checks.py against the plain DFS enumerator (tests/oracles/dfs.py)."""

import numpy as np
import pytest

from rsbench.instances.checks import _exact_serviceable, _single_trip_ok, unserviceable_trips
from rsbench.instances.model import Instance, Params, Timetable, Trip
from rsbench.instances.networks import hub_network
from tests.oracles.dfs import dfs_enumerate


def _random_instance(seed: int) -> Instance:
    """Tiny random timetables on 3..4 hubs with tight limits, so some trips are unserviceable."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(3, 5))
    net = hub_network(("KOE", "FRA", "HAM", "BER")[:k])
    days = 1
    trips = []
    for j in range(int(rng.integers(3, 8))):
        a, b = rng.choice(k, size=2, replace=False)
        mins = int(net.minutes[a, b])
        dep = int(rng.integers(0, 1440 - mins + 1))
        trips.append(Trip(f"x{j}", net.codes[a], net.codes[b], dep, dep + mins, int(net.km[a, b])))
    tt = Timetable.from_trips(net, trips, days)
    params = Params(
        maintenance_station="HAM",
        maintenance_minutes=int(rng.choice([60, 120, 400])),
        l_max_km=int(rng.choice([700, 1200, 4000])),
        min_turnaround=int(rng.choice([0, 20])),
    )
    return Instance(f"rand{seed}", tt, params)


def _oracle_serviceable(inst: Instance) -> set[int]:
    cycles = dfs_enumerate(inst.timetable, inst.params, mode=2)
    return {c for (_, legs) in cycles for c in legs if c >= 0}


@pytest.mark.parametrize("seed", range(40))
def test_exact_dp_matches_dfs_oracle(seed):
    inst = _random_instance(seed)
    truth = _oracle_serviceable(inst)
    dp = _exact_serviceable(inst)
    assert {i for i in range(inst.timetable.n_trips) if dp[i]} == truth
    # the cheap constructions are sufficient conditions only
    assert all(i in truth for i in range(inst.timetable.n_trips) if _single_trip_ok(inst, i))
    expected = [inst.timetable.ids[i] for i in range(inst.timetable.n_trips) if i not in truth]
    assert unserviceable_trips(inst) == expected


def test_the_random_cases_include_unserviceable_trips():
    """Guard: the comparison above must see both answers."""
    n_bad = sum(len(unserviceable_trips(_random_instance(s))) for s in range(40))
    n_all = sum(_random_instance(s).timetable.n_trips for s in range(40))
    assert 0 < n_bad < n_all


def test_a_trip_that_needs_other_trips():
    """Serviceable only through other trips: no single-trip construction works."""
    net = hub_network(("KOE", "FRA", "HAM"))
    # c (KOE->FRA, late): alone, no time is left to reach HAM; a, HAM 544..700, b, c, d works
    trips = [
        Trip("a", "KOE", "HAM", 300, 544, 452),
        Trip("b", "HAM", "KOE", 700, 944, 452),
        Trip("c", "KOE", "FRA", 1290, 1362, 178),
        Trip("d", "FRA", "KOE", 1368, 1440, 178),
    ]
    inst = Instance("x", Timetable.from_trips(net, trips, 1), Params())
    i = inst.timetable.index_of("c")
    assert not _single_trip_ok(inst, i)
    assert "c" not in unserviceable_trips(inst)
    assert _exact_serviceable(inst)[i]
    assert i in _oracle_serviceable(inst)


def test_names_each_unserviceable_trip():
    net = hub_network(("KOE", "MUC", "HAM"))
    trips = [Trip("late", "MUC", "KOE", 1440 - 277, 1440, 592), Trip("ok", "HAM", "KOE", 300, 544, 452),
             Trip("ok2", "KOE", "HAM", 700, 944, 452)]
    inst = Instance("x", Timetable.from_trips(net, trips, 1), Params())
    assert unserviceable_trips(inst) == ["late"]


# --- the rule "interval" and several maintenance stations -------------------------------------

from rsbench.instances.checks import _exact_serviceable_interval, cycle_feasible  # noqa: E402


def _rule_instance(seed: int, rule: str, n_maint: int) -> Instance:
    """``_random_instance`` with the rule and extra maintenance stations; under "interval" a tighter l_max."""
    inst = _random_instance(seed)
    rng = np.random.default_rng([seed, 11])
    codes = inst.network.codes
    others = [c for c in codes if c != "HAM"]
    extra = [str(c) for c in rng.choice(others, size=min(n_maint - 1, len(others)), replace=False)] if n_maint > 1 else []
    changes = {"maintenance_stations": ("HAM", *extra), "maintenance_rule": rule}
    if rule == "interval":
        changes["l_max_km"] = int(rng.choice([500, 700, 900, 1200]))
    return inst.replace(params=inst.params.replace(**changes))


RULES = [("once", 2), ("once", 3), ("interval", 1), ("interval", 2), ("interval", 3)]


@pytest.mark.parametrize("seed", range(30))
@pytest.mark.parametrize("rule, n_maint", RULES)
def test_rules_exact_dp_matches_dfs_oracle(rule, n_maint, seed):
    inst = _rule_instance(seed, rule, n_maint)
    truth = _oracle_serviceable(inst)
    n = inst.timetable.n_trips
    dp = _exact_serviceable_interval(inst) if rule == "interval" else _exact_serviceable(inst)
    assert {i for i in range(n) if dp[i]} == truth
    assert all(i in truth for i in range(n) if _single_trip_ok(inst, i))
    assert unserviceable_trips(inst) == [inst.timetable.ids[i] for i in range(n) if i not in truth]


def test_the_rule_cases_are_not_trivial():
    """Guard: under "interval" some trips are unserviceable, some only by the exact DP, some only under
    "interval", and a small front cap must grow."""
    bad = needs_dp = only_interval = 0
    for seed in range(30):
        for n_maint in (1, 2, 3):
            inst = _rule_instance(seed, "interval", n_maint)
            bad += len(unserviceable_trips(inst))
            needs_dp += sum(not _single_trip_ok(inst, i) and i in _oracle_serviceable(inst)
                            for i in range(inst.timetable.n_trips))
            once = inst.replace(params=inst.params.replace(maintenance_rule="once"))
            only_interval += len(set(unserviceable_trips(once)) - set(unserviceable_trips(inst)))
    assert bad > 0 and needs_dp > 0 and only_interval > 0
    inst = _rule_instance(3, "interval", 3)
    assert np.array_equal(_exact_serviceable_interval(inst, cap=1), _exact_serviceable_interval(inst))


def test_a_trip_only_a_second_maintenance_station_serves():
    """BER -> MUC late in the day: no time back to BER or on to HAM, but a start at MUC with maintenance there."""
    net = hub_network(("MUC", "BER", "HAM"))
    trips = [Trip("a", "HAM", "BER", 300, 410, 284), Trip("b", "BER", "MUC", 1000, 1270, 620)]
    inst = Instance("x", Timetable.from_trips(net, trips, 1), Params(l_max_km=1800))
    assert "b" in unserviceable_trips(inst)
    two = inst.replace(params=inst.params.replace(maintenance_stations=("HAM", "MUC")))
    assert "b" not in unserviceable_trips(two)


def test_a_trip_that_needs_two_maintenance_stops():
    """A round HAM -> MUC -> HAM of 1550 km with l_max 1000: serviceable only with a stop at each end."""
    net = hub_network(("MUC", "HAM"))
    trips = [Trip("out", "HAM", "MUC", 300, 640, 775), Trip("back", "MUC", "HAM", 900, 1240, 775)]
    inst = Instance("x", Timetable.from_trips(net, trips, 1),
                    Params(maintenance_stations=("HAM", "MUC"), l_max_km=1000))
    assert unserviceable_trips(inst) == ["out", "back"]
    interval = inst.replace(params=inst.params.replace(maintenance_rule="interval"))
    assert unserviceable_trips(interval) == []
    ham, muc = inst.network.index("HAM"), inst.network.index("MUC")
    assert cycle_feasible(interval, ham, [("T", 0), ("T", 1)], [0, 1])
    assert not cycle_feasible(interval, ham, [("T", 0), ("T", 1)], [0])
    assert not cycle_feasible(inst, ham, [("T", 0), ("T", 1)], [0, 1])  # "once" has one stop
    assert muc != ham


# --- the near-linear programmes against the quadratic ones they replaced ------------------------

from rsbench.instances.generator import generate_sized  # noqa: E402
from tests.oracles.serviceable_quadratic import quadratic_interval, quadratic_once  # noqa: E402

#: (rule, l_max_km, maintenance_minutes, min_turnaround, maintenance stations): tight enough that
#: many trips are unserviceable, so both answers occur
TIGHT = [
    ("once", 700, 120, 0, ("HAM",)),
    ("once", 1500, 400, 20, ("HAM", "KOE")),
    ("once", 1000, 60, 0, ("HAM", "MUC", "BER")),
    ("interval", 800, 120, 0, ("HAM",)),
    ("interval", 900, 400, 20, ("HAM", "KOE")),
    ("interval", 700, 60, 0, ("HAM", "MUC", "BER")),
]


def _fast_and_slow(inst):
    """The near-linear and the quadratic programme of the instance's rule."""
    if inst.params.maintenance_rule == "once":
        return _exact_serviceable(inst), quadratic_once(inst)
    return _exact_serviceable_interval(inst), quadratic_interval(inst)


@pytest.mark.parametrize("seed", range(2))
@pytest.mark.parametrize("rule, lmax, mm, tau, stations", TIGHT)
def test_linear_dp_matches_the_quadratic_one(rule, lmax, mm, tau, stations, seed):
    inst = generate_sized(160, 6, seed=seed, days=1 + (rule == "interval"))
    params = inst.params.replace(l_max_km=lmax, maintenance_minutes=mm, min_turnaround=tau,
                                 maintenance_stations=stations, maintenance_rule=rule)
    fast, slow = _fast_and_slow(inst.replace(params=params))
    if rule == "interval":
        assert np.array_equal(_exact_serviceable_interval(inst.replace(params=params), cap=1), slow)  # grown fronts
    assert np.array_equal(fast, slow)
    assert 0 < int(fast.sum()) < inst.timetable.n_trips  # both answers occur


@pytest.mark.slow
@pytest.mark.parametrize("rule, lmax, mm, tau, stations", TIGHT)
def test_linear_dp_matches_the_quadratic_one_on_3000_trips(rule, lmax, mm, tau, stations):
    inst = generate_sized(3000, 13, seed=7, days=2)
    params = inst.params.replace(l_max_km=lmax, maintenance_minutes=mm, min_turnaround=tau,
                                 maintenance_stations=stations, maintenance_rule=rule)
    fast, slow = _fast_and_slow(inst.replace(params=params))
    assert np.array_equal(fast, slow)
