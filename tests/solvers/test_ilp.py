"""Packing / partitioning ILP: every backend (HiGHS, SCIP, CP-SAT; direct and Pyomo) against brute force, statuses, guards."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rsbench.formulations.pool import CyclePool
from rsbench.formulations.setpartition import build_pyomo_model, ilp_arrays
from rsbench.solvers.ilp import HIGHS_PROBING_RULE_BIT, build_highs, solve_pool
from rsbench.solvers.subgraph import solve_mwis_highs
from rsbench.formulations.subgraph import Subgraph
from rsbench.solvers.result import Status
from tests.oracles.mwis_brute import (
    brute_mwis_subgraph,
    brute_packing,
    brute_partitioning,
    graph_pool,
    random_pool,
    random_timetable,
)

from rsbench.solvers.ilp import backend_availability


def _backend(solver, via):
    av = backend_availability(solver, via)
    marks = [] if av else [pytest.mark.skip(reason=av.reason)]
    return pytest.param(solver, via, marks=marks, id=f"{solver}-{via}")


BACKENDS = [_backend(s, v) for s, v in [("highs", "direct"), ("scip", "direct"), ("cpsat", "direct"),
                                        ("highs", "pyomo"), ("scip", "pyomo")]]
DIRECT = [_backend(s, "direct") for s in ("highs", "scip", "cpsat")]


def _is_packing(pool: CyclePool, selected) -> bool:
    trips = np.concatenate([pool.trips_of(int(j)) for j in selected]) if len(selected) else np.zeros(0)
    return len(trips) == len(np.unique(trips))


@pytest.fixture(scope="module")
def tiny_pools():
    """Ten seeded random pools, 8 trips, 12-14 cycles, half with an empty leg."""
    return [random_pool(8, 12 + s % 3, seed=s, cover_all=s % 2 == 0) for s in range(10)]


@pytest.mark.parametrize("solver,via", BACKENDS)
def test_packing_matches_brute_force(tiny_pools, solver, via):
    for pool in tiny_pools:
        best, optimal_sets = brute_packing(pool)
        r = solve_pool(pool, "packing", solver, via)
        assert r.status == Status.OPTIMAL, r.termination
        assert r.sense == "max"
        assert r.objective == best and r.bound == best
        sel = r.raw["selected"]
        assert _is_packing(pool, sel)
        assert int(pool.weight[sel].sum()) == best
        assert len(r.plan.cycles) == len(sel)


@pytest.mark.parametrize("solver,via", BACKENDS)
def test_partitioning_matches_brute_force(tiny_pools, solver, via):
    for pool in tiny_pools:
        brute = brute_partitioning(pool)
        r = solve_pool(pool, "partitioning", solver, via)
        if brute is None:
            assert r.status == Status.INFEASIBLE, r.termination
            assert r.plan is None
            continue
        (empty_km, trains), optimal_sets = brute
        assert r.status == Status.OPTIMAL, r.termination
        assert r.sense == "min"
        assert (r.objective, r.raw["trains"]) == (empty_km, trains)
        assert r.bound == empty_km
        assert tuple(sorted(r.raw["selected"].tolist())) in optimal_sets


def _hand_pool(rows, n_trips=3, empty=None):
    """Cycles as trip lists; ``empty[j]`` km of empty legs put on cycle j."""
    tt = random_timetable(n_trips, seed=1)
    pool = CyclePool.from_cycles(tt, 1, [(0, r, 0) for r in rows])
    if empty is not None:
        e = np.asarray(empty, dtype=np.int64)
        pool = dataclasses.replace(pool, empty_km=e, weight=2 * pool.full_km - e)
    return pool


@pytest.mark.parametrize("solver,via", BACKENDS)
def test_partitioning_tie_break_is_lexicographic(solver, via):
    # equal empty km: the one-train cover wins
    pool = _hand_pool([[0, 1], [0], [1]], n_trips=2)
    r = solve_pool(pool, "partitioning", solver, via)
    assert r.raw["selected"].tolist() == [0] and r.raw["trains"] == 1 and r.objective == 0
    # one train costs 1 empty km more: two trains and 0 km win (km before trains)
    pool = _hand_pool([[0, 1], [0], [1]], n_trips=2, empty=[1, 0, 0])
    r = solve_pool(pool, "partitioning", solver, via)
    assert sorted(r.raw["selected"].tolist()) == [1, 2] and r.raw["trains"] == 2 and r.objective == 0


@pytest.mark.parametrize("solver,via", BACKENDS)
def test_partitioning_without_exact_cover_is_infeasible(solver, via):
    pool = _hand_pool([[0, 1], [1, 2], [0, 2]])  # every trip covered, no exact cover
    r = solve_pool(pool, "partitioning", solver, via)
    assert r.status == Status.INFEASIBLE, r.termination
    assert r.plan is None and r.objective is None
    # packing on the same pool is fine: one cycle
    assert solve_pool(pool, "packing", solver, via).raw["selected"].size == 1


@pytest.mark.parametrize("solver,via", BACKENDS)
def test_empty_pool(solver, via):
    pool = random_pool(5, 6, seed=0).select([])
    r = solve_pool(pool, "packing", solver, via)
    assert r.status == Status.OPTIMAL and r.objective == 0 and r.bound == 0 and r.plan.cycles == ()
    assert solve_pool(pool, "partitioning", solver, via).status == Status.INFEASIBLE


def test_partitioning_with_an_uncovered_trip_names_it():
    pool = _hand_pool([[0, 1]])
    r = solve_pool(pool, "partitioning")
    assert r.status == Status.INFEASIBLE
    assert repr(pool.timetable.ids[2]) in r.termination


@pytest.mark.parametrize("solver,via", DIRECT)
def test_node_limit_gives_limit_with_incumbent_and_bound(solver, via):
    pool = graph_pool(80, 0.1, seed=0)  # MWIS on G(80, 0.1): not closed at the root
    # CP-SAT: a conflict limit with presolve and the LP off (its presolve alone closes this graph)
    opts = {"highs": {"mip_max_nodes": 1}, "scip": {"limits/nodes": 1},
            "cpsat": {"max_number_of_conflicts": 5, "cp_model_presolve": False, "linearization_level": 0}}[solver]
    r = solve_pool(pool, "packing", solver, options=opts)
    assert r.status == Status.LIMIT, r.termination
    assert r.plan is not None and _is_packing(pool, r.raw["selected"])
    assert r.bound is not None and r.objective < r.bound
    assert r.gap is not None and r.gap > 0
    assert r.raw["nodes"] >= 1


@pytest.mark.parametrize("solver,via", DIRECT)
def test_time_limit_gives_limit(solver, via):
    pool = graph_pool(150, 0.1, seed=0)  # needs far more than 0.3 s to prove
    r = solve_pool(pool, "packing", solver, time_limit=0.3)
    assert r.status == Status.LIMIT, r.termination
    if r.raw.get("empty_incumbent"):
        assert r.raw["selected"].size == 0 and r.objective == 0
    assert r.plan is not None and _is_packing(pool, r.raw["selected"])
    assert r.bound is None or r.bound >= r.objective


def test_same_seed_same_selection():
    pool = graph_pool(60, 0.1, seed=3)
    for solver in ("highs", "scip", "cpsat"):
        a = solve_pool(pool, "packing", solver, seed=5)
        b = solve_pool(pool, "packing", solver, seed=5)
        assert a.raw["selected"].tolist() == b.raw["selected"].tolist()


@pytest.mark.parametrize("solver,via", BACKENDS)
def test_threads_gap_and_limit_options(solver, via):
    pool = random_pool(8, 12, seed=0)
    best = brute_packing(pool)[0]
    for threads in (1, 2, None, 1):  # HiGHS: changing the thread count within a process
        r = solve_pool(pool, "packing", solver, via, threads=threads, mip_rel_gap=0.0, time_limit=10)
        assert r.status == Status.OPTIMAL and r.objective == best, r.termination


def test_presets_and_options_reach_the_solver():
    pool = random_pool(8, 12, seed=0)
    for preset in ("default", "no-probing", "presolve-off"):
        r = solve_pool(pool, "packing", "highs", preset=preset)
        assert r.status == Status.OPTIMAL
    r = solve_pool(pool, "packing", "highs", preset="no-probing", options={"presolve": "off"})
    assert r.raw["options"]["presolve"] == "off" and r.raw["options"]["presolve_rule_off"] == 1 << 15
    with pytest.raises(ValueError, match="HiGHS rejected option 'no_such_option'"):
        solve_pool(pool, "packing", "highs", options={"no_such_option": 1})
    with pytest.raises(ValueError, match="SCIP rejected parameter"):
        solve_pool(pool, "packing", "scip", options={"no/such/param": 1})


def test_cpsat_options_seed_threads_and_presets_reach_the_solver():
    pytest.importorskip("ortools")
    pool = random_pool(8, 12, seed=0)
    best = brute_packing(pool)[0]
    r = solve_pool(pool, "packing", "cpsat", seed=7, time_limit=5, mip_rel_gap=0.0, threads=2)
    assert r.status == Status.OPTIMAL and r.objective == best and r.version.startswith("CP-SAT (OR-Tools ")
    assert r.raw["options"] == {"max_time_in_seconds": 5.0, "relative_gap_limit": 0.0, "num_workers": 2,
                                "random_seed": 7}  # "auto" is "default" for packing
    part = random_pool(8, 12, seed=0, cover_all=True)
    assert solve_pool(part, "partitioning", "cpsat").raw["options"]["linearization_level"] == 2  # ... "lp" here
    assert solve_pool(pool, "packing", "cpsat").raw["options"]["num_workers"] == 1  # deterministic default
    r = solve_pool(pool, "packing", "cpsat", preset="presolve-off")
    assert r.raw["options"]["cp_model_presolve"] is False and r.objective == best
    with pytest.raises(ValueError, match="CP-SAT rejected parameter 'no_such_param'"):
        solve_pool(pool, "packing", "cpsat", options={"no_such_param": 1})
    with pytest.raises(ValueError, match="CP-SAT rejected parameter 'num_workers'"):
        solve_pool(pool, "packing", "cpsat", options={"num_workers": "many"})
    with pytest.raises(ValueError, match="preset: expected one of default, presolve-off, lp for CP-SAT"):
        solve_pool(pool, "packing", "cpsat", preset="no-probing")
    with pytest.raises(ValueError, match="via: 'pyomo' is for highs and scip"):
        solve_pool(pool, "packing", "cpsat", "pyomo")


def test_missing_backend_is_unavailable_with_the_pip_command(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n, *a: None if n == "ortools" else real(n, *a))
    r = solve_pool(random_pool(5, 6, seed=0), "packing", "cpsat")
    assert r.status == Status.UNAVAILABLE and "pip install 'rsbench[ilp]'" in r.termination
    from rsbench.solvers.registry import availability

    assert "pip install 'rsbench[ilp]'" in availability("ilp-cpsat").reason


def test_probing_bit_is_probing_in_this_highs(tmp_path):
    """Guard: the preset "no-probing" must switch off HiGHS's probing rule."""
    pool = random_pool(8, 12, seed=0)
    h = build_highs(pool, "packing")
    log = tmp_path / "highs.log"
    h.setOptionValue("output_flag", True)
    h.setOptionValue("log_to_console", False)
    h.setOptionValue("log_file", str(log))
    h.setOptionValue("presolve_rule_off", 1 << HIGHS_PROBING_RULE_BIT)
    h.run()
    text = log.read_text()
    assert f"set bit {HIGHS_PROBING_RULE_BIT} " in text
    line = next(ln for ln in text.splitlines() if f"set bit {HIGHS_PROBING_RULE_BIT} " in ln)
    assert line.rstrip().endswith("Probing")


