"""The instance library: instances with best known plans, proven bounds and a checker.

``instances/library/`` in the source checkout holds, MIPLIB- and
QOBLIB-style, a set of instances that anyone can run their own solver on,
with the reference values to compare against:

- ``index.json``, the manifest (``format`` ``rsbench-library``, ``version``
  1): one entry per instance (fields in :data:`ENTRY_FIELDS`);
- ``NAME.json``, the instance, committed when it is small, else generated
  by the entry's recorded ``source`` command and checked against its
  recorded sha256 (``rsbench library build NAME``);
- ``NAME.plan.json``, the best known plan (the project's plan format),
  and ``NAME.plan.record.json``, the record of the run that made it
  (``rsbench solve``'s): committed, except for an entry derived from real
  data (``requires``), whose plan (its trip ids) is as much the data as
  the instance is: ``rsbench library build NAME`` makes it by the entry's
  ``command``, and until then the check says the plan is not built.

An entry's reference values are its best known plan's empty km
``z`` (``best_known``) and trains, and a proven lower bound ``b`` on the
empty km of every complete plan (``bound``). The gap is
``(z - b) / z`` and the status is ``optimal`` exactly when ``b == z``,
else ``open``. ``command`` is the ``rsbench solve`` call that produced
plan and bound (rendered from ``method``, ``seed`` and ``options`` by
:func:`solve_command`, so the two cannot disagree).

:func:`check_library` re-judges every entry: the instance file's sha256
(a missing generated file is generated into a temporary folder first), the
instance's size against the entry, the plan by the one validator
(:func:`rsbench.formulations.validate.validate`: valid and complete), its
empty km and trains against the entry, ``bound <= best_known``, the status
against bound and plan, ``command`` against the fields, the run record
against the plan's sha256, method, seed, empty km and bound, the mode-1
cycle count (re-counted up to ``max_recount`` cycles), and with
``resolve`` re-runs ``command`` under a time limit: the bound it proves
must reach the recorded one and must not exceed the best known plan.

The library is not in the wheel: it is reference data of the checkout, as
the benchmarks are (``library_dir()`` finds it beside
``rsbench.instances``; ``--library DIR`` points elsewhere).
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import shlex
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .records import file_sha256

__all__ = [
    "LIBRARY_FORMAT",
    "ENTRY_FIELDS",
    "DATA_PREFIX",
    "LibraryError",
    "Entry",
    "Library",
    "Outcome",
    "library_dir",
    "default_data_dir",
    "load_library",
    "solve_command",
    "build_entry",
    "check_entry",
    "check_library",
    "library_table",
    "README_BEGIN",
    "README_END",
    "readme_table",
]

LIBRARY_FORMAT = "rsbench-library"
LIBRARY_VERSION = 1

#: prefix of a source command's paths into the shared data folder (``--data`` replaces it)
DATA_PREFIX = "../shared/data/"

#: sub-commands a ``source`` may run (a manifest cannot run anything else)
SOURCE_COMMANDS = ("generate", "import-gtfs")

#: field -> (JSON types, required); ``None`` in the types allows null
ENTRY_FIELDS: dict[str, tuple[tuple, bool]] = {
    "name": ((str,), True),
    "group": ((str,), True),
    "file": ((str,), True),
    "stored": ((str,), True),
    "source": ((str,), True),
    "sha256": ((str,), True),
    "requires": ((str, type(None)), False),
    "licence": ((str, type(None)), False),
    "trips": ((int,), True),
    "stations": ((int,), True),
    "days": ((int,), True),
    "mode1_cycles": ((int, type(None)), True),
    "mode1_note": ((str, type(None)), False),
    "plan": ((str,), True),
    "record": ((str, type(None)), False),
    "best_known": ((int,), True),
    "trains": ((int,), True),
    "bound": ((int,), True),
    "status": ((str,), True),
    "method": ((str,), True),
    "seed": ((int,), True),
    "options": ((dict,), True),
    "command": ((str,), True),
    "seconds": ((int, float), True),
    "run": ((str,), True),
}

_STORED = ("committed", "generated")
_STATUS = ("optimal", "open")

#: beside ``README.md``'s library table
README_BEGIN = "<!-- library-table: begin (rsbench library table; do not edit by hand) -->"
README_END = "<!-- library-table: end -->"


class LibraryError(ValueError):
    """A manifest that cannot be read; the message names the file and the field."""


@dataclass(frozen=True)
class Entry:
    """One instance of the library, as its manifest entry says (see :data:`ENTRY_FIELDS`)."""

    name: str
    group: str
    file: str
    stored: str
    source: str
    sha256: str
    trips: int
    stations: int
    days: int
    mode1_cycles: int | None
    plan: str
    best_known: int
    trains: int
    bound: int
    status: str
    method: str
    seed: int
    options: dict
    command: str
    seconds: float
    run: str
    record: str | None = None
    requires: str | None = None
    licence: str | None = None
    mode1_note: str | None = None

    @property
    def plan_generated(self) -> bool:
        """The plan (and its record) is made by ``command``, not committed: the entry comes from real data."""
        return self.requires is not None

    @property
    def gap(self) -> float:
        """``(best_known - bound) / best_known`` (0 when both are 0)."""
        return 0.0 if self.best_known == 0 else (self.best_known - self.bound) / self.best_known


@dataclass(frozen=True)
class Library:
    """The manifest ``path`` and its entries in manifest order."""

    path: Path
    entries: tuple[Entry, ...]

    @property
    def root(self) -> Path:
        """The library folder (relative file names are relative to it)."""
        return self.path.parent

    def get(self, name: str) -> Entry:
        for e in self.entries:
            if e.name == name:
                return e
        raise LibraryError(f"{self.path}: no instance {name!r}; expected one of "
                           f"{', '.join(e.name for e in self.entries)}")


@dataclass
class Outcome:
    """What :func:`check_entry` found for one entry: ``status`` ``ok``, ``fail`` or ``skip``."""

    name: str
    status: str = "ok"
    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def fail(self, message: str) -> None:
        self.status = "fail"
        self.problems.append(message)

    def line(self) -> str:
        word = {"ok": "ok  ", "fail": "FAIL", "skip": "skip"}[self.status]
        parts = self.problems if self.problems else self.notes
        return f"{word} {self.name}: " + "; ".join(parts)


def library_dir() -> Path:
    """``instances/library`` of the source checkout this package runs from."""
    from . import instances

    return Path(instances.__file__).resolve().parent / "library"


def default_data_dir(lib: "Library") -> Path:
    """``../shared/data`` beside the checkout of ``lib`` (its folder is ``CHECKOUT/instances/library``)."""
    return (lib.root.parent.parent / DATA_PREFIX).resolve()


# ---------------------------------------------------------------- the manifest
def _check_entry_json(obj, where: str) -> Entry:
    if not isinstance(obj, dict):
        raise LibraryError(f"{where}: expected a JSON object, got {type(obj).__name__}")
    unknown = sorted(set(obj) - set(ENTRY_FIELDS))
    if unknown:
        raise LibraryError(f"{where}.{unknown[0]}: unknown field; expected one of {', '.join(ENTRY_FIELDS)}")
    for key, (types, required) in ENTRY_FIELDS.items():
        if key not in obj:
            if required:
                raise LibraryError(f"{where}.{key}: missing")
            continue
        v = obj[key]
        ok = isinstance(v, types) and not (isinstance(v, bool) and bool not in types)
        if not ok:
            names = " or ".join("null" if t is type(None) else {int: "a whole number", float: "a number",
                                                                 str: "a string", dict: "an object"}[t]
                                for t in types)
            raise LibraryError(f"{where}.{key}: expected {names}, got {v!r}")
    for key in ("trips", "stations", "days", "best_known", "trains", "bound", "seed"):
        if obj[key] < 0:
            raise LibraryError(f"{where}.{key}: expected a whole number >= 0, got {obj[key]!r}")
    if obj.get("mode1_cycles") is not None and obj["mode1_cycles"] < 0:
        raise LibraryError(f"{where}.mode1_cycles: expected a whole number >= 0 or null, got {obj['mode1_cycles']!r}")
    if not (isinstance(obj["seconds"], (int, float)) and math.isfinite(obj["seconds"]) and obj["seconds"] >= 0):
        raise LibraryError(f"{where}.seconds: expected finite seconds >= 0, got {obj['seconds']!r}")
    if obj["stored"] not in _STORED:
        raise LibraryError(f"{where}.stored: expected one of {', '.join(_STORED)}, got {obj['stored']!r}")
    if obj["status"] not in _STATUS:
        raise LibraryError(f"{where}.status: expected one of {', '.join(_STATUS)}, got {obj['status']!r}")
    sha = obj["sha256"]
    if len(sha) != 64 or any(c not in "0123456789abcdef" for c in sha):
        raise LibraryError(f"{where}.sha256: expected 64 lowercase hex digits, got {sha!r}")
    for key in ("file", "plan", "record"):
        p = obj.get(key)
        if p is None:
            continue
        if not p or "/" in p or "\\" in p or p.startswith("."):
            raise LibraryError(f"{where}.{key}: expected a file name inside the library folder, got {p!r}")
    return Entry(**obj)


def load_library(path: str | os.PathLike | None = None) -> Library:
    """The manifest at ``path`` (a folder means its ``index.json``; default: :func:`library_dir`).

    Raises
    ------
    LibraryError
        The file cannot be read, or a field is missing or of the wrong
        type or value (the message names the file and the field, for
        example ``index.json: instances[3].bound: expected a whole number``).
    """
    from .instances.files import load_json

    p = Path(path) if path is not None else library_dir()
    if p.is_dir():
        p = p / "index.json"
    if not p.exists():
        raise LibraryError(f"{p}: no such file (the library is part of the source checkout, "
                           "not of the wheel; expected --library DIR of a checkout)")
    obj = load_json(p, error=LibraryError)
    if not isinstance(obj, dict):
        raise LibraryError(f"{p}: expected a JSON object")
    if obj.get("format") != LIBRARY_FORMAT:
        raise LibraryError(f"{p}: format: expected {LIBRARY_FORMAT!r}, got {obj.get('format')!r}")
    if type(obj.get("version")) is not int or obj["version"] != LIBRARY_VERSION:
        raise LibraryError(f"{p}: version: expected {LIBRARY_VERSION}, got {obj.get('version')!r}")
    items = obj.get("instances")
    if not isinstance(items, list):
        raise LibraryError(f"{p}: instances: expected a list")
    entries = tuple(_check_entry_json(e, f"{p}: instances[{i}]") for i, e in enumerate(items))
    seen: set[str] = set()
    for i, e in enumerate(entries):
        if e.name in seen:
            raise LibraryError(f"{p}: instances[{i}].name: {e.name!r} twice; expected unique names")
        seen.add(e.name)
    return Library(p, entries)


def solve_command(entry: Entry) -> str:
    """The ``rsbench solve`` call behind ``entry``'s plan and bound, from the checkout root.

    Examples
    --------
    >>> lib = load_library()
    >>> solve_command(lib.get("paper-190-s0"))  # doctest: +NORMALIZE_WHITESPACE
    'rsbench solve instances/library/paper-190-s0.json --method colgen --seed 0
     --time-limit 600 --option gap=0 --out instances/library/paper-190-s0.plan.json'
    """
    def text(v) -> str:
        if isinstance(v, bool):
            return str(v).lower()
        if isinstance(v, float) and v.is_integer():
            return str(int(v))
        return str(v)

    opts = dict(entry.options)
    parts = ["rsbench", "solve", f"instances/library/{entry.file}", "--method", entry.method,
             "--seed", str(entry.seed)]
    if "time_limit" in opts:
        parts += ["--time-limit", text(opts.pop("time_limit"))]
    for k in sorted(opts):
        parts += ["--option", f"{k}={text(opts[k])}"]
    parts += ["--out", f"instances/library/{entry.plan}"]
    return " ".join(shlex.quote(p) for p in parts)


# ---------------------------------------------------------------- building
def _data_path(entry: Entry, data_dir: Path) -> Path | None:
    return None if entry.requires is None else data_dir / entry.requires


def _source_argv(entry: Entry, out: Path, data_dir: Path) -> list[str]:
    """``entry.source`` as arguments of :func:`rsbench.cli.main`, writing to ``out``."""
    try:
        argv = shlex.split(entry.source)
    except ValueError as exc:
        raise LibraryError(f"{entry.name}: source: cannot split the command: {exc}") from None
    if len(argv) < 2 or argv[0] != "rsbench" or argv[1] not in SOURCE_COMMANDS:
        raise LibraryError(f"{entry.name}: source: expected 'rsbench {' | '.join(SOURCE_COMMANDS)} ...', "
                           f"got {entry.source!r}")
    if argv.count("--out") != 1 or argv.index("--out") == len(argv) - 1:
        raise LibraryError(f"{entry.name}: source: expected one '--out FILE', got {entry.source!r}")
    argv = argv[1:]
    i = argv.index("--out")
    argv[i + 1] = str(Path(out).resolve())
    return argv + (["--quiet"] if argv[0] == "generate" else ["-q"])


@contextlib.contextmanager
def _beside_data(data_dir: Path):
    """Run in a folder whose ``../shared/data`` is ``data_dir``, so that a source's paths stay as recorded.

    The importer records the feed path in the instance's ``meta``, so the
    file's bytes (and sha256) depend on the path being spelt as in the
    recorded command; a scratch folder with a link to ``data_dir`` keeps it so
    wherever the data is.
    """
    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="rsbench-library-anchor-") as anchor:
        (Path(anchor) / "shared").mkdir()
        os.symlink(Path(data_dir).resolve(), Path(anchor) / "shared" / "data")
        (Path(anchor) / "checkout").mkdir()
        os.chdir(Path(anchor) / "checkout")
        try:
            yield
        finally:
            os.chdir(here)


def build_entry(entry: Entry, out: str | os.PathLike, data_dir: str | os.PathLike) -> str:
    """Run ``entry.source`` into ``out`` atomically, checking the recorded sha256.

    The file is written to a temporary name beside ``out`` and renamed only
    when its sha256 equals ``entry.sha256``; otherwise it is deleted and a
    :class:`LibraryError` names both hashes. Returns the sha256.
    """
    from .cli import main

    out = Path(out)
    data_dir = Path(data_dir)
    need = _data_path(entry, data_dir)
    if need is not None and not need.exists():
        raise FileNotFoundError(f"{entry.name}: needs {need} (absent)")
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
    os.close(fd)
    tmp = Path(tmp)
    try:
        err = io.StringIO()
        argv = _source_argv(entry, tmp, data_dir)
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()), _beside_data(data_dir):
            rc = main(argv)
        if rc != 0:
            raise LibraryError(f"{entry.name}: source exited {rc}: {err.getvalue().strip()}")
        sha = file_sha256(tmp)
        if sha != entry.sha256:
            raise LibraryError(f"{entry.name}: sha256: generated {sha}, expected {entry.sha256} "
                               f"(source: {entry.source})")
        os.replace(tmp, out)
        return sha
    finally:
        tmp.unlink(missing_ok=True)


def build_plan(entry: Entry, lib: Library) -> Path:
    """Run the entry's ``command`` (:func:`solve_command`) on its built instance; returns the plan file.

    ``rsbench solve --out`` writes plan and record together, atomically.
    """
    from .cli import main

    inst, plan = lib.root / entry.file, lib.root / entry.plan
    if not inst.exists():
        raise LibraryError(f"{entry.name}: {inst} is not built; build the instance first")
    argv = shlex.split(solve_command(entry))[1:]
    argv[1] = str(inst)
    argv[argv.index("--out") + 1] = str(plan)
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(argv)
    if rc != 0 or not plan.exists():
        raise LibraryError(f"{entry.name}: {entry.command} exited {rc} without a plan: {err.getvalue().strip()}")
    return plan


# ---------------------------------------------------------------- checking
def _instance_file(entry: Entry, lib: Library, data_dir: Path, scratch: Path, out: Outcome) -> Path | None:
    """The instance file whose sha256 matches the entry (generated into ``scratch`` if absent)."""
    path = lib.root / entry.file
    if path.exists():
        sha = file_sha256(path)
        if sha != entry.sha256:
            hint = f"; rebuild it: rsbench library build {entry.name}" if entry.stored == "generated" else ""
            out.fail(f"{entry.file}: sha256 {sha}, expected {entry.sha256} (field sha256){hint}")
            return None
        out.notes.append("sha256 ok")
        return path
    if entry.stored == "committed":
        out.fail(f"{entry.file}: missing (stored: committed)")
        return None
    need = _data_path(entry, data_dir)
    if need is not None and not need.exists():
        if out.status == "ok":
            out.status = "skip"
        out.notes.append(f"needs {need} (absent), so the instance cannot be generated")
        return None
    tmp = scratch / entry.file
    try:
        build_entry(entry, tmp, data_dir)
    except LibraryError as exc:
        out.fail(str(exc))
        return None
    out.notes.append("generated, sha256 ok")
    return tmp


def _check_record(entry: Entry, lib: Library, out: Outcome) -> None:
    """The run record beside the plan (``rsbench solve``'s) must be of this plan, method, seed and bound."""
    from .instances.files import load_json

    if entry.record is None:
        return
    try:
        rec = load_json(lib.root / entry.record, error=LibraryError)
    except (LibraryError, OSError) as exc:
        out.fail(f"{entry.record}: {exc}")
        return
    res = rec.get("result") if isinstance(rec, dict) else None
    if not isinstance(res, dict):
        out.fail(f"{entry.record}: result: expected the run's result object")
        return
    try:
        sha = file_sha256(lib.root / entry.plan)
    except OSError as exc:
        out.fail(f"{entry.plan}: cannot read: {exc.strerror}")
        return
    bound = res.get("bound")
    for what, got, want in (("plan_sha256", rec.get("plan_sha256"), sha),
                            ("method", rec.get("method"), entry.method),
                            ("seed", rec.get("seed"), entry.seed),
                            ("result.empty_km", res.get("empty_km"), entry.best_known),
                            ("result.bound", None if not isinstance(bound, (int, float)) else math.ceil(bound - 1e-6),
                             entry.bound)):
        if got != want:
            out.fail(f"{entry.record}: {what} {got!r}; expected {want!r} (the entry's plan and fields)")
            return
    out.notes.append("run record agrees")


def _recount(entry: Entry, inst, max_recount: int, out: Outcome) -> None:
    from .formulations.enumerate import EnumerationBudgetError, enumerate_cycles

    if entry.mode1_cycles is None:
        out.notes.append("mode-1 cycles not enumerable (mode1_note)")
        return
    if entry.mode1_cycles > max_recount:
        out.notes.append(f"{entry.mode1_cycles:,} mode-1 cycles recorded (not re-counted: above {max_recount:,})")
        return
    try:
        n = enumerate_cycles(inst.timetable, inst.params, 1, max_cycles=entry.mode1_cycles).n_cycles
    except EnumerationBudgetError:
        out.fail(f"mode1_cycles: more than the recorded {entry.mode1_cycles:,}")
        return
    if n != entry.mode1_cycles:
        out.fail(f"mode1_cycles: counted {n:,}, recorded {entry.mode1_cycles:,}")
    else:
        out.notes.append(f"{n:,} mode-1 cycles")


def _resolve(entry: Entry, inst, time_limit: float, out: Outcome) -> None:
    """Re-run the entry's command (:func:`solve_command`) under ``time_limit`` and judge its bound and plan."""
    from .solvers.api import solve

    opts = {**entry.options, "time_limit": float(time_limit)}
    res = solve(inst, entry.method, seed=entry.seed, **opts)
    if res.bound is None:
        out.fail(f"--resolve: {entry.method} ended {res.status.value} without a bound in {time_limit:g} s")
        return
    bound = math.ceil(res.bound - 1e-6)
    if bound > entry.best_known:
        out.fail(f"--resolve: proved bound {bound:,} > best_known {entry.best_known:,}")
    elif bound < entry.bound:
        out.fail(f"--resolve: proved only {bound:,} < recorded bound {entry.bound:,} in {time_limit:g} s "
                 f"(status {res.status.value}; a longer --time-limit may re-prove it)")
    else:
        out.notes.append(f"re-proved bound {bound:,} in {res.seconds:.1f} s")
    if res.plan is not None and res.metrics.get("complete") and res.objective is not None \
            and res.objective < entry.best_known:
        out.notes.append(f"re-run found {res.objective:,.0f} km, better than best_known {entry.best_known:,}")


def check_entry(entry: Entry, lib: Library, *, data_dir: str | os.PathLike | None = None,
                max_recount: int = 1_000_000, resolve: bool = False, time_limit: float = 600.0,
                scratch: str | os.PathLike | None = None) -> Outcome:
    """Every check of one entry (module docstring); never raises for a failed check."""
    from .formulations.plan import Plan, PlanFormatError
    from .formulations.validate import validate
    from .instances.errors import InstanceError
    from .instances.io import load_instance

    out = Outcome(entry.name)
    # the entry's own figures first: they need no file
    if entry.bound > entry.best_known:
        out.fail(f"bound {entry.bound:,} > best_known {entry.best_known:,}; expected bound <= best known plan")
    if (entry.status == "optimal") != (entry.bound == entry.best_known):
        out.fail(f"status {entry.status!r} with bound {entry.bound:,} and best_known {entry.best_known:,}; "
                 "expected 'optimal' exactly when they are equal")
    if entry.command != solve_command(entry):
        out.fail(f"command: {entry.command!r}; expected {solve_command(entry)!r} "
                 "(from the fields method, seed, options)")
    unbuilt = entry.plan_generated and not (lib.root / entry.plan).exists()
    if not unbuilt:
        _check_record(entry, lib, out)
    data = Path(data_dir) if data_dir is not None else default_data_dir(lib)
    with tempfile.TemporaryDirectory(prefix="rsbench-library-", dir=scratch) as tmp:
        path = _instance_file(entry, lib, data, Path(tmp), out)
        if path is None:
            return out
        try:
            inst = load_instance(path)
        except InstanceError as exc:
            out.fail(f"{entry.file}: {exc}")
            return out
    tt = inst.timetable
    for key, got in (("trips", tt.n_trips), ("stations", tt.network.n_stations), ("days", tt.days)):
        if getattr(entry, key) != got:
            out.fail(f"{key}: the instance has {got}, the entry says {getattr(entry, key)}")
    if unbuilt:
        if out.status == "ok":
            out.status = "skip"
        out.notes.append(f"plan not built (it comes from the data, like the instance): "
                         f"rsbench library build {entry.name} runs the entry's command")
        _recount(entry, inst, max_recount, out)
        if resolve:
            _resolve(entry, inst, time_limit, out)
        return out
    try:
        plan = Plan.load(lib.root / entry.plan)
    except (PlanFormatError, OSError) as exc:
        out.fail(f"{entry.plan}: {exc}")
        return out
    rep = validate(plan, tt, inst.params)
    if not rep.complete:
        first = rep.violations[0] if rep.violations else "incomplete"
        out.fail(f"{entry.plan}: {'invalid' if not rep.valid else 'incomplete'} plan "
                 f"({len(rep.violations)} violation(s), first: {first})")
    else:
        if rep.empty_km != entry.best_known:
            out.fail(f"{entry.plan}: {rep.empty_km:,} empty km, best_known says {entry.best_known:,}")
        if rep.trains != entry.trains:
            out.fail(f"{entry.plan}: {rep.trains} trains, trains says {entry.trains}")
        if rep.empty_km < entry.bound:
            out.fail(f"{entry.plan}: {rep.empty_km:,} empty km below the proven bound {entry.bound:,}")
        out.notes.append(f"plan valid and complete, {rep.empty_km:,} empty km, {rep.trains} trains")
    out.notes.append(f"bound {entry.bound:,}, {entry.status}" + ("" if entry.status == "optimal"
                                                                 else f", gap {100 * entry.gap:.2f} %"))
    _recount(entry, inst, max_recount, out)
    if resolve:
        _resolve(entry, inst, time_limit, out)
    return out


def check_library(lib: Library, names=None, **kwargs) -> list[Outcome]:
    """:func:`check_entry` for the entries named (default: all), in manifest order."""
    entries = lib.entries if not names else tuple(lib.get(n) for n in names)
    return [check_entry(e, lib, **kwargs) for e in entries]


# ---------------------------------------------------------------- the table
def library_table(lib: Library) -> str:
    """The MIPLIB-style Markdown table of the library (README "Instance library").

    Columns: name, trips, stations, days, mode-1 cycles (``-`` where not
    enumerable), best known empty km, proven bound, gap
    ``(best - bound) / best``, status.
    """
    rows = ["| name | trips | stations | days | cycles | best known | bound | gap | status |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    for e in lib.entries:
        cycles = "-" if e.mode1_cycles is None else f"{e.mode1_cycles:,}"
        gap = "0" if e.bound == e.best_known else f"{100 * e.gap:.2f} %"
        rows.append(f"| {e.name} | {e.trips:,} | {e.stations} | {e.days} | {cycles} | {e.best_known:,} | "
                    f"{e.bound:,} | {gap} | {e.status} |")
    return "\n".join(rows) + "\n"


def readme_table(readme_text: str) -> str:
    """The text between :data:`README_BEGIN` and :data:`README_END` in a README (LibraryError if absent)."""
    try:
        start = readme_text.index(README_BEGIN) + len(README_BEGIN)
        end = readme_text.index(README_END, start)
    except ValueError:
        raise LibraryError(f"README: expected the markers {README_BEGIN!r} and {README_END!r}") from None
    return readme_text[start:end].strip("\n") + "\n"
