"""Column generation with the time-space duals as the root's dual point (``timespace_center``).

The point comes from the LP that ``BranchAndPrice.timespace_bound`` solves
anyway (no second solve); its bound is checked against the partitioning LP
over the full mode-2 pool (scipy's HiGHS) and every run against the
enumerated ILP.
"""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized
from rsbench.solvers.colgen import BranchAndPrice, ColgenOptions, run_colgen
from rsbench.solvers.pricing import price
from rsbench.solvers.result import Status
from tests.solvers.test_colgen import _check_bounds, _ilp_optimum, _objective_units, _pool_lp

ON = dict(timespace_center=True, timespace_center_min_trips=0, timespace_min_trips=0)
INSTANCES = [(16, 4, 3), (20, 4, 5), (24, 5, 1)]


def _point(inst, **kw):
    bp = BranchAndPrice(inst, ColgenOptions(**{**ON, **kw}), 0)
    bp.timespace_bound()  # the run's first bound: the LP whose duals the point is
    return bp, bp.transport_point()


@pytest.mark.parametrize("kw", [{}, dict(timespace_max_arcs=1), dict(objective="cost", train_cost=300.0, km_cost=2.0),
                                dict(fleet=0)], ids=["empty-km", "one-commodity", "cost", "fleet"])
def test_timespace_point_bound_is_valid_and_near_the_pool_lp(kw):
    """The point's bound is at most the pool LP; every cycle prices at about 0 or more there."""
    for n, k, seed in INSTANCES:
        inst = generate_sized(n, k, seed=seed)
        if "fleet" in kw:  # the optimal plan's fleet: a fleet row with a plan
            kw = dict(fleet=_ilp_optimum(inst)[1])
        bp, (y, lb) = _point(inst, **kw)
        lps = [e for e in bp.log if e["phase"] == "timespace"]
        assert len(lps) == (1 if "timespace_max_arcs" in kw else 3)  # one LP run per network, none again
        pts = [e for e in bp.log if e["phase"] == "timespace-point"]
        assert len(pts) == 1 and pts[0]["homes"] == ("one" if "timespace_max_arcs" in kw else "homes")
        assert y is not None and len(y) == bp.n + (bp.fleet is not None)
        assert np.array_equal(bp.root_center()[0], y)  # the centre whatever transport_center says
        res = price(bp.net, y[: bp.n], max_columns=1, km_cost=bp.km_cost, col_cost=bp.col_cost(y), eps=1e-3)
        assert res.station_min_rc.min() >= -1e-3 * bp.km_cost  # interior point, no crossover: nearly dual feasible
        if not kw or "timespace_max_arcs" in kw:
            assert lb <= _pool_lp(inst) + 1e-6
        if not kw:
            assert lb == pytest.approx(_pool_lp(inst), rel=1e-3)  # km limit loose: the LP equals the pool LP
        assert bp.transport_point()[1] == lb and len([e for e in bp.log if e["phase"] == "timespace-point"]) == 1


def test_point_only_where_asked():
    inst = generate_sized(16, 4, seed=3)
    for kw in (dict(timespace_center_min_trips=17), dict(timespace_center=False)):
        bp, point = _point(inst, **kw)
        assert bp.timespace_point() == (None, -np.inf)  # below timespace_center_min_trips, or off
        assert not any(e["phase"] == "timespace-point" for e in bp.log)
    bp = BranchAndPrice(inst, ColgenOptions(**ON), 0)
    assert bp.timespace_point() == (None, -np.inf)  # no LP solved yet: nothing to take


@pytest.mark.parametrize("kw", [dict(ON), dict(ON, timespace_box=20.0), dict(ON, timespace_box=0.0),
                                dict(ON, transport_warm=True), dict(ON, timespace_max_arcs=1),
                                dict(ON, timespace_center=False)],
                         ids=["centre-box", "centre-box-20", "centre", "warm", "one-commodity", "off"])
def test_colgen_stays_optimal_with_the_timespace_point(kw):
    for n, k, seed in INSTANCES:
        inst = generate_sized(n, k, seed=seed)
        want = _ilp_optimum(inst)
        res = run_colgen(inst, time_limit=60, gap=0.0, **kw)
        assert res.status == Status.OPTIMAL and (res.objective, res.raw["trains"]) == want, res.termination
        _check_bounds(inst, res, want)
        ran = [e for e in res.raw["log"] if e["phase"] == "timespace-point"]
        assert len(ran) == (1 if kw["timespace_center"] else 0)
        if ran:
            assert ran[0]["lagrangian"] <= _objective_units(inst, want) + 1e-6
        boxes = [e["delta"] for e in res.raw["log"] if e["phase"] == "transport-box"]
        width = kw.get("timespace_box", ColgenOptions().timespace_box)
        if kw["timespace_center"]:  # the box around the point has its own width (widened x4 from it)
            assert boxes[:1] == ([width] if width > 0 else [])
        rep = validate(res.plan, inst.timetable, inst.params)
        assert rep.valid and rep.complete


def test_options():
    with pytest.raises(ValueError, match="timespace_center_min_trips"):
        ColgenOptions(timespace_center_min_trips=-1)
    with pytest.raises(ValueError, match="timespace_center"):
        ColgenOptions(timespace_center=1)
    with pytest.raises(ValueError, match="timespace_box"):
        ColgenOptions(timespace_box=-1.0)
    assert (ColgenOptions().timespace_center, ColgenOptions().timespace_center_min_trips) == (True, 700)
