"""The time-space flow bound against an independent LP over every mode-2 cycle.

The reference is the set-partitioning LP (and ILP) over the full mode-2
pool, solved by scipy's ``linprog`` / ``milp`` with the pool's empty km as
costs: it knows nothing of the time-space network. The bound must never
exceed it (validity), must be at least the transportation bound, and the
home-station version must equal it where the km limit cannot bind (every
path of the network is then a valid cycle).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import Bounds, LinearConstraint, linprog, milp
from scipy.sparse import csc_matrix

from rsbench.formulations.bounds import transport_bound
from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.setpartition import ilp_arrays
from rsbench.formulations.timespace import WRAP, _safe_bound, timespace_bound, timespace_network
from rsbench.instances.generator import generate_sized
from rsbench.instances.model import Params

CASES = [(10, 4, 0, 1), (12, 4, 1, 1), (14, 5, 2, 1), (16, 4, 3, 1), (12, 3, 4, 1), (18, 5, 5, 1), (16, 4, 8, 2)]


def _reference(inst, fleet=None):
    """(LP, ILP) minimum empty km over the full mode-2 pool, ``None`` where infeasible."""
    pool = enumerate_cycles(inst.timetable, inst.params, 2)
    a = ilp_arrays(pool, "partitioning")
    A = csc_matrix((np.ones(len(a.index)), a.index, a.start), shape=(a.n_rows, a.n_cols))
    c = np.asarray(pool.empty_km, dtype=float)
    if fleet is not None:
        A = csc_matrix(np.vstack([A.toarray(), np.ones((1, a.n_cols))]))
    b = np.ones(A.shape[0])
    if fleet is not None:
        b[-1] = fleet
    lp = linprog(c, A_eq=A, b_eq=b, bounds=(0, 1), method="highs")
    ip = milp(c, constraints=LinearConstraint(A, b, b), integrality=np.ones(len(c)), bounds=Bounds(0, 1))
    return (lp.fun if lp.status == 0 else None), (ip.fun if ip.status == 0 else None)


@pytest.mark.parametrize("n,k,seed,days", CASES)
def test_bound_is_between_transport_and_the_pool_lp(n, k, seed, days):
    inst = generate_sized(n, k, seed=seed, days=days)
    lp, ip = _reference(inst)
    single = timespace_bound(inst)
    homes = timespace_bound(inst, homes=True)
    simplex = timespace_bound(inst, homes=True, solver="simplex")
    tr = transport_bound(inst.timetable)
    assert single.status == homes.status == "optimal"
    assert tr <= single.bound <= homes.bound
    assert homes.bound == simplex.bound  # the interior point's safe bound rounds to the vertex optimum
    assert homes.bound <= lp + 1e-6 <= ip + 1e-6
    assert tr < homes.bound  # these timetables are balanced: the transportation bound is 0, this one is not


@pytest.mark.parametrize("n,k,seed,days", CASES[:5])
def test_with_homes_it_is_the_pool_lp_when_the_km_limit_cannot_bind(n, k, seed, days):
    inst = generate_sized(n, k, seed=seed, days=days)
    inst = inst.replace(params=inst.params.replace(l_max_km=10**7))
    lp, _ = _reference(inst)
    homes = timespace_bound(inst, homes=True, solver="simplex")
    assert homes.lp_value == pytest.approx(lp, abs=1e-6)


def test_no_plan_is_no_bound():
    # seeds whose mode-2 pool has no complete plan: the LP is infeasible and claims nothing
    inst = generate_sized(20, 5, seed=6, days=1)
    lp, _ = _reference(inst)
    assert lp is None
    b = timespace_bound(inst, homes=True)
    assert b.bound == 0 and b.status != "optimal"


@pytest.mark.parametrize("seed", [0, 3])
def test_fleet_row_bounds_each_fleet_size(seed):
    inst = generate_sized(12 if seed == 0 else 16, 4, seed=seed, days=1)
    checked = 0
    for m in range(1, 13):
        _, ip = _reference(inst, fleet=m)
        b = timespace_bound(inst, homes=True, fleet=m)
        if ip is None:
            continue
        checked += 1
        assert b.status == "optimal" and b.bound <= ip + 1e-6
        assert abs(b.trains - m) < 1e-6
    assert checked >= 2


@pytest.mark.parametrize("seed", [2, 3, 5])
def test_interval_rule_with_two_depots(seed):
    inst = generate_sized(14, 5, seed=seed, days=2)
    p = inst.params
    other = next(c for c in inst.timetable.network.codes if c != p.maintenance_station)
    inst = inst.replace(params=p.replace(maintenance_rule="interval", maintenance_stations=[p.maintenance_station, other],
                                         l_max_km=2500))
    lp, ip = _reference(inst)
    b = timespace_bound(inst, homes=True)
    assert b.status == "optimal" and lp is not None
    assert transport_bound(inst.timetable) <= b.bound <= lp + 1e-6


def test_safe_bound_is_valid_at_any_duals():
    # the Lagrangian bound at arbitrary duals never exceeds the LP optimum; at the optimal duals it is the optimum
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(20):
        A = rng.integers(0, 3, size=(5, 12)).astype(float)
        x0 = rng.uniform(0, 2, size=12)
        b = A @ x0  # feasible by construction
        c = rng.integers(-3, 10, size=12).astype(float)
        u = np.full(12, 2.0)
        res = linprog(c, A_eq=A, b_eq=b, bounds=[(0, 2)] * 12, method="highs")
        assert res.status == 0
        for _ in range(50):
            y = rng.normal(scale=5.0, size=5)
            assert _safe_bound(csc_matrix(A), c, u, b, b, y) <= res.fun + 1e-9
        assert _safe_bound(csc_matrix(A), c, u, b, b, res.eqlin.marginals) == pytest.approx(res.fun, abs=1e-7)
        # a dual that points at an infinite row bound is clipped, not multiplied by infinity
        v = _safe_bound(csc_matrix(A), c, u, np.full(5, -np.inf), b, np.abs(res.eqlin.marginals) + 1.0)
        assert np.isfinite(v)
        checked += 1
    assert checked == 20


def test_network_has_one_wrap_arc_per_station():
    inst = generate_sized(12, 4, seed=1, days=1)
    g = timespace_network(inst.timetable, inst.params)
    assert (g.kind == WRAP).sum() == inst.timetable.network.n_stations
    assert (g.cost >= 0).all() and g.tail.max() < g.n_nodes and g.head.max() < g.n_nodes


@pytest.mark.parametrize("n,k,seed,days", CASES[:4])
def test_grouped_homes_lie_between_one_commodity_and_homes(n, k, seed, days):
    from rsbench.formulations.timespace import by_groups

    inst = generate_sized(n, k, seed=seed, days=days)
    g = timespace_network(inst.timetable, inst.params)
    K = inst.timetable.network.n_stations
    one = timespace_bound(inst, network=g, solver="simplex")
    whole = timespace_bound(inst, network=by_groups(g, [list(range(K))]), solver="simplex")
    depot = inst.maintenance_index
    grouped = timespace_bound(inst, network=by_groups(g, [[depot], [s for s in range(K) if s != depot]]),
                              solver="simplex")
    homes = timespace_bound(inst, homes=True, solver="simplex")
    assert whole.lp_value == pytest.approx(one.lp_value, abs=1e-6)  # one group is the one-commodity network
    assert one.lp_value - 1e-6 <= grouped.lp_value <= homes.lp_value + 1e-6
