"""Column generation: exact optima, proven gaps on paper-190, the real DB 2019 timetable, growing sizes.

``pytest --benchmark-only bench/benchmarks/bench_colgen.py``. Targets (issues 7, 12, 18):

- the 50 generated instances of ``tests/solvers/test_colgen_exact.py``
  (20-80 trips): the optimum of full mode-2 enumeration + the partitioning
  ILP in (empty km, trains), each within 60 s (``test_exact_fifty``);
- ``paper-190`` optimal (seed 0: 6,927 empty km, 47 trains), faster than
  the committed 2.4-4.1 s (recorded, not asserted);
- every time limit ends with a complete plan (``test_tiny_limits``);
- the real 2-day, 5-hub DB Fernverkehr 2019 timetable (623 legs) optimal
  at 12,205 empty km (at most the 115 trains of the committed report)
  within 10 minutes (skipped when
  ``../shared/data/gtfs/db-fv-2019`` is absent);
- the growing-size sweep past the sizes where full mode-2 enumeration stops:
  for every size, ``extra_info`` records whether ``enumerate_cycles(mode=2)``
  finished within its budget and how many cycles it found, next to the
  column-generation gap.

- ``*_versus_reference``: paper-190 and DB 2019 (5 hubs) with the default
  options, with :data:`REFERENCE` (the committed root: no bound probes,
  no transportation bound) and with :data:`BEFORE_BOX` (the root before
  the transportation box and the root's IPM) in one process,
  ``threads=1``; the time ratios and the seconds to root convergence go
  into ``extra_info`` (issue 12.5: faster than the committed figures).

Quality goes into ``extra_info`` (objective, bound, gap, columns, rounds);
the gap targets are asserted, wall times only recorded.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from rsbench.instances.generator import generate, generate_sized
from rsbench.solvers.colgen import run_colgen

FEED = Path(__file__).resolve().parents[3] / "shared" / "data" / "gtfs" / "db-fv-2019"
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


def _load() -> str:
    import os

    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def test_exact_fifty(benchmark):
    """Colgen against enumeration + the partitioning ILP on the slow test's 50 instances (ILP outside the clock)."""
    from tests.solvers.test_colgen_exact import FIFTY, LIMIT_S, OracleOpen, ilp_optimum

    cases = [(generate_sized(t, k, seed=d), (t, k, d)) for t, k, d in FIFTY]
    want = {}
    for inst, key in cases:
        try:
            want[key] = ilp_optimum(inst)
        except OracleOpen:
            want[key] = "oracle open"
    got = {}

    def run_all():
        for inst, key in cases:
            got[key] = run_colgen(inst, time_limit=LIMIT_S, gap=0.0)

    load = _load()
    benchmark.pedantic(run_all, rounds=1, iterations=1)
    rows = {f"{t}x{k}-{d}": {"status": r.status.value, "empty_km": r.objective, "trains": r.raw.get("trains"),
                             "want": want[(t, k, d)], "seconds": round(r.seconds, 3), "nodes": r.raw.get("nodes"),
                             "proof": "enumeration" if any(e["phase"] == "enumeration-mip" and e.get("proven")
                                                           for e in r.raw.get("log", [])) else "tree"}
            for (t, k, d), r in got.items()}
    exact = [key for key, r in got.items()
             if (r.status.value == "optimal" and (r.objective, r.raw.get("trains")) == want[key])
             or (want[key] is None and r.status.value == "infeasible")]
    benchmark.extra_info.update(load_before=load, cases=rows, exact=len(exact), of=len(cases),
                                max_seconds=max(r.seconds for r in got.values()))
    missed = sorted(key for key in set(got) - set(exact) if want[key] != "oracle open")
    assert not missed, missed


@pytest.mark.parametrize("seed", [0, 1])
def test_paper190_proven_gap(benchmark, seed):
    inst = generate("paper-190", seed=seed)
    load = _load()
    res = benchmark.pedantic(run_colgen, args=(inst,), kwargs={"seed": seed, "time_limit": 60.0}, rounds=1,
                             iterations=1)
    _record(benchmark, res)
    benchmark.extra_info.update(load_before=load, committed_seconds="2.4-4.1 s (README, before branch-and-price)")
    assert res.metrics["valid"] and res.metrics["complete"]
    assert res.gap is not None and res.gap <= 1e-3, res.termination
    if seed == 0:
        assert (res.objective, res.raw["trains"]) == (6927, 47)


