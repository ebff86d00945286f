"""Benchmarks of the MWIS solvers and the outer loop on ``paper-190``.

- ``test_greedy_mode1_pool``: greedy (Algorithm 2) on the whole mode-1 pool
  of paper-190 (target: under 10 s), with the seconds of a full exact-degree
  pass and the graph build in ``extra_info`` for scale;
- ``test_method``: whole runs (enumeration, MWIS per round, validation) of
  every method: greedy, dnc with k = 20 and each classical subgraph solver
  (target for exact-clique: under 60 s), dnc with QAOA p = 1, and the
  exact packing ILP per round in HiGHS and SCIP (time limit per round
  ``RSBENCH_SOLVERS_ILP_LIMIT`` seconds, default 60).

Every run puts status, empty km, trains, full km, weight, rounds and the
validator's verdict into ``extra_info``. Run with::

    .venv/bin/python -m pytest bench/benchmarks/bench_solvers.py --benchmark-only \\
        --benchmark-json=/tmp/bench_solvers.json
    .venv/bin/python -m pytest bench/benchmarks/bench_solvers.py --benchmark-only -k "greedy or exact-clique"
"""

from __future__ import annotations

import os
import time
from functools import lru_cache

import pytest

from rsbench.formulations.conflict import ConflictGraph
from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.instances.generator import generate
from rsbench.solvers.api import solve
from rsbench.solvers.greedy import greedy_mwis

ILP_LIMIT = float(os.environ.get("RSBENCH_SOLVERS_ILP_LIMIT", "60"))


@lru_cache(maxsize=1)
def paper():
    return generate("paper-190", seed=0)


@lru_cache(maxsize=1)
def mode1_pool():
    inst = paper()
    return enumerate_cycles(inst.timetable, inst.params, 1)


def test_greedy_mode1_pool(benchmark):
    pool = mode1_pool()
    greedy_mwis(ConflictGraph(pool.select(range(min(len(pool), 2000)))))  # compile outside the timing
    t0 = time.perf_counter()
    g = ConflictGraph(pool)
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    g.degrees()
    all_degrees = time.perf_counter() - t0
    picks, info = benchmark.pedantic(lambda: greedy_mwis(ConflictGraph(pool), seed=0), rounds=3, iterations=1)
    benchmark.extra_info.update(
        {
            "pool": len(pool),
            "picks": info["picks"],
            "weight": info["weight"],
            "trips_serviced": int(pool.n_full[picks].sum()),
            "graph_build_seconds": build,
            "all_exact_degrees_seconds": all_degrees,
            "target_seconds": 10,
        }
    )


METHODS = {
    "greedy": ("greedy", {}),
    "dnc-exact-clique": ("dnc", {"k": 20, "subgraph_solver": "exact-clique"}),
    "dnc-exact-ilp": ("dnc", {"k": 20, "subgraph_solver": "exact-ilp"}),
    "dnc-random": ("dnc", {"k": 20, "subgraph_solver": "random"}),
    "dnc-qaoa-p1": ("dnc", {"k": 20, "subgraph_solver": "qaoa-p1"}),
    "ilp-highs": ("ilp-highs", {"time_limit": ILP_LIMIT}),
    "ilp-scip": ("ilp-scip", {"time_limit": ILP_LIMIT}),
}


@pytest.mark.parametrize("name", list(METHODS))
def test_method(benchmark, name):
    method, opts = METHODS[name]
    inst = paper()
    mode1_pool()  # JIT warm-up of the enumerator outside the timing
    rounds = 1 if method.startswith("ilp") else 2
    res = benchmark.pedantic(lambda: solve(inst, method, seed=0, **opts), rounds=rounds, iterations=1)
    m = res.metrics
    benchmark.extra_info.update(
        {
            "method": method,
            "options": opts,
            "status": res.status.value,
            "termination": res.termination,
            "empty_km": m.get("empty_km"),
            "trains": m.get("trains"),
            "full_km": m.get("full_km"),
            "weight": m.get("weight"),
            "valid": m.get("valid"),
            "complete": m.get("complete"),
            "rounds": len(res.raw.get("rounds", [])),
            "pools": [r["pool"] for r in res.raw.get("rounds", [])],
            "fallbacks": [r.get("fallback") for r in res.raw.get("rounds", []) if r.get("fallback")],
            "target_seconds": 60 if name == "dnc-exact-clique" else None,
        }
    )
    assert res.status.has_solution, res.termination