def test_arrays_are_the_pool_csr():
    pool = random_pool(8, 12, seed=2)
    a = ilp_arrays(pool, "packing")
    dense = np.zeros((pool.n_trips, len(pool)))
    for j in range(a.n_cols):
        dense[a.index[a.start[j] : a.start[j + 1]], j] = 1
    assert np.array_equal(dense, pool.incidence().toarray().T)
    b = ilp_arrays(pool, "partitioning")
    assert np.array_equal(b.cost, (pool.n_trips + 1) * pool.empty_km + 1)
    m = build_pyomo_model(pool, "partitioning")
    assert len(m.cover) == pool.n_trips and len(m.x) == len(pool)


def test_bad_input_is_named():
    pool = random_pool(5, 6, seed=0)
    with pytest.raises(ValueError, match="kind: expected one of packing, partitioning"):
        solve_pool(pool, "cover")
    with pytest.raises(ValueError, match="solver: expected"):
        solve_pool(pool, solver="gurobi")
    with pytest.raises(ValueError, match="via: expected"):
        solve_pool(pool, via="ampl")
    with pytest.raises(ValueError, match="time_limit"):
        solve_pool(pool, time_limit=0)
    with pytest.raises(ValueError, match="mip_rel_gap"):
        solve_pool(pool, mip_rel_gap=1.5)
    with pytest.raises(ValueError, match="threads"):
        solve_pool(pool, threads=0)
    with pytest.raises(ValueError, match="preset"):
        solve_pool(pool, preset="fast")
    with pytest.raises(TypeError, match="pool: expected a CyclePool"):
        solve_pool([1, 2])


