"""The construction heuristic (:mod:`rsbench.solvers.construct`): complete, valid, seeded, checked by oracles.

- plans are complete and pass the validator on generated instances under
  both maintenance rules and with one to three maintenance stations;
- the same seed gives the same plan;
- the split DP agrees with the brute force over every split point
  (:mod:`tests.oracles.splits`) on small chains;
- a segment's cycle is, under the rule "once", exactly the cheapest cycle
  over those trips in that order in the full mode-2 enumeration (and never
  cheaper under "interval");
- the plan's empty km is never below the transportation bound, and equals
  the brute-force optimum on tiny instances whose optimum is a chain.
"""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations.bounds import transport_bound
from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.plan import Cycle, Plan
from rsbench.formulations.pool import CyclePool
from rsbench.formulations.validate import validate
from rsbench.instances.generator import generate_sized, sized_params
from rsbench.instances.model import Instance, Network, Params, Timetable, Trip
from rsbench.solvers import construct as C
from tests.oracles.partitions import brute_best
from tests.oracles.splits import brute_split


def _interval(n, stations, seed, lmax=2500, days=3):
    params = sized_params(4).replace(maintenance_rule="interval", maintenance_stations=stations, l_max_km=lmax)
    return generate_sized(n, 4, seed=seed, days=days, params=params)


