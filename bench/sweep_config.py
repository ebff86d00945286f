"""Sweep configs: a TOML file expanded into run specs, every key checked before anything runs.

Format::

    name = "demo"                        # optional, shown in reports
    description = "..."                  # optional
    [defaults]                           # optional options for every run
    threshold = 40

    [[runs]]                             # a block: the cartesian product of its lists
    name = "fig2"                        # optional; `rsbench sweep --only fig2` runs just it
    instances = [{preset = "paper-190", seed = 0},
                 {trips = [20, 40, 80], stations = 5, seed = 0},   # generate_sized
                 {file = "instances/x.json"}]                       # relative to the config
    methods = ["greedy", "dnc"]          # registry names (rsbench.solvers.registry.METHODS)
    grid = {k = [10, 20], select = ["full-trips", "random"]}       # options with several values
    subgraph_solvers = ["exact-clique"]  # short for grid.subgraph_solver
    k = [20]                             # short for grid.k
    select = ["full-trips"]              # short for grid.select
    seeds = {start = 0, count = 20}      # or a list [0, 1, 2]; default [0]
    options = {threshold = 40}           # further options, one value each

A block expands to ``instances x methods x grid x seeds``, where a method
takes only the grid keys that are options of its own (``k`` goes to ``dnc``,
not to ``greedy``, which runs once per seed); a grid key that no method of
the block takes is an error naming the methods that do. Grid values are
checked against the option's declared choices (``select``), registry names
(``subgraph_solver``) or lower bound (``k``). Instance tables are
:mod:`rsbench.sources`. The harness options ``timeout`` (wall seconds before
a run is killed) and ``max_memory_gb`` (address-space cap) go into
``options`` too.

Before anything runs, every run's options are built through its method's
options class (:func:`rsbench.solvers.options.make_options`, so an unknown
name lists the valid ones and a bad value names the option), once per
method and grid combination; ``solver_options`` of divide-and-conquer go
through the subgraph solver's own factory. A sweep may have at most
:data:`MAX_RUNS` runs (counted before anything is expanded, so ``seeds =
{count = 100000000}`` is refused at once rather than expanded for minutes):
split a larger one into several configs.
"""

from __future__ import annotations

import dataclasses
import itertools
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

from .records import RunSpec
from .sources import MAX_SEED, ConfigError, as_list, expand_instances, ints

__all__ = ["ConfigError", "SweepConfig", "parse_config", "load_config", "HARNESS_OPTIONS", "TIMEOUT_OPTION",
           "MEMORY_OPTION", "GRID_ALIASES", "MAX_RUNS", "check_run_options"]

#: most runs one sweep config may expand to
MAX_RUNS = 100_000

TOP_KEYS = ("name", "description", "defaults", "runs")
#: short block keys for grid entries: block key -> option name
GRID_ALIASES = {"subgraph_solvers": "subgraph_solver", "k": "k", "select": "select"}
BLOCK_KEYS = ("name", "instances", "methods", *GRID_ALIASES, "grid", "seeds", "options")

#: run options handled by the harness, not passed to the method: wall-clock
#: seconds before the run is killed, and a cap on its address space in GiB
TIMEOUT_OPTION = "timeout"
MEMORY_OPTION = "max_memory_gb"
HARNESS_OPTIONS = (TIMEOUT_OPTION, MEMORY_OPTION)


@dataclass(frozen=True)
class SweepConfig:
    """A parsed config: its runs in order, and where it came from."""

    name: str
    description: str
    runs: tuple[RunSpec, ...]
    source: str = ""
    #: the files the sweep reads (the config and every instance file), which its results must not be
    inputs: tuple[str, ...] = ()


def _names(v, where: str, valid: list[str]) -> list[str]:
    out = as_list(v, where)
    for x in out:
        if not isinstance(x, str) or x not in valid:
            raise ConfigError(f"{where}: unknown name {x!r}; valid: {', '.join(valid)}")
    return out


