"""Sweeps: a TOML config expanded into runs, run locally or on Dask, one JSONL record per run.

Config format (TOML; every key is checked before anything runs)::

    name = "demo"                        # optional, shown in reports
    description = "..."                  # optional
    [defaults]                           # optional options for every run
    threshold = 40

    [[runs]]                             # a block: the cartesian product of its lists
    name = "fig2"                        # optional; `rsbench sweep --only fig2` runs just it
    instances = [{preset = "paper-190", seed = 0},
                 {trips = [20, 40, 80], stations = 5, seed = 0},   # generate_sized
                 {file = "instances/x.json"}]                       # relative to the config
    methods = ["greedy", "dnc"]          # registry names, or "enumerate"
    subgraph_solvers = ["exact-clique"]  # dnc only (required for dnc)
    k = [20]                             # dnc only (default 20)
    select = ["full-trips"]              # dnc only (default: the method's own)
    seeds = {start = 0, count = 20}      # or a list [0, 1, 2]; default [0]
    options = {threshold = 40}           # extra keyword options for the method

A block expands to ``instances x methods x (subgraph_solvers x k x select
for dnc) x seeds``. The pseudo-method ``enumerate`` counts the cycle pool
(options ``mode`` = 1, ``max_seconds``, ``max_cycles``) and records
``cycles``; a budget hit gives status ``limit`` with the count so far.

Results file: one JSON object per line (:class:`rsbench.records.Record`).
Each record is encoded first and written with a single ``os.write`` on a
descriptor opened with ``O_APPEND``, then ``fsync``-ed, so a kill (even
SIGKILL) leaves either the whole line or nothing. A rerun reads the file,
skips every run whose key is already there, reports every unreadable line
with its number (and skips it), and appends the rest. A second sweep on the
same file is refused: the sweep holds ``fcntl.flock`` on ``RESULTS.lock``.

Execution: serial in this process (``workers=1``), a local process pool
(``workers=N``), or a Dask distributed cluster (``scheduler=ADDRESS`` or a
``client``); the workers must have ``rsbench`` installed. A run that raises
becomes a record with status ``error`` and the message; an unavailable
method or subgraph solver becomes a record with status ``unavailable`` and
the reason, without running.
"""

from __future__ import annotations

import errno
import fcntl
import functools
import itertools
import math
import os
import sys
import time
import tomllib
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

from .records import Record, RecordError, RunSpec, file_sha256, utc_now

__all__ = [
    "ConfigError",
    "SweepLockedError",
    "SweepConfig",
    "SweepSummary",
    "LineProblem",
    "load_config",
    "parse_config",
    "read_records",
    "ResultsFile",
    "build_instance",
    "execute",
    "run_sweep",
    "SUBGRAPH_METHODS",
    "PSEUDO_METHODS",
]

#: methods that take subgraph_solver, k and select
SUBGRAPH_METHODS = frozenset({"dnc"})
#: methods handled by the harness itself rather than the registry
PSEUDO_METHODS = ("enumerate",)
#: SelectSubgraph strategies of divide-and-conquer (issue 4)
DEFAULT_SELECTORS = ("full-trips", "random", "top-weight")

TOP_KEYS = ("name", "description", "defaults", "runs")
BLOCK_KEYS = ("name", "instances", "methods", "subgraph_solvers", "k", "select", "seeds", "options")
INSTANCE_KINDS = {
    "preset": ("preset", "seed"),
    "trips": ("trips", "stations", "seed", "days"),
    "file": ("file",),
}


class ConfigError(ValueError):
    """A sweep config that cannot run; the message names the key and the valid values."""


class SweepLockedError(RuntimeError):
    """Another sweep holds the lock on this results file."""


@dataclass(frozen=True)
class SweepConfig:
    """A parsed config: its runs in order, and where it came from."""

    name: str
    description: str
    runs: tuple[RunSpec, ...]
    source: str = ""


@dataclass(frozen=True)
class LineProblem:
    """An unreadable line of a results file (1-based line number)."""

    path: str
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: skipped corrupt record: {self.message}"


@dataclass
class SweepSummary:
    """Counts of a sweep: total runs, skipped as done, ran now, of which errors."""

    total: int = 0
    skipped: int = 0
    ran: int = 0
    errors: int = 0
    unavailable: int = 0
    problems: list[LineProblem] = field(default_factory=list)
    seconds: float = 0.0


