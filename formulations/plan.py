"""Plans: sets of cycles, in terms of trip ids and station codes.

A plan is independent of any solver's internal numbering: a cycle names its
start station, its legs (a scheduled trip by id, or an empty trip between two
stations) and the stops at which maintenance happens (one under the
maintenance rule ``"once"``, one or more under ``"interval"``). The validator
(:mod:`rsbench.formulations.validate`) judges a plan against a timetable.

Stops of a cycle with legs ``l_0 .. l_{L-1}``: stop ``0`` is the wait at the
start station from minute 0 to the first departure, stop ``k`` (``0 < k < L``)
the wait between the arrival of ``l_{k-1}`` and the departure of ``l_k``, and
stop ``L`` the wait from the last arrival to the end of the period.

Plan file format (JSON)::

    {"format": "rsbench-plan", "version": 1,
     "instance": "paper-190",
     "cycles": [{"start": "HAM", "maintenance_stop": 0,
                 "legs": ["t001", {"empty": ["FRA", "HAM"]}]}]}

A cycle with several maintenance stops (rule ``"interval"``) also has
``"maintenance_stops": [0, 4, 9]`` (ascending; ``maintenance_stop`` is its
first entry and may be left out). Files with one stop per cycle are written
exactly as before.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

from ..instances.files import atomic_write_text, load_json

__all__ = ["EmptyLeg", "Leg", "Cycle", "Plan", "PlanFormatError", "write_json_atomic", "read_json_file"]

PLAN_FORMAT = "rsbench-plan"
PLAN_VERSION = 1


class PlanFormatError(ValueError):
    """A plan file that cannot be read; the message names file and field."""


@dataclass(frozen=True)
class EmptyLeg:
    """An empty trip from ``origin`` to ``destination`` (station codes)."""

    origin: str
    destination: str


Leg = Union[str, EmptyLeg]


@dataclass(frozen=True, repr=False)
class Cycle:
    """One train's plan for the whole period.

    ``maintenance_stops`` lists every maintenance stop (ascending) and
    ``maintenance_stop`` is its first entry; give either. With only
    ``maintenance_stop`` the cycle has that one stop. Whether the stops are
    feasible is for the validator to judge, not checked here.

    Examples
    --------
    >>> Cycle("A", ("t1", "t2"), 2).maintenance_stops
    (2,)
    >>> Cycle("A", ("t1", "t2"), maintenance_stops=(0, 2)).maintenance_stop
    0
    """

    start: str
    legs: tuple[Leg, ...]
    maintenance_stop: int | None = None
    maintenance_stops: tuple[int, ...] = ()

    def __post_init__(self):
        stops = tuple(self.maintenance_stops)
        if stops:
            if self.maintenance_stop is None:
                object.__setattr__(self, "maintenance_stop", stops[0])
            elif self.maintenance_stop != stops[0]:
                raise ValueError(
                    f"Cycle: maintenance_stop {self.maintenance_stop!r} is not the first of "
                    f"maintenance_stops {stops!r}; give one of the two"
                )
        elif self.maintenance_stop is None:
            raise ValueError("Cycle: expected maintenance_stop or maintenance_stops")
        else:
            stops = (self.maintenance_stop,)
        object.__setattr__(self, "maintenance_stops", stops)

    def __repr__(self) -> str:
        stops = f", maintenance_stops={self.maintenance_stops!r}" if len(self.maintenance_stops) > 1 else ""
        return f"Cycle(start={self.start!r}, legs={self.legs!r}, maintenance_stop={self.maintenance_stop!r}{stops})"

    @property
    def trip_ids(self) -> tuple[str, ...]:
        return tuple(leg for leg in self.legs if isinstance(leg, str))

    @property
    def empty_legs(self) -> tuple[EmptyLeg, ...]:
        return tuple(leg for leg in self.legs if isinstance(leg, EmptyLeg))

    def to_json(self) -> dict:
        out = {"start": self.start, "maintenance_stop": self.maintenance_stop}
        if len(self.maintenance_stops) > 1:
            out["maintenance_stops"] = list(self.maintenance_stops)
        out["legs"] = [leg if isinstance(leg, str) else {"empty": [leg.origin, leg.destination]} for leg in self.legs]
        return out

    @classmethod
    def from_json(cls, obj, where: str = "cycle") -> "Cycle":
        if not isinstance(obj, dict):
            raise PlanFormatError(f"{where}: expected an object, got {type(obj).__name__}")
        keys = ("start",) + (() if "maintenance_stops" in obj else ("maintenance_stop",)) + ("legs",)
        for key in keys:
            if key not in obj:
                raise PlanFormatError(f"{where}: missing field {key!r}")
        if not isinstance(obj["start"], str):
            raise PlanFormatError(f"{where}.start: expected a station code")

        def whole(v):
            return isinstance(v, int) and not isinstance(v, bool)

        ms = obj.get("maintenance_stop")
        if "maintenance_stop" in obj and not whole(ms):
            raise PlanFormatError(f"{where}.maintenance_stop: expected a whole number, got {ms!r}")
        stops = obj.get("maintenance_stops", ())
        if "maintenance_stops" in obj:
            if not isinstance(stops, list) or not stops or not all(whole(v) for v in stops):
                raise PlanFormatError(f"{where}.maintenance_stops: expected a non-empty list of whole numbers, got {stops!r}")
            if ms is not None and ms != stops[0]:
                raise PlanFormatError(
                    f"{where}.maintenance_stop: {ms} is not the first of maintenance_stops {stops}; expected {stops[0]}"
                )
        if not isinstance(obj["legs"], list):
            raise PlanFormatError(f"{where}.legs: expected a list")
        legs: list[Leg] = []
        for j, leg in enumerate(obj["legs"]):
            if isinstance(leg, str):
                legs.append(leg)
            elif (
                isinstance(leg, dict)
                and set(leg) == {"empty"}
                and isinstance(leg["empty"], list)
                and len(leg["empty"]) == 2
                and all(isinstance(s, str) for s in leg["empty"])
            ):
                legs.append(EmptyLeg(leg["empty"][0], leg["empty"][1]))
            else:
                raise PlanFormatError(
                    f"{where}.legs[{j}]: expected a trip id or {{\"empty\": [FROM, TO]}}, got {leg!r}"
                )
        return cls(obj["start"], tuple(legs), ms, tuple(stops))


@dataclass(frozen=True)
class Plan:
    """A set of cycles (a train each). Order carries no meaning."""

    cycles: tuple[Cycle, ...] = ()
    meta: dict = field(default_factory=dict, compare=False)

    def __len__(self) -> int:
        return len(self.cycles)

    def __add__(self, other: "Plan") -> "Plan":
        return Plan(self.cycles + other.cycles, dict(self.meta))

    def to_json(self, instance_name: str = "") -> dict:
        return {
            "format": PLAN_FORMAT,
            "version": PLAN_VERSION,
            "instance": instance_name,
            "cycles": [c.to_json() for c in self.cycles],
        }

    @classmethod
    def from_json(cls, obj, where: str = "plan") -> "Plan":
        if not isinstance(obj, dict):
            raise PlanFormatError(f"{where}: expected a JSON object")
        if obj.get("format") != PLAN_FORMAT:
            raise PlanFormatError(f"{where}.format: expected {PLAN_FORMAT!r}, got {obj.get('format')!r}")
        if type(obj.get("version")) is not int or obj.get("version") != PLAN_VERSION:  # not 1.0 or true
            raise PlanFormatError(f"{where}.version: expected {PLAN_VERSION}, got {obj.get('version')!r}")
        if not isinstance(obj.get("cycles"), list):
            raise PlanFormatError(f"{where}.cycles: expected a list")
        name = obj.get("instance", "")
        if not isinstance(name, str):
            raise PlanFormatError(f"{where}.instance: expected the instance's name, got {name!r}")
        cycles = tuple(Cycle.from_json(c, f"{where}.cycles[{i}]") for i, c in enumerate(obj["cycles"]))
        return cls(cycles, {"instance": name} if name else {})

    def save(self, path: str | os.PathLike, instance_name: str = "") -> None:
        write_json_atomic(path, self.to_json(instance_name))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Plan":
        return cls.from_json(read_json_file(path), where=str(path))


def read_json_file(path: str | os.PathLike):
    """The JSON value in ``path``; a PlanFormatError names the file (and line) when it cannot be read."""
    return load_json(Path(path), error=PlanFormatError)


def write_json_atomic(path: str | os.PathLike, obj, indent: int | None = 1) -> None:
    """Write ``obj`` as JSON to ``path`` via a temporary file and a rename.

    A reader never sees a half-written file, and an existing file is replaced
    only once the new content is complete.
    """
    atomic_write_text(path, json.dumps(obj, indent=indent) + "\n")
