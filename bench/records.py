"""Run records: one JSON object per run of a sweep, and the stable run key.

A sweep is a list of :class:`RunSpec` (what to run); each run yields one
:class:`Record` (what happened), written as one line of a JSONL file. The
record carries everything a report needs and everything needed to redo the
run: the instance (preset or generator parameters, or a file and its
sha256), the method and its options, the seed, the validated plan's figures,
the bound and gap, wall / CPU / QPU seconds, package versions, the machine
and the commit.

The run key is ``sha256`` of the canonical JSON (sorted keys, no spaces) of
the spec's parameters, cut to 16 hex digits; two specs with the same
parameters have the same key, so a resumed sweep skips what is done.

Schema 2 (this version) keeps every method option in ``options``. Records
of schema 1 had the divide-and-conquer options ``subgraph_solver``,
``select`` and ``k`` as fields of their own: they are read as schema 2 with
those values moved into ``options`` (and the key recomputed from them), so
old results files stay readable and resumable.

Examples
--------
>>> spec = RunSpec(instance={"preset": "paper-190", "seed": 0}, method="greedy", seed=3)
>>> spec.key == RunSpec.from_dict(spec.to_dict()).key
True
>>> len(spec.key)
16
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import os
import platform
import socket
import subprocess
from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path
from typing import Any

__all__ = [
    "SCHEMA",
    "RecordError",
    "RunSpec",
    "Record",
    "LineProblem",
    "read_records",
    "run_key",
    "canonical_json",
    "file_sha256",
    "machine_info",
    "package_versions",
    "git_commit",
    "utc_now",
]

#: version of the record schema; bumped when a field changes meaning
SCHEMA = 2
#: fields of schema-1 records that are options in schema 2
_LEGACY_OPTION_FIELDS = ("subgraph_solver", "select", "k")

#: distributions whose versions every record carries
PACKAGES = (
    "rsbench",
    "numpy",
    "scipy",
    "networkx",
    "numba",
    "highspy",
    "pyscipopt",
    "pyomo",
    "qiskit",
    "qiskit-aer",
    "iqm-client",
    "dask",
    "distributed",
)


class RecordError(ValueError):
    """A record or spec that does not follow the schema (names the field)."""


def canonical_json(obj: Any) -> str:
    """JSON with sorted keys and no whitespace: the input of :func:`run_key`.

    >>> canonical_json({"b": 1, "a": [1, 2]})
    '{"a":[1,2],"b":1}'
    """
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def run_key(params: dict) -> str:
    """``sha256(canonical_json(params))[:16]``: a stable identifier of a run.

    >>> run_key({"method": "greedy", "seed": 0}) == run_key({"seed": 0, "method": "greedy"})
    True
    """
    return hashlib.sha256(canonical_json(params).encode()).hexdigest()[:16]


def file_sha256(path: str | os.PathLike) -> str:
    """The sha256 of a file's bytes, in hex."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def utc_now() -> str:
    """The current UTC time as ISO 8601 with seconds, e.g. ``2026-12-14T03:40:00Z``."""
    return datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


@functools.lru_cache(maxsize=1)
def package_versions() -> dict[str, str]:
    """Installed versions of Python and of :data:`PACKAGES` (``"absent"`` if not installed)."""
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _memory_gb() -> float | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                return round(int(line.split()[1]) / 2**20, 1)
    except (OSError, ValueError, IndexError):
        pass
    return None


@functools.lru_cache(maxsize=1)
def machine_info() -> dict:
    """CPU model, logical cores, memory in GiB, OS, and the hostname's sha256 (12 hex digits).

    The hostname is hashed so that records can be shared without naming the
    machine, while runs from one machine still group together.
    """
    return {
        "cpu": _cpu_model(),
        "cores": os.cpu_count(),
        "memory_gb": _memory_gb(),
        "os": f"{platform.system()} {platform.release()}",
        "hostname_sha256": hashlib.sha256(socket.gethostname().encode()).hexdigest()[:12],
    }


@functools.lru_cache(maxsize=1)
def git_commit() -> str:
    """``git rev-parse HEAD`` of the source tree (``+dirty`` if modified), or ``"unknown"``."""
    root = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=10
        )
        if head.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=root,
            capture_output=True,
            text=True,
            timeout=10,
        )
        return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


#: magnitude limit of every whole number in a record (int64, like every figure it reports)
_INT_LIMIT = 2**63
_SCALARS = (str, int, float, bool, type(None))


