"""The instance library (``instances/library/``, :mod:`rsbench.library`, ``rsbench library``).

The committed library must pass its own check; a copy with one thing broken
(a plan, a bound, a status, a sha256, the manifest) must fail it, naming
the entry and the field. Real-data entries skip with the reason when
``../shared/data`` is absent.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from rsbench.cli import main
from rsbench.library import (
    LibraryError,
    check_library,
    library_dir,
    library_table,
    load_library,
    readme_table,
    solve_command,
)

ROOT = Path(__file__).resolve().parents[2]
LIB = library_dir()
DATA = ROOT / ".." / "shared" / "data"
HAVE_DATA = (DATA / "gtfs" / "db-fv-2019" / "stop_times.txt").is_file()
#: the entry that the build tests turn into a generated one (small, so generating it is quick)
GEN = "sized-50x5-s0"


@pytest.fixture(scope="module")
def lib():
    return load_library()


def copy_library(tmp_path: Path, names: list[str] | None = None) -> Path:
    """A checkout-shaped copy ``tmp/instances/library`` of the committed files of ``names`` (default: all).

    As in a fresh clone: generated instances are not there, nor is ../shared/data beside it.
    """
    src = json.loads((LIB / "index.json").read_text())
    keep = [e for e in src["instances"] if names is None or e["name"] in names]
    dst = tmp_path / "instances" / "library"
    dst.mkdir(parents=True)
    for e in keep:
        keys = ("file", "plan", "record") if e["stored"] == "committed" else ("plan", "record")
        for key in keys if e.get("requires") is None else ():  # a real-data entry's plan is generated too
            if e.get(key):
                shutil.copy(LIB / e[key], dst / e[key])
    (dst / "index.json").write_text(json.dumps({**src, "instances": keep}, indent=1))
    return dst


def as_generated(dst: Path, name: str) -> None:
    """Turn a committed entry of a copy into a generated one that is not built (its file removed)."""
    edit_entry(dst, name, stored="generated")
    (dst / f"{name}.json").unlink()


def edit_entry(dst: Path, name: str, **fields) -> None:
    obj = json.loads((dst / "index.json").read_text())
    for e in obj["instances"]:
        if e["name"] == name:
            e.update(fields)
    (dst / "index.json").write_text(json.dumps(obj, indent=1))


def run(capsys, *argv) -> tuple[int, str, str]:
    rc = main(list(argv))
    out = capsys.readouterr()
    return rc, out.out, out.err


# ---------------------------------------------------------------- the committed library
def test_manifest_covers_the_brief(lib):
    """paper-190 seeds 0-4, a size ladder and the real DB 2019 instances, each with plan, bound and command."""
    names = {e.name for e in lib.entries}
    assert {f"paper-190-s{s}" for s in range(5)} <= names
    ladder = sorted(e.trips for e in lib.entries if e.group == "ladder")
    assert ladder[0] <= 50 and ladder[-1] >= 800 and len(ladder) >= 5
    assert {"db-2019-5hub-1d", "db-2019-5hub-2d"} <= names
    for e in lib.entries:
        assert (LIB / e.plan).is_file() or e.plan_generated, e.name  # a real-data plan is built, not committed
        assert e.command == solve_command(e)
        if e.stored == "committed":
            assert (LIB / e.file).is_file(), e.name


def test_committed_library_passes(tmp_path):
    """As cloned, every entry but the real-data ones checks ok without ../shared/data (generated ones are generated)."""
    lib = load_library(copy_library(tmp_path))
    outcomes = check_library(lib)
    by = {o.name: o for o in outcomes}
    for e in lib.entries:
        o = by[e.name]
        if e.requires is not None:
            assert o.status == "skip", o.line()
            assert f"needs {tmp_path.parent}/shared/data/gtfs/db-fv-2019 (absent)" in o.line()
        else:
            assert o.status == "ok", o.line()
            assert f"plan valid and complete, {e.best_known:,} empty km" in o.line()


@pytest.mark.realdata
@pytest.mark.skipif(not HAVE_DATA, reason=f"real DB 2019 feed not found under {DATA} (../shared/data is optional)")
def test_real_data_entries_pass(tmp_path):
    """With the feed, the DB entries are imported by their source command (byte for byte) and check ok."""
    lib = load_library(copy_library(tmp_path, [e.name for e in load_library().entries if e.requires is not None]))
    for o in check_library(lib, data_dir=DATA):
        assert o.status == "skip", o.line()  # the instance checks out; its plan is built only by `library build`
        assert o.line().startswith(f"skip {o.name}: generated, sha256 ok; plan not built") and not o.problems


def test_readme_table_is_generated(lib):
    """The README's table is exactly :func:`library_table` of the manifest (regenerate: rsbench library table)."""
    assert readme_table((ROOT / "README.md").read_text()) == library_table(lib)


