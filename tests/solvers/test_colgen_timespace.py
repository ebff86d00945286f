"""Column generation with the time-space bound as its first bound (``ColgenOptions.timespace``)."""

from __future__ import annotations

import pytest

from rsbench.formulations.bounds import transport_bound
from rsbench.formulations.timespace import timespace_bound
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.solvers.colgen import ColgenOptions, solve_colgen


@pytest.mark.parametrize("seed", [0, 2])
def test_root_starts_from_the_timespace_bound_and_stays_exact(seed):
    inst = generate_sized(14, 5, seed=seed, days=1)
    ts = timespace_bound(inst, homes=True)
    assert ts.bound > transport_bound(inst.timetable)  # balanced: the transportation bound is 0
    on, bp = solve_colgen(inst, ColgenOptions(time_limit=60, timespace_min_trips=0, construct=False), seed=0)
    off, _ = solve_colgen(inst, ColgenOptions(time_limit=60, timespace=False, construct=False), seed=0)
    phases = [r for r in bp.log if r.get("phase") == "timespace"]
    assert [r["homes"] for r in phases] == ["one", "depots", "homes"] and phases[2]["empty_km"] == ts.bound
    assert phases[0]["empty_km"] <= phases[1]["empty_km"] <= ts.bound
    assert on.status == off.status == "optimal"
    assert on.metrics["empty_km"] == off.metrics["empty_km"] >= ts.bound
    assert validate(on.plan, inst.timetable, inst.params).complete


def test_off_below_the_trip_threshold():
    inst = generate_sized(14, 5, seed=0, days=1)
    _, bp = solve_colgen(inst, ColgenOptions(time_limit=60, construct=False), seed=0)  # 14 < timespace_min_trips
    assert not [r for r in bp.log if r.get("phase") == "timespace"]


def test_fleet_row_bound_is_for_that_fleet():
    inst = generate_sized(12, 4, seed=0, days=1)
    free = timespace_bound(inst, homes=True)
    res, bp = solve_colgen(inst, ColgenOptions(time_limit=60, timespace_min_trips=0, construct=False, fleet=7), seed=0)
    rec = [r for r in bp.log if r.get("phase") == "timespace"][-1]
    assert rec["empty_km"] >= free.bound
    if res.status == "optimal":
        assert res.metrics["empty_km"] >= rec["empty_km"] and res.metrics["trains"] == 7
