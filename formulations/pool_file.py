"""Pool files: a cycle pool with its instance, and the answers of outside solvers read back.

A **pool file** (``format`` ``rsbench-pool``, ``version`` 1) is one JSON
object that holds everything needed to turn an outside solver's answer into
an rsbench plan and judge it:

.. code-block:: text

    {"format": "rsbench-pool", "version": 1,
     "instance": { ...the rsbench-instance JSON... },
     "mode": 1,
     "source": {"cycles_in_source": 74442, "indices": null, ...},
     "export": {"what": "model", "model": "packing", "format": "mps", "file": "p.mps",
                "names": "column c<j> is cycle j; row t<i> is trip i"},
     "cycles": [
      {"start": "HAM", "maintenance_stop": 0, "legs": ["t003", "t040", {"empty": ["FRA", "HAM"]}]},
      ...]}

``cycles[j]`` is cycle ``j``, written like a plan's cycle
(:mod:`rsbench.formulations.plan`); the exported file names it as ``export``
says: column ``c<j>`` of an MPS / LP model, node ``j + 1`` of a METIS /
DIMACS graph, variable ``j`` of a sparse QUBO, ``b<j>`` of the QUBO's LP.
``source.indices`` are the cycles' indices in the pool they were taken from
(a divide-and-conquer subgraph, or the positive-weight nodes of a graph),
null when the file holds the whole pool. A pool file written without an
export (``rsbench export --pool``) has ``"export": {"what": "pool"}`` and
is a *stored pool*: ``rsbench export`` reads it back instead of enumerating.

:func:`load_pool` re-checks the instance and every cycle with the validator
(each on its own: cycles of a pool share trips) and names the first bad one.

**Solutions** (:func:`read_solution`): the values an outside solver wrote,
in one of

- ``"values"``: lines ``NAME VALUE`` (Gurobi ``.sol``, SCIP's
  ``writeBestSol``/``write solution``, and any solver's plain listing;
  ``#`` comments and SCIP's ``solution status:`` / ``objective value:``
  lines skipped, names not in the file listed as an error);
- ``"highs"``: HiGHS's ``writeSolution`` file (the ``# Columns N`` block);
- ``"cplex"``: CPLEX's XML ``.sol`` (``<variable name=... value=.../>``);
- ``"vector"``: one 0/1 value per line, line ``j + 1`` for cycle / node /
  variable ``j`` (KaMIS's output, a QUBO sampler's bit string one per line).

``"auto"`` picks by content. :func:`solution_to_plan` maps the values to the
chosen cycles through ``export`` and returns the plan, to be judged by
:func:`rsbench.formulations.validate.validate`.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..instances.errors import InstanceError
from ..instances.io import atomic_write_text, instance_from_json, instance_to_json
from ..instances.model import Instance
from .plan import Cycle, EmptyLeg, Plan, PlanFormatError, read_json_file
from .pool import CyclePool, encode_empty

__all__ = [
    "POOL_FORMAT",
    "POOL_VERSION",
    "SOLUTION_FORMATS",
    "PoolFile",
    "pool_to_json",
    "save_pool",
    "load_pool",
    "read_solution",
    "solution_to_plan",
]

POOL_FORMAT = "rsbench-pool"
POOL_VERSION = 1
SOLUTION_FORMATS = ("auto", "values", "highs", "cplex", "vector")


@dataclass(frozen=True, eq=False)
class PoolFile:
    """What a pool file holds: the instance, the pool over its timetable, and the export record."""

    instance: Instance
    pool: CyclePool
    source: dict = field(default_factory=dict)
    export: dict = field(default_factory=lambda: {"what": "pool"})
    path: str = ""


def pool_to_json(instance: Instance, pool: CyclePool, *, source: dict | None = None,
                 export: dict | None = None) -> dict:
    """The pool file's JSON object (see the module docstring)."""
    if pool.timetable is not instance.timetable and pool.timetable.ids != instance.timetable.ids:
        raise ValueError("pool: its timetable is not the instance's")
    return {
        "format": POOL_FORMAT,
        "version": POOL_VERSION,
        "instance": instance_to_json(instance),
        "mode": int(pool.mode),
        "source": dict(source or {}),
        "export": dict(export or {"what": "pool"}),
        "cycles": [pool.cycle(j).to_json() for j in range(len(pool))],
    }


def save_pool(path: str | os.PathLike, instance: Instance, pool: CyclePool, *, source: dict | None = None,
              export: dict | None = None) -> None:
    """Write a pool file atomically, one cycle per line."""
    obj = pool_to_json(instance, pool, source=source, export=export)
    cycles = obj.pop("cycles")
    head = json.dumps(obj, indent=1)[:-2]
    body = ",\n  ".join(json.dumps(c, separators=(",", ":")) for c in cycles)
    atomic_write_text(path, head + (f',\n "cycles": [\n  {body}\n ]\n}}\n' if cycles else ',\n "cycles": []\n}\n'))


