"""A fake planning method for harness tests: deterministic figures from the seed.

Two ways in, both only inside tests: the sweep's ``_solve`` indirection is
replaced by :func:`fake_solve` (so configs naming ``greedy`` or ``dnc`` run
no real solver), and the method ``fake`` is registered with its own options
class :class:`FakeOptions` (:func:`register_fake`), whose fields are the
harness-test knobs (``delay``, ``fail``, ``plan_only``, ``die``,
``alloc_gb``): the sweep's up-front option check refuses them for any other
method, as it should.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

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


@dataclass(frozen=True)
class FakeOptions:
    """Options of the ``fake`` method: what :func:`fake_solve` does besides returning figures."""

    delay: float = 0.0
    fail: bool = False
    plan_only: int | None = None
    die: bool = False
    alloc_gb: float = 0.0
    k: int | None = None

    def __post_init__(self):
        if isinstance(self.delay, bool) or not isinstance(self.delay, (int, float)) or self.delay < 0:
            raise ValueError(f"delay: expected seconds >= 0, got {self.delay!r}")


def run_fake(instance, *, seed: int = 0, options: FakeOptions | None = None, **overrides):
    """The registered target of ``fake``: the figures of :func:`fake_solve` without its side effects.

    The sweep tests replace the harness's ``_solve`` by :func:`fake_solve`,
    which sleeps, fails or dies as asked; this target is what the run
    child's warm-up calls (:func:`rsbench.solvers.warmup.warm_up`), which
    must not sleep or die before the run's clock starts.
    """
    from rsbench.solvers.options import make_options

    opts = make_options(FakeOptions, options, overrides)
    given = {"k": opts.k} if opts.k is not None else {}
    if opts.plan_only is not None:
        given["plan_only"] = opts.plan_only
    return fake_solve(instance, "fake", seed=seed, **given)


def register_fake(monkeypatch=None):
    """Register the method ``fake`` (with ``monkeypatch``: undone after the test)."""
    from rsbench.solvers import registry

    spec = registry.SolverSpec("fake", run_fake, "a fake method for harness tests", options=FakeOptions)
    if monkeypatch is not None:
        monkeypatch.setitem(registry.METHODS, "fake", spec)
    else:
        registry.register_method(spec)
    return spec


def write_inputs(folder):
    """The tiny instance as ``inst.json`` and ``trips.csv``, a valid ``plan.json`` of it, a ``sweep.toml``
    over it and a results file ``r.jsonl`` of one record, in ``folder``; returns ``folder``."""
    import json

    from rsbench.instances.io import save_instance, write_trips_csv
    from rsbench.records import Record, RunSpec

    inst = tiny_instance()
    save_instance(inst, folder / "inst.json")
    write_trips_csv(inst.timetable, folder / "trips.csv")
    plan = {"format": "rsbench-plan", "version": 1, "instance": "tiny",
            "cycles": [{"start": "HAM", "maintenance_stop": 0, "legs": ["t1", "t2"]}]}
    (folder / "plan.json").write_text(json.dumps(plan))
    (folder / "sweep.toml").write_text('[[runs]]\ninstances = [{file = "inst.json"}]\nmethods = ["greedy"]\n')
    rec = Record(RunSpec({"preset": "paper-190", "seed": 0}, "greedy", 0, {"threshold": 40}), status="feasible",
                 wall_seconds=1.0, empty_km=10, trains=2, instance_info={"name": "p", "trips": 190}).provenance()
    (folder / "r.jsonl").write_text(rec.to_json() + "\n")
    return folder
