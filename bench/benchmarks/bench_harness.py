"""Harness overheads: appending fsync-ed records, and building a report.

``pytest --benchmark-only bench/benchmarks/bench_harness.py``. The sweep's own cost per
run (one encoded line, one ``os.write``, one ``fsync``) should be negligible
beside any solver run; ``extra_info`` gives the seconds per record.
"""

from __future__ import annotations

from rsbench.records import Record, RunSpec
from rsbench.report import build_report
from rsbench.sweep import ResultsFile, read_records

N_RECORDS = 200


def _records(n: int) -> list[Record]:
    out = []
    for i in range(n):
        spec = RunSpec(instance={"preset": "paper-190", "seed": 0}, method="dnc", subgraph_solver="exact-clique",
                       k=5 + 5 * (i % 8), seed=i)
        out.append(Record(spec=spec, status="feasible", wall_seconds=1.0, empty_km=20000 - 30 * (i % 8) + i % 13,
                          trains=44 + i % 3, full_km=60000, weight=100000).provenance())
    return out


def test_append_records(benchmark, tmp_path):
    recs = _records(N_RECORDS)
    counter = iter(range(10**6))

    def write():
        path = tmp_path / f"r{next(counter)}.jsonl"
        with ResultsFile(path) as rf:
            for r in recs:
                rf.append(r)
        return path

    path = benchmark.pedantic(write, rounds=3, iterations=1)
    assert len(read_records(path)[0]) == N_RECORDS
    benchmark.extra_info["records"] = N_RECORDS
    benchmark.extra_info["seconds_per_record"] = benchmark.stats.stats.mean / N_RECORDS


def test_read_records(benchmark, tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_text("".join(r.to_json() + "\n" for r in _records(N_RECORDS)))
    recs, problems = benchmark.pedantic(read_records, args=(path,), rounds=3, iterations=1)
    assert len(recs) == N_RECORDS and not problems
    benchmark.extra_info["seconds_per_record"] = benchmark.stats.stats.mean / N_RECORDS


def test_build_report(benchmark, tmp_path):
    path = tmp_path / "r.jsonl"
    path.write_text("".join(r.to_json() + "\n" for r in _records(N_RECORDS)))
    readme = benchmark.pedantic(build_report, args=(path, tmp_path / "rep"), kwargs={"command": "bench"},
                                rounds=1, iterations=1)
    assert (tmp_path / "rep" / "fig3_empty_km_vs_k.png").exists() and readme.exists()
    benchmark.extra_info["records"] = N_RECORDS