def _pool_from_cycles(instance: Instance, mode: int, cycles: list[Cycle], where: str) -> CyclePool:
    tt = instance.timetable
    codes = {c: i for i, c in enumerate(tt.network.codes)}
    k = tt.network.n_stations
    trip = {t: i for i, t in enumerate(tt.ids)}
    rows = []
    for j, c in enumerate(cycles):
        if c.start not in codes:
            raise PlanFormatError(f"{where}.cycles[{j}].start: unknown station {c.start!r}")
        legs = []
        for q, leg in enumerate(c.legs):
            if isinstance(leg, EmptyLeg):
                if leg.origin not in codes or leg.destination not in codes:
                    raise PlanFormatError(f"{where}.cycles[{j}].legs[{q}]: unknown station in {leg}")
                legs.append(encode_empty(codes[leg.origin], codes[leg.destination], k))
            elif leg in trip:
                legs.append(trip[leg])
            else:
                raise PlanFormatError(f"{where}.cycles[{j}].legs[{q}]: unknown trip {leg!r}")
        rows.append((codes[c.start], legs, c.maintenance_stops))
    return CyclePool.from_cycles(tt, mode, rows)


def load_pool(path: str | os.PathLike) -> PoolFile:
    """Read a pool file; every cycle is checked by the validator (errors name the cycle)."""
    from .validate import validate

    where = str(path)
    obj = read_json_file(path)
    if not isinstance(obj, dict) or obj.get("format") != POOL_FORMAT:
        got = obj.get("format") if isinstance(obj, dict) else type(obj).__name__
        raise PlanFormatError(f"{where}.format: expected {POOL_FORMAT!r}, got {got!r}")
    if obj.get("version") != POOL_VERSION:
        raise PlanFormatError(f"{where}.version: expected {POOL_VERSION}, got {obj.get('version')!r}")
    for key, kind in (("instance", dict), ("cycles", list), ("mode", int)):
        if not isinstance(obj.get(key), kind) or isinstance(obj.get(key), bool):
            raise PlanFormatError(f"{where}.{key}: expected {'an object' if kind is dict else 'a ' + kind.__name__}")
    if obj["mode"] not in (1, 2):
        raise PlanFormatError(f"{where}.mode: expected 1 or 2, got {obj['mode']!r}")
    try:
        instance = instance_from_json(obj["instance"], f"{where}: instance")
    except InstanceError as exc:
        raise PlanFormatError(str(exc)) from None
    cycles = [Cycle.from_json(c, f"{where}.cycles[{j}]") for j, c in enumerate(obj["cycles"])]
    pool = _pool_from_cycles(instance, obj["mode"], cycles, where)
    report = validate(Plan(tuple(cycles)), instance.timetable, instance.params)
    if report.cycle_errors:
        j = min(report.cycle_errors)
        raise PlanFormatError(f"{where}.cycles[{j}]: not a feasible cycle: {report.cycle_errors[j][0]}")
    if obj["mode"] == 1 and any(c.empty_legs for c in cycles):
        j = next(j for j, c in enumerate(cycles) if c.empty_legs)
        raise PlanFormatError(f"{where}.cycles[{j}]: an empty leg in a mode-1 pool")
    keys = {pool.key(j) for j in range(len(pool))}
    if len(keys) != len(pool):
        raise PlanFormatError(f"{where}.cycles: a cycle is listed twice (same start and legs)")
    export = obj.get("export", {"what": "pool"})
    if not isinstance(export, dict):
        raise PlanFormatError(f"{where}.export: expected an object")
    return PoolFile(instance, pool, dict(obj.get("source") or {}), export, where)


# --------------------------------------------------------------------------- solutions
_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _value(text: str, where: str) -> float:
    if not _NUMBER.match(text):
        raise PlanFormatError(f"{where}: expected a number, got {text!r}")
    return float(text)