def _bad_number(v) -> bool:
    """True for a bool, an int beyond int64, or a float that is not finite."""
    if isinstance(v, bool):
        return True
    if isinstance(v, int):
        return not -_INT_LIMIT < v < _INT_LIMIT
    if isinstance(v, float):
        return not math.isfinite(v)
    return False


def _check_type(obj: dict, name: str, types, where: str, optional: bool = True) -> None:
    v = obj.get(name)
    if v is None and optional:
        return
    allowed = types if isinstance(types, tuple) else (types,)
    numeric = any(t in (int, float) for t in allowed)
    ok = isinstance(v, allowed) and not (isinstance(v, bool) and bool not in allowed)
    if ok and numeric and isinstance(v, (int, float)) and not isinstance(v, bool) and _bad_number(v):
        ok = False
    if not ok:
        names = " or ".join(t.__name__ for t in allowed)
        shown = repr(v) if len(repr(v)) <= 60 else repr(v)[:57] + "..."
        what = " (finite, within int64)" if numeric else ""
        raise RecordError(f"{where}.{name}: expected {names}{what}, got {shown}")


def _check_table(obj, where: str, *, scalars: bool, known: dict | None = None) -> None:
    """A JSON object with string keys; with ``scalars``, flat (JSON scalar values, numbers finite)."""
    if not isinstance(obj, dict):
        raise RecordError(f"{where}: expected a table, got {type(obj).__name__}")
    for key, v in obj.items():
        if not isinstance(key, str):
            raise RecordError(f"{where}: expected string keys, got {key!r}")
        if scalars and (not isinstance(v, _SCALARS) or (isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        and _bad_number(v))):
            raise RecordError(f"{where}.{key}: expected a plain value (text, finite number, true/false or "
                              f"null), got {type(v).__name__}")
    for key, types in (known or {}).items():
        _check_type(obj, key, types, where)


#: option names every report reads, and their types (others are the method's business)
_KNOWN_OPTIONS = {"k": int, "subgraph_solver": str, "select": str, "mode": int}
#: ``instance_info`` and ``extra`` keys the reports read, and their types
_KNOWN_INFO = {"name": str, "trips": int, "stations": int, "days": int, "sha256": str}
_KNOWN_EXTRA = {"enumerate_seconds": (int, float), "solver_seconds": (int, float)}


@dataclass(frozen=True)
class RunSpec:
    """What to run: one instance, one method with its options, one seed.

    Attributes
    ----------
    instance : dict
        An instance source's table (see :mod:`rsbench.sources`):
        ``{"preset": NAME, "seed": S}``, ``{"trips": N, "stations": M,
        "seed": S, "days": D}`` (``generate_sized``) or ``{"file": PATH,
        "sha256": HEX}``.
    method : str
        A registered method (``greedy``, ``dnc``, ``enumerate``, ...).
    seed : int
    options : dict
        The method's options (``k``, ``subgraph_solver``, ``threshold``,
        ``mode``, ...) and the harness's own (``timeout``,
        ``max_memory_gb``); part of the key.
    """

    instance: dict
    method: str
    seed: int = 0
    options: dict = field(default_factory=dict)

    def __post_init__(self):
        where = "run"
        if not isinstance(self.instance, dict) or not self.instance:
            raise RecordError(f"{where}.instance: expected a non-empty table, got {self.instance!r}")
        _check_table(self.instance, f"{where}.instance", scalars=True)
        fields = {"method": self.method, "seed": self.seed, "options": self.options}
        _check_type(fields, "method", str, where, optional=False)
        _check_type(fields, "seed", int, where, optional=False)
        if self.seed < 0 or not self.method:
            raise RecordError(f"{where}: expected a method name and a seed >= 0, got {self.method!r}, {self.seed}")
        _check_type(fields, "options", dict, where, optional=False)
        _check_table(self.options, f"{where}.options", scalars=False, known=_KNOWN_OPTIONS)
        d = self.to_dict()
        try:
            canonical_json(d)
        except (TypeError, ValueError, RecursionError) as exc:
            raise RecordError(f"{where}: parameters must be plain JSON values ({type(exc).__name__})") from None

    def to_dict(self) -> dict:
        return {
            "instance": dict(self.instance),
            "method": self.method,
            "seed": self.seed,
            "options": dict(self.options),
        }

    @classmethod
    def from_dict(cls, obj: dict) -> "RunSpec":
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(obj) - names
        if unknown:
            raise RecordError(f"run: unknown field(s) {sorted(unknown)}; valid: {sorted(names)}")
        return cls(**{k: obj[k] for k in obj})

    def option(self, name: str, default=None):
        """The value of option ``name``, or ``default``."""
        return self.options.get(name, default)

    @property
    def key(self) -> str:
        """Stable hash of the parameters (see :func:`run_key`).

        A file instance is identified by its base name and sha256, not its
        absolute path, so a results file stays resumable after the tree moves.
        """
        params = self.to_dict()
        inst = params["instance"]
        if "file" in inst and "sha256" in inst:
            params["instance"] = {**inst, "file": os.path.basename(str(inst["file"]))}
        return run_key(params)

    @property
    def label(self) -> str:
        """The name a report shows: ``method``, or ``method/VALUE`` of the method's label option.

        The label option is the registry's ``label_option`` of the method
        (``dnc``: ``subgraph_solver``), so ``dnc/qaoa-p1``.
        """
        from .solvers.registry import METHODS

        spec = METHODS.get(self.method)
        name = getattr(spec, "label_option", None)
        value = self.options.get(name) if name else None
        if name and value is None and spec is not None:
            cls = spec.options_class()
            value = getattr(cls, name, None) if cls is not None else None
        return f"{self.method}/{value}" if value is not None else self.method