CASES = {
    "once-1": lambda: generate_sized(40, 5, seed=3),
    "once-1-b": lambda: generate_sized(60, 4, seed=7),
    "interval-1": lambda: _interval(30, ("KOE",), 1),
    "interval-2": lambda: _interval(30, ("KOE", "MUC"), 2),
    "interval-3": lambda: _interval(30, ("KOE", "MUC", "BER"), 4),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    return request.param, CASES[request.param]()


def _check(inst, res):
    plan = res.plan(inst.timetable)
    rep = validate(plan, inst.timetable, inst.params)
    assert rep.valid, rep.violations[:5]
    assert rep.complete and res.complete
    assert (rep.empty_km, rep.trains) == (res.empty_km, res.trains)
    return rep


def test_complete_valid_and_above_the_transport_bound(case):
    name, inst = case
    res = C.construct_plan(inst, seed=0, time_limit=20)
    rep = _check(inst, res)
    assert rep.empty_km >= transport_bound(inst.timetable)
    assert rep.trains < inst.timetable.n_trips  # chained, not the single-trip plan
    assert any(e["phase"].startswith("rematch") for e in res.log)


def test_same_seed_same_plan(case):
    _, inst = case
    a = C.construct_plan(inst, seed=5, time_limit=60)
    b = C.construct_plan(inst, seed=5, time_limit=60)
    assert a.rows == b.rows


def test_improvement_never_worse_than_the_repaired_chains(case):
    _, inst = case
    base = C.construct_plan(inst, seed=0, rounds=0, time_limit=20)
    better = C.construct_plan(inst, seed=0, time_limit=20)
    _check(inst, base)
    assert (better.empty_km * (inst.timetable.n_trips + 1) + better.trains
            <= base.empty_km * (inst.timetable.n_trips + 1) + base.trains)


def _chains(inst, max_len):
    D = C._Data(inst)
    out = []
    for ch in C.chain_trips(D, 4, 2):
        for a in range(0, len(ch), max_len):
            if len(ch[a : a + max_len]) >= 2:
                out.append(ch[a : a + max_len])
    return D, out


@pytest.mark.parametrize("lmax", [4000, 1500])
def test_split_dp_against_brute_force_once(lmax):
    inst = generate_sized(40, 5, seed=3)
    inst = Instance(inst.name, inst.timetable, inst.params.replace(l_max_km=lmax))
    D, chains = _chains(inst, 9)
    assert len(chains) >= 3
    seg = lambda s: C.segment_cycle(D, s)
    for ch in chains:
        cost, cycles = C.split_chain(D, ch)
        assert cost == brute_split(ch, seg, D.scale)
        if cost < np.inf:
            assert [t for c in cycles for t in c[2] if t >= 0] == ch


def test_split_dp_against_brute_force_interval():
    inst = _interval(30, ("KOE", "MUC"), 2, lmax=1500)
    D, chains = _chains(inst, 8)
    assert len(chains) >= 2
    seg = lambda s: C.segment_cycle(D, s)
    split_somewhere = False
    for ch in chains:
        cost, cycles = C.split_chain(D, ch)
        assert cost == brute_split(ch, seg, D.scale)
        split_somewhere |= len(cycles) > 1
    assert split_somewhere


def _by_sequence(inst):
    pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
    best = {}
    for j in range(pool.n_cycles):
        key = tuple(int(t) for t in pool.trips_of(j))
        best[key] = min(best.get(key, np.inf), int(pool.empty_km[j]))
    return best


@pytest.mark.parametrize("rule", ["once", "interval"])
def test_segment_cycle_against_the_enumeration(rule):
    """Every trip sequence of a mode-2 cycle: segment_cycle finds one (valid), exactly as cheap under "once"."""
    inst = generate_sized(14, 4, seed=2) if rule == "once" else _interval(14, ("KOE", "MUC"), 3, lmax=1800)
    D = C._Data(inst)
    best = _by_sequence(inst)
    assert len(best) > 20
    rows = []
    for seq, e in best.items():
        got = C.segment_cycle(D, list(seq))
        if rule == "once":
            assert got is not None and got[0] == e, seq
        elif got is not None:
            assert got[0] >= e, seq
        if got is not None:
            rows.append((got[1], got[2], got[3]))
    plan_rows = CyclePool.from_cycles(inst.timetable, 2, rows)
    for z in range(len(rows)):
        rep = validate(plan_rows.to_plan([z]), inst.timetable, inst.params)
        assert not rep.cycle_errors, rep.violations
    # nothing is found for a sequence that is no cycle's (a sample of infeasible pairs)
    n = inst.timetable.n_trips
    for i in range(n):
        for j in range(n):
            if i != j and (i, j) not in best and C.segment_cycle(D, [i, j]) is not None:
                pytest.fail(f"segment_cycle built a cycle over ({i}, {j}) that the enumeration does not have")


def _line(n_round_trips: int, gap: int):
    """A-B shuttles: round trips A->B->A, each 100 km, one after another ``gap`` minutes apart; H = A."""
    net = Network(("A", "B"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    trips, t = [], 150
    for r in range(n_round_trips):
        trips.append(Trip(f"o{r}", "A", "B", t, t + 60, 100))
        trips.append(Trip(f"r{r}", "B", "A", t + 60 + gap, t + 120 + gap, 100))
        t += 120 + 2 * gap
    tt = Timetable.from_trips(net, trips, days=1)
    return Instance("line", tt, Params(maintenance_station="A", maintenance_minutes=120, l_max_km=4000))


@pytest.mark.parametrize("rounds, lmax, trains", [(3, 4000, 1), (4, 400, 2), (4, 600, 2)])
def test_tiny_chains_reach_the_optimum(rounds, lmax, trains):
    """Shuttles: the optimum (brute force over every exact cover) is 0 empty km with the fewest trains the km allow."""
    inst = _line(rounds, 10)
    inst = Instance(inst.name, inst.timetable, inst.params.replace(l_max_km=lmax))
    res = C.construct_plan(inst, time_limit=10)
    rep = _check(inst, res)
    (e, t), _ = brute_best(enumerate_cycles(inst.timetable, inst.params, mode=2), "empty-km")
    assert (e, t) == (0, trains)
    assert (rep.empty_km, rep.trains) == (e, t)


def test_tiny_generated_optimum():
    """Tiny generated instances: never better than the brute-force optimum, and often at it.

    Some of them are hard to cover at all (late trips that only special
    cycles can take); the plan is then still valid, and ``complete`` says
    that it is not complete (column generation completes it by pricing).
    """
    hits = complete = 0
    for seed in range(6):
        inst = generate_sized(10, 3, seed=seed)
        res = C.construct_plan(inst, seed=seed, time_limit=10)
        rep = validate(res.plan(inst.timetable), inst.timetable, inst.params)
        assert rep.valid and rep.complete == res.complete
        if not res.complete:
            continue
        complete += 1
        (e, t), _ = brute_best(enumerate_cycles(inst.timetable, inst.params, mode=2), "empty-km")
        assert (rep.empty_km, rep.trains) >= (e, t)
        hits += (rep.empty_km, rep.trains) == (e, t)
    assert complete >= 4 and hits >= 2


def test_bad_options():
    with pytest.raises(ValueError, match="successors"):
        C.ConstructOptions(successors=0)
    with pytest.raises(ValueError, match="time_limit"):
        C.construct_plan(generate_sized(10, 3, seed=0), time_limit=0)
    with pytest.raises(TypeError, match="instance"):
        C.construct_plan("x")


def test_colgen_starts_from_the_construction():
    """Column generation runs the heuristic first (its plan offered, its cycles columns) only with ``construct``."""
    from rsbench.solvers.colgen import ColgenOptions, run_colgen
    from rsbench.solvers.result import Status

    inst = generate_sized(60, 4, seed=7)
    on = run_colgen(inst, time_limit=30, threads=1, construct_min_trips=0)
    off = run_colgen(inst, time_limit=30, threads=1, construct=False)
    small = run_colgen(inst, time_limit=30, threads=1)  # below the default construct_min_trips
    entry = [e for e in on.raw["log"] if e["phase"] == "construct"]
    assert len(entry) == 1 and entry[0]["complete"] and entry[0]["columns"] == entry[0]["trains"]
    for r in (off, small):
        assert not [e for e in r.raw["log"] if e["phase"] == "construct"]
    for r in (on, off):
        assert r.metrics["valid"] and r.metrics["complete"]
    assert on.objective <= entry[0]["empty_km"]
    assert on.status == off.status == Status.OPTIMAL
    assert on.objective == off.objective
    with pytest.raises(ValueError, match="construct_share"):
        ColgenOptions(construct_share=0)
    with pytest.raises(ValueError, match="construct"):
        ColgenOptions(construct=1)