def test_mwis_highs_matches_brute_force():
    rng = np.random.default_rng(0)
    for k in (1, 2, 5, 9, 13):
        for _ in range(6):
            iu, ju = np.triu_indices(k, 1)
            keep = rng.random(len(iu)) < 0.4
            edges = np.stack([iu[keep], ju[keep]], axis=1)
            w = rng.integers(-3, 20, k)
            g = Subgraph(w, edges)
            chosen = solve_mwis_highs(g)
            mask = np.zeros(k, dtype=bool)
            mask[chosen] = True
            assert g.is_independent(mask)
            assert g.weight_of(chosen) == brute_mwis_subgraph(w, edges)
    assert solve_mwis_highs(Subgraph(np.zeros(0, dtype=np.int64), np.zeros((0, 2)))).size == 0
    with pytest.raises(TypeError, match="subgraph: expected a Subgraph"):
        solve_mwis_highs([1, 2])


def _real_pool_or_skip(n_trips=24, seed=0):
    gen = pytest.importorskip("rsbench.instances.generator")
    enum = pytest.importorskip("rsbench.formulations.enumerate")
    inst = gen.generate_sized(n_trips, 3, seed=seed, days=1)
    return inst, enum.enumerate_cycles(inst.timetable, inst.params, mode=1, max_cycles=20000)


