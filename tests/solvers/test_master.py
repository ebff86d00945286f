"""The restricted master, the cover MIP and arc branching: nothing trusted from a solver's objective or bound."""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.solvers import master as master_mod
from rsbench.solvers import branching
from rsbench.solvers.colgen import BranchAndPrice, ColgenOptions, run_colgen
from rsbench.solvers.ilp import solve_pool
from rsbench.solvers.master import cover_mip, is_exact_cover
from rsbench.solvers.result import Status


class _LyingInfo:
    """A HiGHS info whose objective and MIP bound are off by ``-lie`` (the HiGHS 1.16 fault, exaggerated)."""

    def __init__(self, info, lie: float):
        self._info, self._lie = info, lie

    def __getattr__(self, name):
        v = getattr(self._info, name)
        if name in ("objective_function_value", "mip_dual_bound"):
            return v - self._lie
        return v


class _LyingHighs:
    """Delegates to a real ``highspy.Highs``; every objective and bound it reports is off by ``-lie``."""

    def __init__(self, h, lie: float):
        self._h, self._lie = h, lie

    def __getattr__(self, name):
        return getattr(self._h, name)

    def getInfo(self):
        return _LyingInfo(self._h.getInfo(), self._lie)

    def getObjectiveValue(self):
        return self._h.getObjectiveValue() - self._lie

    def getInfoValue(self, name):
        status, v = self._h.getInfoValue(name)
        return status, (v - self._lie if name in ("objective_function_value", "mip_dual_bound") else v)


@pytest.fixture(params=[10_000.0, -10_000.0], ids=["too-low", "too-high"])
def lying_highs(monkeypatch, request):
    real = master_mod.new_highs
    made = []

    def fake():
        h = _LyingHighs(real(), lie=request.param)
        made.append(h)
        return h

    monkeypatch.setattr(master_mod, "new_highs", fake)
    return made


def _optimum(inst):
    res = solve_pool(enumerate_cycles(inst.timetable, inst.params, mode=2), kind="partitioning", mip_rel_gap=0.0)
    assert res.status == Status.OPTIMAL
    return res.objective, res.raw["trains"]


def test_colgen_ignores_a_solver_reporting_objectives_and_bounds_below_the_truth(lying_highs):
    """Would catch any use of a HiGHS objective or MIP bound (issue 18.3): the answers must stay exact."""
    inst = generate_sized(30, 5, seed=4)
    want = _optimum(inst)
    res = run_colgen(inst, time_limit=60, gap=0.0, dive=False, mip_rounds=1)  # a MIP after every round
    assert lying_highs, "the master and the MIP must make their HiGHS through master.new_highs"
    assert res.raw["mip_runs"] >= 1
    assert res.status == Status.OPTIMAL, res.termination
    assert (res.objective, res.raw["trains"]) == want
    assert res.bound == want[0]
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete and rep.empty_km == res.objective
    opt = want[0] + want[1] / (inst.timetable.n_trips + 1)
    assert res.raw["lp_bound"] is None or res.raw["lp_bound"] <= opt + 1e-6
    assert res.raw["root_bound"] <= opt + 1e-6


def _store_and_master(inst):
    """A run's store and master after the trivial plan and the greedy start; also the trivial plan's ids."""
    bp = BranchAndPrice(inst, ColgenOptions(), seed=0)
    bp.trivial = bp.trivial_plan()
    bp.greedy_cover(deadline=30)
    return bp


def test_cover_mip_answer_is_an_exact_cover_whatever_the_solver_reports(lying_highs):
    inst = generate_sized(30, 4, seed=2)
    bp = _store_and_master(inst)
    st = bp.store
    ids = np.arange(len(st))
    start = bp.trivial
    sel = cover_mip(st, ids, bp.n, bp.tau, time_limit=10, seed=0, start=start)
    assert sel is not None and is_exact_cover(st, sel, bp.n)
    # started from the trivial plan, a HiGHS that stops with a feasible point never returns a worse one
    cost = float(st.empty_km[sel].sum() + bp.tau * len(sel))
    assert cost <= float(st.empty_km[start].sum() + bp.tau * len(start)) + 1e-9


def test_enumeration_proof_exact_whatever_the_solver_reports(lying_highs):
    """The reduced-cost enumeration's cold MIP: its status is the proof, its objective and bound never read."""
    inst = generate_sized(35, 4, seed=134)  # a root gap of 17 %
    res = run_colgen(inst, time_limit=60, gap=0.0)
    assert any(e["phase"] == "enumeration-mip" and e["proven"] for e in res.raw["log"])
    assert res.status == Status.OPTIMAL and res.raw["nodes"] == 1
    tree = run_colgen(inst, time_limit=60, gap=0.0, enum_cycles=0)  # the tree: a proof by duals only
    assert (res.objective, res.raw["trains"], res.bound) == (tree.objective, tree.raw["trains"], tree.bound)
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete and rep.empty_km == res.objective


