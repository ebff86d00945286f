"""Benchmarks of the construction heuristic (:mod:`rsbench.solvers.construct`, issue 12.1).

``test_construct_scale``: the heuristic alone on the scale ladder's rows
(built as :mod:`rsbench.scale_report` builds them), 60 s budget, one round;
``extra_info`` holds the plan's empty km and trains, the transportation
bound and the gap to it, the sweeps done, the peak RSS of the process so
far and the load. Asserted: the plan is complete and valid, and never below
the transportation bound (a check that can fail); wall times only recorded.
Run one row per process for a clean peak RSS, e.g. ``pytest --benchmark-only
bench/benchmarks/bench_construct.py -k db-13hub-2d``.
"""

from __future__ import annotations

import os
import resource
from pathlib import Path

import pytest

from rsbench.formulations.bounds import transport_bound
from rsbench.formulations.validate import validate
from rsbench.solvers.construct import construct_plan

FEED = Path(__file__).resolve().parents[3] / "shared" / "data" / "gtfs" / "db-fv-2019"
ROWS = ["db-9hub-2d", "db-13hub-2d", "db-5hub-7d-interval", "gen-3200", "gen-6400"]
BUDGET_S = 60.0


@pytest.mark.parametrize("row", ROWS)
def test_construct_scale(benchmark, row):
    from rsbench.scale_report import _instance

    if not row.startswith("gen") and not FEED.is_dir():
        pytest.skip(f"real GTFS feed not found at {FEED}")
    inst = _instance(row, FEED)
    load = " ".join(f"{v:.2f}" for v in os.getloadavg())
    res = benchmark.pedantic(construct_plan, args=(inst,), kwargs={"seed": 0, "time_limit": BUDGET_S}, rounds=1,
                             iterations=1)
    rep = validate(res.plan(inst.timetable), inst.timetable, inst.params)
    tb = transport_bound(inst.timetable)
    benchmark.extra_info.update(
        row=row, trips=inst.timetable.n_trips, empty_km=rep.empty_km, trains=rep.trains, transport_bound=tb,
        gap=(rep.empty_km - tb) / rep.empty_km if rep.empty_km else 0.0, seconds=res.seconds,
        sweeps=sum(e["phase"].startswith("rematch") for e in res.log),
        peak_rss_mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, load_before=load)
    assert rep.valid and rep.complete, rep.violations[:5]
    assert rep.empty_km >= tb
