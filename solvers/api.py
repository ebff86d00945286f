"""One entry point for every planning method: :func:`solve`.

``solve(instance, method, seed=..., options=None, **overrides)``

1. looks ``method`` up in :data:`rsbench.solvers.registry.METHODS` (an
   unknown name raises :class:`~rsbench.solvers.registry.UnknownNameError`
   listing the valid ones);
2. checks availability: an unavailable method returns a Result with status
   ``UNAVAILABLE`` and the reason, without running;
3. checks the option names against the fields of the method's options
   class (an unknown option raises ValueError listing the valid ones; the
   options class itself checks the values: ``k < 1``, a negative
   threshold, ...);
4. runs it;
5. judges every plan with :func:`rsbench.formulations.validate.validate`
   and puts the figures into ``Result.metrics`` (empty_km, full_km, trains,
   weight, valid, complete, violations). A plan that is not valid, or not
   complete, or whose reported objective disagrees with the validator, turns
   the status into ``ERROR`` (the plan is kept for inspection): an invalid
   plan is never reported as a success.
"""

from __future__ import annotations

import inspect
import time

from ..instances.model import Instance
from . import registry
from .options import callable_option_names, option_names
from .result import Result, Status

__all__ = ["solve", "method_options", "judge"]


def method_options(method: str) -> list[str]:
    """Names of the options a method accepts (``seed`` excluded): its options class's fields."""
    spec = registry.get_method(method)
    cls = spec.options_class()
    if cls is not None:
        return option_names(cls)
    return [n for n in callable_option_names(spec.load()) if n not in ("seed", "options")]


def _check_options(method: str, options: dict) -> None:
    spec = registry.get_method(method)
    if spec.options is None and any(
        p.kind == p.VAR_KEYWORD for p in inspect.signature(spec.load()).parameters.values()
    ):
        return
    valid = method_options(method)
    bad = sorted(set(options) - set(valid))
    if bad:
        raise ValueError(f"method {method!r}: unknown option(s) {', '.join(bad)}; valid: {', '.join(valid)}")


def judge(result: Result, instance: Instance) -> Result:
    """Put the validator's figures of ``result.plan`` into ``result.metrics`` (in place).

    A plan that is not valid, or not complete, or whose reported objective
    disagrees with the validator's figures, turns the status into ``ERROR``
    (the plan is kept for inspection, the claimed status in
    ``raw["claimed_status"]``). The objective is the one named in
    ``raw["plan_objective"]`` (:class:`~rsbench.formulations.objective.Objective`;
    absent: empty km); ``metrics["objective_name"]`` names it.
    """
    from ..formulations.objective import Objective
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
        "objective_name": Objective.from_dict(result.raw.get("plan_objective")).name,
    }
    problems = []
    if not rep.valid:
        problems.append(f"invalid plan ({len(rep.violations)} violations; first: {rep.violations[0]})")
    elif not rep.complete:
        problems.append(f"incomplete plan ({len(rep.missing_trips)} trips unserviced)")
    objective = Objective.from_dict(result.raw.get("plan_objective"))
    expected = objective.value(int(rep.trains), int(rep.empty_km))
    if result.sense == "min" and result.objective is not None and result.objective != expected:
        what = "empty km" if objective.name == "empty-km" else f"{objective.name} objective"
        problems.append(f"reported {what} {result.objective:g} but the validator finds {expected:g}")
    if problems and result.status.has_solution:
        result.raw["claimed_status"] = result.status.value
        result.status = Status.ERROR
        result.termination = "; ".join(problems) + (f" (solver said: {result.termination})" if result.termination else "")
    return result


def solve(instance: Instance, method: str, *, seed: int = 0, options=None, **overrides) -> Result:
    """Run a planning method on ``instance`` and validate its plan.

    Parameters
    ----------
    instance : Instance
    method : str
        A name of :data:`rsbench.solvers.registry.METHODS` (``greedy``,
        ``dnc``, ``ilp-highs``, ``ilp-scip``, ``colgen``, ``enumerate``).
    seed : int
        Every random choice of the method derives from it.
    options : optional
        An instance of the method's options class (for example
        :class:`~rsbench.solvers.dnc.DncOptions`).
    **overrides
        Fields of the method's options class (see :func:`method_options`).

    Returns
    -------
    Result
        ``metrics`` holds the validator's figures whenever there is a plan.
        A method that finds at run time that it cannot run (raising
        :class:`~rsbench.solvers.registry.UnavailableError`, say an
        unreachable quantum computer) gives status ``unavailable`` with the
        reason; one that proves that no complete plan exists (raising
        :class:`~rsbench.solvers.registry.InfeasibleError`) gives
        ``infeasible``.

    Examples
    --------
    >>> from rsbench.solvers.api import solve
    >>> solve(None, "magic")
    Traceback (most recent call last):
    ...
    rsbench.solvers.registry.UnknownNameError: unknown method 'magic'; valid: greedy, dnc, ilp-highs, ilp-scip, ilp-cpsat, colgen, enumerate
    """
    spec = registry.get_method(method)
    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise ValueError(f"seed: expected a whole number >= 0 and < 2**63, got {seed!r}")
    avail = spec.availability()
    if not avail:
        return Result(method, Status.UNAVAILABLE, termination=avail.reason)
    run = spec.load()
    _check_options(method, overrides)
    kwargs = dict(overrides)
    if options is not None:
        kwargs["options"] = options
    t0 = time.perf_counter()
    try:
        result = run(instance, seed=seed, **kwargs)
    except registry.UnavailableError as exc:
        return Result(method, Status.UNAVAILABLE, termination=str(exc), seconds=time.perf_counter() - t0)
    except registry.InfeasibleError as exc:
        return Result(method, Status.INFEASIBLE, termination=str(exc), seconds=time.perf_counter() - t0)
    if not isinstance(result, Result):
        raise TypeError(f"method {method!r} returned {type(result).__name__}, expected a Result")
    if not result.seconds:
        result.seconds = time.perf_counter() - t0
    if result.plan is not None:
        judge(result, instance)
    elif result.status.has_solution and spec.plans:
        result.raw["claimed_status"] = result.status.value
        result.status = Status.ERROR
        result.termination = f"status {result.raw['claimed_status']} without a plan"
    return result
