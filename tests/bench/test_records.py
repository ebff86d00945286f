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


# ---------------------------------------------------------------- records that do not follow the schema
#: a field and a wrong value for it, each a line a resumed sweep and a report must skip, naming the line
WRONG = [
    ("options", "x"), ("options", [1, 2]), ("options", {"k": "twenty"}), ("options", {"k": True}),
    ("options", {"subgraph_solver": 3}), ("instance", "paper-190"), ("instance", {}),
    ("instance", {"preset": {"nested": 1}}), ("seed", -1), ("seed", 10**30), ("seed", 1.5), ("seed", "0"),
    ("method", ""), ("method", 7), ("status", None), ("status", 5), ("wall_seconds", "fast"),
    ("wall_seconds", 1e999), ("empty_km", 10**30), ("trains", 2.5), ("cycles", "many"), ("gap", -1e999),
    ("instance_info", "x"), ("instance_info", {"trips": "190"}), ("instance_info", {"name": ["a"]}),
    ("extra", []), ("extra", {"enumerate_seconds": "2"}), ("extra", {"nested": {"a": 1}}), ("versions", 1), ("versions", {"numpy": 2.1}),
    ("machine", {"cpu": {"a": 1}}), ("commit", 12), ("started_at", 3), ("schema", True), ("schema", 1.0),
    ("key", 5),
]


@pytest.mark.parametrize("field, value", WRONG)
def test_a_record_of_the_wrong_type_is_refused(field, value):
    d = json.loads(_record().to_json())
    d[field] = value
    with pytest.raises(RecordError, match=field.split(".")[0] if field not in ("schema", "key") else field):
        Record.from_json(json.dumps(d))


def _bad_lines() -> list[str]:
    good = json.loads(_record().to_json())
    lines = []
    for field, value in WRONG:
        d = dict(good)
        d[field] = value
        lines.append(json.dumps(d))
    digits = json.dumps(good).replace('"seed": 4', '"seed": ' + "9" * 5000)
    nested = json.dumps(good).replace('"extra": {"rounds": 3}', '"extra": ' + "[" * 50_000 + "]" * 50_000)
    surrogate = json.dumps(good).replace('"greedy"', '"gr\\ud800edy"').replace('"dnc"', '"d\\udfffnc"')
    return lines + [digits, nested, surrogate, "[1, 2]", "null", '"text"', "\ufeff{}", "{" * 100_000]


def test_every_bad_line_is_skipped_with_its_number_on_resume_and_in_the_report(tmp_path):
    """The sweep's reader and the report skip each bad line, name its number, and keep every good record."""
    from rsbench.records import read_records
    from rsbench.report import build_report

    pytest.importorskip("matplotlib")
    bad = _bad_lines()
    recs = []
    for s in range(3):
        spec = RunSpec(instance={"preset": "paper-190", "seed": 0}, method="greedy", seed=s)
        recs.append(Record(spec=spec, status="feasible", wall_seconds=1.0, empty_km=800 + s, trains=30,
                           instance_info={"name": "paper-190", "trips": 190}).provenance().to_json())
    lines = [recs[0], *bad[: len(bad) // 2], recs[1], *bad[len(bad) // 2:], recs[2]]
    path = tmp_path / "r.jsonl"
    path.write_text("\n".join(lines) + "\n")
    read, problems = read_records(path)
    assert sorted(r.spec.seed for r in read) == [0, 1, 2]
    expected = [i + 1 for i, line in enumerate(lines) if line not in recs]
    assert [p.line for p in problems] == expected
    readme = build_report(path, tmp_path / "rep").read_text()
    for no in expected:
        assert f"- line {no}: " in readme
    assert "3 runs" in readme