@pytest.mark.parametrize("solver,via", DIRECT)
def test_plans_from_real_cycles_validate(solver, via):
    validate = pytest.importorskip("rsbench.formulations.validate").validate
    inst, pool = _real_pool_or_skip()
    if len(pool) == 0:
        pytest.skip("the generated instance has no mode-1 cycle")
    for kind in ("packing", "partitioning"):
        r = solve_pool(pool, kind, solver, via, time_limit=20)
        if r.status == Status.INFEASIBLE:
            continue  # mode-1 pools need not cover every trip
        assert r.status == Status.OPTIMAL, r.termination
        rep = validate(r.plan, inst.timetable, inst.params)
        assert rep.valid, rep.violations
        if kind == "packing":
            assert rep.weight == r.objective
        else:
            assert rep.complete and rep.empty_km == r.objective and rep.trains == r.raw["trains"]


def test_mode2_partitioning_gives_a_complete_valid_plan():
    """Mode-2 pool of 20 generated trips: every solver, same (empty km, trains), plan judged."""
    validate = pytest.importorskip("rsbench.formulations.validate").validate
    gen = pytest.importorskip("rsbench.instances.generator")
    enum = pytest.importorskip("rsbench.formulations.enumerate")
    inst = gen.generate_sized(20, 5, seed=0)
    pool = enum.enumerate_cycles(inst.timetable, inst.params, mode=2)
    found = set()
    for solver in ("highs", "scip", "cpsat"):
        r = solve_pool(pool, "partitioning", solver, time_limit=30)
        assert r.status == Status.OPTIMAL, r.termination
        rep = validate(r.plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete, rep.violations
        assert (rep.empty_km, rep.trains) == (r.objective, r.raw["trains"])
        found.add((r.objective, r.raw["trains"]))
    assert len(found) == 1


def test_partitioning_proves_the_tie_break_by_default():
    """Default partitioning is exact in empty km *and* trains (HiGHS's 1e-4 gap stopped before the tie-break)."""
    from rsbench.formulations.enumerate import enumerate_cycles
    from tests.oracles.partitions import brute_best

    from rsbench.instances.generator import generate_sized

    inst = generate_sized(12, 3, seed=2)
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    best, _ = brute_best(pool, "empty-km")
    res = solve_pool(pool, kind="partitioning", solver="highs")
    sel = np.asarray(res.raw["selected"])
    assert res.status == Status.OPTIMAL
    assert (int(pool.empty_km[sel].sum()), len(sel)) == best
