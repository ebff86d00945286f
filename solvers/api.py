"""One entry point for every planning method: :func:`solve`.

``solve(instance, method, seed=..., **options)``

1. looks ``method`` up in :data:`rsbench.solvers.registry.METHODS` (an
   unknown name raises :class:`~rsbench.solvers.registry.UnknownNameError`
   listing the valid ones);
2. checks availability: an unavailable method returns a Result with status
   ``UNAVAILABLE`` and the reason, without running;
3. checks the option names against the method's keyword arguments (an
   unknown option raises ValueError listing the valid ones; the method
   itself checks the values: ``k < 1``, a negative threshold, ...);
4. runs it;
5. judges every plan with :func:`rsbench.formulations.validate.validate`
   and puts the figures into ``Result.metrics`` (empty_km, full_km, trains,
   weight, valid, complete, violations). A plan that is not valid, or not
   complete, or whose reported empty km disagree with the validator, turns
   the status into ``ERROR`` (the plan is kept for inspection): an invalid
   plan is never reported as a success.
"""

from __future__ import annotations

import inspect
import time

from ..instances.model import Instance
from . import registry
from .result import Result, Status

__all__ = ["solve", "method_options"]


def method_options(method: str) -> list[str]:
    """Names of the keyword options a method accepts (``seed`` excluded)."""
    run = registry.get_method(method).load()
    params = inspect.signature(run).parameters
    return [n for n, p in params.items() if p.kind == p.KEYWORD_ONLY and n != "seed"]


def _check_options(method: str, run, options: dict) -> None:
    params = inspect.signature(run).parameters
    if any(p.kind == p.VAR_KEYWORD for p in params.values()):
        return
    valid = [n for n, p in params.items() if p.kind == p.KEYWORD_ONLY and n != "seed"]
    bad = sorted(set(options) - set(valid))
    if bad:
        raise ValueError(f"method {method!r}: unknown option(s) {', '.join(bad)}; valid: {', '.join(valid)}")


def _judge(result: Result, instance: Instance) -> Result:
    from ..formulations.validate import validate

    rep = validate(result.plan, instance.timetable, instance.params)
    result.metrics = {
        "empty_km": int(rep.empty_km),
        "full_km": int(rep.full_km),
        "trains": int(rep.trains),
        "weight": int(rep.weight),
        "valid": bool(rep.valid),
        "complete": bool(rep.complete),
        "violations": list(rep.violations),
    }
    problems = []
    if not rep.valid:
        problems.append(f"invalid plan ({len(rep.violations)} violations; first: {rep.violations[0]})")
    elif not rep.complete:
        problems.append(f"incomplete plan ({len(rep.missing_trips)} trips unserviced)")
    if result.sense == "min" and result.objective is not None and result.objective != rep.empty_km:
        problems.append(f"reported empty km {result.objective:g} but the validator finds {rep.empty_km}")
    if problems and result.status.has_solution:
        result.raw["claimed_status"] = result.status.value
        result.status = Status.ERROR
        result.termination = "; ".join(problems) + (f" (solver said: {result.termination})" if result.termination else "")
    return result


def solve(instance: Instance, method: str, *, seed: int = 0, **options) -> Result:
    """Run a planning method on ``instance`` and validate its plan.

    Parameters
    ----------
    instance : Instance
    method : str
        A name of :data:`rsbench.solvers.registry.METHODS` (``greedy``,
        ``dnc``, ``ilp-highs``, ``ilp-scip``, ``colgen``).
    seed : int
        Every random choice of the method derives from it.
    **options
        The method's keyword options (see :func:`method_options`).

    Returns
    -------
    Result
        ``metrics`` holds the validator's figures whenever there is a plan.

    Examples
    --------
    >>> from rsbench.solvers.api import solve
    >>> solve(None, "magic")
    Traceback (most recent call last):
    ...
    rsbench.solvers.registry.UnknownNameError: unknown method 'magic'; valid: greedy, dnc, ilp-highs, ilp-scip, colgen
    """
    spec = registry.get_method(method)
    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed: expected a whole number >= 0, got {seed!r}")
    avail = spec.availability()
    if not avail:
        return Result(method, Status.UNAVAILABLE, termination=avail.reason)
    run = spec.load()
    _check_options(method, run, options)
    t0 = time.perf_counter()
    result = run(instance, seed=seed, **options)
    if not isinstance(result, Result):
        raise TypeError(f"method {method!r} returned {type(result).__name__}, expected a Result")
    if not result.seconds:
        result.seconds = time.perf_counter() - t0
    if result.plan is not None:
        _judge(result, instance)
    elif result.status.has_solution:
        result.raw["claimed_status"] = result.status.value
        result.status = Status.ERROR
        result.termination = f"status {result.raw['claimed_status']} without a plan"
    return result
