"""A fake planning method for harness tests: deterministic figures from the seed.

It is registered only inside tests (the sweep's ``_solve`` indirection is
replaced), so no real solver runs and the harness is tested on its own.
"""

from __future__ import annotations

import time

from rsbench.instances.model import Instance, Network, Timetable, Trip
from rsbench.solvers.result import Result, Status


def tiny_instance() -> Instance:
    """Two stations, two trips that close one cycle."""
    net = Network(codes=("HAM", "BER"), km=[[0, 290], [290, 0]], minutes=[[0, 110], [110, 0]])
    trips = [Trip("t1", "HAM", "BER", 300, 410, 290), Trip("t2", "BER", "HAM", 600, 710, 290)]
    return Instance("tiny", Timetable.from_trips(net, trips, days=1))


def fake_solve(instance, method, *, seed=0, **options):
    """Figures that depend on the seed and k only; ``method="boom"`` raises; sleeps ``delay``."""
    delay = options.get("delay", 0.0)
    if delay:
        time.sleep(delay)
    if options.get("die"):  # the process is killed as the OOM killer would
        import os
        import signal

        os.kill(os.getpid(), signal.SIGKILL)
    if options.get("alloc_gb"):  # ask for more memory than a run may have
        import numpy as np

        np.ones(int(options["alloc_gb"] * 2**30) // 8)
    if options.get("fail"):
        raise RuntimeError(f"planned failure for seed {seed}")
    if "plan_only" in options:  # a plan without metrics: the harness must ask the validator
        from rsbench.formulations.plan import Cycle, Plan

        stop = options["plan_only"]  # 0 valid (maintenance at HAM), 1 invalid (at BER)
        return Result(solver=method, status=Status.FEASIBLE, plan=Plan((Cycle("HAM", ("t1", "t2"), stop),)))
    k = options.get("k") or 20
    empty = 100 + 10 * (seed % 7) - k
    return Result(
        solver=method,
        status=Status.FEASIBLE,
        objective=float(empty),
        bound=50.0 if method == "colgen" else None,
        seconds=0.01,
        metrics={"empty_km": empty, "full_km": 580, "trains": 3 + seed % 3, "weight": 1160 - empty,
                 "complete": True, "valid": True},
        raw={"rounds": 2, "big": list(range(3))},
    )
