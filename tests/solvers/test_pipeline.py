"""The outer loop: complete, valid plans, also where empty trips are needed."""

import numpy as np
import pytest

from rsbench.formulations.pool import CyclePool
from rsbench.formulations.validate import validate
from rsbench.instances.errors import InstanceError
from rsbench.instances.generator import generate_sized
from rsbench.instances.model import Instance, Params, Timetable, Trip
from rsbench.instances.networks import hub_network
from rsbench.solvers.dnc import run_dnc
from rsbench.solvers.greedy import run_greedy
from rsbench.solvers.ilp import run_ilp_highs
from rsbench.solvers.pipeline import outer_loop
from tests.oracles.dfs import dfs_enumerate


def unbalanced_instance() -> Instance:
    """Trains only run away from Hamburg: no mode-1 cycle exists at all."""
    net = hub_network(5)
    trips = [
        Trip("a", "HAM", "BER", 300, 405, 284),
        Trip("b", "HAM", "BER", 500, 605, 284),
        Trip("c", "BER", "MUC", 700, 974, 653),
        Trip("d", "HAM", "FRA", 1700, 1923, 513),
        Trip("e", "KOE", "FRA", 1600, 1672, 178),
    ]
    return Instance("unbalanced", Timetable.from_trips(net, trips, days=2), Params())


def reference_enumerate(timetable, params, mode=1, *, max_cycles=None, max_seconds=None):
    found = dfs_enumerate(timetable, params, mode)
    return CyclePool.from_cycles(timetable, mode, [(s, legs, m) for (s, legs), m in sorted(found.items())])


def assert_complete(res, inst):
    rep = validate(res.plan, inst.timetable, inst.params)
    assert rep.valid and rep.complete, rep.violations
    assert res.objective == rep.empty_km
    return rep


@pytest.mark.parametrize("run", [run_greedy, run_dnc, run_ilp_highs])
def test_unbalanced_timetable_gets_a_complete_plan_with_empty_trips(run):
    inst = unbalanced_instance()
    res = run(inst, seed=1, threshold=0)  # T = 0: start in mode 1 although there are few trips
    rep = assert_complete(res, inst)
    assert rep.empty_km > 0
    modes = [r["mode"] for r in res.raw["rounds"]]
    assert modes[0] == 1 and modes[-1] == 2  # mode 1 finds nothing, mode 2 finishes
    assert res.raw["rounds"][0]["pool"] == 0


@pytest.mark.parametrize("seed", range(3))
def test_generated_timetables_with_the_reference_enumerator(seed):
    inst = generate_sized(14, 4, seed=seed)
    for run in (run_greedy, run_dnc):
        res = run(inst, seed=seed, threshold=5, enumerate_fn=reference_enumerate)
        assert_complete(res, inst)
        served = sum(r["serviced"] for r in res.raw["rounds"])
        assert served == inst.timetable.n_trips


def test_threshold_switches_to_mode_2():
    inst = generate_sized(30, 5, seed=4)
    res = run_greedy(inst, threshold=1000)  # fewer than 1000 trips: mode 2 from the start
    assert_complete(res, inst)
    assert all(r["mode"] == 2 for r in res.raw["rounds"])
    res = run_greedy(inst, threshold=0)
    assert res.raw["rounds"][0]["mode"] == 1


def test_same_seed_same_plan():
    inst = generate_sized(40, 5, seed=2)
    for run, kw in ((run_greedy, {}), (run_dnc, {"k": 5, "subgraph_solver": "random", "solver_options": {"shots": 300}})):
        a = run(inst, seed=3, **kw)
        b = run(inst, seed=3, **kw)
        assert a.plan == b.plan
        assert_complete(a, inst)


def test_stall_fallback_takes_nonpositive_cycles():
    inst = unbalanced_instance()

    def nothing(pool, r):  # an MWIS that never picks anything
        return np.zeros(0, dtype=np.int64), {}

    plan, rounds = outer_loop(inst, nothing, threshold=0)
    rep = validate(plan, inst.timetable, inst.params)
    assert rep.complete
    assert all(r["fallback"] == "greedy" for r in rounds if r["pool"])