@pytest.mark.parametrize("time_limit", [0.05, 0.5, 2.0])
def test_tiny_limits(benchmark, time_limit):
    """Every limit ends with a complete, validated plan and a valid bound (numba compiled before the clock)."""
    inst = generate("paper-190", seed=0)
    res = benchmark.pedantic(run_colgen, args=(inst,), kwargs={"time_limit": time_limit}, rounds=1, iterations=1)
    _record(benchmark, res)
    assert res.plan is not None and res.metrics["valid"] and res.metrics["complete"]
    assert res.bound <= 6927 <= res.objective


@pytest.mark.skipif(not FEED.is_dir(), reason=f"real GTFS feed not found at {FEED}")
def test_db2019_five_hubs(benchmark):
    from rsbench.instances.gtfs import import_gtfs

    inst, _ = import_gtfs(FEED, "KOE,MUC,BER,FRA,HAM", "2019-05-14,2019-05-15")
    load = _load()
    res = benchmark.pedantic(run_colgen, args=(inst,), kwargs={"time_limit": 600.0}, rounds=1, iterations=1)
    _record(benchmark, res)
    benchmark.extra_info.update(n_trips=inst.timetable.n_trips, load_before=load,
                                committed_seconds="66 s (reports/db-2019, before branch-and-price)")
    assert res.plan is not None and res.metrics["valid"] and res.metrics["complete"]
    assert res.gap is not None and res.gap <= 1e-2, res.termination
    # 115 trains was the old, unproven tie-break; the combined objective finds fewer (106 measured)
    assert res.objective == 12205 and res.raw["trains"] <= 115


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


#: the root options of the committed figures (before the bound probes and the transportation bound of issue 12.3)
REFERENCE = {"probe_rounds": 0, "transport": False}
#: the root before the transportation box, the root's IPM and the probe from the transportation duals
BEFORE_BOX = {"transport_box": 0.0, "root_lp": "simplex", "transport_probe": False}


def _root_seconds(res) -> float | None:
    """Wall seconds until the root LP converged (the first log entry after the root), None if it did not."""
    return next((e["t"] for e in res.raw.get("log", []) if e.get("phase") in ("dive", "node", "enumeration")), None)


def _versus_reference(benchmark, inst, limit: float, **kw):
    """Default options against :data:`REFERENCE` on ``inst`` in this process: both records and the time ratio."""
    load = _load()
    ref = run_colgen(inst, time_limit=limit, threads=1, **REFERENCE, **kw)
    before = run_colgen(inst, time_limit=limit, threads=1, **BEFORE_BOX, **kw)
    res = benchmark.pedantic(run_colgen, args=(inst,), kwargs={"time_limit": limit, "threads": 1, **kw}, rounds=1,
                             iterations=1)
    _record(benchmark, res)
    benchmark.extra_info.update(load_before=load, load_after=_load(), reference=REFERENCE,
                                reference_seconds=ref.seconds, reference_status=ref.status.value,
                                reference_objective=ref.objective, reference_trains=ref.raw.get("trains"),
                                ratio_new_over_reference=res.seconds / ref.seconds,
                                before_box=BEFORE_BOX, before_box_seconds=before.seconds,
                                before_box_status=before.status.value, before_box_objective=before.objective,
                                ratio_new_over_before_box=res.seconds / before.seconds,
                                root_seconds={"reference": _root_seconds(ref), "before_box": _root_seconds(before),
                                              "new": _root_seconds(res)})
    for r in (ref, before, res):
        assert r.plan is not None and r.metrics["valid"] and r.metrics["complete"]
    return ref, res


@pytest.mark.parametrize("seed", [0, 1])
def test_paper190_versus_reference(benchmark, seed):
    """paper-190 optimal with both option sets; the time ratio recorded (issue 12.5: faster than committed)."""
    ref, res = _versus_reference(benchmark, generate("paper-190", seed=seed), 60.0, seed=seed)
    assert (res.objective, res.raw["trains"]) == (ref.objective, ref.raw["trains"])
    assert res.status.value == ref.status.value == "optimal"


@pytest.mark.skipif(not FEED.is_dir(), reason=f"real GTFS feed not found at {FEED}")
def test_db2019_five_hubs_versus_reference(benchmark):
    """DB 2019, 5 hubs, 2 days: optimal at 12,205 empty km with both option sets, time ratio recorded."""
    from rsbench.instances.gtfs import import_gtfs

    inst, _ = import_gtfs(FEED, "KOE,MUC,BER,FRA,HAM", "2019-05-14,2019-05-15")
    ref, res = _versus_reference(benchmark, inst, 600.0)
    assert res.objective == ref.objective == 12205
    assert res.status.value == "optimal", res.termination
