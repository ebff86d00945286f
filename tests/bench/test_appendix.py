"""The appendix numbers: 299,915, the bound, the growth fit, and the estimate against brute force."""

from __future__ import annotations

import itertools
import json
import math

import pytest

from rsbench.appendix import PAPER, appendix_report, estimate, fit_growth, upper_bound
from rsbench.cli import main


def _brute(slots: int, d: int) -> int:
    """Sequences 1..slots (including the empty one) with consecutive gaps >= d, by listing subsets."""
    count = 0
    for k in range(slots + 1):
        for c in itertools.combinations(range(1, slots + 1), k):
            if all(b - a >= d for a, b in zip(c, c[1:])):
                count += 1
    return count


def test_paper_estimate_and_its_off_by_one():
    e = estimate(190, 5, 30, 3)
    assert (e.per_station, e.d, e.k_max) == (38.0, 4, 10)
    assert e.delta == pytest.approx(30 / 38)
    assert e.total_from_0 == PAPER["estimate"] == 299_915
    assert e.total_from_1 == 299_914  # the sum as printed, from k = 1
    assert e.terms[0] == 1 and e.terms[10] == math.comb(11, 10)
    # other readings miss it
    assert estimate(190, 5, 30, 2.2).total_from_0 != 299_915


@pytest.mark.parametrize("slots, d", [(1, 1), (5, 2), (12, 3), (16, 4), (9, 5)])
def test_estimate_formula_against_brute_force(slots, d):
    # choose T', t' so that Delta = T'/slots and ceil(t'/Delta) = d exactly
    e = estimate(slots, 1, float(slots), d - 0.5 if d > 1 else 0.5)
    assert e.d == d
    assert e.total_from_0 == _brute(slots, d)


def test_upper_bound():
    u = upper_bound(190, 48, 1.1)
    assert u.exponent == pytest.approx(48 / 1.1)
    assert u.log10 == pytest.approx(48 / 1.1 * math.log10(190))
    assert u.value == pytest.approx(190 ** (48 / 1.1), rel=1e-9)
    assert u.whole_exponent == 43
    assert math.isinf(upper_bound(10**6, 48, 0.1).value)
    with pytest.raises(ValueError, match="min_trip_hours"):
        upper_bound(190, 48, 0)


def test_growth_fit_recovers_polynomial_and_exponential():
    n = [10, 20, 40, 80, 160]
    poly = fit_growth(n, [3 * x**4 for x in n])
    assert poly.exponent == pytest.approx(4.0) and poly.r2_loglog == pytest.approx(1.0)
    assert poly.verdict.startswith("polynomial") and all(v == pytest.approx(4.0) for v in poly.local_exponents)
    expo = fit_growth(n, [math.exp(0.05 * x) for x in n])
    assert expo.rate == pytest.approx(0.05) and expo.verdict.startswith("faster than polynomial")
    with pytest.raises(ValueError, match="at least 3 distinct"):
        fit_growth([10, 20, 20], [1, 2, 3])
    # repeated sizes (several seeds): local exponents from geometric means per size
    rep = fit_growth([10, 10, 20, 20, 40], [50, 200, 1600, 1600, 16000])
    assert rep.local_exponents == pytest.approx((math.log2(1600 / 100), math.log2(10)))


def test_growth_stops_at_the_budget():
    pytest.importorskip("rsbench.formulations.enumerate")
    rep = appendix_report(sizes=[10, 20, 40, 60, 80, 2000], max_seconds=20, max_cycles=50)
    assert rep.growth, rep.note
    assert rep.stopped_at is not None and not rep.growth[-1].complete
    assert rep.growth[-1].cycles >= 50
    assert all(p.complete for p in rep.growth[:-1])
    assert [p.trips for p in rep.growth] == sorted(p.trips for p in rep.growth)


def test_cli(capsys):
    assert main(["appendix", "--no-enumerate", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["estimate"]["total_from_0"] == 299_915
    assert out["upper_bound"]["whole_exponent"] == 43
    assert main(["appendix", "--no-enumerate"]) == 0
    assert "the paper's 299,915 is the sum from k=0" in capsys.readouterr().out
    assert main(["appendix", "--stations", "0", "--no-enumerate"]) == 2
    assert "stations: expected a whole number >= 1" in capsys.readouterr().err
    assert main(["appendix", "--sizes", "10,x"]) == 2


def test_growth_with_several_timetables_per_size():
    pytest.importorskip("rsbench.formulations.enumerate")
    rep = appendix_report(sizes=[20, 40, 60], n_seeds=2, max_seconds=20)
    assert [(p.trips, p.seed) for p in rep.growth] == [(20, 0), (20, 1), (40, 0), (40, 1), (60, 0), (60, 1)]
    assert rep.fit is not None and rep.fit.n_points == 6 and len(rep.fit.local_exponents) == 2
