"""rsbench: a benchmark suite for rolling stock planning.

The package maps the repository's fixed top level onto one namespace:
``rsbench.instances``, ``rsbench.formulations``, ``rsbench.solvers``, and
this package (``bench/``: the command line, sweeps, reports).

The names a notebook needs are here, imported only when first used
(PEP 562), so ``import rsbench`` stays light:

>>> import rsbench
>>> inst = rsbench.generate_sized(20, 5, seed=0)
>>> res = rsbench.solve(inst, "greedy", seed=0)
>>> res.status, res.metrics["valid"], res.metrics["complete"]
(<Status.FEASIBLE: 'feasible'>, True, True)
>>> sorted(rsbench.METHODS)[:3]
['colgen', 'dnc', 'enumerate']
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

#: public name -> (module relative to this package, attribute)
_API = {
    "generate": ("instances.generator", "generate"),
    "generate_sized": ("instances.generator", "generate_sized"),
    "load_instance": ("instances.io", "load_instance"),
    "load_instance_file": ("instances.io", "load_instance_file"),
    "save_instance": ("instances.io", "save_instance"),
    "import_gtfs": ("instances.gtfs", "import_gtfs"),
    "unserviceable_trips": ("instances.checks", "unserviceable_trips"),
    "Instance": ("instances.model", "Instance"),
    "Params": ("instances.model", "Params"),
    "enumerate_cycles": ("formulations.enumerate", "enumerate_cycles"),
    "Plan": ("formulations.plan", "Plan"),
    "validate": ("formulations.validate", "validate"),
    "solve": ("solvers.api", "solve"),
    "method_options": ("solvers.api", "method_options"),
    "Result": ("solvers.result", "Result"),
    "Status": ("solvers.result", "Status"),
    "METHODS": ("solvers.registry", "METHODS"),
    "SUBGRAPH_SOLVERS": ("solvers.registry", "SUBGRAPH_SOLVERS"),
    "availability": ("solvers.registry", "availability"),
}

__all__ = ["__version__", *_API]


def __getattr__(name: str):
    try:
        module, attr = _API[name]
    except KeyError:
        raise AttributeError(f"module 'rsbench' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f"{__name__}.{module}"), attr)
    globals()[name] = value  # later lookups skip __getattr__
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_API})