def test_cover_mip_proof_refuses_a_warm_start():
    inst = generate_sized(12, 3, seed=1)
    bp = _store_and_master(inst)
    with pytest.raises(ValueError, match="start"):
        cover_mip(bp.store, np.arange(len(bp.store)), bp.n, bp.tau, 5, 0, start=bp.trivial, proof=True)
    sel, proven = cover_mip(bp.store, np.arange(len(bp.store)), bp.n, bp.tau, 5, 0, proof=True)
    assert proven and is_exact_cover(bp.store, sel, bp.n)


def test_master_lp_objective_is_recomputed_from_the_values(lying_highs):
    inst = generate_sized(20, 4, seed=1)
    bp = _store_and_master(inst)
    sol = bp.master.solve()
    cost = bp.master.cost(sol.ids)
    assert sol.objective == pytest.approx(float(cost @ sol.values) + bp.master.art_cost * sol.artificial.sum())
    # LP duality: the objective equals sum(pi) at an optimum (rows are equalities with right-hand side 1)
    assert sol.objective == pytest.approx(float(sol.duals.sum()), rel=1e-7)


def test_column_store_arrays_follow_the_columns():
    inst = generate_sized(20, 4, seed=3)
    bp = _store_and_master(inst)
    st = bp.store
    n = st.n
    for j, c in enumerate(st.columns):
        seg = slice(st.trip_ptr[j], st.trip_ptr[j + 1])
        assert tuple(st.trip_idx[seg]) == c.trips
        assert st.pred[seg][0] == n + c.start and st.succ[seg][-1] == n + c.start
        assert list(st.pred[seg][1:]) == list(c.trips[:-1]) and list(st.succ[seg][:-1]) == list(c.trips[1:])
        assert st.empty_km[j] == c.empty_km and all(st.col_of[seg] == j)


def test_arc_flows_and_compatibility_against_a_direct_count():
    inst = generate_sized(20, 4, seed=3)
    bp = _store_and_master(inst)
    st = bp.store
    n, k = st.n, st.k
    rng = np.random.default_rng(0)
    ids = rng.choice(len(st), size=min(25, len(st)), replace=False)
    x = rng.random(len(ids))
    codes, flows = branching.arc_flows(st, ids, x)
    want: dict[int, float] = {}
    for j, v in zip(ids, x):
        c = st.columns[int(j)]
        seq = [n + c.start, *c.trips, n + c.start]
        for a, b in zip(seq[:-1], seq[1:]):
            want[a * (n + k) + b] = want.get(a * (n + k) + b, 0.0) + v
    assert dict(zip(codes.tolist(), flows.tolist())) == pytest.approx(want)
    # a forced arc a -> b: no column has a followed by another node, or b preceded by another one
    a, b, _ = branching.choose_arc(codes, flows, n + k)
    for value in (0, 1):
        ok = branching.compatible(st, [branching.Decision(a, b, value)])
        for j, c in enumerate(st.columns):
            seq = [n + c.start, *c.trips, n + c.start]
            arcs = set(zip(seq[:-1], seq[1:]))
            if value == 0:
                expect = (a, b) not in arcs
            else:
                expect = all((p == a) == (q == b) for p, q in arcs if (p == a and a < n) or (q == b and b < n))
            assert ok[j] == expect, (j, c, a, b, value)


def test_trip_artificial_costs_box_the_duals_and_the_unknown_status_is_retried_cold():
    """``set_trip_art_costs``: each trip's dual at most its artificial's cost; a kUnknown solve is redone cold."""
    from rsbench.solvers.colgen import BranchAndPrice, ColgenOptions
    from tests.solvers.test_pricing import tiny_instance

    bp = BranchAndPrice(tiny_instance(3, n=9, k=4), ColgenOptions(), 0)
    bp.offer(bp.trivial_plan(), "trivial")
    free = bp.master.solve()
    u = np.full(bp.n, 0.5 * float(free.duals.max()))
    bp.master.set_trip_art_costs(u)
    boxed = bp.master.solve()
    assert np.all(boxed.duals <= u + 1e-7) and boxed.art_max > 0
    assert boxed.objective == pytest.approx(float(u @ boxed.artificial) + float(bp.master.cost(boxed.ids) @ boxed.values))
    with pytest.raises(ValueError, match="costs"):
        bp.master.set_trip_art_costs(np.ones(bp.n + 1))
    real_run, calls = bp.master.h.run, []

    def flaky_run():  # the first run of the next solve "ends" without a status, as HiGHS did in a node
        calls.append(1)
        real_run()
        if len(calls) == 1:
            bp.master.h.getModelStatus = lambda: "HighsModelStatus.kUnknown"
        else:
            del bp.master.h.getModelStatus

    bp.master.h.run = flaky_run
    again = bp.master.solve()
    assert len(calls) == 2 and bp.master.cold_retries == 1
    assert again.objective == pytest.approx(boxed.objective)