def _detect(lines: list[str]) -> str:
    first = next((ln.strip() for ln in lines if ln.strip()), "")
    if first.startswith("<?xml") or first.startswith("<CPLEXSolution"):
        return "cplex"
    if first == "Model status":
        return "highs"
    data = [ln.split() for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    if data and all(len(d) == 1 for d in data):
        return "vector"
    return "values"


def _read_cplex(text: str, where: str) -> dict[str, float]:
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise PlanFormatError(f"{where}: malformed CPLEX XML solution: {exc}") from None
    out = {}
    for k, var in enumerate(root.iter("variable")):
        name, value = var.get("name"), var.get("value")
        if name is None or value is None:
            raise PlanFormatError(f"{where}: <variable> {k}: expected attributes name and value")
        out[name] = _value(value, f"{where}: <variable name={name!r}>")
    if not out:
        raise PlanFormatError(f"{where}: no <variable> element in the CPLEX solution")
    return out


def _read_highs(lines: list[str], where: str) -> dict[str, float]:
    for i, ln in enumerate(lines):
        m = re.match(r"^# Columns (\d+)$", ln.strip())
        if m:
            n = int(m.group(1))
            block = lines[i + 1 : i + 1 + n]
            if len(block) < n:
                raise PlanFormatError(f"{where}:{i + 1}: '# Columns {n}' but only {len(block)} lines follow")
            out = {}
            for q, row in enumerate(block):
                parts = row.split()
                if len(parts) != 2:
                    raise PlanFormatError(f"{where}:{i + 2 + q}: expected 'NAME VALUE', got {row.strip()!r}")
                out[parts[0]] = _value(parts[1], f"{where}:{i + 2 + q}")
            return out
    raise PlanFormatError(f"{where}: HiGHS solution without a '# Columns N' block (no primal solution?)")


_SCIP_HEADERS = ("solution status:", "objective value:")


def _read_values(lines: list[str], where: str) -> dict[str, float]:
    out = {}
    for i, ln in enumerate(lines, 1):
        s = ln.strip()
        if not s or s.startswith("#") or s.lower().startswith(_SCIP_HEADERS):
            continue
        parts = s.split()
        if len(parts) < 2:
            raise PlanFormatError(f"{where}:{i}: expected 'NAME VALUE', got {s!r}")
        if parts[0] in out:
            raise PlanFormatError(f"{where}:{i}: {parts[0]!r} given twice")
        out[parts[0]] = _value(parts[1], f"{where}:{i}")
    return out


def _read_vector(lines: list[str], where: str) -> list[float]:
    out = []
    for i, ln in enumerate(lines, 1):
        s = ln.strip()
        if not s or s.startswith("#"):
            continue
        parts = s.split()
        if len(parts) != 1:
            raise PlanFormatError(f"{where}:{i}: expected one 0/1 value per line, got {s!r}")
        out.append(_value(parts[0], f"{where}:{i}"))
    return out


def read_solution(path: str | os.PathLike, fmt: str = "auto") -> dict[str, float] | list[float]:
    """The values in an outside solver's solution file: ``{name: value}``, or a list for ``"vector"``."""
    if fmt not in SOLUTION_FORMATS:
        raise ValueError(f"fmt: expected one of {', '.join(SOLUTION_FORMATS)}, got {fmt!r}")
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise PlanFormatError(f"{path}: cannot read: {exc.strerror}") from None
    lines = text.splitlines()
    fmt = _detect(lines) if fmt == "auto" else fmt
    where = str(path)
    if fmt == "cplex":
        return _read_cplex(text, where)
    if fmt == "highs":
        return _read_highs(lines, where)
    if fmt == "vector":
        return _read_vector(lines, where)
    return _read_values(lines, where)


#: variables a solver adds itself and writes into its solution (SCIP: the objective of a quadratic program)
_AUXILIARY = frozenset({"quadobjvar"})


def _naming(export: dict) -> tuple[str, int, int]:
    """``(pattern, base, selected value)`` for the names of the exported file."""
    what = export.get("what")
    if what == "model":
        return "c{}", 0, 1
    if what == "graph":
        return "{}", 1, 1
    if what == "qubo":
        return ("b{}", 0, 0) if export.get("format") == "lp" else ("{}", 0, 1)
    raise PlanFormatError(f"export.what: expected model, graph or qubo in the pool file, got {what!r} "
                          "(a stored pool has no exported file whose answer could be read)")


def solution_to_plan(pool_file: PoolFile, values, *, where: str = "solution") -> tuple[Plan, np.ndarray]:
    """The plan of the cycles an outside solution selects, and their indices in the pool file.

    ``values`` is what :func:`read_solution` returned. Every value must be
    0 or 1 (within 1e-6); a name the export does not have is an error
    (except SCIP's own ``quadobjvar``, the objective of a quadratic program), a
    name left out has the value 0, as solvers that list only nonzeros mean it
    (for the QUBO's LP, where ``b = 0`` selects, a left-out ``b<i>`` is selected).
    """
    pattern, base, sel_value = _naming(pool_file.export)
    n = len(pool_file.pool)
    if isinstance(values, list):
        if len(values) != n:
            raise PlanFormatError(f"{where}: expected {n} values (one per line), got {len(values)}")
        x = np.asarray(values, dtype=float)
        names = [str(j + base) for j in range(n)]
    else:
        index = {pattern.format(j + base): j for j in range(n)}
        unknown = [k for k in values if k not in index and k not in _AUXILIARY]
        if unknown:
            raise PlanFormatError(f"{where}: {unknown[0]!r} is not a name of the exported file "
                                  f"(expected {pattern.format(base)} .. {pattern.format(n - 1 + base)})")
        x = np.zeros(n)  # solvers list nonzeros only: a missing name is 0
        for k, v in values.items():
            if k in index:
                x[index[k]] = v
        names = [pattern.format(j + base) for j in range(n)]
    bad = np.flatnonzero(~(np.isclose(x, 0, atol=1e-6) | np.isclose(x, 1, atol=1e-6)))
    if bad.size:
        j = int(bad[0])
        raise PlanFormatError(f"{where}: {names[j]} = {x[j]:g}; expected 0 or 1")
    chosen = np.flatnonzero(np.rint(x) == sel_value)
    return pool_file.pool.to_plan(chosen), chosen