def test_generated_files_are_ignored_by_git(lib):
    """Generated instances never get committed by accident; committed ones are not ignored."""
    import subprocess

    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    for e in lib.entries:
        rc = subprocess.run(["git", "check-ignore", "-q", f"instances/library/{e.file}"], cwd=ROOT).returncode
        assert (rc == 0) == (e.stored == "generated"), e.name
        for f in (e.plan, e.record):  # a real-data entry's plan carries the data's trip ids: never committed
            rc = subprocess.run(["git", "check-ignore", "-q", f"instances/library/{f}"], cwd=ROOT).returncode
            assert (rc == 0) == e.plan_generated, (e.name, f)


def test_cli_check_one_entry(capsys):
    rc, out, _ = run(capsys, "library", "check", "--instance", "sized-50x5-s0")
    assert rc == 0
    assert out.startswith("ok   sized-50x5-s0: run record agrees; sha256 ok; plan valid and complete, "
                          "4,107 empty km, 14 trains; bound 4,107, optimal; 156 mode-1 cycles\n")
    assert "1 ok, 0 failed, 0 skipped" in out


# ---------------------------------------------------------------- a broken copy fails, naming the entry
def test_tampered_plan_fails(tmp_path, capsys):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    plan = json.loads((dst / "sized-50x5-s0.plan.json").read_text())
    plan["cycles"] = plan["cycles"][1:]
    (dst / "sized-50x5-s0.plan.json").write_text(json.dumps(plan))
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 1
    assert out.startswith("FAIL sized-50x5-s0: ") and "; sized-50x5-s0.plan.json: incomplete plan" in out
    assert "sized-50x5-s0.plan.record.json: plan_sha256" in out


def test_plan_with_an_illegal_leg_fails(tmp_path, capsys):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    plan = json.loads((dst / "sized-50x5-s0.plan.json").read_text())
    legs = plan["cycles"][0]["legs"]
    plan["cycles"][0]["legs"] = [legs[-1]] + legs[:-1]  # rotated: breaks the chaining or the times
    (dst / "sized-50x5-s0.plan.json").write_text(json.dumps(plan))
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 1 and "sized-50x5-s0.plan.json: invalid plan" in out and "cycle 0" in out


def test_bound_above_plan_fails(tmp_path, capsys):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    edit_entry(dst, "sized-50x5-s0", bound=4108, status="open")
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 1
    assert "FAIL sized-50x5-s0: bound 4,108 > best_known 4,107" in out


def test_status_must_match_bound(tmp_path, capsys):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    edit_entry(dst, "sized-50x5-s0", status="open")
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 1 and "status 'open' with bound 4,107 and best_known 4,107" in out


def test_best_known_must_be_the_plans(tmp_path, capsys):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    edit_entry(dst, "sized-50x5-s0", best_known=4000, bound=4000)
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 1 and "sized-50x5-s0.plan.json: 4,107 empty km, best_known says 4,000" in out


def test_wrong_sha256_fails(tmp_path, capsys):
    dst = copy_library(tmp_path, ["paper-190-s0", GEN])
    edit_entry(dst, "paper-190-s0", sha256="0" * 64)
    as_generated(dst, GEN)
    edit_entry(dst, GEN, sha256="f" * 64)
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 1
    assert "FAIL paper-190-s0: paper-190-s0.json: sha256 " in out and f"expected {'0' * 64} (field sha256)" in out
    # a generated instance that is not built is generated, and its sha256 compared
    assert f"FAIL {GEN}: {GEN}: sha256: generated " in out and f"expected {'f' * 64}" in out
    assert "0 ok, 2 failed" in out


def test_generated_entry_is_generated_and_checked(tmp_path, capsys):
    dst = copy_library(tmp_path, [GEN])
    as_generated(dst, GEN)
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 0 and f"ok   {GEN}: run record agrees; generated, sha256 ok; plan valid and complete" in out
    assert not (dst / f"{GEN}.json").exists()  # generated into a temporary folder, not into the library


def test_command_must_match_fields(tmp_path, capsys):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    edit_entry(dst, "sized-50x5-s0", options={"gap": 0.01, "time_limit": 600.0})
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 1 and "command: " in out and "--option gap=0.01" in out


def test_real_data_entry_skips_with_reason(tmp_path, capsys):
    dst = copy_library(tmp_path, ["db-2019-5hub-1d"])
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 0
    assert out.startswith("skip db-2019-5hub-1d: ")
    assert f"needs {tmp_path.parent}/shared/data/gtfs/db-fv-2019 (absent)" in out
    assert "0 ok, 0 failed, 1 skipped" in out


# ---------------------------------------------------------------- bad manifests and usage: exit 2
@pytest.mark.parametrize(
    "edit, message",
    [
        ({"bound": "4107"}, "instances[0].bound: expected a whole number, got '4107'"),
        ({"bound": True}, "instances[0].bound: expected a whole number, got True"),
        ({"status": "proven"}, "instances[0].status: expected one of optimal, open, got 'proven'"),
        ({"sha256": "abc"}, "instances[0].sha256: expected 64 lowercase hex digits"),
        ({"plan": "../x.plan.json"}, "instances[0].plan: expected a file name inside the library folder"),
        ({"colour": 1}, "instances[0].colour: unknown field"),
    ],
)
def test_bad_manifest_names_file_and_field(tmp_path, capsys, edit, message):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    edit_entry(dst, "sized-50x5-s0", **edit)
    rc, _, err = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 2
    assert str(dst / "index.json") in err and message in err


