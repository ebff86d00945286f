"""Option objects of the planning methods and subgraph solvers.

Every method has one frozen dataclass of options (PyVRP's ``SolveParams``
style): defaults written once, values checked in ``__post_init__`` with the
helpers of :mod:`rsbench.instances.args`. A method's function takes such an
object and keyword overrides of its fields::

    run_dnc(instance, seed=0, options=DncOptions(k=10), select="random")

:func:`make_options` builds the object from both, refusing an unknown key
with the list of valid ones (own fields first, then inherited ones, in
declaration order). :func:`parse_value` types a ``KEY=VALUE`` string of the
command line from the field's annotation.

Examples
--------
>>> from dataclasses import dataclass
>>> @dataclass(frozen=True)
... class Toy(Options):
...     k: int = 20
...     label: str = "x"
>>> make_options(Toy, None, {"k": 5})
Toy(k=5, label='x')
>>> make_options(Toy, None, {"kk": 5})
Traceback (most recent call last):
...
ValueError: unknown option(s) kk; valid: k, label
>>> parse_value(Toy, "k", "12"), parse_value(Toy, "label", "abc")
(12, 'abc')
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import types
import typing
from dataclasses import dataclass
from typing import Any, Callable

__all__ = ["Options", "option_names", "make_options", "parse_value", "parse_assignment", "callable_option_names"]


@dataclass(frozen=True)
class Options:
    """Base of every options dataclass: ``to_dict`` (JSON-ready) and the field order."""

    def to_dict(self) -> dict[str, Any]:
        """The public fields and their values (fields with ``metadata={"record": False}`` left out)."""
        out = {}
        for f in dataclasses.fields(self):
            if f.metadata.get("record", True):
                v = getattr(self, f.name)
                out[f.name] = v.to_dict() if isinstance(v, Options) else v
        return out


def option_names(cls) -> list[str]:
    """Field names of an options class: its own first, then those of its bases."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not an options dataclass")
    own, seen = [], set()
    for klass in cls.__mro__:
        for name in getattr(klass, "__annotations__", {}):
            if name in {f.name for f in dataclasses.fields(cls)} and name not in seen:
                seen.add(name)
                own.append(name)
    return own


def callable_option_names(fn: Callable) -> list[str]:
    """Keyword-only parameter names of a function (for factories without an options class)."""
    params = inspect.signature(fn).parameters
    return [n for n, p in params.items() if p.kind == p.KEYWORD_ONLY]


def make_options(cls, options=None, overrides: dict | None = None, *, where: str = ""):
    """``options`` (an instance of ``cls``, or None for the defaults) with ``overrides`` applied.

    Raises ValueError naming an unknown key and listing the valid ones, or
    whatever the class's own checks raise for a bad value.
    """
    overrides = dict(overrides or {})
    prefix = f"{where}: " if where else ""
    if options is not None and not isinstance(options, cls):
        raise TypeError(f"{prefix}options: expected {cls.__name__}, got {type(options).__name__}")
    valid = option_names(cls)
    bad = sorted(set(overrides) - set(valid))
    if bad:
        raise ValueError(f"{prefix}unknown option(s) {', '.join(bad)}; valid: {', '.join(valid)}")
    base = options if options is not None else None
    if base is None:
        return cls(**overrides)
    return dataclasses.replace(base, **overrides) if overrides else base


def _field_type(cls, name: str):
    hints = typing.get_type_hints(cls)
    return hints.get(name, Any)


def _alternatives(tp) -> tuple:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        return typing.get_args(tp)
    return (tp,)


def parse_value(cls, name: str, text: str):
    """The value of ``text`` typed by field ``name`` of ``cls`` (or of a function's keyword default).

    ``none`` / ``null`` give None where the field allows it; booleans are
    ``true`` / ``false``; numbers as Python writes them; everything else a
    string. Raises ValueError naming the field and the expected type.
    """
    if dataclasses.is_dataclass(cls):
        valid = option_names(cls)
        tp = _field_type(cls, name) if name in valid else None
    else:  # a factory function: type from the default value
        params = inspect.signature(cls).parameters
        valid = callable_option_names(cls)
        tp = type(params[name].default) if name in valid and params[name].default is not None else Any
    if name not in valid:
        raise ValueError(f"unknown option {name!r}; valid: {', '.join(valid) or '(none)'}")
    alts = _alternatives(tp)
    s = text.strip()
    if s.lower() in ("none", "null") and (type(None) in alts or Any in alts):
        return None
    for t in alts:
        if t is bool and s.lower() in ("true", "false"):
            return s.lower() == "true"
        if t is int:
            try:
                return int(s)
            except ValueError:
                pass
        if t is float:
            try:
                v = float(s)
            except ValueError:
                continue
            if math.isfinite(v):
                return v
        if t is str:
            return s
        if t is Any or typing.get_origin(t) in (dict, list, tuple) or t in (dict, list, tuple):
            import json

            try:
                return json.loads(s)
            except ValueError:
                if t is Any:
                    return s
    names = " or ".join(getattr(t, "__name__", str(t)) for t in alts)
    raise ValueError(f"option {name!r}: expected {names}, got {text!r}")


def parse_assignment(cls, text: str) -> tuple[str, Any]:
    """``"KEY=VALUE"`` -> ``(key, typed value)`` (see :func:`parse_value`)."""
    if "=" not in text:
        raise ValueError(f"expected KEY=VALUE, got {text!r}")
    key, value = text.split("=", 1)
    key = key.strip()
    return key, parse_value(cls, key, value)
