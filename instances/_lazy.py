"""A module imported on first use, with the pip command in the error when it is missing.

>>> json = lazy_module("json", extra="none")
>>> json.dumps([1])
'[1]'
>>> missing = lazy_module("no_such_module_xyz", extra="gtfs")
>>> missing.anything
Traceback (most recent call last):
...
ModuleNotFoundError: this needs the Python package 'no_such_module_xyz': pip install 'rsbench[gtfs]'
"""

from __future__ import annotations

import importlib
import types

__all__ = ["lazy_module"]


class _LazyModule(types.ModuleType):
    def __init__(self, name: str, extra: str):
        super().__init__(name)
        self._lazy_extra = extra
        self._lazy_module = None

    def _load(self):
        if self._lazy_module is None:
            try:
                self._lazy_module = importlib.import_module(self.__name__)
            except ModuleNotFoundError as exc:
                raise ModuleNotFoundError(
                    f"this needs the Python package {self.__name__!r}: pip install 'rsbench[{self._lazy_extra}]'",
                    name=self.__name__,
                ) from exc
        return self._lazy_module

    def __getattr__(self, attr: str):
        if attr.startswith("_lazy_"):
            raise AttributeError(attr)
        return getattr(self._load(), attr)


def lazy_module(name: str, *, extra: str) -> types.ModuleType:
    """A stand-in for ``import name`` that imports ``name`` when an attribute is first used."""
    return _LazyModule(name, extra)