# ---------------------------------------------------------------- config


def _valid_methods() -> list[str]:
    from .solvers.registry import METHODS

    return [*METHODS, *PSEUDO_METHODS]


def _valid_subgraph_solvers() -> list[str]:
    from .solvers.registry import SUBGRAPH_SOLVERS

    return list(SUBGRAPH_SOLVERS)


def _valid_selectors() -> list[str]:
    try:
        from .solvers import dnc  # written by the solvers issue

        sel = getattr(dnc, "SELECTORS", None)
        if sel:
            return list(sel)
    except ImportError:
        pass
    return list(DEFAULT_SELECTORS)


def _valid_presets() -> list[str] | None:
    """Preset names of the generator, or None when the generator cannot say."""
    try:
        from .instances import generator
    except ImportError:
        return None
    presets = getattr(generator, "PRESETS", None)
    return list(presets) if presets else None


def _as_list(v, where: str) -> list:
    if isinstance(v, list):
        if not v:
            raise ConfigError(f"{where}: expected a non-empty list")
        return v
    return [v]


def _names(v, where: str, valid: list[str]) -> list[str]:
    out = _as_list(v, where)
    for x in out:
        if not isinstance(x, str) or x not in valid:
            raise ConfigError(f"{where}: unknown name {x!r}; valid: {', '.join(valid)}")
    return out


def _ints(v, where: str, lo: int) -> list[int]:
    out = _as_list(v, where)
    for x in out:
        if isinstance(x, bool) or not isinstance(x, int) or x < lo:
            raise ConfigError(f"{where}: expected whole numbers >= {lo}, got {x!r}")
    return out


def _seeds(v, where: str) -> list[int]:
    if isinstance(v, dict):
        unknown = set(v) - {"start", "count"}
        if unknown:
            raise ConfigError(f"{where}: unknown key {sorted(unknown)[0]!r}; valid: start, count")
        start = _ints(v.get("start", 0), f"{where}.start", 0)[0]
        count = _ints(v.get("count", 1), f"{where}.count", 1)[0]
        return list(range(start, start + count))
    return _ints(v, where, 0)


def _check_keys(obj: dict, valid: Iterable[str], where: str) -> None:
    valid = list(valid)
    for key in obj:
        if key not in valid:
            raise ConfigError(f"{where}: unknown key {key!r}; valid: {', '.join(valid)}")


def _instances(entries, where: str, base: Path) -> list[dict]:
    out: list[dict] = []
    for i, ent in enumerate(_as_list(entries, where)):
        w = f"{where}[{i}]"
        if not isinstance(ent, dict):
            raise ConfigError(f"{w}: expected a table such as {{preset = \"paper-190\"}}, got {ent!r}")
        kinds = [k for k in INSTANCE_KINDS if k in ent]
        if len(kinds) != 1:
            raise ConfigError(f"{w}: expected exactly one of the keys {', '.join(INSTANCE_KINDS)}, got {sorted(ent)}")
        kind = kinds[0]
        _check_keys(ent, INSTANCE_KINDS[kind], w)
        if kind == "preset":
            presets = _valid_presets()
            name = ent["preset"]
            if not isinstance(name, str) or (presets is not None and name not in presets):
                valid = ", ".join(presets) if presets else "a generator preset name"
                raise ConfigError(f"{w}.preset: unknown instance {name!r}; valid: {valid}")
            for seed in _ints(ent.get("seed", 0), f"{w}.seed", 0):
                out.append({"preset": name, "seed": seed})
        elif kind == "trips":
            if "stations" not in ent:
                raise ConfigError(f"{w}: generator parameters need 'stations' beside 'trips'")
            days = _ints(ent.get("days", 2), f"{w}.days", 1)
            for n, m, seed, d in itertools.product(
                _ints(ent["trips"], f"{w}.trips", 1),
                _ints(ent["stations"], f"{w}.stations", 2),
                _ints(ent.get("seed", 0), f"{w}.seed", 0),
                days,
            ):
                out.append({"trips": n, "stations": m, "seed": seed, "days": d})
        else:
            p = ent["file"]
            if not isinstance(p, str):
                raise ConfigError(f"{w}.file: expected a path, got {p!r}")
            path = (base / p).resolve()
            if not path.is_file():
                raise ConfigError(f"{w}.file: unknown instance: no such file {str(path)!r}")
            out.append({"file": str(path), "sha256": file_sha256(path)})
    return out


