"""The transportation bound: against a permutation oracle, and below the exact optimum of small instances."""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.bounds import shortest_km, transport_bound
from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.solvers.ilp import solve_pool
from rsbench.solvers.result import Status
from tests.oracles.transport import permutation_bound, shortest_km_dijkstra
from tests.solvers.test_pricing import tiny_instance


@pytest.mark.parametrize("seed", range(6))
def test_shortest_km_matches_dijkstra(seed):
    rng = np.random.default_rng(seed)
    km = rng.integers(1, 300, (6, 6))
    assert np.array_equal(shortest_km(km), shortest_km_dijkstra(km))


@pytest.mark.parametrize("seed,triangle", [(s, t) for s in range(8) for t in (True, False)])
def test_transport_bound_equals_the_permutation_minimum(seed, triangle):
    inst = tiny_instance(seed, n=7, k=4, triangle=triangle)
    assert transport_bound(inst.timetable) == permutation_bound(inst.timetable)


def test_transport_bound_rejects_nothing_and_is_zero_when_balanced():
    from rsbench.instances.generator import generate_sized

    inst = generate_sized(40, 5, seed=0)  # generated timetables return every train: balanced per station
    dest = np.bincount(inst.timetable.destination, minlength=5)
    orig = np.bincount(inst.timetable.origin, minlength=5)
    assert (transport_bound(inst.timetable) == 0) == bool(np.array_equal(dest, orig))


def test_transport_bound_is_below_the_exact_optimum():
    """On unbalanced tiny timetables (mode-2 optimum by full enumeration + the partitioning ILP)."""
    positive = 0
    checked = 0
    for seed in range(12):
        for triangle in (True, False):
            inst = tiny_instance(seed, n=9, k=4, triangle=triangle)
            pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
            res = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, time_limit=60)
            if res.status != Status.OPTIMAL:
                continue
            lb = transport_bound(inst.timetable)
            assert lb <= res.objective, (seed, triangle, lb, res.objective)
            checked += 1
            positive += lb > 0
    assert checked >= 8 and positive >= 3, (checked, positive)  # the bound is tested where it says something


@pytest.mark.parametrize("seed,triangle", [(s, t) for s in range(8) for t in (True, False)])
def test_transport_duals_sum_to_the_bound_and_price_every_cycle_nonnegative(seed, triangle):
    """``sum pi = E_lb``; every mode-2 cycle has ``e_j - sum pi >= 0``; the potentials meet every pair's constraint."""
    from rsbench.formulations.bounds import transport_duals

    inst = tiny_instance(seed, n=8, k=4, triangle=triangle)
    tt = inst.timetable
    td = transport_duals(tt)
    assert int(td.pi.sum()) == td.bound == transport_bound(tt) == permutation_bound(tt)
    sp = shortest_km_dijkstra(tt.network.km)
    for x in set(tt.destination.tolist()):
        for y in set(tt.origin.tolist()):
            assert td.alpha[x] + td.beta[y] <= sp[x, y], (x, y)
    pool = enumerate_cycles(tt, inst.params, mode=2)
    assert pool.n_cycles > 0
    sums = np.array([int(td.pi[list(pool.trips_of(j))].sum()) for j in range(pool.n_cycles)])
    rc = pool.empty_km.astype(np.int64) - sums
    assert rc.min() >= 0, (int(rc.min()), int(np.argmin(rc)))


def test_transport_duals_are_tight_somewhere():
    """Not the zero duals: on unbalanced timetables some duals are nonzero and some cycle prices at 0."""
    from rsbench.formulations.bounds import transport_duals

    tight = 0
    for seed in range(8):
        inst = tiny_instance(seed, n=8, k=4)
        td = transport_duals(inst.timetable)
        if td.bound == 0:
            continue
        assert np.any(td.pi != 0)
        pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
        sums = np.array([int(td.pi[list(pool.trips_of(j))].sum()) for j in range(pool.n_cycles)])
        tight += int(np.any(pool.empty_km == sums))
    assert tight >= 2, tight
