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