def parse_config(
    obj: dict, *, base: str | os.PathLike = ".", source: str = "<config>", only: Iterable[str] | None = None
) -> SweepConfig:
    """Check a config dict (as from TOML) and expand it into runs.

    ``only`` keeps the blocks with those ``name`` values (every block is
    still checked); an unknown name is an error listing the valid ones.

    Raises
    ------
    ConfigError
        For an unknown key, method, subgraph solver, selector or instance
        (the message names it and lists the valid ones), or an empty sweep.
    """
    base = Path(base)
    if not isinstance(obj, dict):
        raise ConfigError(f"{source}: expected a table")
    _check_keys(obj, TOP_KEYS, source)
    defaults = obj.get("defaults", {})
    if not isinstance(defaults, dict):
        raise ConfigError(f"{source}: defaults: expected a table of options")
    blocks = obj.get("runs")
    if not isinstance(blocks, list) or not blocks:
        raise ConfigError(f"{source}: expected at least one [[runs]] block")
    methods_valid = _valid_methods()
    solvers_valid = _valid_subgraph_solvers()
    selectors_valid = _valid_selectors()
    specs: list[RunSpec] = []
    seen: set[str] = set()
    names = [b.get("name") if isinstance(b, dict) else None for b in blocks]
    keep = None
    if only is not None:
        keep = set(only)
        valid_names = [n for n in names if n]
        for n in keep:
            if n not in valid_names:
                raise ConfigError(f"only: unknown block name {n!r}; valid: {', '.join(valid_names) or '(no named blocks)'}")
    for b, block in enumerate(blocks):
        where = f"{source}: runs[{b}]"
        if not isinstance(block, dict):
            raise ConfigError(f"{where}: expected a table")
        _check_keys(block, BLOCK_KEYS, where)
        for need in ("instances", "methods"):
            if need not in block:
                raise ConfigError(f"{where}: missing key {need!r}")
        instances = _instances(block["instances"], f"{where}.instances", base)
        methods = _names(block["methods"], f"{where}.methods", methods_valid)
        seeds = _seeds(block.get("seeds", [0]), f"{where}.seeds")
        options = block.get("options", {})
        if not isinstance(options, dict):
            raise ConfigError(f"{where}.options: expected a table of keyword options")
        options = {**defaults, **options}
        for key, what in ((TIMEOUT_OPTION, "seconds"), (MEMORY_OPTION, "GiB")):
            if key in options:
                t = options[key]
                if isinstance(t, bool) or not isinstance(t, (int, float)) or not t > 0:
                    raise ConfigError(f"{where}.options.{key}: expected {what} > 0, got {t!r}")
        has_dnc = any(m in SUBGRAPH_METHODS for m in methods)
        for key in ("subgraph_solvers", "k", "select"):
            if key in block and not has_dnc:
                raise ConfigError(
                    f"{where}.{key}: only for the methods {', '.join(sorted(SUBGRAPH_METHODS))}, "
                    f"none of which is in methods"
                )
        if has_dnc and "subgraph_solvers" not in block:
            raise ConfigError(f"{where}: method 'dnc' needs subgraph_solvers; valid: {', '.join(solvers_valid)}")
        sub = _names(block["subgraph_solvers"], f"{where}.subgraph_solvers", solvers_valid) if has_dnc else []
        ks = _ints(block.get("k", 20), f"{where}.k", 1) if has_dnc else []
        sel = _names(block["select"], f"{where}.select", selectors_valid) if "select" in block else [None]
        if keep is not None and block.get("name") not in keep:
            continue  # checked above, not selected
        for inst, method in itertools.product(instances, methods):
            variants = itertools.product(sub, ks, sel) if method in SUBGRAPH_METHODS else [(None, None, None)]
            for (s, k, se), seed in itertools.product(list(variants), seeds):
                opts = dict(options)
                if method == "enumerate":
                    opts.setdefault("mode", 1)
                spec = RunSpec(instance=inst, method=method, subgraph_solver=s, select=se, k=k, seed=seed, options=opts)
                if spec.key not in seen:  # the same run listed twice runs once
                    seen.add(spec.key)
                    specs.append(spec)
    return SweepConfig(
        name=str(obj.get("name", Path(source).stem)),
        description=str(obj.get("description", "")),
        runs=tuple(specs),
        source=source,
    )


