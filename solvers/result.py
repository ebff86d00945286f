"""One result type for every solver.

Following Pyomo's ``contrib.solver``, a result keeps *why the solver stopped*
(:attr:`Result.termination`, the solver's own words) apart from *what it
returned* (:attr:`Result.status`, one of :class:`Status`).

For a planning method (greedy, divide-and-conquer, ILP, column generation)
the objective is the plan's empty km (minimised) and ``bound`` a proven lower
bound on it; for a formulation-level solve (for example MWIS over a pool)
``sense`` says whether the objective is minimised or maximised.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

from ..formulations.plan import Plan

__all__ = ["Status", "Result", "relative_gap"]


class Status(str, enum.Enum):
    """What a solver returned."""

    OPTIMAL = "optimal"  #: a proven optimum (gap within the solver's tolerance)
    FEASIBLE = "feasible"  #: a solution, no optimality claim (heuristics)
    LIMIT = "limit"  #: a limit stopped the solver; incumbent and bound kept
    INFEASIBLE = "infeasible"  #: proven infeasible
    ERROR = "error"  #: the solver failed; the raw message is kept
    UNAVAILABLE = "unavailable"  #: the solver cannot run here; reason kept

    @property
    def has_solution(self) -> bool:
        return self in (Status.OPTIMAL, Status.FEASIBLE, Status.LIMIT)


def relative_gap(objective: float | None, bound: float | None, sense: str = "min") -> float | None:
    """``|objective - bound| / max(|objective|, 1e-9)``, or None when undefined.

    >>> relative_gap(105.0, 100.0)
    0.047619047619047616
    >>> relative_gap(100.0, 100.0)
    0.0
    >>> relative_gap(None, 3.0) is None
    True
    """
    if objective is None or bound is None:
        return None
    if any(isinstance(v, float) and not math.isfinite(v) for v in (objective, bound)):
        return None
    diff = objective - bound if sense == "min" else bound - objective
    diff = max(diff, 0.0)
    if diff == 0:
        return 0.0
    return diff / max(abs(objective), 1e-9)


@dataclass
class Result:
    """A solver's answer.

    Attributes
    ----------
    solver : str
        Registry name (``"greedy"``, ``"dnc"``, ``"ilp-highs"``, ...).
    status : Status
    plan : Plan or None
        Judged by the validator before it is reported (see ``metrics``).
    objective, bound : float or None
        Incumbent value and proven bound, in the units of ``sense``.
    seconds : float
        Wall time of the solve.
    version : str
        Solver and library versions.
    termination : str
        The solver's own reason for stopping.
    sense : {"min", "max"}
    metrics : dict
        Validator's figures of the plan: empty_km, full_km, trains, weight,
        complete, valid.
    raw : dict
        Solver-specific output (log of rounds, native status, counts, ...).
    cpu_seconds, qpu_seconds : float
        Process CPU time, and time spent on quantum hardware (0 if none).
    """

    solver: str
    status: Status
    plan: Plan | None = None
    objective: float | None = None
    bound: float | None = None
    seconds: float = 0.0
    version: str = ""
    termination: str = ""
    sense: str = "min"
    metrics: dict = field(default_factory=dict)
    raw: dict[str, Any] = field(default_factory=dict)
    cpu_seconds: float = 0.0
    qpu_seconds: float = 0.0

    @property
    def gap(self) -> float | None:
        return relative_gap(self.objective, self.bound, self.sense)

    def summary(self) -> dict:
        """A JSON-ready dict of everything but the plan and the raw output."""
        return {
            "solver": self.solver,
            "status": self.status.value,
            "termination": self.termination,
            "objective": self.objective,
            "bound": self.bound,
            "gap": self.gap,
            "sense": self.sense,
            "seconds": self.seconds,
            "cpu_seconds": self.cpu_seconds,
            "qpu_seconds": self.qpu_seconds,
            "version": self.version,
            **{k: v for k, v in self.metrics.items() if k != "violations"},
        }