def _seeds(v, where: str) -> list[int]:
    if isinstance(v, dict):
        unknown = set(v) - {"start", "count"}
        if unknown:
            raise ConfigError(f"{where}: unknown key {sorted(unknown)[0]!r}; valid: start, count")
        start = ints(v.get("start", 0), f"{where}.start", 0, MAX_SEED)[0]
        count = ints(v.get("count", 1), f"{where}.count", 1, MAX_RUNS)[0]
        if start + count - 1 > MAX_SEED:
            raise ConfigError(f"{where}: seeds up to {start + count - 1}; expected seeds <= {MAX_SEED}")
        return list(range(start, start + count))
    return ints(v, where, 0, MAX_SEED)


def _check_keys(obj: dict, valid: Iterable[str], where: str) -> None:
    valid = list(valid)
    for key in obj:
        if key not in valid:
            raise ConfigError(f"{where}: unknown key {key!r}; valid: {', '.join(valid)}")


def _method_fields(method: str) -> dict[str, dataclasses.Field]:
    """The options dataclass fields of a registered method (empty if it has none)."""
    from .solvers.registry import get_method

    cls = get_method(method).options_class()
    return {f.name: f for f in dataclasses.fields(cls)} if cls is not None else {}


def _grid_values(values, where: str, fld: dataclasses.Field) -> list:
    """Check a grid key's values against the field's declared choices, registry or lower bound."""
    meta = fld.metadata
    if "choices" in meta:
        return _names(values, where, list(meta["choices"]))
    if meta.get("registry") == "subgraph_solvers":
        from .solvers.registry import SUBGRAPH_SOLVERS

        return _names(values, where, list(SUBGRAPH_SOLVERS))
    if "min" in meta:
        return ints(values, where, int(meta["min"]))
    return as_list(values, where)


def _block_grid(block: dict, where: str, methods: list[str]) -> dict[str, list]:
    """Option name -> checked values of a block's grid (``grid`` table plus the short keys)."""
    grid_tab = block.get("grid", {})
    if not isinstance(grid_tab, dict):
        raise ConfigError(f"{where}.grid: expected a table of option lists, got {grid_tab!r}")
    keys = {name: (f"{where}.grid.{name}", v) for name, v in grid_tab.items()}
    for alias, name in GRID_ALIASES.items():
        if alias in block:
            if name in keys:
                raise ConfigError(f"{where}.{alias}: also given as grid.{name}; give it once")
            keys[name] = (f"{where}.{alias}", block[alias])
    fields = {m: _method_fields(m) for m in methods}
    grid: dict[str, list] = {}
    for name, (w, values) in keys.items():
        takers = [m for m in methods if name in fields[m]]
        if not takers:
            from .solvers.registry import METHODS

            able = sorted(m for m in METHODS if name in _method_fields(m))
            raise ConfigError(f"{w}: only for the methods {', '.join(able) or '(none)'}, none of which is in methods")
        grid[name] = _grid_values(values, w, fields[takers[0]][name])
    return grid


def check_run_options(method: str, options: dict, where: str) -> None:
    """Build the method's options object from ``options`` (harness options apart); ConfigError naming the option.

    ``solver_options`` of a method with a subgraph solver build that solver once, through its factory.
    """
    from .solvers.options import make_options
    from .solvers.registry import get_method

    spec = get_method(method)
    cls = spec.options_class()
    mine = {k: v for k, v in options.items() if k not in HARNESS_OPTIONS}
    if cls is None:
        from .solvers.api import method_options

        bad = sorted(set(mine) - set(method_options(method)))
        if bad:
            raise ConfigError(f"{where}: method {method!r}: unknown option(s) {', '.join(bad)}; "
                              f"valid: {', '.join(method_options(method))}")
        return
    try:
        built = make_options(cls, None, mine)
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"{where}: method {method!r}: {exc}") from None
    solver_options = getattr(built, "solver_options", None)
    if solver_options:
        _check_solver_options(str(getattr(built, "subgraph_solver", "")), solver_options, where)


def _check_solver_options(name: str, options: dict, where: str) -> None:
    """Build the subgraph solver once with ``options`` (availability is the run's business, not the config's)."""
    from .solvers.registry import UnavailableError, get_subgraph_solver

    spec = get_subgraph_solver(name)
    if not spec.availability():
        return  # recorded as unavailable when it runs
    try:
        spec.load()(**options)
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"{where}.solver_options: subgraph solver {name!r}: {exc}") from None
    except (UnavailableError, ImportError, RuntimeError):
        pass  # e.g. hardware without credentials: the run records it as unavailable