def load_config(path: str | os.PathLike, *, only: Iterable[str] | None = None) -> SweepConfig:
    """Read and check a TOML sweep config (paths in it are relative to its folder)."""
    path = Path(path)
    try:
        obj = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    return parse_config(obj, base=path.parent, source=str(path), only=only)


# ---------------------------------------------------------------- results file


def read_records(path: str | os.PathLike) -> tuple[list[Record], list[LineProblem]]:
    """All readable records of a JSONL file, and every unreadable line with its number.

    Blank lines are ignored; a line that is not a valid record (for example
    a last line cut short) is reported with its number and skipped.
    """
    path = Path(path)
    records: list[Record] = []
    problems: list[LineProblem] = []
    if not path.exists():
        return records, problems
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


class ResultsFile:
    """An append-only JSONL results file held under an exclusive lock.

    Use as a context manager; :meth:`append` writes one record as one line
    with a single ``os.write`` (``O_APPEND``) followed by ``fsync``.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.lock_path = self.path.with_name(self.path.name + ".lock")
        self._lock_fd: int | None = None
        self._fd: int | None = None

    def __enter__(self) -> "ResultsFile":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise SweepLockedError(
                    f"{self.path}: another sweep is writing to this file (lock {self.lock_path} is held)"
                ) from None
            raise
        self._lock_fd = fd
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        # a last line without its newline must not swallow the next record
        size = os.fstat(self._fd).st_size
        if size:
            with open(self.path, "rb") as fh:
                fh.seek(size - 1)
                if fh.read(1) != b"\n":
                    self._write(b"\n")
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def _write(self, data: bytes) -> None:
        n = os.write(self._fd, data)
        if n != len(data):  # only on a full disk; a torn tail is then reported on read
            raise OSError(errno.ENOSPC, f"{self.path}: short write ({n} of {len(data)} bytes)")
        os.fsync(self._fd)

    @property
    def descriptors(self) -> tuple[int, ...]:
        """The open descriptors (lock and results), for forked children to close."""
        return tuple(fd for fd in (self._lock_fd, self._fd) if fd is not None)

    def read(self) -> tuple[list[Record], list[LineProblem]]:
        return read_records(self.path)

    def append(self, record: Record) -> None:
        if self._fd is None:
            raise RuntimeError("ResultsFile.append outside its context manager")
        self._write((record.to_json() + "\n").encode("utf-8"))


# ---------------------------------------------------------------- one run


def _solve(instance, method: str, *, seed: int = 0, **options):
    """Indirection to :func:`rsbench.solvers.api.solve` (tests replace it)."""
    from .solvers.api import solve

    return solve(instance, method, seed=seed, **options)


@functools.lru_cache(maxsize=8)
def _instance_cached(key: str, spec_json: str):
    import json

    spec = json.loads(spec_json)
    if "preset" in spec:
        from .instances.generator import generate

        return generate(spec["preset"], seed=spec.get("seed", 0))
    if "trips" in spec:
        from .instances.generator import generate_sized

        return generate_sized(spec["trips"], spec["stations"], seed=spec.get("seed", 0), days=spec.get("days", 2))
    from .instances.io import load_instance

    if file_sha256(spec["file"]) != spec.get("sha256", ""):
        raise RecordError(f"{spec['file']}: file changed since the sweep was configured (sha256 differs)")
    return load_instance(spec["file"])


def build_instance(spec: dict):
    """The Instance a run spec's ``instance`` table describes (cached per process)."""
    from .records import canonical_json, run_key

    return _instance_cached(run_key(spec), canonical_json(spec))


def _instance_info(inst) -> dict:
    tt = inst.timetable
    return {"name": inst.name, "trips": int(tt.n_trips), "stations": int(tt.network.n_stations), "days": int(tt.days)}


def _scalar_extras(raw: dict, limit: int = 30) -> dict:
    out = {}
    for k, v in (raw or {}).items():
        if isinstance(v, (bool, int, float, str)) and not (isinstance(v, str) and len(v) > 200):
            if isinstance(v, float) and not math.isfinite(v):
                continue  # NaN / inf are not JSON (records are written with allow_nan=False)
            out[str(k)] = v
        if len(out) >= limit:
            break
    return out


