"""The hybrid report's table: reference bound, gaps, priced-pool figures, failed runs."""

from rsbench.hybrid_report import hybrid_table, main
from rsbench.records import Record, RunSpec


def _rec(method, status="feasible", empty_km=None, bound=None, seed=0, message="", extra=None, **options):
    ok = empty_km is not None
    return Record(RunSpec({"preset": "paper-190", "seed": 0}, method, seed, options), status, wall_seconds=12.0,
                  empty_km=empty_km, trains=40 if ok else None, valid=ok or None, complete=ok or None,
                  bound=bound, message=message, instance_info={"name": "paper-190"}, extra=extra or {})


def test_gaps_are_to_the_reference_bound_and_failures_keep_their_message(tmp_path):
    recs = [
        _rec("colgen", "optimal", 6927, 6927),
        _rec("dnc", empty_km=7619, pool="priced", subgraph_solver="sa", k=20,
             extra={"total_priced_cycles": 5012, "total_pricing_seconds": 31.0}),
        _rec("greedy", "error", message="MemoryError: pool too large"),
    ]
    text = hybrid_table(recs)
    assert "proven optimum 6,927 km, bound 6,927 km" in text
    assert "| dnc | priced | sa | 20 | 0 | feasible | 7,619 | 40 | 9.08 % | 12 | 5,012 | 31 |" in text
    assert "| greedy | enumerate | - | - | 0 | error: MemoryError: pool too large | - | - | - |" in text

    path = tmp_path / "results.jsonl"
    path.write_text("".join(r.to_json() + "\n" for r in recs))
    assert main([str(path)]) == 0
    assert (tmp_path / "results.md").read_text().count("| dnc | priced |") == 1
    assert main([str(tmp_path / "missing.jsonl")]) == 2


def test_a_killed_run_is_listed_under_its_instance():
    killed = Record(RunSpec({"preset": "paper-190", "seed": 0}, "ilp-highs", 0, {"pool": "priced"}), "limit",
                    wall_seconds=900.0, message="did not finish within the run timeout of 900 s (killed)")
    text = hybrid_table([_rec("colgen", "optimal", 6927, 6927), killed])
    assert text.count("### ") == 1 and "| ilp-highs | priced |" in text
