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
from .sources import ConfigError, as_list, expand_instances, ints

__all__ = ["ConfigError", "SweepConfig", "parse_config", "load_config", "HARNESS_OPTIONS", "TIMEOUT_OPTION",
           "MEMORY_OPTION", "GRID_ALIASES"]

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
        start = ints(v.get("start", 0), f"{where}.start", 0)[0]
        count = ints(v.get("count", 1), f"{where}.count", 1)[0]
        return list(range(start, start + count))
    return ints(v, where, 0)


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
        instances = expand_instances(block["instances"], f"{where}.instances", base)
        methods = _names(block["methods"], f"{where}.methods", list(METHODS))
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
        grid = _block_grid(block, where, methods)
        if keep is not None and block.get("name") not in keep:
            continue  # checked above, not selected
        for inst, method in itertools.product(instances, methods):
            fields = _method_fields(method)
            mine = [n for n in grid if n in fields]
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