def _num(v):
    if v is None:
        return None
    if isinstance(v, bool):
        return v
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    if f != f or f in (float("inf"), float("-inf")):
        return None
    return int(f) if f.is_integer() and not isinstance(v, float) else f


def _check_available(spec: RunSpec) -> str:
    """Empty string if the run can start, else why not."""
    if spec.method in PSEUDO_METHODS:
        return ""
    from .solvers.registry import availability

    for name in (spec.method, spec.subgraph_solver):
        if name is None:
            continue
        av = availability(name)
        if not av:
            return f"{name}: {av.reason or 'unavailable'}"
    return ""


_WARM: set[int] = set()


def _run_enumerate(inst, spec: RunSpec, rec: Record) -> None:
    from .formulations.enumerate import EnumerationBudgetError, enumerate_cycles

    opts = {k: v for k, v in spec.options.items() if k not in HARNESS_OPTIONS}
    mode = int(opts.pop("mode", 1))
    kwargs = {k: opts[k] for k in ("max_cycles", "max_seconds") if k in opts}
    if mode not in _WARM:  # compile the JIT kernels outside the timed run
        from .instances.generator import generate_sized

        warm = generate_sized(10, 5, seed=0)
        enumerate_cycles(warm.timetable, warm.params, mode, max_seconds=60)
        _WARM.add(mode)
    t0 = time.perf_counter()
    try:
        pool = enumerate_cycles(inst.timetable, inst.params, mode, **kwargs)
    except EnumerationBudgetError as exc:
        found = getattr(exc, "found", None)
        rec.status = "limit"
        rec.termination = f"budget exceeded: {exc}"
        rec.cycles = int(found if isinstance(found, int) else len(found)) if found is not None else None
        rec.extra["mode"] = mode
        rec.extra["enumerate_seconds"] = time.perf_counter() - t0
        return
    rec.status = "optimal"
    rec.termination = "enumerated every cycle"
    rec.cycles = int(len(pool))
    rec.extra["mode"] = mode
    rec.extra["enumerate_seconds"] = time.perf_counter() - t0


def _fill_from_result(rec: Record, result) -> None:
    from .solvers.result import relative_gap

    rec.status = getattr(result.status, "value", str(result.status))
    rec.termination = str(result.termination or "")
    if rec.status in ("error", "unavailable"):
        rec.message = rec.termination
    m = dict(result.metrics or {})
    for name in ("empty_km", "full_km", "trains", "weight"):
        v = _num(m.get(name))
        setattr(rec, name, int(v) if name == "trains" and v is not None else v)
    for name in ("complete", "valid"):
        if name in m:
            setattr(rec, name, bool(m[name]))
    if m.get("violations") and not rec.message:
        rec.message = "plan rejected by the validator: " + "; ".join(map(str, m["violations"][:3]))[:1000]
    rec.objective = _num(result.objective)
    rec.bound = _num(result.bound)
    obj = rec.empty_km if rec.empty_km is not None else rec.objective
    rec.gap = relative_gap(obj, rec.bound) if rec.bound is not None else None
    rec.qpu_seconds = _num(getattr(result, "qpu_seconds", 0.0)) or 0.0
    if getattr(result, "cpu_seconds", 0.0):
        rec.cpu_seconds = _num(result.cpu_seconds)
    rec.extra.update(_scalar_extras(result.raw))
    rounds = (result.raw or {}).get("rounds")
    if isinstance(rounds, list) and rounds and all(isinstance(r, dict) for r in rounds):
        # totals over the outer loop's rounds (subgraph iterations, pool sizes, seconds per stage)
        numeric = {k for r in rounds for k, v in r.items() if isinstance(v, (int, float))}
        for key in sorted(numeric - {"round", "mode"}):
            vals = [r[key] for r in rounds if isinstance(r.get(key), (int, float)) and not isinstance(r[key], bool)]
            if vals:
                rec.extra[f"total_{key}"] = _num(sum(vals))
    rec.extra["solver_seconds"] = _num(result.seconds)
    if result.version:
        rec.extra["solver_version"] = str(result.version)[:200]


