"""Registries of planning methods and of divide-and-conquer subgraph solvers.

Entries point at ``"module:function"`` strings and are imported only when
used, so an optional heavy backend never breaks ``import rsbench``. Each
entry may name an availability check that returns :class:`Availability`,
which says *why* a solver cannot run (missing package, no credentials).

Method functions have the signature ``run(instance, *, seed, options=None,
**overrides) -> Result``, with ``options`` an instance of the spec's options
class (:mod:`rsbench.solvers.options`) and ``overrides`` its fields;
subgraph solver factories ``make(**options) -> SubgraphSolver``, where a
SubgraphSolver is called as ``solver(subgraph, rng) -> SubgraphSolution``
(see :mod:`rsbench.formulations.subgraph`).

A new method or subgraph solver is one module plus one entry here (or one
call of :func:`register_method` / :func:`register_subgraph_solver` at run
time, with the function itself as the target).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

__all__ = [
    "Availability",
    "SolverSpec",
    "UnknownNameError",
    "UnavailableError",
    "InfeasibleError",
    "METHODS",
    "SUBGRAPH_SOLVERS",
    "get_method",
    "get_subgraph_solver",
    "availability",
    "register_method",
    "register_subgraph_solver",
    "requires",
    "EXTRAS",
    "missing_extra_message",
]


class UnknownNameError(ValueError):
    """An unknown method or solver name; the message lists the valid ones."""


class UnavailableError(RuntimeError):
    """Raised by a method or subgraph solver that finds at run time that it cannot run (the message says why)."""


class InfeasibleError(RuntimeError):
    """Raised by a method that has proven that the instance has no complete plan (the message says how)."""


@dataclass(frozen=True)
class Availability:
    """Whether a solver can run here, and if not, why."""

    ok: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


AVAILABLE = Availability(True)


@dataclass(frozen=True)
class SolverSpec:
    """A registry entry.

    ``target``, ``check`` and ``options`` are ``"module:name"`` strings
    relative to the ``rsbench`` package (imported when first used), or the
    objects themselves. ``check`` returns :class:`Availability`; ``options``
    is the options dataclass (methods) or config class (subgraph solvers)
    whose fields are the valid option names; ``plans`` is False for a
    method that counts rather than plans (``enumerate``); ``label_option``
    names the option whose value a report shows beside the method's name
    (``dnc/qaoa-p1``).
    """

    name: str
    target: str | Callable
    description: str
    check: str | Callable | None = None
    options: str | type | None = None
    plans: bool = True
    label_option: str | None = None

    def load(self) -> Callable:
        return _resolve(self.target)

    def options_class(self) -> type | None:
        return None if self.options is None else _resolve(self.options)

    def availability(self) -> Availability:
        if self.check is None:
            return AVAILABLE
        try:
            return _resolve(self.check)()
        except ImportError as exc:  # the check itself needs a missing package
            return Availability(False, f"import failed: {exc}")


def _resolve(ref):
    if not isinstance(ref, str):
        return ref
    module, func = ref.split(":")
    mod = importlib.import_module(f"rsbench.{module}")
    return getattr(mod, func)


#: top-level module of an optional dependency -> the extra that installs it
EXTRAS = {
    "pyomo": "ilp", "pyscipopt": "ilp", "qiskit": "qaoa", "qiskit_aer": "qaoa", "qiskit_optimization": "qaoa",
    "iqm": "iqm", "dask": "dask", "distributed": "dask", "pandas": "gtfs", "matplotlib": "report",
    "dwave": "anneal",
}


def missing_extra_message(exc: ImportError) -> str | None:
    """``needs the Python package X: pip install 'rsbench[E]'`` for a missing optional package, else None."""
    name = (getattr(exc, "name", None) or "").split(".")[0]
    if "pip install" in str(exc):
        return str(exc)
    if name in EXTRAS:
        return f"needs the Python package {name!r}: pip install 'rsbench[{EXTRAS[name]}]'"
    return None


def requires(*modules: str, extra: str) -> Availability:
    """Available when every module can be found; else the missing one and the pip command.

    >>> requires("json", extra="x").ok
    True
    >>> requires("no_such_module_xyz", extra="ilp").reason
    "needs the Python package 'no_such_module_xyz': pip install 'rsbench[ilp]'"
    """
    import importlib.util

    for m in modules:
        try:
            found = importlib.util.find_spec(m) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            return Availability(False, f"needs the Python package {m!r}: pip install 'rsbench[{extra}]'")
    return AVAILABLE


def _specs(*specs: SolverSpec) -> dict[str, SolverSpec]:
    return {s.name: s for s in specs}


#: Planning methods: an instance in, a complete validated plan out.
METHODS: dict[str, SolverSpec] = _specs(
    SolverSpec("greedy", "solvers.greedy:run_greedy", "paper's outer loop with greedy MWIS (Algorithm 2)",
               options="solvers.greedy:GreedyOptions"),
    SolverSpec("dnc", "solvers.dnc:run_dnc", "paper's outer loop with divide-and-conquer MWIS (Algorithm 1)",
               options="solvers.dnc:DncOptions", label_option="subgraph_solver"),
    SolverSpec("ilp-highs", "solvers.ilp:run_ilp_highs", "outer loop with exact MWIS per round by HiGHS",
               options="solvers.ilp:IlpOptions"),
    SolverSpec("ilp-scip", "solvers.ilp:run_ilp_scip", "outer loop with exact MWIS per round by SCIP",
               check="solvers.ilp:scip_availability", options="solvers.ilp:IlpOptions"),
    SolverSpec("ilp-cpsat", "solvers.ilp:run_ilp_cpsat", "outer loop with exact MWIS per round by CP-SAT (OR-Tools)", check="solvers.ilp:cpsat_availability", options="solvers.ilp:IlpOptions"),  # noqa: E501
    SolverSpec(
        "colgen",
        "solvers.colgen:run_colgen",
        "set partitioning by column generation and branch-and-price (proven bound)",
        options="solvers.colgen:ColgenOptions",
    ),
    SolverSpec("enumerate", "solvers.enumeration:run_enumerate",
               "count the cycle pool of a mode (no plan; status limit when a budget stops it)",
               options="solvers.enumeration:EnumerateOptions", plans=False),
)

#: Subgraph solvers for divide-and-conquer (SolveSubgraph of Algorithm 1).
SUBGRAPH_SOLVERS: dict[str, SolverSpec] = _specs(
    SolverSpec("exact-clique", "solvers.subgraph:make_exact_clique", "networkx max_weight_clique on the complement"),
    SolverSpec("exact-ilp", "solvers.subgraph:make_exact_ilp", "MWIS as an ILP in HiGHS"),
    SolverSpec("random", "solvers.subgraph:make_random", "uniform random samples, each pruned, best kept",
               options="solvers.subgraph:RandomOptions"),
    SolverSpec("qaoa-p1", "solvers.qaoa:make_qaoa_p1", "QAOA p=1, analytic angles, fast simulator, pruned samples",
               options="solvers.qaoa:QaoaConfig"),
    SolverSpec("qaoa-p5", "solvers.qaoa:make_qaoa_p5", "QAOA p=5, linear-ramp angles, fast simulator, pruned samples",
               options="solvers.qaoa:QaoaConfig"),
    SolverSpec("sa", "solvers.sa:make_sa", "simulated annealing (dwave-samplers) on the same QUBO, pruned reads",
               check="solvers.sa:sa_availability", options="solvers.sa:SaOptions"),
    SolverSpec(
        "qaoa-iqm",
        "solvers.iqm:make_qaoa_iqm",
        "QAOA p=1 on an IQM backend (hardware, or a fake backend offline)",
        check="solvers.iqm:iqm_availability",
        options="solvers.iqm:IqmConfig",
    ),
)


def _lookup(table: dict[str, SolverSpec], name: str, what: str) -> SolverSpec:
    try:
        return table[name]
    except KeyError:
        raise UnknownNameError(f"unknown {what} {name!r}; valid: {', '.join(table)}") from None


def get_method(name: str) -> SolverSpec:
    return _lookup(METHODS, name, "method")


def get_subgraph_solver(name: str) -> SolverSpec:
    return _lookup(SUBGRAPH_SOLVERS, name, "subgraph solver")


def availability(name: str) -> Availability:
    """Availability of a method or subgraph solver by name."""
    if name in METHODS:
        return METHODS[name].availability()
    return get_subgraph_solver(name).availability()


def register_method(spec: SolverSpec) -> SolverSpec:
    """Add (or replace) a method; returns the spec."""
    METHODS[spec.name] = spec
    return spec


def register_subgraph_solver(spec: SolverSpec) -> SolverSpec:
    """Add (or replace) a subgraph solver; returns the spec."""
    SUBGRAPH_SOLVERS[spec.name] = spec
    return spec