def test_mode2_budget_halves_the_batch():
    inst = generate_sized(24, 5, seed=1)
    res = run_greedy(inst, threshold=1000, max_cycles=40)
    assert_complete(res, inst)
    hits = [h for r in res.raw["rounds"] for h in r["budget_hits"]]
    assert hits and all(h["found"] > 40 for h in hits)
    assert any(r["batch"] < r["unserviced"] for r in res.raw["rounds"])
    # with batches this small a trip gets stranded and the tail is finished by
    # set partitioning with backtracking (this instance and budget exercise that path)
    tail = [r for r in res.raw["rounds"] if r.get("fallback") == "partitioning"]
    assert tail and tail[0]["backtracked"] >= 1


def test_partitioning_stopped_by_the_time_limit_hands_the_rest_to_colgen(monkeypatch):
    """With a time limit the tail's partitioning MIP is bounded; stopped without a cover, colgen completes the plan."""
    import rsbench.solvers.ilp as ilp
    from rsbench.solvers.result import Result, Status

    real, limits = ilp.solve_pool, []

    def stopped(pool, kind="packing", **kw):
        if kind != "partitioning":
            return real(pool, kind=kind, **kw)
        limits.append(kw.get("time_limit"))  # as HiGHS ends at its limit before any cover
        return Result("ilp-highs", Status.ERROR, termination="time limit without a solution",
                      raw={"selected": np.zeros(0, dtype=np.int64), "native_status": "kTimeLimit"})

    monkeypatch.setattr(ilp, "solve_pool", stopped)
    inst = generate_sized(24, 5, seed=1)
    res = run_greedy(inst, threshold=1000, max_cycles=40, time_limit=120)
    assert_complete(res, inst)
    tail = [r for r in res.raw["rounds"] if r.get("fallback") == "partitioning"]
    assert tail and tail[0]["completion"].startswith("colgen") and tail[0]["partition_status"] == "limit"
    assert tail[0]["backtracked"] >= 1  # colgen proved the first tail had no exact cover: a cycle was released
    assert limits and all(lim is not None and 0 < lim <= 120 + 60 for lim in limits)
    # without a time limit the MIP is not bounded and is the one that completes the plan
    monkeypatch.setattr(ilp, "solve_pool", real)
    free = run_greedy(inst, threshold=1000, max_cycles=40)
    tail = [r for r in free.raw["rounds"] if r.get("fallback") == "partitioning"]
    assert tail and "completion" not in tail[0] and tail[0]["partition_status"] == "optimal"


def test_unserviceable_trips_are_named_before_any_work():
    net = hub_network(5)
    # "long" alone is longer than l_max; "ok" there and back fits
    trips = [Trip("long", "MUC", "HAM", 700, 1040, 775), Trip("ok", "HAM", "BER", 300, 405, 284)]
    inst = Instance("bad", Timetable.from_trips(net, trips, days=2), Params(l_max_km=700))
    with pytest.raises(InstanceError, match="1 trip.*'?long'?"):
        run_greedy(inst)


def test_bad_options():
    inst = unbalanced_instance()
    with pytest.raises(ValueError, match="threshold"):
        run_greedy(inst, threshold=-1)
    with pytest.raises(ValueError, match="k: expected"):
        run_dnc(inst, k=0)
    with pytest.raises(ValueError, match="max_cycles"):
        run_greedy(inst, max_cycles=0)
    with pytest.raises(ValueError, match="time_limit"):
        run_ilp_highs(inst, time_limit=-3)


def test_a_run_time_limit_still_ends_with_a_complete_plan():
    """After the run-level limit the rounds finish by greedy: status limit, every trip serviced."""
    from rsbench.solvers.api import solve

    inst = generate_sized(30, 5, seed=0)
    for method, opts in (("greedy", {}), ("dnc", {"k": 5}), ("ilp-highs", {})):
        res = solve(inst, method, seed=1, time_limit=1e-6, **opts)
        assert res.status.value == "limit", (method, res.termination)
        assert res.metrics["valid"] and res.metrics["complete"], method
        assert "time limit" in res.termination and res.raw["rounds"][0].get("after_limit")
        free = solve(inst, method, seed=1, **opts)
        assert free.status.value == "feasible" and not any(r.get("after_limit") for r in free.raw["rounds"])


