"""The frontier's proof steps (``rsbench.solvers.pareto``) against the exact ILP over the full mode-2 pool."""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.objective import Objective
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.solvers.colgen import ColgenOptions, solve_colgen
from rsbench.solvers.ilp import solve_pool
from rsbench.solvers.pareto import FleetCut, colgen_frontier, fleet_frontier, fleet_lower_bound, km_floor, mode2_pool
from tests.oracles.chains import least_chain_cover

#: (trips, stations, seed, days): small instances with their exact E(m) for every m (README: non-monotone above m_E)
CASES = [(8, 4, 4, 1), (10, 4, 2, 1), (12, 4, 8, 1), (14, 4, 3, 2)]


def _exact(inst) -> dict[int, int]:
    """E(m) for every fleet size with a plan: the partitioning ILP over the full mode-2 pool, row sum x = m."""
    pool = mode2_pool(inst)
    out = {}
    for m in range(1, inst.timetable.n_trips + 1):
        r = solve_pool(pool, kind="partitioning", cardinality=m, mip_rel_gap=0.0)
        assert r.status.value in ("optimal", "infeasible")
        if r.status.value == "optimal":
            out[m] = int(r.raw["empty_km"])
    return out


@pytest.fixture(scope="module")
def exact():
    return {c: _exact(generate_sized(c[0], c[1], seed=c[2], days=c[3])) for c in CASES}


@pytest.mark.parametrize("case", CASES + [(6, 4, 2, 2), (10, 5, 13, 1), (24, 5, 0, 2)], ids=str)
def test_fleet_lower_bound_is_the_chain_cover_and_below_the_minimum_fleet(case):
    inst = generate_sized(case[0], case[1], seed=case[2], days=case[3])
    lb = fleet_lower_bound(inst)
    assert lb == least_chain_cover(inst.timetable)
    best = solve_pool(mode2_pool(inst), kind="partitioning", objective=Objective("trains"), mip_rel_gap=0.0)
    assert best.status.value == "optimal" and lb <= best.objective


def test_fleet_lower_bound_can_be_below_the_minimum_fleet(exact):
    """(10, 4, 2, 1): the chain cover is 5, the least plan has 6 trains (maintenance and km are ignored)."""
    inst = generate_sized(10, 4, seed=2, days=1)
    assert fleet_lower_bound(inst) == 5 and min(exact[(10, 4, 2, 1)]) == 6


@pytest.mark.parametrize("case", CASES, ids=str)
def test_fleet_cuts_bound_every_fleet_size(case, exact):
    """A cut from any duals (random ones, and each point's root LP duals) is at most E(m) at every m."""
    inst = generate_sized(case[0], case[1], seed=case[2], days=case[3])
    want = exact[case]
    rng = np.random.default_rng(0)
    cuts = []
    store, warm = None, ()
    for m in sorted(want):
        res, bp = solve_colgen(inst, ColgenOptions(time_limit=30, gap=0.0, threads=1, fleet=m), store=store, warm=warm)
        store, warm = bp.store, tuple(bp.master.in_lp)
        assert res.status.value == "optimal" and res.raw["empty_km"] == want[m]
        cuts.append((m, FleetCut.from_duals(bp, bp.root_duals())))
        y = np.append(rng.uniform(-200, 2000, bp.n), rng.uniform(-3000, 3000))
        cuts.append((None, FleetCut.from_duals(bp, y)))
    tight = 0
    for m0, cut in cuts:
        for m, e in want.items():
            assert cut.bound(m) <= e + 1e-6, (m0, m, cut.bound(m), e)
        tight += m0 is not None and km_floor(cut.bound(m0)) == want[m0]
    assert tight >= 1  # the root LP duals of a point bound it exactly somewhere (LP tight)


def test_a_neighbours_optimum_is_no_bound(exact):
    """E(m+1) does not bound E(m) with the row sum x = m: (8, 4, 4, 1) has E(5) = 3848 < E(6) = 4204.

    The shortcut "E(m) >= E(m+1)" holds for the row ``<=`` only; the frontier
    uses the cut of the solve at 6 at 5 instead, which stays below E(5).
    """
    want = exact[(8, 4, 4, 1)]
    assert want[5] < want[6]
    inst = generate_sized(8, 4, seed=4, days=1)
    res, bp = solve_colgen(inst, ColgenOptions(time_limit=30, gap=0.0, threads=1, fleet=6))
    assert res.status.value == "optimal" and res.raw["empty_km"] == want[6]
    cut = FleetCut.from_duals(bp, bp.root_duals())
    assert cut.bound(5) <= want[5] < want[6]
    le, _ = solve_colgen(inst, ColgenOptions(time_limit=30, gap=0.0, threads=1, fleet=6, fleet_row="le"))
    assert le.status.value == "optimal" and le.raw["empty_km"] <= want[5]  # "<= 6" includes the 5-train plan


