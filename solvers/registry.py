"""Registries of planning methods and of divide-and-conquer subgraph solvers.

Entries point at ``"module:function"`` strings and are imported only when
used, so an optional heavy backend never breaks ``import rsbench``. Each
entry may name an availability check that returns :class:`Availability`,
which says *why* a solver cannot run (missing package, no credentials).

Method functions have the signature ``run(instance, *, seed, **options) ->
Result``; subgraph solver factories ``make(**options) -> SubgraphSolver``,
where a SubgraphSolver is called as ``solver(subgraph, rng) ->
SubgraphSolution`` (see :mod:`rsbench.formulations.subgraph`).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

__all__ = [
    "Availability",
    "SolverSpec",
    "UnknownNameError",
    "METHODS",
    "SUBGRAPH_SOLVERS",
    "get_method",
    "get_subgraph_solver",
    "availability",
]


class UnknownNameError(ValueError):
    """An unknown method or solver name; the message lists the valid ones."""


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
    name: str
    target: str  #: "module:function", relative to the rsbench package
    description: str
    check: str | None = None  #: "module:function" returning Availability

    def load(self) -> Callable:
        return _resolve(self.target)

    def availability(self) -> Availability:
        if self.check is None:
            return AVAILABLE
        try:
            return _resolve(self.check)()
        except ImportError as exc:  # the check itself needs a missing package
            return Availability(False, f"import failed: {exc}")


def _resolve(ref: str) -> Callable:
    module, func = ref.split(":")
    mod = importlib.import_module(f"rsbench.{module}")
    return getattr(mod, func)


def _specs(*specs: SolverSpec) -> dict[str, SolverSpec]:
    return {s.name: s for s in specs}


#: Planning methods: an instance in, a complete validated plan out.
METHODS: dict[str, SolverSpec] = _specs(
    SolverSpec("greedy", "solvers.pipeline:run_greedy", "paper's outer loop with greedy MWIS (Algorithm 2)"),
    SolverSpec("dnc", "solvers.pipeline:run_dnc", "paper's outer loop with divide-and-conquer MWIS (Algorithm 1)"),
    SolverSpec("ilp-highs", "solvers.pipeline:run_ilp_highs", "outer loop with exact MWIS per round by HiGHS"),
    SolverSpec("ilp-scip", "solvers.pipeline:run_ilp_scip", "outer loop with exact MWIS per round by SCIP"),
    SolverSpec(
        "colgen",
        "solvers.colgen:run_colgen",
        "set partitioning by column generation and price-and-branch (proven bound)",
    ),
)

#: Subgraph solvers for divide-and-conquer (SolveSubgraph of Algorithm 1).
SUBGRAPH_SOLVERS: dict[str, SolverSpec] = _specs(
    SolverSpec("exact-clique", "solvers.subgraph:make_exact_clique", "networkx max_weight_clique on the complement"),
    SolverSpec("exact-ilp", "solvers.subgraph:make_exact_ilp", "MWIS as an ILP in HiGHS"),
    SolverSpec("random", "solvers.subgraph:make_random", "uniform random samples, each pruned, best kept"),
    SolverSpec("qaoa-p1", "solvers.qaoa:make_qaoa_p1", "QAOA p=1, analytic angles, fast simulator, pruned samples"),
    SolverSpec("qaoa-p5", "solvers.qaoa:make_qaoa_p5", "QAOA p=5, linear-ramp angles, fast simulator, pruned samples"),
    SolverSpec("sa", "solvers.sa:make_sa", "simulated annealing (dwave-samplers) on the same QUBO, pruned reads", check="solvers.sa:sa_availability"),
    SolverSpec(
        "qaoa-iqm",
        "solvers.iqm:make_qaoa_iqm",
        "QAOA p=1 on an IQM backend (hardware, or a fake backend offline)",
        check="solvers.iqm:iqm_availability",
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