def test_missing_field_and_malformed_json(tmp_path, capsys):
    dst = copy_library(tmp_path, ["sized-50x5-s0"])
    obj = json.loads((dst / "index.json").read_text())
    del obj["instances"][0]["trains"]
    (dst / "index.json").write_text(json.dumps(obj))
    with pytest.raises(LibraryError, match=r"instances\[0\]\.trains: missing"):
        load_library(dst)
    (dst / "index.json").write_text('{"format": "rsbench-library", "version": 1, "instances": [')
    rc, _, err = run(capsys, "library", "check", "--library", str(dst))
    assert rc == 2 and "index.json" in err


def test_unknown_instance_is_bad_usage(capsys):
    rc, _, err = run(capsys, "library", "check", "--instance", "no-such")
    assert rc == 2 and "no instance 'no-such'; expected one of paper-190-s0" in err


def test_build_needs_names(capsys):
    rc, _, err = run(capsys, "library", "build")
    assert rc == 2 and "expected instance names or --all" in err


# ---------------------------------------------------------------- build
def test_build_generates_with_the_recorded_sha256(tmp_path, capsys):
    dst = copy_library(tmp_path, [GEN, "paper-190-s0"])
    as_generated(dst, GEN)
    rc, out, _ = run(capsys, "library", "build", GEN, "paper-190-s0", "--library", str(dst))
    assert rc == 0 and out.count("as recorded") == 2
    # the committed files are byte-identical to what their source commands make
    for name in (GEN, "paper-190-s0"):
        assert (dst / f"{name}.json").read_bytes() == (LIB / f"{name}.json").read_bytes()
    line = check_library(load_library(dst), [GEN])[0].line()
    assert line.startswith(f"ok   {GEN}: ") and "; sha256 ok; plan valid and complete" in line


def test_build_refuses_a_different_file_and_leaves_nothing(tmp_path, capsys):
    dst = copy_library(tmp_path, [GEN])
    as_generated(dst, GEN)
    edit_entry(dst, GEN, sha256="a" * 64)
    rc, _, err = run(capsys, "library", "build", GEN, "--library", str(dst))
    assert rc == 1 and f"{GEN}: sha256: generated " in err and f"expected {'a' * 64}" in err
    assert sorted(p.name for p in dst.iterdir()) == ["index.json", f"{GEN}.plan.json", f"{GEN}.plan.record.json"]


def test_source_must_be_a_generator_command(tmp_path, capsys):
    dst = copy_library(tmp_path, [GEN])
    edit_entry(dst, GEN, source=f"rsbench sweep x.toml --out instances/library/{GEN}.json")
    rc, _, err = run(capsys, "library", "build", GEN, "--library", str(dst))
    assert rc == 1 and "source: expected 'rsbench generate | import-gtfs ...'" in err


# ---------------------------------------------------------------- --resolve
def test_resolve_reproves_the_bound(capsys):
    """Re-running colgen on the 50-trip rung re-proves its optimum (a few seconds)."""
    rc, out, _ = run(capsys, "library", "check", "--instance", "sized-50x5-s0", "--resolve", "--time-limit", "120")
    assert rc == 0 and "re-proved bound 4,107" in out


@pytest.mark.slow
def test_resolve_paper_190(capsys):
    rc, out, _ = run(capsys, "library", "check", "--instance", "paper-190-s0", "--instance", "paper-190-s1",
                     "--resolve", "--time-limit", "300")
    assert rc == 0 and out.count("re-proved bound") == 2


def test_build_makes_a_real_data_entrys_plan_by_its_command(tmp_path, capsys):
    """A plan derived from data is not committed: build runs the entry's command, then check judges it."""
    name = "sized-50x5-s0"  # stands in for a real-data entry: its plan is made the same way, in 0.5 s
    dst = copy_library(tmp_path, [name])
    for f in (f"{name}.plan.json", f"{name}.plan.record.json"):
        (dst / f).unlink()
    edit_entry(dst, name, requires="gtfs/db-fv-2019")
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst), "--data", str(tmp_path))
    assert rc == 0 and out.startswith(f"skip {name}: sha256 ok; plan not built")
    (tmp_path / "gtfs" / "db-fv-2019").mkdir(parents=True)  # the 'data' the entry requires
    rc, out, _ = run(capsys, "library", "build", name, "--library", str(dst), "--data", str(tmp_path))
    assert rc == 0 and f"by: rsbench solve instances/library/{name}.json --method colgen" in out
    rc, out, _ = run(capsys, "library", "check", "--library", str(dst), "--data", str(tmp_path))
    assert rc == 0 and f"ok   {name}: run record agrees; sha256 ok; plan valid and complete, 4,107 empty km" in out