#: (name, type, required) of the outcome fields of a record
_OUTCOME_FIELDS = (
    ("status", str, True),
    ("termination", str, False),
    ("message", str, False),
    ("empty_km", (int, float), False),
    ("full_km", (int, float), False),
    ("trains", int, False),
    ("weight", (int, float), False),
    ("complete", bool, False),
    ("valid", bool, False),
    ("objective", (int, float), False),
    ("bound", (int, float), False),
    ("gap", (int, float), False),
    ("cycles", int, False),
    ("wall_seconds", (int, float), True),
    ("cpu_seconds", (int, float), False),
    ("qpu_seconds", (int, float), False),
)


@dataclass
class Record:
    """What happened in one run: the spec, the outcome and the provenance.

    ``status`` is a :class:`rsbench.solvers.result.Status` value (``optimal``,
    ``feasible``, ``limit``, ``infeasible``, ``error``, ``unavailable``);
    ``message`` says why for ``error`` / ``unavailable``. Plan figures
    (``empty_km``, ``trains``, ``full_km``, ``weight``) come from the
    validator; ``bound`` is a proven lower bound on empty km and ``gap`` is
    ``(empty_km - bound) / empty_km``. ``cycles`` is the pool size of an
    ``enumerate`` run (the count found so far when a budget stopped it).
    ``instance_info`` holds what the run learnt about the instance (name,
    trips, stations, file sha256); ``extra`` small solver-specific figures.
    """

    spec: RunSpec
    status: str
    wall_seconds: float
    termination: str = ""
    message: str = ""
    empty_km: float | None = None
    full_km: float | None = None
    trains: int | None = None
    weight: float | None = None
    complete: bool | None = None
    valid: bool | None = None
    objective: float | None = None
    bound: float | None = None
    gap: float | None = None
    cycles: int | None = None
    cpu_seconds: float | None = None
    qpu_seconds: float | None = None
    instance_info: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)
    versions: dict = field(default_factory=dict)
    machine: dict = field(default_factory=dict)
    commit: str = ""
    started_at: str = ""
    worker: str = ""

    @property
    def key(self) -> str:
        return self.spec.key

    @property
    def label(self) -> str:
        return self.spec.label

    def to_dict(self) -> dict:
        """A JSON-ready dict: the spec's fields flat, plus ``key`` and ``schema``."""
        out = {"schema": SCHEMA, "key": self.key, **self.spec.to_dict()}
        for f in dataclasses.fields(self):
            if f.name != "spec":
                out[f.name] = getattr(self, f.name)
        return out

    def to_json(self) -> str:
        """One line of JSON (no newline inside; NaN is refused)."""
        return json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"), allow_nan=False)

    @classmethod
    def from_dict(cls, obj: Any) -> "Record":
        """Rebuild a record; raises :class:`RecordError` naming the bad field.

        The stored ``key`` must equal the key recomputed from the spec, so a
        hand-edited record cannot masquerade as another run.
        """
        if not isinstance(obj, dict):
            raise RecordError(f"record: expected a JSON object, got {type(obj).__name__}")
        schema = obj.get("schema")
        if type(schema) is not int or schema not in (1, SCHEMA):  # not true, not 2.0
            raise RecordError(f"record.schema: expected {SCHEMA} (or 1, read as {SCHEMA}), got {schema!r}")
        if schema == 1:
            obj = _from_schema_1(obj)
        spec_names = [f.name for f in dataclasses.fields(RunSpec)]
        missing = [n for n in ("instance", "method", "seed") if n not in obj]
        if missing:
            raise RecordError(f"record: missing field(s) {missing}")
        spec = RunSpec.from_dict({n: obj[n] for n in spec_names if n in obj})
        rec_names = {f.name for f in dataclasses.fields(cls)} - {"spec"}
        unknown = set(obj) - rec_names - set(spec_names) - {"schema", "key"}
        if unknown:
            raise RecordError(f"record: unknown field(s) {sorted(unknown)}")
        for name, types, required in _OUTCOME_FIELDS:
            _check_type(obj, name, types, "record", optional=not required)
        for name, known in (("instance_info", _KNOWN_INFO), ("extra", _KNOWN_EXTRA), ("versions", None),
                            ("machine", None)):
            if obj.get(name) is not None:
                _check_table(obj[name], f"record.{name}", scalars=True, known=known)
        for pkg, version in (obj.get("versions") or {}).items():
            if not isinstance(version, str):
                raise RecordError(f"record.versions.{pkg}: expected a version string, got {version!r}")
        for name in ("commit", "started_at", "worker"):
            _check_type(obj, name, str, "record")
        rec = cls(spec=spec, **{n: obj[n] for n in rec_names if n in obj})
        if "key" in obj and obj["key"] != rec.key:
            raise RecordError(f"record.key: {obj['key']!r} does not match its parameters (expected {rec.key!r})")
        return rec

    @classmethod
    def from_json(cls, line: str) -> "Record":
        try:
            obj = json.loads(line)
        except json.JSONDecodeError as exc:
            raise RecordError(f"not JSON ({exc.msg} at column {exc.colno})") from None
        except RecursionError:
            raise RecordError("not JSON this parser can read (nested too deeply)") from None
        except ValueError as exc:  # an integer of more than 4300 digits
            raise RecordError(f"not JSON this parser can read ({exc})") from None
        from .instances.files import lone_surrogate

        found = lone_surrogate(obj, line)
        if found is not None:
            raise RecordError(found)
        try:
            return cls.from_dict(obj)
        except RecursionError:
            raise RecordError("a value nested too deeply") from None

    def provenance(self) -> "Record":
        """Fill ``versions``, ``machine`` and ``commit`` from this process (in place)."""
        self.versions = self.versions or package_versions()
        self.machine = self.machine or machine_info()
        self.commit = self.commit or git_commit()
        self.worker = self.worker or f"{self.machine.get('hostname_sha256', '?')}:{os.getpid()}"
        return self


