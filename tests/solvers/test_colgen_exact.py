"""Slow: colgen against full mode-2 enumeration + the partitioning ILP on 50 generated instances.

Each must end OPTIMAL (or INFEASIBLE) within 60 s, with the ILP's (empty km, trains) and a
plan the validator accepts. ``make test-slow`` runs it; the benchmark
``bench/benchmarks/bench_colgen.py::test_exact_fifty`` records the times.
"""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.setpartition import ilp_arrays
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.solvers.colgen import run_colgen
from rsbench.solvers.ilp import solve_pool
from rsbench.solvers.result import Status

#: (trips, stations, seed): 20-80 trips, 2-8 stations (3 for an odd count, which 2 cannot balance);
#: the issue's two 40-trip cases first
FIFTY = [(40, 5, 0), (40, 5, 3)] + [
    (t, 3 if (k == 2 and t % 2) else k, 100 + i)
    for i, t, k in ((i, 20 + (i * 13) % 61, 2 + (i * 5) % 7) for i in range(48))
]
LIMIT_S = 60.0
#: cases colgen has not closed within LIMIT_S on this 2-core machine: they must still end with a valid plan
#: and a bound around the optimum, then count as an expected failure of the 60 s target. Empty since the
#: reduced-cost enumeration closed the last two, (74, 5, 137) and (67, 4, 113) (issue 18).
OPEN: dict = {}
#: the oracle's own limit: on a few cases (67 trips on 4 stations: 423,207 cycles) the ILP proves nothing in 900 s;
#: then :func:`filtered_optimum` decides
ORACLE_LIMIT_S = 300.0


class OracleOpen(Exception):
    """The enumeration ILP stopped without proving its optimum: ``(objective, bound)`` in empty km."""


def ilp_optimum(inst, pool=None):
    """(empty km, trains) of the partitioning ILP over the full mode-2 pool, or None without a plan.

    Raises :class:`OracleOpen` when the ILP stops at its limit without a proof.
    """
    pool = enumerate_cycles(inst.timetable, inst.params, mode=2) if pool is None else pool
    res = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, time_limit=ORACLE_LIMIT_S)
    if res.status == Status.INFEASIBLE:
        return None
    if res.status != Status.OPTIMAL:
        raise OracleOpen(res.objective, res.bound)
    return res.objective, res.raw["trains"]


def filtered_optimum(pool, cap: float):
    """(empty km, trains) of the best plan over ``pool`` if its combined cost ``(N+1) E + T`` is at most ``cap``, else None.

    The LP of the full pool (its own HiGHS) gives duals ``pi`` with every
    reduced cost ``rc_j >= 0``, so a plan of cost ``C`` has ``rc_j <= C -
    LP`` for each of its cycles; the ILP over the cycles with ``rc_j <= cap
    - LP`` therefore holds every plan of cost at most ``cap``.
    """
    import highspy

    a = ilp_arrays(pool, "partitioning")
    n = pool.n_cycles
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n, len(a.row_lower)
    # no upper bounds (the rows imply x <= 1): at the LP optimum every reduced cost is then >= 0
    lp.col_cost_, lp.col_lower_, lp.col_upper_ = a.cost, np.zeros(n), np.full(n, highspy.kHighsInf)
    lp.row_lower_, lp.row_upper_ = a.row_lower, a.row_upper
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_, lp.a_matrix_.index_ = a.start, a.index
    lp.a_matrix_.value_ = np.ones(len(a.index))
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.passModel(lp)
    h.run()
    assert str(h.getModelStatus()) == "HighsModelStatus.kOptimal"
    pi = np.array(h.getSolution().row_dual)
    lens = np.diff(a.start)
    rc = a.cost - np.bincount(np.repeat(np.arange(n), lens), weights=pi[a.index], minlength=n)
    z_lp = float(a.cost @ np.array(h.getSolution().col_value))
    keep = np.flatnonzero(rc <= cap - z_lp + 1e-6 * max(1.0, cap))
    res = solve_pool(pool.select(keep), kind="partitioning", mip_rel_gap=0.0, time_limit=ORACLE_LIMIT_S)
    if res.status == Status.INFEASIBLE:
        return None
    assert res.status == Status.OPTIMAL, res.termination
    if (pool.n_trips + 1) * res.objective + res.raw["trains"] > cap:  # the best of the kept cycles is above it
        return None
    return res.objective, res.raw["trains"]


@pytest.mark.slow
@pytest.mark.parametrize("trips,stations,seed", FIFTY, ids=[f"{t}x{s}-{d}" for t, s, d in FIFTY])
def test_colgen_reaches_the_enumerated_optimum(trips, stations, seed):
    inst = generate_sized(trips, stations, seed=seed)
    res = run_colgen(inst, time_limit=LIMIT_S, gap=0.0)
    if (trips, stations, seed) not in OPEN:  # fails on a regression even where the oracle proves nothing
        assert res.status in (Status.OPTIMAL, Status.INFEASIBLE), res.termination
    pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
    try:
        want = ilp_optimum(inst, pool)
    except OracleOpen as exc:  # the ILP proved nothing: the two must agree where both did, then the filtered ILP
        ilp_obj, ilp_bound = exc.args
        assert res.bound <= (ilp_obj if ilp_obj is not None else res.bound)
        assert ilp_bound is None or res.objective >= ilp_bound
        if res.plan is None:
            pytest.skip(f"the ILP oracle proved nothing in {ORACLE_LIMIT_S:g} s and colgen has no plan")
        rep = validate(res.plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete and rep.empty_km == res.objective
        # every plan at least as good as the validated one: the ILP over the cycles that can be in one
        want = filtered_optimum(pool, (trips + 1) * rep.empty_km + rep.trains)
    if want is None:
        assert res.status == Status.INFEASIBLE, res.termination
        return
    if (trips, stations, seed) in OPEN and res.status == Status.LIMIT:
        rep = validate(res.plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete and rep.empty_km == res.objective
        assert res.bound <= want[0] <= res.objective
        pytest.xfail(f"open within {LIMIT_S:g} s: {OPEN[(trips, stations, seed)]} (measured); "
                     f"this run {res.objective} >= {res.bound}")
    assert res.status == Status.OPTIMAL, res.termination
    assert (res.objective, res.raw["trains"]) == want
    assert res.bound == want[0]
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete and rep.empty_km == want[0] and rep.trains == want[1]
