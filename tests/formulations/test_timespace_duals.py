"""The time-space LP's duals as master duals, against an enumerated mode-2 pool.

The reference knows nothing of the time-space network: every cycle of the
full mode-2 pool (:func:`~rsbench.formulations.enumerate.enumerate_cycles`)
is priced at the returned duals by its empty km and trips alone, and the
master's Lagrangian bound ``sum pi + m mu + n min(0, min_j rc_j)`` is
computed from those reduced costs. At an optimal (simplex) dual solution no
cycle may price below 0 and the bound must equal the LP value; it must never
exceed the set-partitioning LP over the pool (scipy's HiGHS, independent).
Each of the three networks column generation solves the LP over (one
commodity, :func:`by_groups` of the maintenance stations and the rest,
:func:`by_home`) is checked.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog
from scipy.sparse import csc_matrix

from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.timespace import (WRAP, by_groups, solve_lp, timespace_bound, timespace_duals, timespace_lp,
                                            timespace_network)
from rsbench.instances.generator import generate_sized

CASES = [(10, 4, 0, 1), (12, 4, 1, 1), (14, 5, 2, 1), (16, 4, 3, 1), (18, 5, 5, 1), (16, 4, 8, 2)]
NETWORKS = ["one", "depots", "homes"]


def _network(inst, kind):
    """The network of ``kind`` as colgen's ``timespace_bound`` builds it (None: the per-home copies)."""
    if kind == "homes":
        return None
    single = timespace_network(inst.timetable, inst.params)
    if kind == "one":
        return single
    depots = list(inst.maintenance_indices)
    rest = [s for s in range(inst.timetable.network.n_stations) if s not in depots]
    return by_groups(single, [[d] for d in depots] + ([rest] if rest else []))


def _solve(inst, kind, **kw):
    kw.setdefault("solver", "simplex")
    return timespace_bound(inst, homes=kind == "homes", network=_network(inst, kind), duals=True, **kw)


def _pool(inst):
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    n = inst.timetable.n_trips
    a = csc_matrix((np.ones(len(pool.trip_idx)), pool.trip_idx, pool.trip_ptr), shape=(n, pool.n_cycles))
    return pool, a


def _pool_lp(a, cost, fleet=None, fleet_row="eq"):
    """The set-partitioning LP over the pool (None when it has no solution)."""
    kw = {}
    if fleet is not None:
        row = np.ones((1, a.shape[1]))
        kw = dict(A_eq=np.vstack([a.toarray(), row]), b_eq=np.append(np.ones(a.shape[0]), fleet)) if fleet_row == "eq" \
            else dict(A_eq=a, b_eq=np.ones(a.shape[0]), A_ub=row, b_ub=[fleet])
    else:
        kw = dict(A_eq=a, b_eq=np.ones(a.shape[0]))
    res = linprog(cost, bounds=(0, None), method="highs", **kw)
    return float(res.fun) if res.status == 0 else None


def _reduced(pool, a, pi, col_cost):
    """Every pool cycle's master reduced cost ``e_j + col_cost - sum_{t in j} pi_t``."""
    return np.asarray(pool.empty_km, dtype=float) + col_cost - a.T @ pi


def _lagrangian(rc, pi, n, fleet=None, mu=0.0) -> float:
    """``sum pi (+ m mu) + (n or m) min(0, min rc)``: a valid (loose) worst case over the stations."""
    lb = float(pi.sum()) + (fleet * mu if fleet is not None else 0.0)
    return lb + (fleet if fleet is not None else n) * min(0.0, float(rc.min()))


@pytest.mark.parametrize("kind", NETWORKS)
@pytest.mark.parametrize("n,k,seed,days", CASES)
def test_cover_duals_price_every_cycle_at_or_above_zero_without_the_km_row(n, k, seed, days, kind):
    inst = generate_sized(n, k, seed=seed, days=days)
    pool, a = _pool(inst)
    res = _solve(inst, kind, km_row=False)
    d = res.duals
    assert res.status == "optimal" and d.km_dual == 0.0 and d.fleet_dual == 0.0
    np.testing.assert_array_equal(d.pi, d.cover)
    rc = _reduced(pool, a, d.pi, 0.0)
    assert rc.min() >= -1e-6
    lb = _lagrangian(rc, d.pi, n)
    assert lb == pytest.approx(res.lp_value, abs=1e-6)  # the master's Lagrangian bound there is the LP value
    assert lb <= _pool_lp(a, pool.empty_km) + 1e-6
    assert d.bound == pytest.approx(res.lp_value, abs=1e-6)  # the safe bound of an optimal vertex is its value


TRAIN = 2000.0  # a train's cost (km): the LP then wants few trains, and a short l_max makes the km row bind


def _with_train_cost(inst, kind, theta):
    """The LP with every wrap arc costing ``theta``, by simplex: ``(LP value, duals)`` or None without duals.

    With wrap arcs at 0 (:func:`timespace_bound`) the km row never changes the LP value (module
    docstring); a train cost makes it bind, which is what the fold of its dual is for.
    """
    import highspy

    lp, a, g = timespace_lp(inst, homes=kind == "homes", network=_network(inst, kind))
    lp.col_cost_ = np.where(g.kind == WRAP, theta, g.cost.astype(np.float64))
    status, sol, h = solve_lp(lp, solver="simplex")
    if status != highspy.HighsModelStatus.kOptimal:
        return None
    return float(h.getInfo().objective_function_value), timespace_duals(inst, lp, a, g, sol.row_dual)


