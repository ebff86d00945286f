"""Benchmarks of cycle enumeration against the plain pure-Python DFS reference.

Each case enumerates one generated instance with
:func:`rsbench.formulations.enumerate.enumerate_cycles` (numba kernels loaded
first by ``warm_up``, so compile time is not counted) and runs the reference
:func:`tests.oracles.dfs.dfs_enumerate` once in the same process on the same
instance. ``extra_info`` records the pool size (``cycles``, ``pool_mb``), the
fastest enumeration (``seconds``), the reference's time
(``dfs_seconds``), their ratio ``speedup = dfs_seconds / seconds``, and
whether the targets hold (``under_half_second``,
``speedup_at_least_20``, ``pool_under_100mb``); results must agree with the
reference exactly (asserted: correctness, not timing).

Cases: ``paper-190`` in mode 1 (the target: under 0.5 s, at least
20 times faster than the reference, pool under 100 MB), mode 1 at growing
sizes ``generate_sized(n, 5, seed=0)`` for n = 40, 80, 120, 160, 200, and
mode 2 for n = 20, 30, 40::

    .venv/bin/python -m pytest bench/benchmarks/bench_enumerate.py --benchmark-only   # ~1 min
"""

from __future__ import annotations

import time

import pytest

from rsbench.formulations.enumerate import enumerate_cycles, warm_up
from tests.oracles.dfs import dfs_enumerate

ROUNDS = 5


def _instance(name: str):
    from rsbench.instances.generator import generate, generate_sized

    if name == "paper-190":
        return generate("paper-190", seed=0)
    return generate_sized(int(name), 5, seed=0)


def _run(benchmark, name: str, mode: int):
    inst = _instance(name)
    tt, params = inst.timetable, inst.params
    jit = warm_up()
    t0 = time.perf_counter()
    reference = dfs_enumerate(tt, params, mode)
    dfs_seconds = time.perf_counter() - t0
    pool = benchmark.pedantic(enumerate_cycles, args=(tt, params, mode), rounds=ROUNDS, iterations=1)
    seconds = benchmark.stats.stats.min
    got = {pool.key(i): int(pool.maint_stop[i]) for i in range(len(pool))}
    assert len(got) == len(pool)
    assert got == reference
    speedup = dfs_seconds / seconds
    pool_mb = pool.nbytes / 1e6
    benchmark.extra_info.update(
        {
            "instance": inst.name,
            "mode": mode,
            "trips": tt.n_trips,
            "cycles": len(pool),
            "pool_mb": round(pool_mb, 3),
            "seconds": round(seconds, 5),
            "dfs_seconds": round(dfs_seconds, 4),
            "speedup": round(speedup, 1),
            "jit_seconds": round(jit, 3),
            "under_half_second": seconds < 0.5,
            "speedup_at_least_20": speedup >= 20,
            "pool_under_100mb": pool_mb < 100,
        }
    )


def test_paper_190_mode1(benchmark):
    _run(benchmark, "paper-190", 1)


@pytest.mark.parametrize("n", ["40", "80", "120", "160", "200"])
def test_sized_mode1(benchmark, n):
    _run(benchmark, n, 1)


@pytest.mark.parametrize("n", ["20", "30", "40"])
def test_sized_mode2(benchmark, n):
    _run(benchmark, n, 2)