def test_after_the_grace_trips_run_alone_and_the_plan_stays_complete(monkeypatch):
    """Past the limit and its grace, trips that can run alone take single-trip cycles; the rest need partners."""
    from rsbench.formulations.validate import validate
    from rsbench.solvers import pipeline
    from rsbench.solvers.api import solve
    from tests.oracles.dfs import dfs_enumerate

    monkeypatch.setattr(pipeline, "after_limit_grace", lambda _limit: 1e-9)
    inst = generate_sized(60, 5, seed=0)
    res = solve(inst, "greedy", seed=1, time_limit=1e-6)
    assert res.status.value == "limit" and res.metrics["valid"] and res.metrics["complete"], res.termination
    single = [r for r in res.raw["rounds"] if r.get("fallback") == "single trips"]
    assert len(single) == 1 and single[0]["cycles"] > 0 and "single-trip cycles" in res.termination

    # _alone_cycles against the DFS oracle: a trip runs alone iff the oracle finds a cycle of it alone
    tt = inst.timetable
    alone, needy = pipeline._alone_cycles(inst, np.arange(tt.n_trips), None)
    assert len(alone) + len(needy) == tt.n_trips
    for t in range(tt.n_trips):
        oracle = dfs_enumerate(tt.subset(np.array([t])), inst.params, mode=2)
        assert (t in alone) == bool(oracle), t
        if t in alone:  # and its cycle services exactly that trip, by the one validator
            sub = tt.subset(np.array([t]))
            assert validate(type(res.plan)((alone[t],)), sub, inst.params).complete, t


def test_a_pool_restricted_to_unserviced_trips_equals_their_own_enumeration():
    """_restrict (the priced pool's rounds) keeps exactly the cycles of the unserviced trips."""
    from rsbench.formulations.enumerate import enumerate_cycles
    from rsbench.solvers.pipeline import _restrict

    inst = generate_sized(24, 4, seed=2)
    tt = inst.timetable
    full = enumerate_cycles(tt, inst.params, 2)
    rng = np.random.default_rng(0)
    for _ in range(3):
        rest = np.sort(rng.choice(tt.n_trips, size=15, replace=False))
        sub = _restrict(full, tt, rest)
        own = enumerate_cycles(tt.subset(rest), inst.params, 2)
        assert sorted(sub.key(i) for i in range(len(sub))) == sorted(own.key(i) for i in range(len(own)))
        assert np.array_equal(np.sort(sub.empty_km), np.sort(own.empty_km))


def test_pool_priced_runs_the_rounds_on_the_priced_cycles(monkeypatch):
    """pool='priced': rounds take the given pool's cycles, then mode-2 enumeration finishes."""
    from rsbench.formulations.enumerate import enumerate_cycles
    from rsbench.solvers import pipeline

    inst = generate_sized(30, 5, seed=0)
    full = enumerate_cycles(inst.timetable, inst.params, 2)
    few = full.select(np.arange(0, len(full), 50))  # a thin pool: enumeration has to finish the plan
    monkeypatch.setattr(pipeline, "_priced_pool", lambda *a, **k: few)
    from rsbench.solvers.api import solve

    res = solve(inst, "greedy", seed=0, pool="priced")  # judged by the one validator
    assert res.metrics["valid"] and res.metrics["complete"]
    rounds = res.raw["rounds"]
    assert rounds[0]["source"] == "priced" and rounds[0]["priced_cycles"] == len(few)
    assert any(r.get("source") != "priced" for r in rounds)  # the completion by enumeration
    with pytest.raises(ValueError, match="pool: expected one of enumerate, priced"):
        run_greedy(inst, pool="bogus")
