"""Column-generation pricing against brute force over every mode-2 cycle."""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.pool import encode_empty
from rsbench.instances.model import Instance, Network, Params, Timetable, Trip
from rsbench.solvers.pricing import (
    ArcRules,
    PricingNetwork,
    column_arcs,
    cycle_feasible,
    price,
    single_trip_columns,
    smallest_maintenance_stop,
)
from tests.oracles.brute_cycles import all_cycles, feasible


def tiny_instance(seed: int, n: int = 8, k: int = 3, days: int = 1, triangle: bool = True, **params) -> Instance:
    """A seeded random timetable on ``k`` stations (the last one ``H``) with short legs.

    Distances are small against ``l_max`` so that many cycles exist; with
    ``triangle=False`` one pair is made far longer than the detour via ``H``,
    which switches off the cross-flag dominance of the pricing.
    """
    rng = np.random.default_rng(seed)
    codes = tuple("ABCDE"[: k - 1]) + ("H",)
    km = rng.integers(40, 160, (k, k))
    km = (km + km.T) // 2
    np.fill_diagonal(km, 0)
    if not triangle and k >= 3:
        km[0, 1] = km[1, 0] = km[0, k - 1] + km[k - 1, 1] + 50
    mins = (km * rng.uniform(0.5, 1.0)).astype(int) + 5
    np.fill_diagonal(mins, 0)
    net = Network(codes, km, mins)
    period = 1440 * days
    trips = []
    for i in range(n):
        o, d = rng.choice(k, 2, replace=False)
        dep = int(rng.integers(0, period - 200))
        trips.append(
            Trip(f"t{i}", codes[o], codes[d], dep, dep + int(mins[o, d] + rng.integers(0, 30)),
                 int(km[o, d] + rng.integers(0, 20)))
        )
    return Instance(f"tiny{seed}", Timetable.from_trips(net, trips, days), Params(maintenance_station="H", **params))


CASES = [
    dict(seed=s, n=8, k=int(k), maintenance_minutes=int(mm), l_max_km=int(lm), min_turnaround=int(tu), triangle=tri)
    for s, (k, mm, lm, tu, tri) in enumerate(
        [
            (3, 120, 2000, 0, True),
            (2, 60, 2000, 10, True),
            (3, 300, 600, 30, True),
            (4, 120, 600, 0, True),
            (3, 60, 300, 10, True),
            (3, 120, 2000, 0, False),
            (4, 60, 800, 15, False),
            (3, 120, 2000, 20, False),
        ]
    )
]


def _rc(net: PricingNetwork, legs, pi, a: float = 1.0, b: float = 0.0) -> float:
    k = net.n_stations
    empty = sum(int(net.km[divmod(-1 - c, k)]) for c in legs if c < 0)
    return a * empty + b - float(sum(pi[c] for c in legs if c >= 0))


@pytest.fixture(scope="module", params=CASES, ids=lambda c: f"s{c['seed']}k{c['k']}tri{int(c['triangle'])}")
def case(request):
    inst = tiny_instance(**request.param)
    return inst, PricingNetwork.from_instance(inst), all_cycles(inst)


def test_cross_flag_follows_the_triangle_inequality():
    assert PricingNetwork.from_instance(tiny_instance(0, triangle=True)).cross_flag
    assert not PricingNetwork.from_instance(tiny_instance(0, triangle=False)).cross_flag


def test_brute_oracle_agrees_with_the_dfs_reference(case):
    inst, _, cycles = case
    dfs = pytest.importorskip("tests.oracles.dfs")
    assert cycles == dfs.dfs_enumerate(inst.timetable, inst.params, mode=2)


def test_exact_pricing_finds_the_minimum_reduced_cost(case):
    inst, net, cycles = case
    rng = np.random.default_rng(7)
    for _ in range(15):
        pi = rng.uniform(0, 300, inst.timetable.n_trips)
        res = price(net, pi, max_columns=10**6, eps=-1e18)  # every closed label is a candidate
        brute = min((_rc(net, legs, pi) for (_, legs) in cycles), default=np.inf)
        assert res.exact
        assert res.min_rc == pytest.approx(brute, abs=1e-9)


