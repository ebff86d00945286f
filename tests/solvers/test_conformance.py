"""Every registered method and subgraph solver on the same small cases.

Each is classified below; a guard test fails when the registry and this table
drift apart (a new solver must say what it promises). Unavailable ones skip
with their reason. Exact ones must reach the brute-force optimum; every plan
must be valid and complete; every subgraph answer must be independent, and
the same seed must give the same answer.
"""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.pool import decode_empty
from rsbench.formulations.subgraph import Subgraph
from rsbench.instances.generator import generate_sized
from rsbench.solvers import registry
from rsbench.solvers.api import solve
from tests.oracles.brute_cycles import all_cycles
from tests.oracles.dfs import dfs_enumerate
from tests.oracles.mwis_brute import brute_mwis_subgraph

#: what each method promises: "exact" (the optimum of (empty km, trains)),
#: "heuristic" (a valid complete plan), "count" (the number of cycles, no plan)
METHODS = {
    "greedy": "heuristic",
    "dnc": "heuristic",
    "ilp-highs": "heuristic",  # exact per round, not over the whole timetable
    "ilp-scip": "heuristic",
    "ilp-cpsat": "heuristic",
    "colgen": "exact",
    "enumerate": "count",
}
#: "exact" (a maximum-weight independent set) or "sampler" (an independent set)
SUBGRAPH_SOLVERS = {
    "exact-clique": "exact",
    "exact-ilp": "exact",
    "random": "sampler",
    "qaoa-p1": "sampler",
    "qaoa-p5": "sampler",
    "qaoa-iqm": "sampler",
    "sa": "sampler",
}
#: factory options of the fast conformance run (qaoa-iqm: the small generic stand-in backend,
#: not iqm-client's fake devices, whose noisy simulation belongs in the slow set)
SOLVER_OPTIONS = {"qaoa-iqm": {"backend": "generic-9q", "shots": 500}}
#: largest subgraph a solver takes in this run (generic-9q has 9 qubits)
MAX_K = {"qaoa-iqm": 9}
SLOW: set[str] = set()

#: generate_sized(trips, stations, seed) with a complete plan (checked by the brute force)
INSTANCES = [(6, 3, 1), (7, 3, 4), (8, 4, 0), (10, 4, 3)]
#: every trip is in some cycle, but no set of disjoint cycles covers them all (the brute force finds none)
NO_COVER = (6, 3, 0)


def _param(name):
    return pytest.param(name, marks=pytest.mark.slow) if name in SLOW else name


def test_the_registry_and_this_table_agree():
    assert set(registry.METHODS) == set(METHODS), "classify every registered method in METHODS"
    assert set(registry.SUBGRAPH_SOLVERS) == set(SUBGRAPH_SOLVERS), "classify every subgraph solver"


def _skip_unavailable(name):
    av = registry.availability(name)
    if not av:
        pytest.skip(f"{name} unavailable: {av.reason}")


def _optimum(inst) -> tuple[int, int] | None:
    """(empty km, trains) of the best exact cover by brute-force mode-2 cycles (README semantics), or None."""
    tt, km = inst.timetable, inst.network.km
    k = inst.network.n_stations
    by_trip: dict[int, list[tuple[frozenset, int]]] = {t: [] for t in range(tt.n_trips)}
    for (start, legs), _m in all_cycles(inst).items():
        trips = frozenset(t for t in legs if t >= 0)
        empty = sum(int(km[a, b]) for a, b in (decode_empty(c, k) for c in legs if c < 0))
        for t in trips:
            by_trip[t].append((trips, empty))
    best = [None]

    def cover(left: frozenset, empty: int, trains: int):
        if best[0] is not None and (empty, trains) >= best[0]:
            return
        if not left:
            best[0] = (empty, trains)
            return
        t = min(left)
        for trips, e in by_trip[t]:
            if trips <= left:
                cover(left - trips, empty + e, trains + 1)

    cover(frozenset(range(tt.n_trips)), 0, 0)
    return best[0]


@pytest.mark.parametrize("name", [_param(n) for n in sorted(METHODS)])
def test_method(name):
    _skip_unavailable(name)
    for trips, stations, seed in INSTANCES:
        inst = generate_sized(trips, stations, seed=seed)
        res = solve(inst, name, seed=seed)
        where = f"{name} on generate_sized({trips}, {stations}, seed={seed})"
        if METHODS[name] == "count":
            assert res.status.value == "optimal" and res.plan is None, where
            assert res.raw["cycles"] == len(dfs_enumerate(inst.timetable, inst.params, 1)), where
            continue
        assert res.status.has_solution, (where, res.termination)
        assert res.metrics["valid"] and res.metrics["complete"], (where, res.metrics["violations"][:3])
        best = _optimum(inst)
        assert best is not None, f"{where}: the case must have a complete plan"
        got = (res.metrics["empty_km"], res.metrics["trains"])
        assert got >= best, where  # nothing beats the optimum
        if METHODS[name] == "exact":
            assert got == best and res.status.value == "optimal", (where, got, best)
            assert res.bound == best[0], where


#: known faults, each with its reason (strict: a fix turns the xfail into a failure, so the entry goes)
KNOWN: dict[str, str] = {}


def _no_cover_param(name):
    if name in KNOWN:
        return pytest.param(name, marks=pytest.mark.xfail(reason=KNOWN[name], strict=True))
    return _param(name)


@pytest.mark.parametrize("name", [_no_cover_param(n) for n in sorted(METHODS) if METHODS[n] != "count"])
def test_method_on_an_instance_without_a_complete_plan(name):
    """No method claims a plan where none exists; the exact one proves it."""
    _skip_unavailable(name)
    inst = generate_sized(*NO_COVER[:2], seed=NO_COVER[2])
    assert _optimum(inst) is None
    res = solve(inst, name, seed=0)
    assert not res.status.has_solution, (name, res.status, res.termination)
    assert res.status.value == "infeasible", (name, res.termination)


def _random_subgraphs(n: int = 6):
    rng = np.random.default_rng(7)
    for _ in range(n):
        k = int(rng.integers(2, 11))
        w = rng.integers(-20, 200, size=k)
        pairs = [(i, j) for i in range(k) for j in range(i + 1, k) if rng.random() < 0.4]
        yield Subgraph(w, np.array(pairs, dtype=np.int64).reshape(-1, 2))


@pytest.mark.parametrize("name", [_param(n) for n in sorted(SUBGRAPH_SOLVERS)])
def test_subgraph_solver(name):
    _skip_unavailable(name)
    solver = registry.get_subgraph_solver(name).load()(**SOLVER_OPTIONS.get(name, {}))
    for sub in _random_subgraphs():
        if sub.k > MAX_K.get(name, sub.k):
            continue
        a = solver(sub, np.random.default_rng(3))
        b = solver(sub, np.random.default_rng(3))
        nodes = np.asarray(a.nodes, dtype=np.int64)
        mask = np.zeros(sub.k, dtype=bool)
        mask[nodes] = True
        assert sub.is_independent(mask), name
        assert np.array_equal(np.sort(nodes), np.sort(np.asarray(b.nodes, dtype=np.int64))), f"{name}: same seed"
        best = brute_mwis_subgraph(sub.weights, sub.edges)
        assert sub.weight_of(nodes) <= best
        if SUBGRAPH_SOLVERS[name] == "exact":
            assert sub.weight_of(nodes) == best, name
