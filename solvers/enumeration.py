"""The ``enumerate`` method: count the cycle pool of a mode.

It plans nothing: the Result has no plan, status ``optimal`` when every
cycle was enumerated (``raw["cycles"]`` is the pool size) and ``limit`` when
a budget stopped the enumeration (``raw["cycles"]`` is the count so far).
The sweeps use it for the cycle counts of the paper's appendix.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from ..instances.args import optional_seconds, optional_whole
from .options import Options, make_options
from .result import Result, Status

__all__ = ["EnumerateOptions", "run_enumerate"]


@dataclass(frozen=True)
class EnumerateOptions(Options):
    """Options of ``enumerate``: the mode and the budgets of :func:`~rsbench.formulations.enumerate.enumerate_cycles`."""

    mode: int = field(default=1, metadata={"in_key": True})
    max_cycles: int | None = None
    max_seconds: float | None = None

    def __post_init__(self):
        if isinstance(self.mode, bool) or self.mode not in (1, 2):
            raise ValueError(f"mode: expected 1 or 2, got {self.mode!r}")
        optional_whole(self.max_cycles, "max_cycles", 1)
        optional_seconds(self.max_seconds, "max_seconds")


def run_enumerate(instance, *, seed: int = 0, options: EnumerateOptions | None = None, **overrides) -> Result:
    """Count the cycles of ``instance`` in ``mode`` (``seed`` is unused: the count is deterministic)."""
    from ..formulations.enumerate import EnumerationBudgetError, enumerate_cycles, warm_up

    opts = make_options(EnumerateOptions, options, overrides)
    warm_up()  # compile the kernels before the clock starts
    t0, c0 = time.perf_counter(), time.process_time()
    raw = {"mode": opts.mode, "options": opts.to_dict()}
    try:
        pool = enumerate_cycles(instance.timetable, instance.params, opts.mode,
                                max_cycles=opts.max_cycles, max_seconds=opts.max_seconds)
    except EnumerationBudgetError as exc:
        raw.update(cycles=int(exc.found), enumerate_seconds=time.perf_counter() - t0)
        return Result("enumerate", Status.LIMIT, termination=f"budget exceeded: {exc}", raw=raw,
                      seconds=time.perf_counter() - t0, cpu_seconds=time.process_time() - c0)
    raw.update(cycles=int(len(pool)), enumerate_seconds=time.perf_counter() - t0)
    return Result("enumerate", Status.OPTIMAL, termination="enumerated every cycle", raw=raw,
                  seconds=time.perf_counter() - t0, cpu_seconds=time.process_time() - c0)