def _km_binding(kind, count):
    """Instances whose km row has a nonzero dual (few trains wanted, ``l_max`` short)."""
    out = []
    for seed in range(10):
        inst = generate_sized(12, 4, seed=seed, days=1)
        for lmax in (800, 1000, 1200):
            cut = inst.replace(params=inst.params.replace(l_max_km=lmax))
            got = _with_train_cost(cut, kind, TRAIN)
            if got is not None and got[1].km_dual < -1e-6:
                out.append((cut, *got))
                break
        if len(out) == count:
            return out
    raise AssertionError(f"only {len(out)} instances with a binding km row")


@pytest.mark.parametrize("kind", NETWORKS)
def test_folded_duals_are_master_feasible_and_bound_the_lp_value_with_the_km_row(kind):
    # the short l_max leaves some trips in no cycle (no complete plan): the dual claims are about every cycle
    for inst, value, d in _km_binding(kind, 2):
        pool, a = _pool(inst)
        assert pool.n_cycles > 0
        n = inst.timetable.n_trips
        np.testing.assert_allclose(d.pi, d.cover - d.km_dual * inst.timetable.km)
        rc = _reduced(pool, a, d.pi, TRAIN)
        assert rc.min() >= -1e-6  # every cycle's own km limit pays the km row's share
        assert _lagrangian(rc, d.pi, n) == pytest.approx(value, abs=1e-6)
        assert d.bound == pytest.approx(value, abs=1e-6)
        # the cover duals alone are feasible too, but bound only LP + lambda * sum km
        assert _reduced(pool, a, d.cover, TRAIN).min() >= -1e-6
        assert float(d.cover.sum()) == pytest.approx(value + d.km_dual * float(inst.timetable.km.sum()))
        assert float(d.cover.sum()) < value - 1e-6


@pytest.mark.parametrize("kind", NETWORKS)
@pytest.mark.parametrize("fleet_row", ["eq", "le"])
def test_fleet_row_duals(kind, fleet_row):
    n, k, seed, days = CASES[2]
    inst = generate_sized(n, k, seed=seed, days=days)
    pool, a = _pool(inst)
    fleets = 0
    for m in range(1, n + 1):
        res = _solve(inst, kind, fleet=m, fleet_row=fleet_row)
        if res.status != "optimal":
            continue
        fleets += 1
        d = res.duals
        if fleet_row == "le":
            assert d.fleet_dual <= 0.0
        rc = _reduced(pool, a, d.pi, -d.fleet_dual)
        assert rc.min() >= -1e-6
        lb = _lagrangian(rc, d.pi, n, fleet=m, mu=d.fleet_dual)
        assert lb == pytest.approx(res.lp_value, abs=1e-6)
        ref = _pool_lp(a, pool.empty_km, fleet=m, fleet_row=fleet_row)
        assert ref is None or lb <= ref + 1e-6
    assert fleets >= 2


def test_a_train_cost_leaves_the_duals_feasible():
    """The master's column cost ``e_j + tau`` (colgen's tie-break) prices every cycle at ``>= tau``."""
    n, k, seed, days = CASES[1]
    inst = generate_sized(n, k, seed=seed, days=days)
    pool, a = _pool(inst)
    tau = 1.0 / (n + 1)
    d = _solve(inst, "homes").duals
    rc = _reduced(pool, a, d.pi, tau)
    assert rc.min() >= tau - 1e-6
    assert _lagrangian(rc, d.pi, n) <= _pool_lp(a, pool.empty_km + tau) + 1e-6


def test_interior_point_duals_give_a_safe_bound_at_most_the_vertex_value():
    inst = generate_sized(16, 4, seed=3, days=1)
    pool, a = _pool(inst)
    ipm = _solve(inst, "homes", solver="ipm")
    vertex = _solve(inst, "homes")
    assert ipm.status == "optimal"
    assert ipm.duals.bound <= vertex.lp_value + 1e-6
    assert ipm.duals.bound == pytest.approx(vertex.lp_value, rel=1e-5)
    rc = _reduced(pool, a, ipm.duals.pi, 0.0)
    lb = _lagrangian(rc, ipm.duals.pi, inst.timetable.n_trips)
    assert lb <= _pool_lp(a, pool.empty_km) + 1e-6  # valid at any duals
    assert lb == pytest.approx(vertex.lp_value, rel=1e-4)  # and near the LP value at the IPM's


def test_bad_input_and_no_duals():
    inst = generate_sized(10, 4, seed=0, days=1)
    lp, a, g = timespace_lp(inst)
    with pytest.raises(ValueError, match="row_dual"):
        timespace_duals(inst, lp, a, g, np.zeros(lp.num_row_ + 1))
    with pytest.raises(ValueError, match="fleet row"):
        timespace_duals(inst, lp, a, g, np.zeros(lp.num_row_), fleet=3)  # the LP has no fleet row
    assert timespace_bound(inst).duals is None  # only when asked
    infeasible = timespace_bound(generate_sized(12, 4, seed=0, days=1), fleet=1, duals=True)  # one train: no plan
    assert infeasible.status == "infeasible" and infeasible.duals is None