def test_negative_column_found_whenever_one_exists(case):
    inst, net, cycles = case
    rng = np.random.default_rng(11)
    hits = 0
    for _ in range(15):
        pi = rng.uniform(0, 200, inst.timetable.n_trips)
        res = price(net, pi, max_columns=50)
        brute = min((_rc(net, legs, pi) for (_, legs) in cycles), default=np.inf)
        if brute < -1e-6:
            hits += 1
            assert res.columns, "a negative column exists but pricing returned none"
            assert res.columns[0].reduced_cost == pytest.approx(brute, abs=1e-9)
        else:
            assert not res.columns
    if cycles:
        assert hits > 0  # the duals above do make negative columns


def test_columns_are_feasible_cycles_with_the_reported_reduced_cost(case):
    inst, net, cycles = case
    rng = np.random.default_rng(3)
    pi = rng.uniform(100, 400, inst.timetable.n_trips)
    res = price(net, pi, max_columns=10**6, eps=-1e18)
    rcs = [c.reduced_cost for c in res.columns]
    assert rcs == sorted(rcs)
    for col in res.columns:
        key = (col.start, col.legs)
        assert key in cycles
        assert cycles[key] == col.maint_stop  # the smallest feasible stop, like the enumerator
        assert col.reduced_cost == pytest.approx(_rc(net, col.legs, pi), abs=1e-9)
        assert col.empty_km == sum(int(net.km[divmod(-1 - c, net.n_stations)]) for c in col.legs if c < 0)


def test_forbidden_trips_never_appear(case):
    inst, net, cycles = case
    n = inst.timetable.n_trips
    allowed = np.ones(n, dtype=bool)
    allowed[::2] = False
    pi = np.full(n, 250.0)
    res = price(net, pi, allowed=allowed, max_columns=10**6, eps=-1e18)
    for col in res.columns:
        assert all(allowed[t] for t in col.trips)
    ok = [legs for (_, legs) in cycles if all(allowed[c] for c in legs if c >= 0)]
    brute = min((_rc(net, legs, pi) for legs in ok), default=np.inf)
    assert res.min_rc == pytest.approx(brute, abs=1e-9)


def test_label_cap_is_a_heuristic_that_returns_valid_columns(case):
    inst, net, cycles = case
    pi = np.random.default_rng(5).uniform(0, 300, inst.timetable.n_trips)
    exact = price(net, pi)
    capped = price(net, pi, max_labels=1)
    assert not capped.exact
    assert capped.min_rc >= exact.min_rc - 1e-9
    assert all((c.start, c.legs) in cycles for c in capped.columns)


def test_cycle_check_matches_the_oracle(case):
    inst, net, cycles = case
    for (s, legs), m in list(cycles.items())[:60]:
        assert cycle_feasible(net, s, legs, m)
        assert smallest_maintenance_stop(net, s, legs) == m
        for mm in range(len(legs) + 1):
            assert cycle_feasible(net, s, legs, mm) == feasible(inst, s, legs, mm)
        # a cycle that does not end at its start is rejected by both
        other = (s + 1) % net.n_stations
        assert not cycle_feasible(net, other, legs, m) and not feasible(inst, other, legs, m)


def test_two_empty_legs_need_the_maintenance_stop_between():
    inst = tiny_instance(0, k=3)
    net = PricingNetwork.from_instance(inst)
    k = net.n_stations
    t = 0
    o, d = int(net.origin[t]), int(net.destination[t])
    h = net.maint_station
    x = next(i for i in range(k) if i not in (d,))
    if x != o:
        legs = (t, encode_empty(d, x, k), encode_empty(x, o, k))
        assert not cycle_feasible(net, o, legs, 0)  # stop 2 is not the maintenance stop
        assert cycle_feasible(net, o, legs, 0) == feasible(inst, o, legs, 0)
    assert not cycle_feasible(net, h, (encode_empty(h, 0, k),), 0)  # no scheduled trip


def test_cycle_costs_and_per_station_minimum(case):
    """The reduced cost ``a e_j + b - sum pi`` of any costs, and the least one per start station."""
    inst, net, cycles = case
    rng = np.random.default_rng(13)
    for a, b in ((1.0, 0.0), (1.0, 0.25), (0.0, 0.0), (2.5, -3.0)):
        pi = rng.uniform(0, 300, inst.timetable.n_trips)
        res = price(net, pi, km_cost=a, col_cost=b, max_columns=10**6, eps=-1e18)
        for s in range(net.n_stations):
            brute = min((_rc(net, legs, pi, a, b) for (st, legs) in cycles if st == s), default=np.inf)
            assert res.station_min_rc[s] == pytest.approx(brute, abs=1e-9)
        for col in res.columns:
            assert col.reduced_cost == pytest.approx(_rc(net, col.legs, pi, a, b), abs=1e-9)