@pytest.mark.parametrize("case", CASES, ids=str)
def test_colgen_frontier_matches_the_exact_ilp(case, exact):
    """Every point proven, equal to the ILP over the full mode-2 pool; below the least fleet nothing is claimed."""
    inst = generate_sized(case[0], case[1], seed=case[2], days=case[3])
    want = exact[case]
    f = colgen_frontier(inst, time_limit=30)
    ilp = fleet_frontier(inst)
    lo, hi = min(want), ilp.fleet_at_min_km
    assert {p.trains: p.empty_km for p in f.points} == {m: want[m] for m in range(lo, hi + 1)}
    assert {p.trains: p.empty_km for p in ilp.points} == {p.trains: p.empty_km for p in f.points}
    assert f.complete and f.min_fleet == lo and f.fleet_at_min_km == hi
    assert f.ends["min-fleet"]["status"] == "optimal" and f.ends["min-fleet"]["trains"] == lo
    for p in f.points:
        rep = validate(p.plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete and rep.trains == p.trains and rep.empty_km == p.empty_km
        assert p.bound == p.empty_km


def test_total_limit_lists_unreached_points_unsolved():
    """generate_sized(24, 5, seed=0): points 6, 7, 8; with no time left the middle point is not solved, not claimed."""
    inst = generate_sized(24, 5, seed=0)
    f = colgen_frontier(inst, total_limit=1e-6)
    mid = [p for p in f.points if p.termination == "not solved: total_limit reached"]
    assert mid and all(p.status == "no plan" and not p.proven and p.plan is None for p in mid)
    assert not f.complete
    for p in f.points:
        if p.plan is not None:
            rep = validate(p.plan, inst.timetable, inst.params)
            assert p.valid and rep.valid and rep.complete and rep.trains == p.trains


def test_fleet_cut_rounds_up_to_whole_km():
    assert km_floor(12205.0000001) == 12205 and km_floor(12204.2) == 12205 and km_floor(-3.5) == -3


def test_recombination_offers_exact_covers_of_the_point_size_only(exact):
    """The kept covers of 4, 5 and 6 trains recombined for every size: each cover found is exact, of that size,
    and never below the ILP's E(m)."""
    from rsbench.solvers.master import is_exact_cover
    from rsbench.solvers.pareto import FrontierPoint, _recombine, _recorder

    inst = generate_sized(8, 4, seed=4, days=1)
    want = exact[(8, 4, 4, 1)]
    side: dict = {}
    store, warm = None, ()
    for m in (4, 5, 6):
        _, bp = solve_colgen(inst, ColgenOptions(time_limit=30, gap=0.0, threads=1, fleet=m), store=store,
                             warm=warm, make=_recorder(side))
        store, warm = bp.store, tuple(bp.master.in_lp)
    kept = {t: v[0] for t, v in side.items()}
    points = {m: FrontierPoint(m, "no plan") for m in range(1, 9)}
    _recombine(points, side, store, lambda: 60.0, 0)
    assert set(kept) <= set(side)
    for t, (e, ids, _) in side.items():
        assert len(ids) == t and is_exact_cover(store, ids, store.n) and e == int(store.empty_km[ids].sum())
        assert e >= want[t] and e <= kept.get(t, e)


@pytest.mark.parametrize("trains_end", [True, False], ids=["trains-end", "chain-cover"])
def test_the_sweep_ends_at_the_first_plan_at_the_empty_km_bound(monkeypatch, exact, trains_end):
    """(12, 4, 8, 1): E(9) = E(10) = E* = 5725. An empty-km end without its trains tie-break stops at 10 trains;
    the frontier still ends at m_E = 9 (a plan of 9 trains at the bound of every plan), with 10 left out."""
    import dataclasses

    import rsbench.solvers.colgen as cg

    want = exact[(12, 4, 8, 1)]
    assert want[9] == want[10] == min(want.values())
    orig, ends = cg.solve_colgen, []

    def solve(inst, opts, *args, **kwargs):
        if opts.fleet is None and opts.objective == "empty-km":
            opts = dataclasses.replace(opts, tie_break_trains=False)
        if opts.objective == "trains" and not trains_end:
            opts = dataclasses.replace(opts, time_limit=1e-3)
        res = orig(inst, opts, *args, **kwargs)
        ends.append((opts.objective, opts.fleet, res[0].raw.get("trains")))
        return res

    monkeypatch.setattr(cg, "solve_colgen", solve)
    f = colgen_frontier(generate_sized(12, 4, seed=8, days=1), time_limit=30)
    assert ends[0] == ("empty-km", None, 10)  # the case this test is for
    assert {p.trains: p.empty_km for p in f.points} == {9: 5725}
    assert f.complete and f.fleet_at_min_km == 9 and f.min_fleet == 9
