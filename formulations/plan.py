"""Plans: sets of cycles, in terms of trip ids and station codes.

A plan is independent of any solver's internal numbering: a cycle names its
start station, its legs (a scheduled trip by id, or an empty trip between two
stations) and the stop at which maintenance happens. The validator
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


@dataclass(frozen=True)
class Cycle:
    """One train's plan for the whole period."""

    start: str
    legs: tuple[Leg, ...]
    maintenance_stop: int

    @property
    def trip_ids(self) -> tuple[str, ...]:
        return tuple(leg for leg in self.legs if isinstance(leg, str))

    @property
    def empty_legs(self) -> tuple[EmptyLeg, ...]:
        return tuple(leg for leg in self.legs if isinstance(leg, EmptyLeg))

    def to_json(self) -> dict:
        return {
            "start": self.start,
            "maintenance_stop": self.maintenance_stop,
            "legs": [leg if isinstance(leg, str) else {"empty": [leg.origin, leg.destination]} for leg in self.legs],
        }

    @classmethod
    def from_json(cls, obj, where: str = "cycle") -> "Cycle":
        if not isinstance(obj, dict):
            raise PlanFormatError(f"{where}: expected an object, got {type(obj).__name__}")
        for key in ("start", "maintenance_stop", "legs"):
            if key not in obj:
                raise PlanFormatError(f"{where}: missing field {key!r}")
        if not isinstance(obj["start"], str):
            raise PlanFormatError(f"{where}.start: expected a station code")
        ms = obj["maintenance_stop"]
        if not isinstance(ms, int) or isinstance(ms, bool):
            raise PlanFormatError(f"{where}.maintenance_stop: expected a whole number, got {ms!r}")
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
        return cls(obj["start"], tuple(legs), ms)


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
