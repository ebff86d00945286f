"""Column generation: proven gaps on paper-190, the real DB 2019 timetable, growing sizes.

``pytest --benchmark-only bench/benchmarks/bench_colgen.py``. Targets (issue 7):

- ``paper-190`` to a proven gap of at most 0.1 % in under 60 s;
- the real 2-day, 5-hub DB Fernverkehr 2019 timetable (about 640 legs) to a
  gap of at most 1 % within 10 minutes (skipped when
  ``../shared/data/gtfs/db-fv-2019`` is absent);
- the growing-size sweep past the sizes where full mode-2 enumeration stops:
  for every size, ``extra_info`` records whether ``enumerate_cycles(mode=2)``
  finished within its budget and how many cycles it found, next to the
  column-generation gap.

Quality goes into ``extra_info`` (objective, bound, gap, columns, rounds);
the gap targets are asserted, wall times only recorded.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from rsbench.instances.generator import generate, generate_sized
from rsbench.solvers.colgen import run_colgen

FEED = Path(__file__).resolve().parents[2] / "shared" / "data" / "gtfs" / "db-fv-2019"
ENUM_BUDGET_S = 20.0
ENUM_BUDGET_CYCLES = 2_000_000


def _record(benchmark, res) -> None:
    benchmark.extra_info.update(
        status=res.status.value,
        objective=res.objective,
        bound=res.bound,
        gap=res.gap,
        seconds=res.seconds,
        trains=res.metrics.get("trains"),
        valid=res.metrics.get("valid"),
        columns=res.raw.get("n_columns"),
        rounds=sum(1 for e in res.raw.get("log", []) if e.get("phase") == "root"),
        lp_bound=res.raw.get("lp_bound"),
        source=res.raw.get("source"),
        termination=res.termination,
    )


@pytest.mark.parametrize("seed", [0, 1])
def test_paper190_proven_gap(benchmark, seed):
    inst = generate("paper-190", seed=seed)
    res = benchmark.pedantic(run_colgen, args=(inst,), kwargs={"seed": seed, "time_limit": 60.0}, rounds=1,
                             iterations=1)
    _record(benchmark, res)
    assert res.metrics["valid"] and res.metrics["complete"]
    assert res.gap is not None and res.gap <= 1e-3, res.termination


@pytest.mark.skipif(not FEED.is_dir(), reason=f"real GTFS feed not found at {FEED}")
def test_db2019_five_hubs(benchmark):
    from rsbench.instances.gtfs import import_gtfs

    inst, _ = import_gtfs(FEED, "KOE,MUC,BER,FRA,HAM", "2019-05-14,2019-05-15")
    res = benchmark.pedantic(run_colgen, args=(inst,), kwargs={"time_limit": 600.0}, rounds=1, iterations=1)
    _record(benchmark, res)
    benchmark.extra_info["n_trips"] = inst.timetable.n_trips
    assert res.plan is not None and res.metrics["valid"] and res.metrics["complete"]
    assert res.gap is not None and res.gap <= 1e-2, res.termination


@pytest.mark.parametrize("n_trips,n_stations,limit", [(100, 5, 120), (190, 5, 120), (300, 5, 120), (400, 8, 120),
                                                     (600, 13, 300)])
def test_growing_sizes(benchmark, n_trips, n_stations, limit):
    from rsbench.formulations.enumerate import EnumerationBudgetError, enumerate_cycles

    inst = generate_sized(n_trips, n_stations, seed=0)
    try:
        pool = enumerate_cycles(inst.timetable, inst.params, mode=2, max_cycles=ENUM_BUDGET_CYCLES,
                                max_seconds=ENUM_BUDGET_S)
        enum = {"enumeration": "complete", "enumerated_cycles": pool.n_cycles}
    except EnumerationBudgetError as exc:
        enum = {"enumeration": f"stopped by its budget ({ENUM_BUDGET_S:g} s / {ENUM_BUDGET_CYCLES} cycles)",
                "enumerated_cycles": getattr(exc, "found", None)}
    res = benchmark.pedantic(run_colgen, args=(inst,), kwargs={"time_limit": float(limit)}, rounds=1, iterations=1)
    _record(benchmark, res)
    benchmark.extra_info.update(enum, n_trips=n_trips, n_stations=n_stations, time_limit=limit)
    assert res.plan is not None and res.metrics["valid"]
    assert res.bound <= res.objective
