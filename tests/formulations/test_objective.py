"""Objectives of the partitioning model: checked weights, exact lexicographic costs, decoding."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rsbench.formulations.objective import EXACT_LIMIT, Objective
from rsbench.formulations.setpartition import ilp_arrays
from tests.oracles.mwis_brute import random_pool


@pytest.mark.parametrize("kwargs,field", [
    ({"name": "fleet"}, "objective"),
    ({"name": "cost"}, "train_cost"),
    ({"name": "cost", "train_cost": 1.0}, "km_cost"),
    ({"name": "cost", "train_cost": -1.0, "km_cost": 1.0}, "train_cost"),
    ({"name": "cost", "train_cost": 1.0, "km_cost": float("nan")}, "km_cost"),
    ({"name": "cost", "train_cost": float("inf"), "km_cost": 1.0}, "train_cost"),
    ({"name": "cost", "train_cost": True, "km_cost": 1.0}, "train_cost"),
    ({"name": "cost", "train_cost": "1", "km_cost": 1.0}, "train_cost"),
    ({"name": "cost", "train_cost": 0, "km_cost": 0.0}, "train_cost, km_cost"),
    ({"name": "trains", "train_cost": 5.0}, "train_cost"),
    ({"name": "empty-km", "km_cost": 5.0}, "km_cost"),
])
def test_bad_objectives_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}: "):
        Objective(**kwargs)


def test_default_costs_are_todays_model_bit_for_bit():
    pool = random_pool(8, 14, seed=3, cover_all=True)
    n = pool.n_trips
    old = ((n + 1) * pool.empty_km + 1).astype(np.float64)
    assert np.array_equal(ilp_arrays(pool, "partitioning").cost, old)
    assert np.array_equal(ilp_arrays(pool, "partitioning", Objective()).cost, old)
    assert np.array_equal(ilp_arrays(pool, "packing").cost, pool.weight.astype(np.float64))


@pytest.mark.parametrize("obj", [Objective(), Objective("trains"), Objective("cost", train_cost=700, km_cost=3)])
def test_combined_value_decodes_to_the_lexicographic_key(obj):
    """Every subset of every size: C = scale * value + tie with 0 <= tie <= tie_max, ordered as the key."""
    pool = random_pool(6, 9, seed=5, cover_all=True)
    c = obj.costs(pool.empty_km, pool.n_trips)
    assert c.exact and np.all(c.cost == np.rint(c.cost))
    seen = []
    for r in range(1, pool.n_trips + 1):  # a cover has at most N cycles
        for s in itertools.combinations(range(len(pool)), r):
            s = list(s)
            t, e = len(s), int(pool.empty_km[s].sum())
            big = float(c.cost[s].sum())
            v = obj.value(t, e)
            tie = big - c.scale * v
            assert 0 <= tie <= c.tie_max
            assert c.value_bound(big) == v  # a tight bound decodes to the value itself
            key = {"empty-km": (e, t), "trains": (t, e), "cost": (v, t)}[obj.name]
            seen.append((big, key))
    seen.sort()
    keys = [k for _, k in seen]
    assert keys == sorted(keys)  # ordering by C is ordering by the key


def test_weights_that_pass_2_53_are_refused():
    pool = random_pool(8, 12, seed=1, cover_all=True)
    with pytest.raises(ValueError, match=r"objective 'cost': combined costs reach .* above 2\*\*53"):
        Objective("cost", train_cost=1e15, km_cost=1).costs(pool.empty_km, pool.n_trips)
    with pytest.raises(ValueError, match=r"2\*\*53"):
        ilp_arrays(pool, "partitioning", Objective("cost", train_cost=1, km_cost=1e14))
    assert EXACT_LIMIT == 2**53


def test_fractional_weights_have_no_tie_break():
    obj = Objective("cost", train_cost=2.5, km_cost=0.1)
    assert not obj.integral and obj.tie_break is None
    pool = random_pool(6, 9, seed=2, cover_all=True)
    c = obj.costs(pool.empty_km, pool.n_trips)
    assert np.allclose(c.cost, 2.5 + 0.1 * pool.empty_km) and not c.exact
    assert obj.value(3, 10) == pytest.approx(8.5)
    assert Objective.from_dict(obj.to_dict()) == obj