def _key_defaults(method: str) -> dict:
    """Defaults of the options marked ``in_key`` (always written into a spec, e.g. enumerate's mode)."""
    return {n: f.default for n, f in _method_fields(method).items() if f.metadata.get("in_key")}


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
    from .solvers.registry import METHODS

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
    names = [b.get("name") if isinstance(b, dict) else None for b in blocks]
    keep = None
    if only is not None:
        keep = set(only)
        valid_names = [n for n in names if n]
        for n in keep:
            if n not in valid_names:
                raise ConfigError(f"only: unknown block name {n!r}; valid: {', '.join(valid_names) or '(no named blocks)'}")
    plans = []  # (instances, [(method, grid keys)], grid, seeds, options) of the kept blocks
    inputs = [source] if source != "<config>" else []
    total = 0
    for b, block in enumerate(blocks):
        where = f"{source}: runs[{b}]"
        if not isinstance(block, dict):
            raise ConfigError(f"{where}: expected a table")
        _check_keys(block, BLOCK_KEYS, where)
        for need in ("instances", "methods"):
            if need not in block:
                raise ConfigError(f"{where}: missing key {need!r}")
        instances = expand_instances(block["instances"], f"{where}.instances", base)
        inputs += [i["file"] for i in instances if "file" in i]
        methods = _names(block["methods"], f"{where}.methods", list(METHODS))
        seeds = _seeds(block.get("seeds", [0]), f"{where}.seeds")
        options = block.get("options", {})
        if not isinstance(options, dict):
            raise ConfigError(f"{where}.options: expected a table of keyword options")
        options = {**defaults, **options}
        for key, what in ((TIMEOUT_OPTION, "seconds"), (MEMORY_OPTION, "GiB")):
            if key in options:
                t = options[key]
                if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0 < t < float("inf"):
                    raise ConfigError(f"{where}.options.{key}: expected finite {what} > 0, got {t!r}")
        grid = _block_grid(block, where, methods)
        per_method = []
        for method in methods:
            fields = _method_fields(method)
            mine = [n for n in grid if n in fields]
            combos = 1
            for n in mine:
                combos *= len(grid[n])
            total += len(instances) * combos * len(seeds) if keep is None or block.get("name") in keep else 0
            if total > MAX_RUNS:
                raise ConfigError(f"{where}: the sweep expands to more than {MAX_RUNS:,} runs; expected at most "
                                  f"{MAX_RUNS:,} (split it into several configs)")
            per_method.append((method, mine))
        for method, mine in per_method:  # every option of every run, built once per combination
            for values in itertools.product(*(grid[n] for n in mine)):
                opts = {**_key_defaults(method), **options, **dict(zip(mine, values))}
                check_run_options(method, opts, f"{where}.options")
        if keep is not None and block.get("name") not in keep:
            continue  # checked above, not selected
        plans.append((instances, per_method, grid, seeds, options))
    specs: list[RunSpec] = []
    seen: set[str] = set()
    for instances, per_method, grid, seeds, options in plans:
        for inst, (method, mine) in itertools.product(instances, per_method):
            for values, seed in itertools.product(itertools.product(*(grid[n] for n in mine)), seeds):
                opts = {**_key_defaults(method), **options, **dict(zip(mine, values))}
                spec = RunSpec(instance=inst, method=method, seed=seed, options=opts)
                if spec.key not in seen:  # the same run listed twice runs once
                    seen.add(spec.key)
                    specs.append(spec)
    return SweepConfig(
        name=str(obj.get("name", Path(source).stem)),
        description=str(obj.get("description", "")),
        runs=tuple(specs),
        source=source,
        inputs=tuple(dict.fromkeys(inputs)),
    )


def load_config(path: str | os.PathLike, *, only: Iterable[str] | None = None) -> SweepConfig:
    """Read and check a TOML sweep config (paths in it are relative to its folder)."""
    from .instances.files import read_text

    path = Path(path)
    if not path.exists():
        raise ConfigError(f"{path}: no such file")
    text = read_text(path, error=ConfigError)
    try:
        obj = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ConfigError(f"{path}: not valid TOML: nested too deeply") from None
    return parse_config(obj, base=path.parent, source=str(path), only=only)
