"""The record schema: round trips, stable keys, field checks."""

from __future__ import annotations

import json

import pytest

from rsbench.records import Record, RecordError, RunSpec, run_key


def _record(**over) -> Record:
    spec = RunSpec(instance={"preset": "paper-190", "seed": 0}, method="dnc", seed=4,
                   options={"subgraph_solver": "exact-clique", "select": "full-trips", "k": 20, "threshold": 40})
    fields = dict(status="feasible", wall_seconds=1.5, empty_km=812, full_km=60000, trains=30, weight=119188,
                  complete=True, valid=True, objective=812.0, bound=790.5, gap=0.0264, cpu_seconds=1.4,
                  qpu_seconds=0.0, instance_info={"name": "paper-190", "trips": 190}, extra={"rounds": 3},
                  started_at="2026-12-14T03:00:00Z")
    fields.update(over)
    return Record(spec=spec, **fields).provenance()


def test_round_trip_is_identity():
    rec = _record()
    line = rec.to_json()
    assert "\n" not in line
    back = Record.from_json(line)
    assert back == rec
    assert back.to_json() == line
    d = json.loads(line)
    for name in ("instance", "method", "options", "seed", "status", "empty_km", "trains",
                 "full_km", "weight", "bound", "gap", "wall_seconds", "cpu_seconds", "qpu_seconds", "versions",
                 "machine", "commit", "started_at", "key"):
        assert name in d, name
    assert d["versions"]["numpy"] != "absent"
    assert set(d["machine"]) >= {"cpu", "cores", "memory_gb", "hostname_sha256"}


def test_key_depends_on_parameters_only():
    a = _record().spec
    b = RunSpec.from_dict(json.loads(json.dumps(a.to_dict())))
    assert a.key == b.key == run_key(a.to_dict())
    assert RunSpec(instance=a.instance, method="dnc", seed=4,
                   options={"subgraph_solver": "exact-clique", "select": "full-trips", "k": 19,
                            "threshold": 40}).key != a.key
    assert _record(empty_km=1).key == _record().key  # outcome is not part of the key


def test_tampered_key_and_bad_fields_are_refused():
    d = _record().to_dict()
    with pytest.raises(RecordError, match="record.key"):
        Record.from_dict({**d, "key": "0" * 16})
    with pytest.raises(RecordError, match="record.trains"):
        Record.from_dict({**d, "trains": "thirty"})
    with pytest.raises(RecordError, match="unknown field"):
        Record.from_dict({**d, "colour": 1})
    with pytest.raises(RecordError, match="schema"):
        Record.from_dict({**d, "schema": 99})
    with pytest.raises(RecordError, match="not JSON"):
        Record.from_json('{"schema": 1, "ke')
    with pytest.raises(RecordError, match="run.options"):
        RunSpec(instance={"preset": "x"}, method="dnc", options="k=3")
    with pytest.raises(RecordError, match="plain JSON"):
        RunSpec(instance={"preset": "x"}, method="dnc", options={"x": float("nan")})


def test_file_instance_key_survives_a_move():
    a = RunSpec(instance={"file": "/old/place/x.json", "sha256": "ab" * 32}, method="greedy")
    b = RunSpec(instance={"file": "/new/tree/x.json", "sha256": "ab" * 32}, method="greedy")
    c = RunSpec(instance={"file": "/new/tree/x.json", "sha256": "cd" * 32}, method="greedy")
    assert a.key == b.key != c.key


def test_schema_1_records_read_as_schema_2_with_the_dnc_fields_in_options():
    """Results files written before options held every method option stay readable and resumable."""
    new = _record()
    old = new.to_dict()
    opts = dict(old["options"])
    old.update(schema=1, key="0123456789abcdef", subgraph_solver=opts.pop("subgraph_solver"),
               select=opts.pop("select"), k=opts.pop("k"), options=opts)
    back = Record.from_dict(old)
    assert back.spec == new.spec and back.key == new.key
    plain = {**old, "subgraph_solver": None, "select": None, "k": None, "method": "greedy"}
    assert Record.from_dict(plain).spec.options == {"threshold": 40}
