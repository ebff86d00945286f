"""Instance sources of the sweeps: a registry from a config key to a builder.

An entry of a sweep block's ``instances`` list is a table with exactly one
source key, for example ``{preset = "paper-190", seed = [0, 1]}``. The
source named by that key

- *expands* the entry into instance specs (lists become one spec per value,
  files are resolved and hashed), checking every key and value, and
- *builds* the :class:`~rsbench.instances.model.Instance` of one spec.

A spec is a plain JSON table, so it is part of a run's key. A new source is
one function pair plus one :func:`register_source` call (or one line in
:data:`SOURCES`).

Built-in sources: ``preset`` (:func:`rsbench.instances.generator.generate`),
``trips`` (:func:`~rsbench.instances.generator.generate_sized`: ``trips``
2..10,000,000, ``stations`` 2..13, ``days`` 1..3660, ``seed`` 0..2**63-1, the
ranges of ``rsbench generate``) and ``file``
(:func:`rsbench.instances.io.load_instance`, with the file's sha256; the
file is loaded once when the config is read, so a malformed one is a config
error naming it, not an error record per run).
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .records import RecordError, canonical_json, file_sha256

__all__ = ["ConfigError", "SourceSpec", "SOURCES", "register_source", "expand_instances", "build_instance", "kind_of",
           "MAX_DAYS", "MAX_TRIPS", "MAX_SEED"]

#: largest ``days`` of a generated instance (ten years), here and in ``rsbench generate``
from .instances.model import MAX_DAYS  # noqa: E402  (one cap for sources and the model)
#: largest ``trips`` of a generated instance
MAX_TRIPS = 10_000_000
#: largest seed (numpy and every method take seeds below 2**63)
MAX_SEED = 2**63 - 1


class ConfigError(ValueError):
    """A sweep config that cannot run; the message names the key and the valid values."""


@dataclass(frozen=True)
class SourceSpec:
    """One instance source.

    ``keys`` are the keys an entry may have (the first is the source's own
    key); ``expand(entry, where, base) -> list[dict]`` and ``build(spec) ->
    Instance``.
    """

    keys: tuple[str, ...]
    expand: Callable[[dict, str, Path], list[dict]]
    build: Callable[[dict], object]
    description: str = ""

    @property
    def kind(self) -> str:
        return self.keys[0]


def as_list(v, where: str) -> list:
    """``v`` if it is a non-empty list, else ``[v]``."""
    if isinstance(v, list):
        if not v:
            raise ConfigError(f"{where}: expected a non-empty list")
        return v
    return [v]


def ints(v, where: str, lo: int, hi: int | None = None) -> list[int]:
    """A whole number or a list of them, each in ``[lo, hi]``; ConfigError naming ``where`` otherwise."""
    out = as_list(v, where)
    for x in out:
        if isinstance(x, bool) or not isinstance(x, int) or x < lo or (hi is not None and x > hi):
            upper = f" and <= {hi}" if hi is not None else ""
            raise ConfigError(f"{where}: expected whole numbers >= {lo}{upper}, got {x!r}")
    return out


# ---------------------------------------------------------------- built-in sources
def _expand_preset(ent: dict, w: str, base: Path) -> list[dict]:
    from .instances import generator

    presets = list(getattr(generator, "PRESETS", ()))
    name = ent["preset"]
    if not isinstance(name, str) or (presets and name not in presets):
        raise ConfigError(f"{w}.preset: unknown instance {name!r}; valid: {', '.join(presets)}")
    return [{"preset": name, "seed": seed} for seed in ints(ent.get("seed", 0), f"{w}.seed", 0, MAX_SEED)]


def _build_preset(spec: dict):
    from .instances.generator import generate

    return generate(spec["preset"], seed=spec.get("seed", 0))


def _expand_trips(ent: dict, w: str, base: Path) -> list[dict]:
    from .sweep_config import MAX_RUNS

    if "stations" not in ent:
        raise ConfigError(f"{w}: generator parameters need 'stations' beside 'trips'")
    axes = (
        ints(ent["trips"], f"{w}.trips", 2, MAX_TRIPS),
        ints(ent["stations"], f"{w}.stations", 2, 13),
        ints(ent.get("seed", 0), f"{w}.seed", 0, MAX_SEED),
        ints(ent.get("days", 2), f"{w}.days", 1, MAX_DAYS),
    )
    if len(axes[0]) * len(axes[1]) * len(axes[2]) * len(axes[3]) > MAX_RUNS:
        raise ConfigError(f"{w}: more than {MAX_RUNS:,} instances; expected fewer (split the sweep)")
    return [{"trips": n, "stations": m, "seed": seed, "days": d} for n, m, seed, d in itertools.product(*axes)]


def _build_trips(spec: dict):
    from .instances.generator import generate_sized

    return generate_sized(spec["trips"], spec["stations"], seed=spec.get("seed", 0), days=spec.get("days", 2))


def _expand_file(ent: dict, w: str, base: Path) -> list[dict]:
    p = ent["file"]
    if not isinstance(p, str):
        raise ConfigError(f"{w}.file: expected a path, got {p!r}")
    from .instances.errors import InstanceError
    from .instances.io import load_instance

    path = (base / p).resolve()
    if not path.is_file():
        raise ConfigError(f"{w}.file: unknown instance: no such file {str(path)!r}")
    try:
        load_instance(path)
    except InstanceError as exc:
        raise ConfigError(f"{w}.file: {exc}") from None
    return [{"file": str(path), "sha256": file_sha256(path)}]


def _build_file(spec: dict):
    from .instances.io import load_instance

    if file_sha256(spec["file"]) != spec.get("sha256", ""):
        raise RecordError(f"{spec['file']}: file changed since the sweep was configured (sha256 differs)")
    return load_instance(spec["file"])


#: source key -> SourceSpec
SOURCES: dict[str, SourceSpec] = {
    "preset": SourceSpec(("preset", "seed"), _expand_preset, _build_preset, "a generator preset"),
    "trips": SourceSpec(("trips", "stations", "seed", "days"), _expand_trips, _build_trips, "generate_sized"),
    "file": SourceSpec(("file",), _expand_file, _build_file, "an instance file (JSON)"),
}


def register_source(spec: SourceSpec) -> SourceSpec:
    """Add (or replace) an instance source under its key; returns it."""
    SOURCES[spec.kind] = spec
    _build_cached.cache_clear()
    return spec


def kind_of(entry: dict, where: str = "instance") -> str:
    """The source key of an entry (exactly one must be present)."""
    kinds = [k for k in SOURCES if k in entry]
    if len(kinds) != 1:
        raise ConfigError(f"{where}: expected exactly one of the keys {', '.join(SOURCES)}, got {sorted(entry)}")
    return kinds[0]


def expand_instances(entries, where: str, base: Path) -> list[dict]:
    """Every instance spec of a block's ``instances`` list, checked."""
    out: list[dict] = []
    for i, ent in enumerate(as_list(entries, where)):
        w = f"{where}[{i}]"
        if not isinstance(ent, dict):
            raise ConfigError(f"{w}: expected a table such as {{preset = \"paper-190\"}}, got {ent!r}")
        src = SOURCES[kind_of(ent, w)]
        for key in ent:
            if key not in src.keys:
                raise ConfigError(f"{w}: unknown key {key!r}; valid: {', '.join(src.keys)}")
        out.extend(src.expand(ent, w, base))
    return out


@functools.lru_cache(maxsize=8)
def _build_cached(spec_json: str):
    import json

    spec = json.loads(spec_json)
    return SOURCES[kind_of(spec)].build(spec)


def build_instance(spec: dict):
    """The Instance a run spec's ``instance`` table describes (cached per process)."""
    return _build_cached(canonical_json(spec))
