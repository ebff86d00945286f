"""Tests of the seeded generator (instances/generator.py)."""

import numpy as np
import pytest

from rsbench.instances.checks import unserviceable_trips
from rsbench.instances.errors import InstanceError
from rsbench.instances.generator import PRESETS, apportion, generate, generate_sized, pair_weights
from rsbench.instances.networks import HUBS_13, pair_legs_per_weekday


def _balance(tt):
    k = tt.network.n_stations
    return np.bincount(tt.origin, minlength=k), np.bincount(tt.destination, minlength=k)


@pytest.mark.parametrize("seed", [0, 3])
def test_deterministic_per_seed(seed):
    assert generate("paper-190", seed).timetable == generate("paper-190", seed).timetable
    assert generate_sized(60, 7, seed).timetable == generate_sized(60, 7, seed).timetable


def test_seeds_differ():
    assert generate("paper-190", 0).timetable != generate("paper-190", 1).timetable


def test_paper_190_shape():
    inst = generate("paper-190", 0)
    tt = inst.timetable
    assert inst.name == "paper-190" and tt.n_trips == 190 and tt.days == 2
    assert tt.network.codes == ("KOE", "MUC", "BER", "FRA", "HAM")
    p = inst.params
    assert (p.maintenance_station, p.maintenance_minutes, p.l_max_km, p.min_turnaround, p.threshold) == (
        "HAM", 120, 4000, 0, 40)
    dep_out, arr_in = _balance(tt)
    assert np.array_equal(dep_out, arr_in)
    # ids in departure order
    assert list(tt.ids) == [f"t{i:03d}" for i in range(1, 191)]
    assert np.all(np.diff(tt.departure) >= 0)
    # departures inside the operating day 05:00..22:00 of their day
    tod = tt.departure % 1440
    assert np.all((tod >= 300) & (tod <= 1320))
    assert np.all(tt.arrival <= tt.period)
    # km from the network
    assert np.array_equal(tt.km, tt.network.km[tt.origin, tt.destination])
    dur = (tt.arrival - tt.departure) / 60
    assert 1.0 <= dur.min() <= 1.2
    assert 2.8 <= dur.mean() <= 3.4
    g = inst.meta["generator"]
    assert g["min_trip_hours"] == round(float(dur.min()), 3)


def test_pair_frequencies_follow_the_timetable():
    tt = generate("paper-190", 0).timetable
    k = tt.network.n_stations
    counts = np.zeros((k, k), dtype=int)
    np.add.at(counts, (np.minimum(tt.origin, tt.destination), np.maximum(tt.origin, tt.destination)), 1)
    legs = pair_legs_per_weekday(tt.network.codes)
    iu = np.triu_indices(k, 1)
    expected = 2 * apportion(95, legs[iu])
    assert counts[iu].tolist() == expected.tolist()


def test_apportion_against_definition():
    rng = np.random.default_rng(5)
    for _ in range(200):
        w = rng.integers(0, 50, size=rng.integers(1, 12)).astype(float)
        if w.sum() == 0:
            continue
        total = int(rng.integers(0, 300))
        parts = apportion(total, w)
        quota = total * w / w.sum()
        assert parts.sum() == total
        assert np.all(parts >= np.floor(quota - 1e-9)) and np.all(parts <= np.ceil(quota + 1e-9))


@pytest.mark.parametrize("k", list(range(2, 14)))
def test_sized_every_station_count(k):
    n = 40 if k < 8 else 80
    inst = generate_sized(n, k, seed=1)
    tt = inst.timetable
    assert tt.n_trips == n and tt.network.codes == HUBS_13[:k]
    assert inst.params.maintenance_station == ("HAM" if k >= 5 else "KOE")
    a, b = _balance(tt)
    assert np.array_equal(a, b)
    assert unserviceable_trips(inst) == []


@pytest.mark.parametrize("n,k", [(10, 5), (11, 3), (301, 13), (1200, 13), (1000, 5)])
def test_sized_sizes(n, k):
    inst = generate_sized(n, k, seed=2)
    tt = inst.timetable
    assert tt.n_trips == n
    a, b = _balance(tt)
    assert np.array_equal(a, b)
    assert unserviceable_trips(inst) == []


def test_gravity_fallback_for_unobserved_pairs():
    pairs, w, obs = pair_weights(HUBS_13)
    assert not obs.all() and np.all(w > 0)
    assert np.max(w[~obs]) < np.max(w[obs])


@pytest.mark.parametrize(
    "args,match",
    [((11, 2), "odd number"), ((1, 5), "trips"), ((20, 1), "stations"), ((20, 14), "stations"),
     ((20, 5, -1), "seed"), ((20, 5, 0, 0), "days")],
)
def test_sized_rejects_bad_arguments(args, match):
    with pytest.raises(InstanceError, match=match):
        generate_sized(*args)


def test_unknown_preset():
    with pytest.raises(InstanceError, match="paper-190"):
        generate("nope")
    assert "paper-190" in PRESETS


def test_calibrated_mode1_counts():
    """The recorded calibration is what the enumerator counts, inside 30k..300k for seeds 0..4."""
    enum = pytest.importorskip("rsbench.formulations.enumerate")
    from rsbench.instances.generator import PAPER_190_MODE1_COUNTS

    assert sorted(PAPER_190_MODE1_COUNTS) == [0, 1, 2, 3, 4]
    for seed, expected in PAPER_190_MODE1_COUNTS.items():
        inst = generate("paper-190", seed)
        n = enum.enumerate_cycles(inst.timetable, inst.params, mode=1).n_cycles
        assert n == expected
        assert 30_000 <= n <= 300_000


def test_sized_days_and_numpy_integers():
    """Any number of days; numpy integers become plain ints (so the instance writes as JSON)."""
    import json

    from rsbench.instances.io import instance_to_json

    inst = generate_sized(np.int64(60), np.int64(5), seed=np.int64(2), days=np.int64(7))
    assert type(inst.timetable.days) is int and inst.timetable.days == 7
    json.dumps(instance_to_json(inst))
    # round trips spread over the days: every day has departures
    assert set(np.asarray(inst.timetable.departure) // 1440) == set(range(7))
    with pytest.raises(InstanceError, match="days: expected a whole number >= 1, got True"):
        generate_sized(10, 5, days=True)


def test_sized_with_params():
    """A week under the rule "interval" at two stations: serviceable under those parameters."""
    from rsbench.instances.checks import unserviceable_trips
    from rsbench.instances.generator import sized_params
    from rsbench.instances.model import Params

    week = Params(maintenance_rule="interval", maintenance_stations=("HAM", "MUC"), l_max_km=2500)
    inst = generate_sized(80, 5, seed=4, days=7, params=week)
    assert inst.params == week and unserviceable_trips(inst) == []
    assert generate_sized(80, 5, seed=4, days=7, params=sized_params(5)) == generate_sized(80, 5, seed=4, days=7)
    with pytest.raises(InstanceError, match="'HAM' is not among the hubs KOE, MUC, BER"):
        generate_sized(20, 3, params=week)
