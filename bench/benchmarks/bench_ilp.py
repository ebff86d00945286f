"""Benchmarks of the packing / partitioning ILP: HiGHS vs SCIP vs CP-SAT, direct vs Pyomo.

Packing runs on the mode-1 cycle pools of generated instances of growing
size (``generate_sized(n, 5, seed=0)`` for n = 40, 80, 120: 90, 1,083 and
8,020 cycles, and the ``paper-190`` preset: 74,442 cycles); partitioning on
the mode-2 pools of n = 20, 30, 40 (1,398, 3,522 and 41,841 cycles). Every run records in ``extra_info``: pool size,
build and solve seconds, status, objective, bound, gap, nodes, the preset
and options, and for Pyomo the build-time ratio to the direct builder timed
in the same process (``pyomo_build_ratio``).

Paper-sized runs go to a child process that is killed ``KILL_GRACE`` seconds
(``KILL_GRACE_PYOMO`` via Pyomo, whose model translation is slow) after the
time limit, because some HiGHS option sets do not honour the limit
on this pool (see :mod:`rsbench.solvers.ilp`); a killed run is
recorded with ``status="killed"`` and ``seconds_over_limit``.

The time limit per solve is ``RSBENCH_ILP_TIME_LIMIT`` seconds (default 60;
up to 120 is reasonable on this pool)::

    .venv/bin/python -m pytest bench/benchmarks/bench_ilp.py --benchmark-only -k "not paper"   # ~1 min
    RSBENCH_ILP_TIME_LIMIT=120 .venv/bin/python -m pytest bench/benchmarks/bench_ilp.py \\
        --benchmark-only --benchmark-json=/tmp/bench_ilp.json                    # ~25 min

``test_preset_paper`` measures the effect of each HiGHS option set of
``HIGHS_PRESETS`` and each SCIP set of ``SCIP_PRESETS`` on paper-190 packing.

``test_race`` runs HiGHS, SCIP and CP-SAT (one worker, and the 2-worker
portfolio) one after the other on the same pool in the same benchmark run,
each in its own child process killed on overrun, with
``RSBENCH_ILP_RACE_LIMIT`` seconds each (default 300), and names the one
that proves the optimum fastest (``extra_info["fastest"]``): the paper-190
packing model (mode-1 pool, 74,442 columns) and the partitioning model of
``generate_sized(60, 5, seed=0)``'s mode-2 pool (118,775 columns, the top of
the issue's 40-60 trips, where all three finish; paper-190's
mode-2 pool is too large to enumerate)::

    .venv/bin/python -m pytest bench/benchmarks/bench_ilp.py --benchmark-only -k race \\
        --benchmark-json=/tmp/bench_race.json -s                                # about 20 min at load 10-13
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from functools import lru_cache

import pytest

from rsbench.formulations.setpartition import ilp_arrays
from rsbench.solvers.ilp import HIGHS_PRESETS, SCIP_PRESETS, build_cpsat, build_highs, build_scip, solve_pool

TIME_LIMIT = float(os.environ.get("RSBENCH_ILP_TIME_LIMIT", "60"))
KILL_GRACE = 60.0  # seconds after the limit before a direct run is killed
KILL_GRACE_PYOMO = 300.0  # Pyomo's translation of 74k columns alone takes minutes here
SMALL = ["40", "80", "120"]
PAPER = "paper-190"


PARTITION_SIZES = ["20", "30", "40"]  # mode-2 pools: 1,398 / 3,522 / 41,841 cycles
RACE_LIMIT = float(os.environ.get("RSBENCH_ILP_RACE_LIMIT", "300"))
#: the race entrants: (solver, threads); CP-SAT with its default single worker and with 2 (this machine's cores)
RACE_SOLVERS = [("highs", None), ("scip", None), ("cpsat", None), ("cpsat", 2)]
#: (pool, model): paper-190 packing over mode 1; the largest sized partitioning pool that all three finish
RACE_CASES = [(PAPER, "packing"), ("60", "partitioning")]


@lru_cache(maxsize=None)
def _pool(size: str, mode: int = 1):
    from rsbench.formulations.enumerate import enumerate_cycles
    from rsbench.instances.generator import generate, generate_sized

    inst = generate(PAPER, seed=0) if size == PAPER else generate_sized(int(size), 5, seed=0)
    return inst, enumerate_cycles(inst.timetable, inst.params, mode=mode)


@lru_cache(maxsize=None)
def _warm_up() -> None:
    """Import Pyomo and its solver interfaces once, outside every timing."""
    import pyomo.environ  # noqa: F401
    from pyomo.contrib.solver.common.factory import SolverFactory

    from rsbench.formulations.setpartition import build_pyomo_model

    inst, pool = _pool("40")
    for name in ("highs", "scip_direct"):
        SolverFactory(name).available()
    build_pyomo_model(pool, "packing")


def _direct_build_seconds(pool, kind, solver) -> float:
    t0 = time.perf_counter()
    a = ilp_arrays(pool, kind)
    {"highs": build_highs, "scip": build_scip, "cpsat": build_cpsat}[solver](pool, kind, a)
    return time.perf_counter() - t0


def run_case(size: str, kind: str, solver: str, via: str, preset: str, time_limit: float,
             threads: int | None = None) -> dict:
    """One solve, as a JSON-ready dict (also the child process's output).

    Packing runs on the mode-1 pool, partitioning on the mode-2 pool (mode 1
    cannot cover every trip, so partitioning over it is infeasible).
    """
    inst, pool = _pool(size, 1 if kind == "packing" else 2)
    r = solve_pool(pool, kind, solver, via, time_limit=time_limit, preset=preset, threads=threads)
    out = {
        "size": size,
        "kind": kind,
        "solver": solver,
        "via": via,
        "preset": r.raw.get("preset", preset),
        "n_cycles": len(pool),
        "n_trips": pool.n_trips,
        "nnz": int(len(pool.trip_idx)),
        "mode": pool.mode,
        "status": r.status.value,
        "termination": r.termination,
        "objective": r.objective,
        "bound": r.bound,
        "gap": r.gap,
        "nodes": r.raw.get("nodes"),
        "build_seconds": r.raw.get("build_seconds"),
        "solve_seconds": r.raw.get("solve_seconds"),
        "seconds_over_limit": max((r.raw.get("solve_seconds") or 0.0) - time_limit, 0.0),
        "trains": r.raw.get("trains"),
        "threads": threads,
        "options": {k: v for k, v in (r.raw.get("options") or {}).items()},
        "time_limit": time_limit,
        "version": r.version,
    }
    if r.plan is not None:  # every plan is judged by the validator before it is reported
        from rsbench.formulations.validate import validate

        rep = validate(r.plan, inst.timetable, inst.params)
        out.update(valid=rep.valid, complete=rep.complete,
                   validated_objective=rep.weight if kind == "packing" else rep.empty_km)
        if not rep.valid or out["validated_objective"] != r.objective or (kind == "partitioning" and not rep.complete):
            out["status"] = "invalid-plan"
    if via == "pyomo":
        direct = _direct_build_seconds(pool, kind, solver)
        out.update(
            direct_build_seconds=direct,
            pyomo_build_ratio=r.raw["build_seconds"] / max(direct, 1e-9),
            pyomo_model_seconds=r.raw.get("pyomo_model_seconds"),
            pyomo_translate_seconds=r.raw.get("pyomo_translate_seconds"),
        )
    return out


def _run_isolated(*args) -> dict:
    """``run_case`` in a child process, killed KILL_GRACE s after the limit."""
    size, kind, solver, via, preset, time_limit = args[:6]
    kill_after = time_limit + (KILL_GRACE_PYOMO if via == "pyomo" else KILL_GRACE)
    cmd = [sys.executable, os.path.abspath(__file__), "--child", json.dumps(list(args))]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=kill_after)
    except subprocess.TimeoutExpired:
        wall = time.perf_counter() - t0
        return {
            "size": size, "kind": kind, "solver": solver, "via": via, "preset": preset,
            "status": "killed", "termination": f"no answer {kill_after:g} s after start (limit {time_limit:g} s)",
            "seconds_over_limit": wall - time_limit, "time_limit": time_limit,
        }  # fmt: skip
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        return {"status": "child-error", "termination": proc.stderr[-2000:], "preset": preset}
    return json.loads(lines[-1])


def _solve(benchmark, size, kind, solver, via, preset):
    args = (size, kind, solver, via, preset, TIME_LIMIT)
    fn = _run_isolated if size == PAPER else run_case
    if fn is run_case:  # enumerate and import outside the timing
        _pool(size, 1 if kind == "packing" else 2)
        _warm_up()
    out = benchmark.pedantic(fn, args=args, rounds=1, iterations=1)
    benchmark.extra_info.update(out)
    return out


@pytest.mark.parametrize("size", SMALL + [PAPER])
@pytest.mark.parametrize("solver,via", [("highs", "direct"), ("scip", "direct"), ("cpsat", "direct"),
                                        ("highs", "pyomo"), ("scip", "pyomo")])
def test_packing(benchmark, size, solver, via):
    """Packing (the paper's MWIS) with the automatic preset of each solver."""
    out = _solve(benchmark, size, "packing", solver, via, "auto")
    assert out["status"] in ("optimal", "limit"), out["termination"]


@pytest.mark.parametrize("size", PARTITION_SIZES)
@pytest.mark.parametrize("solver", ["highs", "scip", "cpsat"])
def test_partitioning(benchmark, size, solver):
    """Partitioning (min empty km, then trains) over the mode-2 pool."""
    out = _solve(benchmark, size, "partitioning", solver, "direct", "auto")
    assert out["status"] in ("optimal", "limit"), out["termination"]


@pytest.mark.parametrize(
    "solver,preset", [("highs", p) for p in HIGHS_PRESETS] + [("scip", p) for p in SCIP_PRESETS]
)
def test_preset_paper(benchmark, solver, preset):
    """Effect of each option set on paper-190 packing: status, gap, limit honoured."""
    _solve(benchmark, PAPER, "packing", solver, "direct", preset)


def fastest_to_prove(runs: list[dict]) -> str | None:
    """Label of the run that proved optimality in the fewest solve seconds, or None if none did."""
    proved = [r for r in runs if r.get("status") == "optimal"]
    return min(proved, key=lambda r: r["solve_seconds"])["label"] if proved else None


def race(size: str, kind: str, time_limit: float) -> dict:
    """Every entrant of RACE_SOLVERS on one pool, one after the other, each in a child process."""
    runs = []
    for solver, threads in RACE_SOLVERS:
        out = _run_isolated(size, kind, solver, "direct", "auto", time_limit, threads)
        out["label"] = solver if threads is None else f"{solver}-{threads}"
        runs.append(out)
        print(f"race {size} {kind}: {out['label']}: {out.get('status')} objective={out.get('objective')} "
              f"bound={out.get('bound')} gap={out.get('gap')} solve={out.get('solve_seconds')}", flush=True)
    return {"size": size, "kind": kind, "time_limit": time_limit, "runs": runs, "fastest": fastest_to_prove(runs)}


@pytest.mark.parametrize("size,kind", RACE_CASES)
def test_race(benchmark, size, kind):
    """Which of HiGHS, SCIP and CP-SAT proves the optimum fastest (same run, same pool, child processes)."""
    _pool(size, 1 if kind == "packing" else 2)  # enumerated once here; each child enumerates its own
    out = benchmark.pedantic(race, args=(size, kind, RACE_LIMIT), rounds=1, iterations=1)
    benchmark.extra_info.update(out)
    print(f"race {size} {kind}: fastest to prove: {out['fastest']}", flush=True)


@pytest.mark.parametrize("solver", ["highs", "scip", "cpsat"])
def test_build_paper(benchmark, solver):
    """Direct model build alone on paper-190 (3 rounds)."""
    inst, pool = _pool(PAPER)
    benchmark.pedantic(_direct_build_seconds, args=(pool, "packing", solver), rounds=3, iterations=1)
    benchmark.extra_info.update({"n_cycles": len(pool), "nnz": int(len(pool.trip_idx))})


if __name__ == "__main__" and len(sys.argv) == 3 and sys.argv[1] == "--child":
    a = json.loads(sys.argv[2])
    print(json.dumps(run_case(*a)), flush=True)
