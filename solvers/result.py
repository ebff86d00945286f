"""One result type for every solver.

Following Pyomo's ``contrib.solver``, a result keeps *why the solver stopped*
(:attr:`Result.termination`, the solver's own words) apart from *what it
returned* (:attr:`Result.status`, one of :class:`Status`).

For a planning method (greedy, divide-and-conquer, ILP, column generation)
the objective is the plan's empty km (minimised), or the value of the
objective option where a method has one (``objective = "trains"`` or
``"cost"`` of the ILP methods: :class:`rsbench.formulations.objective.Objective`),
and ``bound`` a proven lower bound on that value; for a formulation-level solve (for example MWIS over a pool)
``sense`` says whether the objective is minimised or maximised.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

from ..formulations.plan import Plan

__all__ = ["Status", "Result", "relative_gap", "jsonable"]


def jsonable(obj):
    """``obj`` with numpy scalars and arrays turned into plain JSON values (NaN -> None).

    >>> import numpy as np
    >>> jsonable({"a": np.int64(3), "b": np.arange(2), "c": float("nan")})
    {'a': 3, 'b': [0, 1], 'c': None}
    """
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return jsonable(float(obj))
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, float) and (obj != obj or obj in (float("inf"), float("-inf"))):
        return None
    if obj is None or isinstance(obj, (str, int, float, bool)):
        return obj
    if isinstance(obj, enum.Enum):
        return jsonable(obj.value)
    return str(obj)


def _fmt(v) -> str:
    return f"{v:.0f}" if isinstance(v, float) and v.is_integer() else f"{v:g}"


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
    cpu_seconds : float
        Process CPU time.
    qpu_seconds : float or None
        Execution time on quantum hardware as the backend reports it: 0 for
        a classical run, None ("none") when a quantum backend does not say
        (fake backends, or a timeline without execution times).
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
    qpu_seconds: float | None = 0.0

    @property
    def gap(self) -> float | None:
        return relative_gap(self.objective, self.bound, self.sense)

    def __repr__(self) -> str:
        """One short line: solver, status, the validated plan's figures, bound and gap, seconds.

        >>> Result("colgen", Status.OPTIMAL, objective=6927.0, bound=6927.0, seconds=2.5,
        ...        metrics={"empty_km": 6927, "trains": 47})
        Result(colgen, optimal, empty_km=6927, bound=6927, gap=0.00%, trains=47, 2.50 s)
        >>> Result("colgen", Status.UNAVAILABLE, termination="needs highspy")
        Result(colgen, unavailable: needs highspy)
        """
        if not self.status.has_solution and self.objective is None:
            why = f": {self.termination[:120]}" if self.termination else ""
            return f"Result({self.solver}, {self.status.value}{why})"
        parts = [self.solver, self.status.value]
        name = "empty_km" if self.sense == "min" else "objective"
        value = self.metrics.get("empty_km", self.objective) if self.sense == "min" else self.objective
        if value is not None:
            parts.append(f"{name}={_fmt(value)}")
        if self.bound is not None:
            parts.append(f"bound={_fmt(self.bound)}")
            if self.gap is not None:
                parts.append(f"gap={self.gap:.2%}")
        if "trains" in self.metrics:
            parts.append(f"trains={self.metrics['trains']}")
        parts.append(f"{self.seconds:.2f} s")
        return f"Result({', '.join(parts)})"

    def to_dict(self, *, plan: bool = False, raw: bool = False) -> dict:
        """A JSON-ready dict: :meth:`summary`, plus the plan (``rsbench-plan`` JSON) and the raw output on request."""
        out = self.summary()
        out["violations"] = list(self.metrics.get("violations", []))
        if plan:
            out["plan"] = self.plan.to_json() if self.plan is not None else None
        if raw:
            out["raw"] = jsonable(self.raw)
        return jsonable(out)

    def table(self, instance=None) -> str:
        """The readable summary the command line prints: status, plan figures, bound, times and the rounds."""
        m = self.metrics
        lines = []
        if instance is not None:
            tt = instance.timetable
            lines.append(f"instance   {instance.name} ({tt.n_trips} trips, {instance.network.n_stations} stations, "
                         f"{tt.days} days)")
        lines.append(f"method     {self.solver}  status {self.status.value}  ({self.termination})")
        if m:
            lines.append(
                f"plan       empty km {m['empty_km']}  trains {m['trains']}  full km {m['full_km']}  "
                f"weight {m['weight']}  valid {m['valid']}  complete {m['complete']}"
            )
        if self.bound is not None:
            gap = "n/a" if self.gap is None else f"{self.gap:.4%}"
            lines.append(f"bound      {self.bound:g}  gap {gap}")
        if "cycles" in self.raw:
            lines.append(f"cycles     {self.raw['cycles']}")
        qpu = "none" if self.qpu_seconds is None else f"{self.qpu_seconds:.2f} s"
        lines.append(f"time       {self.seconds:.2f} s wall, {self.cpu_seconds:.2f} s CPU, {qpu} QPU")
        for r in self.raw.get("rounds", []):
            extra = ""
            if r.get("fallback"):
                extra += f"  fallback {r['fallback']}"
            if r.get("released"):
                extra += f"  released {r['released']}"
            if r.get("budget_hits"):
                extra += f"  batch {r['batch']}/{r['unserviced']}"
            lines.append(
                f"  round {r['round']}: mode {r['mode']}  unserviced {r['unserviced']}  pool {r['pool']}  "
                f"cycles {r.get('cycles', 0)}  serviced {r.get('serviced', 0)}  "
                f"{r.get('enumerate_seconds', 0.0) + r.get('mwis_seconds', 0.0):.2f} s{extra}"
            )
        return "\n".join(lines)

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
