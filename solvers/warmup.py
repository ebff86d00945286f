"""Compile (or load from numba's cache) what a method needs, before any clock starts.

A time budget or a run timeout measures the method, never imports or JIT
compilation: the first call of a numba kernel in a fresh environment
compiles it, which takes seconds to a minute on a cold cache. Callers that
start a clock (a method with a ``time_limit``, see
:func:`rsbench.solvers.pipeline.run_clock`; the sweep's run timeout) first
call :func:`warm_up`, which

1. calls every kernel module's own ``warm_up()`` (:data:`KERNEL_WARMERS`),
   which compiles each kernel for the argument types it is used with, and
2. runs the method once, with the same options, on a tiny generated
   instance, so that the imports and kernels of its actual code path are
   loaded too.

It is done once per process for each (method, options); errors of the tiny
run are ignored (the real run reports them).
"""

from __future__ import annotations

import importlib
import json
import time

__all__ = ["KERNEL_WARMERS", "warm_up", "warm_kernels"]

#: "module:function" of the kernel warm-ups, relative to the rsbench package
KERNEL_WARMERS = ("formulations.enumerate:warm_up",)

_DONE: set[str] = set()
_KERNELS_DONE = False


def warm_kernels() -> float:
    """Run every kernel warm-up of :data:`KERNEL_WARMERS` once per process; returns the seconds taken."""
    global _KERNELS_DONE
    if _KERNELS_DONE:
        return 0.0
    t0 = time.perf_counter()
    for ref in KERNEL_WARMERS:
        module, func = ref.split(":")
        getattr(importlib.import_module(f"rsbench.{module}"), func)()
    _KERNELS_DONE = True
    return time.perf_counter() - t0


def warm_up(method: str, options: dict | None = None) -> float:
    """Compile and import what ``method`` with ``options`` needs; returns the seconds taken (0 if done)."""
    options = dict(options or {})
    try:
        key = json.dumps([method, options], sort_keys=True, default=str)
    except (TypeError, ValueError):
        key = method
    if key in _DONE:
        return 0.0
    _DONE.add(key)  # first: the tiny run below asks for its own warm-up
    t0 = time.perf_counter()
    warm_kernels()
    from ..instances.generator import generate_sized
    from . import registry

    spec = registry.get_method(method)
    if spec.availability():
        tiny = generate_sized(8, 3, seed=0)
        try:
            spec.load()(tiny, seed=0, **options)
        except Exception:  # noqa: BLE001 - the real run reports what fails
            pass
    return time.perf_counter() - t0
