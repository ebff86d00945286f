"""A new method and a new instance source each take one module plus one registry line."""

from __future__ import annotations

from dataclasses import dataclass

from rsbench.formulations.plan import Cycle, Plan
from rsbench.instances.model import Instance, Network, Timetable, Trip
from rsbench.solvers import registry
from rsbench.solvers.options import Options, make_options
from rsbench.solvers.result import Result, Status


# ---- the "module" of a toy instance source: N round trips HAM -> BER -> HAM, one per morning
def expand_toy(entry: dict, where: str, base) -> list[dict]:
    from rsbench.sources import ints

    return [{"toy": n} for n in ints(entry["toy"], f"{where}.toy", 1, 5)]


def build_toy(spec: dict) -> Instance:
    net = Network(codes=("HAM", "BER"), km=[[0, 290], [290, 0]], minutes=[[0, 110], [110, 0]])
    trips = []
    for i in range(spec["toy"]):
        trips += [Trip(f"o{i}", "HAM", "BER", 300 + 20 * i, 410 + 20 * i, 290),
                  Trip(f"b{i}", "BER", "HAM", 700 + 20 * i, 810 + 20 * i, 290)]
    return Instance(f"toy-{spec['toy']}", Timetable.from_trips(net, trips, days=1))


# ---- the "module" of a toy method: pair each outbound trip with its return
@dataclass(frozen=True)
class PairOptions(Options):
    maintenance_first: bool = True


def run_pairs(instance, *, seed: int = 0, options: PairOptions | None = None, **overrides) -> Result:
    opts = make_options(PairOptions, options, overrides)
    stop = 0 if opts.maintenance_first else 2
    n = instance.timetable.n_trips // 2
    plan = Plan(tuple(Cycle("HAM", (f"o{i}", f"b{i}"), stop) for i in range(n)))
    return Result("pairs", Status.FEASIBLE, plan=plan, objective=0.0)


def test_toy_method_and_source_sweep_end_to_end(tmp_path, monkeypatch):
    from rsbench import sources
    from rsbench.sweep import parse_config, read_records, run_sweep

    monkeypatch.setitem(registry.METHODS, "pairs",
                        registry.SolverSpec("pairs", run_pairs, "pair trips", options=PairOptions))
    monkeypatch.setitem(sources.SOURCES, "toy", sources.SourceSpec(("toy",), expand_toy, build_toy))
    cfg = parse_config({"runs": [{"instances": [{"toy": [1, 3]}], "methods": ["pairs", "greedy"],
                                  "grid": {"maintenance_first": [True, False]}}]})
    # the grid key is an option of pairs only: greedy runs once per instance
    assert sorted((r.method, r.instance["toy"], r.option("maintenance_first")) for r in cfg.runs) == [
        ("greedy", 1, None), ("greedy", 3, None),
        ("pairs", 1, False), ("pairs", 1, True), ("pairs", 3, False), ("pairs", 3, True)]
    out = tmp_path / "r.jsonl"
    summary = run_sweep(cfg, out, progress=False)
    assert (summary.ran, summary.errors) == (6, 0)
    recs = {(r.spec.method, r.spec.instance["toy"], r.spec.option("maintenance_first")): r for r in read_records(out)[0]}
    for n in (1, 3):
        for first in (True, False):
            r = recs[("pairs", n, first)]
            # judged by the validator: maintenance at HAM at the start (stop 0) or the end (stop 2) of the day
            assert (r.status, r.valid, r.complete, r.trains, r.empty_km) == ("feasible", True, True, n, 0)
            assert r.instance_info["name"] == f"toy-{n}"
        assert recs[("greedy", n, None)].valid
    assert {r.label for r in read_records(out)[0]} == {"pairs", "greedy"}
