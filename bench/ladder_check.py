"""Check instances of the scale ladder: serviceability, and sampled cycles judged by the validator.

``python -m rsbench.ladder_check FILE [FILE ...] [--seed S] [--budget N]``

For each instance file: :func:`~rsbench.instances.checks.unserviceable_trips`
under its own parameters, with its first maintenance station alone, and
under the rule ``"once"``; then, for mode 1 with 60 and 100 random legs and
mode 2 with 12 and 16 random legs, every cycle of the sub-timetable is
enumerated under the instance's parameters (a cycle of a subset of the legs
is a cycle of the instance) and up to 5,000 of them are judged by
:func:`~rsbench.formulations.validate.validate` against the whole instance,
once under its parameters and once under ``"once"`` (a contrast: the
cycles with several stops or long stretches must fail there). A pool over
``--budget`` cycles is reported as such and not sampled. One line per
check on stdout; the seed of leg and cycle sampling is ``seed + days``.
"""

from __future__ import annotations

import argparse
import time

__all__ = ["check_instance", "main"]

SAMPLES = ((1, 60), (1, 100), (2, 12), (2, 16))
JUDGED = 5000


def check_instance(path: str, seed: int = 100, budget: int = 500_000) -> list[str]:
    """The report lines of one instance file (see the module docstring)."""
    import numpy as np

    from .formulations.enumerate import EnumerationBudgetError, enumerate_cycles, warm_up
    from .formulations.validate import validate
    from .instances.checks import unserviceable_trips
    from .instances.io import load_instance

    warm_up()
    inst = load_instance(path)
    tt, p = inst.timetable, inst.params
    once = p.replace(maintenance_rule="once")
    t0 = time.perf_counter()
    bad = unserviceable_trips(inst)
    sec = time.perf_counter() - t0
    bad_one = unserviceable_trips(inst.replace(params=p.replace(maintenance_stations=p.maintenance_stations[:1])))
    bad_once = unserviceable_trips(inst.replace(params=once))
    lines = [
        f"{path}: {tt.n_trips} legs, {tt.days} days, rule {p.maintenance_rule}, stations "
        f"{','.join(p.maintenance_stations)}, l_max {p.l_max_km} km; unserviceable trips {len(bad)} "
        f"({sec:.2f} s){': ' + ', '.join(bad) if bad else ''}; with {p.maintenance_stations[0]} alone "
        f"{len(bad_one)}; under 'once' {len(bad_once)}"
    ]
    rng = np.random.default_rng(seed + tt.days)
    for mode, size in SAMPLES:
        size = min(size, tt.n_trips)
        sub = tt.subset(np.sort(rng.choice(tt.n_trips, size=size, replace=False)))
        t0 = time.perf_counter()
        try:
            pool = enumerate_cycles(sub, p, mode, max_cycles=budget)
        except EnumerationBudgetError:
            lines.append(f"  mode {mode}, {size} random legs: over the {budget:,}-cycle budget, not sampled")
            continue
        sec = time.perf_counter() - t0
        if len(pool) == 0:
            lines.append(f"  mode {mode}, {size} random legs: no cycle")
            continue
        take = rng.choice(len(pool), size=min(len(pool), JUDGED), replace=False)
        plan = pool.to_plan(take)
        errors = len(validate(plan, tt, p).cycle_errors)
        errors_once = len(validate(plan, tt, once).cycle_errors)
        stops = np.array([len(pool.stops_of(int(i))) for i in take])
        lines.append(
            f"  mode {mode}, {size} random legs: {len(pool):,} cycles ({sec:.2f} s), {len(take):,} judged: "
            f"{errors} invalid (under 'once': {errors_once}); maintenance stops per cycle max {stops.max()}, "
            f"mean {stops.mean():.2f}"
        )
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rsbench.ladder_check", description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", metavar="FILE", help="instance JSON files")
    ap.add_argument("--seed", type=int, default=100, help="seed of the sampling, plus the instance's days")
    ap.add_argument("--budget", type=int, default=500_000, help="most cycles per sampled pool")
    args = ap.parse_args(argv)
    failed = False
    for path in args.files:
        for line in check_instance(path, args.seed, args.budget):
            failed |= "invalid" in line and not line.split(" judged: ")[1].startswith("0 invalid")
            print(line, flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