def _respects(n, start, legs, decisions) -> bool:
    trips = [c for c in legs if c >= 0]
    arcs = column_arcs(n, start, trips)
    succ = {a: b for a, b in arcs if a < n}
    pred = {b: a for a, b in arcs if b < n}
    for a, b, v in decisions:
        if v == 0 and (a, b) in arcs:
            return False
        if v == 1 and ((a < n and a in succ and succ[a] != b) or (b < n and b in pred and pred[b] != a)):
            return False
    return True


def _random_decisions(cycles, n, rng, count):
    """Arc decisions drawn from the arcs of the oracle's cycles (forced ones kept consistent)."""
    arcs = sorted({arc for (s, legs) in cycles for arc in column_arcs(n, s, [c for c in legs if c >= 0])})
    rng.shuffle(arcs)
    out, heads, tails = [], set(), set()
    for a, b in arcs[: 3 * count]:
        if len(out) >= count:
            break
        v = int(rng.integers(0, 2))
        if v == 1:
            if (a < n and a in heads) or (b < n and b in tails):
                continue
            heads.add(a)
            tails.add(b)
        out.append((a, b, v))
    return out


def test_arc_rules_match_the_oracle(case):
    """Forbidden and forced arcs (trip-trip, start-first, last-home): pricing = brute force over the allowed cycles."""
    inst, net, cycles = case
    n = inst.timetable.n_trips
    rng = np.random.default_rng(17)
    for rep in range(12):
        dec = _random_decisions(cycles, n, rng, 1 + rep % 4)
        rules = ArcRules.from_decisions(n, net.n_stations, net.pos, dec)
        pi = rng.uniform(0, 300, n)
        res = price(net, pi, rules=rules, max_columns=10**6, eps=-1e18)
        ok = [(s, legs) for (s, legs) in cycles if _respects(n, s, legs, dec)]
        brute = min((_rc(net, legs, pi) for _, legs in ok), default=np.inf)
        assert res.min_rc == pytest.approx(brute, abs=1e-9), dec
        assert {(c.start, c.legs) for c in res.columns} <= set(ok)
        # with the usual threshold the negative ones are found too
        res2 = price(net, pi, rules=rules, max_columns=5)
        if brute < -1e-6:
            assert res2.columns and res2.columns[0].reduced_cost == pytest.approx(brute, abs=1e-9)


def test_single_trip_columns_are_the_cheapest_lone_cycles(case):
    inst, net, cycles = case
    got = single_trip_columns(net)
    for t in range(inst.timetable.n_trips):
        alone = [(s, legs) for (s, legs) in cycles if [c for c in legs if c >= 0] == [t]]
        if not alone:
            assert got[t] is None
            continue
        best = min(_rc(net, legs, np.zeros(inst.timetable.n_trips)) for _, legs in alone)
        assert got[t] is not None and got[t].trips == (t,)
        assert got[t].empty_km == best and (got[t].start, got[t].legs) in cycles


def test_threads_do_not_change_the_answer(case):
    inst, net, _ = case
    pi = np.random.default_rng(23).uniform(0, 300, inst.timetable.n_trips)
    one = price(net, pi, max_columns=40, threads=1)
    two = price(net, pi, max_columns=40, threads=3)
    assert one.columns == two.columns and one.min_rc == two.min_rc
    assert np.array_equal(one.station_min_rc, two.station_min_rc)


def test_bad_input_is_rejected():
    net = PricingNetwork.from_instance(tiny_instance(0))
    with pytest.raises(ValueError, match="duals: expected shape"):
        price(net, np.zeros(3))
    with pytest.raises(ValueError, match="max_labels"):
        price(net, np.zeros(net.n_trips), max_labels=-1)
    with pytest.raises(ValueError, match="allowed: expected shape"):
        price(net, np.zeros(net.n_trips), allowed=np.ones(2, dtype=bool))
    with pytest.raises(ValueError, match="arc"):
        ArcRules.from_decisions(net.n_trips, net.n_stations, net.pos, [(net.n_trips, net.n_trips + 1, 1)])
