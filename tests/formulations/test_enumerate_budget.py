"""The enumeration's time budget on long timetables (issue 17): work between checks is counted.

The kernel counts every departure its km bound skips as a step, and the
driver halves a slice that takes longer than ``SLICE_SECONDS``; the slices
must not change the pool (the search is resumable at any step), and a
``max_seconds`` budget must end a long run about one slice after it is used
up (the slow cases, 200,000 trips).
"""

import time

import numpy as np
import pytest

from rsbench.formulations import enumerate as enum
from rsbench.formulations.enumerate import EnumerationBudgetError, enumerate_cycles, warm_up
from rsbench.instances.generator import generate_sized

FIELDS = ("trip_ptr", "trip_idx", "leg_ptr", "leg_code", "start", "maint_stop", "full_km", "empty_km", "n_full")


def _same_pool(a, b):
    for f in FIELDS:
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    if a.stop_ptr is not None or b.stop_ptr is not None:
        assert np.array_equal(a.stop_ptr, b.stop_ptr) and np.array_equal(a.stop_idx, b.stop_idx)


def test_next_slice_halves_slow_calls_and_regrows_fast_ones():
    big = enum.STEP_SLICE
    assert enum._next_slice(big, 10 * enum.SLICE_SECONDS) == big // 2
    assert enum._next_slice(1 << 10, 10 * enum.SLICE_SECONDS) == 1 << 10  # a floor
    assert enum._next_slice(1 << 12, 0.0) == 1 << 13
    assert enum._next_slice(big, 0.0) == big  # a ceiling
    assert enum._next_slice(1 << 12, enum.SLICE_SECONDS / 2) == 1 << 12


@pytest.mark.parametrize("rule", ["once", "interval"])
@pytest.mark.parametrize("mode", [1, 2])
def test_tiny_slices_give_the_same_pool(monkeypatch, rule, mode):
    """Slices of 1,024 steps (every call 'too slow') pause the search at thousands of places, skips included."""
    inst = generate_sized(120, 5, seed=3)
    params = inst.params.replace(maintenance_rule=rule, l_max_km=2500 if rule == "once" else 1200)
    whole = enumerate_cycles(inst.timetable, params, mode=mode)
    monkeypatch.setattr(enum, "STEP_SLICE", 1 << 10)
    monkeypatch.setattr(enum, "SLICE_SECONDS", -1.0)
    sliced = enumerate_cycles(inst.timetable, params, mode=mode)
    assert len(whole) > 500
    _same_pool(whole, sliced)


@pytest.fixture(scope="module")
def long_timetable():
    """200,000 trips on 13 hubs over 14 days: on main a 5 s budget ran to 11.9 s (mode 1)."""
    return generate_sized(200_000, 13, seed=0, days=14)


@pytest.mark.slow
@pytest.mark.parametrize("rule", ["once", "interval"])
@pytest.mark.parametrize("mode", [1, 2])
def test_max_seconds_ends_a_200k_trip_run_within_about_a_second(long_timetable, rule, mode):
    inst = long_timetable
    params = inst.params.replace(maintenance_rule=rule)
    warm_up((rule,))
    budget = 3.0
    t0 = time.perf_counter()
    with pytest.raises(EnumerationBudgetError, match="budget of 3 s exceeded") as err:
        enumerate_cycles(inst.timetable, params, mode=mode, max_seconds=budget)
    wall = time.perf_counter() - t0
    # the setup before the clock (sorting, arrays) is inside wall, so allow it and a busy machine
    assert err.value.seconds < budget + 1.5
    assert wall < budget + 10
