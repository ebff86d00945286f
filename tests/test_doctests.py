"""Run the Examples sections of every module's docstrings as doctests."""

import doctest
import importlib
import pkgutil

import pytest

import rsbench


def _modules():
    names = ["rsbench"]
    for sub in ("instances", "formulations", "solvers"):
        names.append(f"rsbench.{sub}")
    for pkg in list(names):
        mod = importlib.import_module(pkg)
        for info in pkgutil.iter_modules(mod.__path__):
            full = f"{pkg}.{info.name}"
            if info.name.startswith(("bench_", "__main__")) or full in names:
                continue
            names.append(full)
    return sorted(set(names))


@pytest.mark.parametrize("name", _modules())
def test_doctests(name):
    mod = importlib.import_module(name)
    result = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0, f"{result.failed} doctest(s) failed in {name}"