def _judge(result, inst) -> None:
    """Fill ``result.metrics`` from the validator when the solver left them out.

    Every plan figure in a record comes from
    :func:`rsbench.formulations.validate.validate`, never from a solver's
    own claim; an invalid or incomplete plan is kept, with ``valid`` /
    ``complete`` false and the first violations in ``message``.
    """
    if result.plan is None or "valid" in (result.metrics or {}):
        return
    from .formulations.validate import validate

    rep = validate(result.plan, inst.timetable, inst.params)
    result.metrics = {**(result.metrics or {}), "empty_km": rep.empty_km, "full_km": rep.full_km,
                      "trains": rep.trains, "weight": rep.weight, "complete": rep.complete, "valid": rep.valid,
                      "violations": list(rep.violations)}


#: run options handled by the harness, not passed to the method: wall-clock
#: seconds before the run is killed, and a cap on its address space in GiB
TIMEOUT_OPTION = "timeout"
MEMORY_OPTION = "max_memory_gb"
HARNESS_OPTIONS = (TIMEOUT_OPTION, MEMORY_OPTION)


def execute(spec_dict: dict) -> dict:
    """Run one spec and return its record as a dict; never raises for a failed run.

    Top-level and dict-in / dict-out so that it pickles to process pools and
    Dask workers. A run whose options hold ``timeout = S`` or
    ``max_memory_gb = G`` runs in a forked child: killed after ``S`` wall
    seconds (record status ``limit``, "run timeout"), or refused memory past
    ``G`` GiB of address space (a ``MemoryError`` becomes an ``error`` record).
    A child that dies (say, killed by the kernel's OOM killer) gives an
    ``error`` record with its exit code, never a crash of the sweep. These
    guards are for methods with no limit of their own, such as the paper's
    pipelines on a timetable where they do not finish.
    """
    spec = RunSpec.from_dict(spec_dict)
    if not any(k in spec.options for k in HARNESS_OPTIONS):
        return _execute_here(spec)
    return _execute_in_child(spec)


def _child(spec_dict: dict, conn) -> None:
    try:
        gb = spec_dict.get("options", {}).get(MEMORY_OPTION)
        if gb is not None:
            import resource

            cap = int(float(gb) * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
        conn.send(_execute_here(RunSpec.from_dict(spec_dict)))
    finally:
        conn.close()


def _execute_in_child(spec: RunSpec) -> dict:
    import multiprocessing as mp

    timeout = spec.options.get(TIMEOUT_OPTION)
    timeout = None if timeout is None else float(timeout)
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    t0 = time.perf_counter()
    started = utc_now()
    proc = ctx.Process(target=_child, args=(spec.to_dict(), send), daemon=False)
    proc.start()
    send.close()
    out, timed_out = None, False
    try:
        if recv.poll(timeout):
            out = recv.recv()
        else:
            timed_out = True
    except EOFError:  # the child died without sending its record
        pass
    finally:
        recv.close()
    if proc.is_alive():
        proc.kill()
    proc.join()
    if out is not None:
        return out
    rec = Record(spec=spec, status="limit", wall_seconds=time.perf_counter() - t0, started_at=started)
    rec.provenance()
    if timed_out:
        rec.termination = f"run timeout: killed after {timeout:g} s wall"
        rec.message = f"did not finish within the run timeout of {timeout:g} s (killed)"
    else:
        code = proc.exitcode
        why = " (SIGKILL: out of memory?)" if code == -9 else ""
        rec.status = "error"
        rec.termination = "run process died"
        rec.message = f"the run's process died with exit code {code}{why} after {rec.wall_seconds:.0f} s"
    rec.cpu_seconds = None
    rec.qpu_seconds = 0.0
    return rec.to_dict()


def _execute_here(spec: RunSpec) -> dict:
    rec = Record(spec=spec, status="error", wall_seconds=0.0, started_at=utc_now())
    rec.provenance()
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        why = _check_available(spec)
        if why:
            rec.status, rec.message, rec.termination = "unavailable", why, "not run"
        else:
            inst = build_instance(spec.instance)
            rec.instance_info = _instance_info(inst)
            if "file" in spec.instance:
                rec.instance_info["sha256"] = spec.instance["sha256"]
            if spec.method == "enumerate":
                _run_enumerate(inst, spec, rec)
            else:
                opts = {k: v for k, v in spec.options.items() if k not in HARNESS_OPTIONS}
                for name in ("subgraph_solver", "select", "k"):
                    v = getattr(spec, name)
                    if v is not None:
                        opts[name] = v
                result = _solve(inst, spec.method, seed=spec.seed, **opts)
                _judge(result, inst)
                _fill_from_result(rec, result)
    except Exception as exc:  # a failed run is a record, not a crash
        rec.status = "error"
        rec.message = f"{type(exc).__name__}: {exc}"[:2000]
        tb = traceback.extract_tb(exc.__traceback__)[-3:]
        rec.extra["traceback"] = " | ".join(f"{Path(f.filename).name}:{f.lineno} in {f.name}" for f in tb)
    rec.wall_seconds = time.perf_counter() - t0
    if rec.cpu_seconds is None:
        rec.cpu_seconds = time.process_time() - c0
    if rec.qpu_seconds is None:
        rec.qpu_seconds = 0.0
    return rec.to_dict()


# ---------------------------------------------------------------- the sweep


def _progress(total: int, enabled: bool, desc: str):
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc=desc, disable=not enabled, file=sys.stderr, dynamic_ncols=True)


