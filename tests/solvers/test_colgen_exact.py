"""Slow: colgen against full mode-2 enumeration + the partitioning ILP on 50 generated instances.

Each must end OPTIMAL (or INFEASIBLE) within 60 s, with the ILP's (empty km, trains) and a
plan the validator accepts. ``make test-slow`` runs it; the benchmark
``bench/benchmarks/bench_colgen.py::test_exact_fifty`` records the times.
"""

from __future__ import annotations

import pytest

from rsbench.formulations.enumerate import enumerate_cycles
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
#: the oracle's own limit: on a few cases (67 trips on 4 stations: 423,207 cycles) the ILP proves nothing in 300 s
ORACLE_LIMIT_S = 900.0


class OracleOpen(Exception):
    """The enumeration ILP stopped without proving its optimum: ``(objective, bound)`` in empty km."""


def ilp_optimum(inst):
    """(empty km, trains) of the partitioning ILP over the full mode-2 pool, or None without a plan.

    Raises :class:`OracleOpen` when the ILP stops at its limit without a proof.
    """
    pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
    res = solve_pool(pool, kind="partitioning", mip_rel_gap=0.0, time_limit=ORACLE_LIMIT_S)
    if res.status == Status.INFEASIBLE:
        return None
    if res.status != Status.OPTIMAL:
        raise OracleOpen(res.objective, res.bound)
    return res.objective, res.raw["trains"]


@pytest.mark.slow
@pytest.mark.parametrize("trips,stations,seed", FIFTY, ids=[f"{t}x{s}-{d}" for t, s, d in FIFTY])
def test_colgen_reaches_the_enumerated_optimum(trips, stations, seed):
    inst = generate_sized(trips, stations, seed=seed)
    res = run_colgen(inst, time_limit=LIMIT_S, gap=0.0)
    if (trips, stations, seed) not in OPEN:  # fails on a regression even where the oracle proves nothing
        assert res.status in (Status.OPTIMAL, Status.INFEASIBLE), res.termination
    try:
        want = ilp_optimum(inst)
    except OracleOpen as exc:  # no oracle: the two must still agree where both proved something
        ilp_obj, ilp_bound = exc.args
        assert res.bound <= (ilp_obj if ilp_obj is not None else res.bound)
        assert ilp_bound is None or res.objective >= ilp_bound
        if res.plan is not None:
            rep = validate(res.plan, inst.timetable, inst.params)
            assert rep.valid and rep.complete and rep.empty_km == res.objective
        pytest.skip(f"the ILP oracle proved nothing in {ORACLE_LIMIT_S:g} s (incumbent {ilp_obj}, bound {ilp_bound}); "
                    f"colgen: {res.status.value} {res.objective} >= {res.bound}")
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
