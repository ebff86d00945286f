"""Every planning method on timetables of growing size, with its gap to the proven bound.

For each instance (``generate_sized(n, 5)`` for n = 60, 120, 250 and the
``paper-190`` preset) the column-generation bound is computed once, outside
the timing, and every method's run records in ``extra_info``: status, empty
km, trains, full km, weight, validity, and ``gap_to_bound`` =
(empty km - bound) / empty km against that best known bound. The exact
per-round ILP methods are in ``bench_solvers.py`` / ``bench_ilp.py`` (their
2-minute limits per round would dominate this file). Run with::

    .venv/bin/python -m pytest bench/benchmarks/bench_methods.py --benchmark-only \\
        --benchmark-json=/tmp/bench_methods.json
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from rsbench.instances.generator import generate, generate_sized
from rsbench.solvers.api import solve
from rsbench.solvers.result import relative_gap

INSTANCES = {
    "n60-m5": lambda: generate_sized(60, 5, seed=0),
    "n120-m5": lambda: generate_sized(120, 5, seed=0),
    "paper-190": lambda: generate("paper-190", seed=0),
    "n250-m5": lambda: generate_sized(250, 5, seed=0),
}

METHODS = {
    "greedy": ("greedy", {}),
    "dnc-exact-clique": ("dnc", {"k": 20, "subgraph_solver": "exact-clique"}),
    "dnc-random": ("dnc", {"k": 20, "subgraph_solver": "random"}),
    "dnc-qaoa-p1": ("dnc", {"k": 20, "subgraph_solver": "qaoa-p1"}),
    "dnc-qaoa-p5": ("dnc", {"k": 20, "subgraph_solver": "qaoa-p5"}),
    "dnc-qaoa-iqm-fake-garnet-k5": ("dnc", {"k": 5, "subgraph_solver": "qaoa-iqm"}),
    "colgen": ("colgen", {"time_limit": 120.0}),
}


@lru_cache(maxsize=None)
def instance(name: str):
    return INSTANCES[name]()


@lru_cache(maxsize=None)
def bound(name: str) -> float | None:
    """Best known lower bound on empty km: column generation's proven bound."""
    res = solve(instance(name), "colgen", seed=0, time_limit=120.0)
    return res.bound


@pytest.mark.parametrize("method_name", list(METHODS))
@pytest.mark.parametrize("inst_name", list(INSTANCES))
def test_method_on_size(benchmark, inst_name, method_name):
    method, opts = METHODS[method_name]
    if method_name.startswith("dnc-qaoa-iqm") and inst_name != "n60-m5":
        pytest.skip("noisy fake-backend simulation: only on the smallest instance (seconds per subgraph)")
    inst = instance(inst_name)
    lb = bound(inst_name)
    res = benchmark.pedantic(lambda: solve(inst, method, seed=0, **opts), rounds=1, iterations=1)
    m = res.metrics
    benchmark.extra_info.update(
        {
            "instance": inst_name,
            "trips": inst.timetable.n_trips,
            "method": method,
            "options": opts,
            "status": res.status.value,
            "empty_km": m.get("empty_km"),
            "trains": m.get("trains"),
            "full_km": m.get("full_km"),
            "weight": m.get("weight"),
            "valid": m.get("valid"),
            "complete": m.get("complete"),
            "bound": lb,
            "gap_to_bound": relative_gap(m.get("empty_km"), lb),
        }
    )
    assert res.status.has_solution and m.get("valid") and m.get("complete"), res.termination