def _iter_serial(specs: list[RunSpec]):
    for s in specs:
        yield execute(s.to_dict())


def _close_inherited(fds: tuple[int, ...]) -> None:
    """Pool initializer: a forked worker must not keep the results file's lock alive."""
    for fd in fds:
        try:
            os.close(fd)
        except OSError:
            pass


def _iter_pool(specs: list[RunSpec], workers: int, inherited: tuple[int, ...] = ()):
    with ProcessPoolExecutor(max_workers=workers, initializer=_close_inherited, initargs=(inherited,)) as ex:
        futures = [ex.submit(execute, s.to_dict()) for s in specs]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()


def _iter_dask(specs: list[RunSpec], scheduler: str | None, client):
    from distributed import Client, as_completed as dask_completed

    own = client is None
    if own:
        client = Client(scheduler, timeout="30s")
    try:
        futures = [client.submit(execute, s.to_dict(), key=f"rsbench-run-{s.key}", pure=False) for s in specs]
        try:
            for fut in dask_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)
    finally:
        if own:
            client.close()


def run_sweep(
    config: SweepConfig,
    out: str | os.PathLike,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    client: Any = None,
    progress: bool = True,
    retry_errors: bool = False,
    report_problem: Callable[[LineProblem], None] | None = None,
) -> SweepSummary:
    """Run every spec of ``config`` whose key is not yet in ``out``; append one record each.

    Parameters
    ----------
    workers : int
        1 runs in this process; N > 1 a local process pool of N.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); ``client`` an
        existing ``distributed.Client`` (takes precedence).
    retry_errors : bool
        Run again the runs whose only records have status ``error``.
    report_problem : callable, optional
        Called with each corrupt line found (default: print to stderr).

    Raises
    ------
    SweepLockedError
        If another sweep holds the results file.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers: expected a whole number >= 1, got {workers!r}")
    report_problem = report_problem or (lambda p: print(f"rsbench sweep: warning: {p}", file=sys.stderr))
    t0 = time.perf_counter()
    summary = SweepSummary(total=len(config.runs))
    with ResultsFile(out) as rf:
        done_records, problems = rf.read()
        summary.problems = problems
        for p in problems:
            report_problem(p)
        done: set[str] = set()
        for r in done_records:
            if not (retry_errors and r.status == "error"):
                done.add(r.key)
        pending = [s for s in config.runs if s.key not in done]
        summary.skipped = summary.total - len(pending)
        if scheduler is not None or client is not None:
            stream = _iter_dask(pending, scheduler, client)
        elif workers > 1 and len(pending) > 1:
            stream = _iter_pool(pending, workers, rf.descriptors)
        else:
            stream = _iter_serial(pending)
        with _progress(len(pending), progress, config.name or "sweep") as bar:
            for obj in stream:
                rec = Record.from_dict(obj)
                rf.append(rec)
                summary.ran += 1
                summary.errors += rec.status == "error"
                summary.unavailable += rec.status == "unavailable"
                bar.update(1)
                bar.set_postfix(errors=summary.errors, refresh=False)
    summary.seconds = time.perf_counter() - t0
    return summary
