"""The fleet-size frontier with the time-space flow MIP's points (``ParetoOptions.flow_seconds``)."""

from __future__ import annotations

import pytest

from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.solvers.pareto import colgen_frontier


@pytest.mark.parametrize("n,k,seed", [(8, 4, 4), (12, 4, 0)])
def test_flow_points_give_the_same_proven_frontier(n, k, seed):
    inst = generate_sized(n, k, seed=seed, days=1)
    plain = colgen_frontier(inst)
    flow = colgen_frontier(inst, flow_seconds=20)
    assert plain.complete and flow.complete
    assert [(p.trains, p.empty_km) for p in flow.points] == [(p.trains, p.empty_km) for p in plain.points]
    for p in flow.points:
        rep = validate(p.plan, inst.timetable, inst.params)
        assert rep.complete and rep.trains == p.trains and rep.empty_km == p.empty_km
    if n == 8:  # E(4) = 3,997 > E(5) = 3,848: the flow MIP with fleet 4 proves the point of the least fleet
        assert flow.points[0].source == "flow" and flow.points[0].proven