def _from_schema_1(obj: dict) -> dict:
    """A schema-1 record as schema 2: the dnc fields moved into ``options``, the key recomputed."""
    obj = dict(obj)
    options = obj.get("options", {})
    if not isinstance(options, dict):
        raise RecordError(f"record.options: expected a table, got {options!r}")
    options = dict(options)
    for name in _LEGACY_OPTION_FIELDS:
        value = obj.pop(name, None)
        if value is not None:
            options[name] = value
    obj["options"] = options
    obj["schema"] = SCHEMA
    obj.pop("key", None)  # computed from the old fields; the new one follows from the spec
    return obj


@dataclass(frozen=True)
class LineProblem:
    """An unreadable line of a results file (1-based line number)."""

    path: str
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: skipped corrupt record: {self.message}"


def read_records(path: str | os.PathLike) -> tuple[list[Record], list[LineProblem]]:
    """All readable records of a JSONL file, and every unreadable line with its number.

    Blank lines are ignored; a line that is not a valid record (for example
    a last line cut short) is reported with its number and skipped.
    """
    import stat

    path = Path(path)
    records: list[Record] = []
    problems: list[LineProblem] = []
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return records, problems
    if not stat.S_ISREG(st.st_mode):  # /dev/zero would be read for ever
        from .instances.files import file_kind

        raise RecordError(f"{path}: it is {file_kind(st.st_mode)}; expected a results file")
    data = path.read_bytes()
    lines = data.split(b"\n")
    for no, raw in enumerate(lines, start=1):
        if not raw.strip():
            continue
        try:
            records.append(Record.from_json(raw.decode("utf-8")))
        except UnicodeDecodeError:
            problems.append(LineProblem(str(path), no, "not UTF-8"))
        except RecordError as exc:
            problems.append(LineProblem(str(path), no, str(exc)))
    return records, problems
