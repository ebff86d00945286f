"""No traceback on any bad input: one case per cause, each through the command line in this process.

Every case asserts the exit status (2 for bad input, 1 where the README says
a run ended without a plan), a one-line message on stderr that names the
file, line, field or flag, and that nothing was written (the folder's files,
sizes and inodes are the same before and after). The causes are those of
the bad-input trials of a new user; ``test_fuzz_cli.py`` mutates inputs at random.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

from rsbench.cli import main
from tests.bench.fakes import write_inputs
from tests.gtfs_feeds import feeds_dir

ROOT = Path(__file__).resolve().parents[1]
CSV_FLAGS = ["--stations", "HAM,BER", "--days", "1"]


# ---------------------------------------------------------------- helpers
def run(capsys, *argv) -> tuple[int, str, str]:
    """``rsbench ARGV`` in this process: (exit status, stdout, stderr)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def snapshot(folder: Path) -> dict:
    """Every file under ``folder`` with its size, inode and modification time (folders: that they exist)."""
    out = {}
    for p in sorted(folder.rglob("*")):
        st = p.lstat()
        # a folder's own times change when a temporary file comes and goes: only its existence counts
        out[str(p.relative_to(folder))] = "folder" if p.is_dir() else (st.st_size, st.st_ino, st.st_mtime_ns)
    return out


def refused(capsys, folder: Path, *argv, code: int = 2, says: tuple[str, ...] = ()) -> str:
    """Run ``argv``; assert exit ``code``, one error line containing ``says``, no traceback, nothing written."""
    before = snapshot(folder)
    got, _, err = run(capsys, *argv)
    lines = err.strip().splitlines()
    assert "Traceback" not in err, err
    assert got == code, (got, err)
    assert len(lines) == 1, err
    for part in says:
        assert part in lines[0], (part, lines[0])
    assert snapshot(folder) == before, "something was written"
    return lines[0]


@pytest.fixture
def files(tmp_path):
    """A tiny instance (JSON, CSV), a plan, a sweep config and a results file in ``tmp_path`` (see write_inputs)."""
    return write_inputs(tmp_path)


@pytest.fixture
def locked_dir(tmp_path):
    """A folder nothing can be created in: immutable as root (``chattr +i``), read-only otherwise."""
    d = tmp_path / "locked"
    d.mkdir()
    if os.geteuid() == 0:
        if shutil.which("chattr") is None or subprocess.run(["chattr", "+i", str(d)], capture_output=True).returncode:
            pytest.skip("running as root and chattr +i is not available here: no folder is read-only for root")
        try:
            yield d
        finally:
            subprocess.run(["chattr", "-i", str(d)], capture_output=True)
    else:
        d.chmod(0o555)
        try:
            yield d
        finally:
            d.chmod(0o755)


def results_file(folder: Path) -> Path:
    """The results file of :func:`write_inputs` (one record)."""
    return folder / "r.jsonl"


# ---------------------------------------------------------------- encoding
@pytest.mark.parametrize("command", ["validate", "solve", "cycles", "convert"])
def test_non_utf8_instance_json(files, capsys, command):
    bad = files / "latin1.json"
    bad.write_bytes((files / "inst.json").read_bytes().replace(b'"tiny"', b'"t\xefny"'))
    argv = {"validate": ["validate", bad, files / "plan.json"], "solve": ["solve", bad, "--method", "greedy"],
            "cycles": ["cycles", bad], "convert": ["convert", bad, "--out", files / "x.csv"]}[command]
    refused(capsys, files, *argv, says=(f"{bad}:", "not UTF-8", "byte 0xef"))


def test_non_utf8_trips_csv(files, capsys):
    bad = files / "latin1.csv"
    bad.write_bytes((files / "trips.csv").read_bytes().replace(b"t2", b"t\xe92"))
    refused(capsys, files, "convert", bad, *CSV_FLAGS, "--out", files / "x.json", says=(f"{bad}:3:", "not UTF-8"))


def test_non_utf8_sweep_config(files, capsys):
    bad = files / "latin1.toml"
    bad.write_bytes(b'name = "caf\xe9"\n' + (files / "sweep.toml").read_bytes())
    refused(capsys, files, "sweep", bad, "--out", files / "r.jsonl", says=(f"{bad}:1:", "not UTF-8"))


def test_non_utf8_plan(files, capsys):
    bad = files / "latin1-plan.json"
    bad.write_bytes(b'{"instance": "\xff"}')
    refused(capsys, files, "validate", files / "inst.json", bad, says=(f"{bad}:1:", "not UTF-8"))


def test_a_lone_surrogate_escape(files, capsys):
    """``"\\ud800"`` parses as JSON but is no Unicode text: it could never be printed or written."""
    bad = files / "surrogate.json"
    bad.write_text((files / "inst.json").read_text().replace('"tiny"', '"\\ud800"'))
    refused(capsys, files, "cycles", bad, says=(f"{bad}: name:", "lone surrogate"))


def test_csv_with_a_byte_order_mark_is_accepted(files, capsys):
    bom = files / "excel.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + (files / "trips.csv").read_bytes())
    assert run(capsys, "convert", bom, *CSV_FLAGS, "--out", files / "from-bom.json")[0] == 0
    assert run(capsys, "convert", files / "trips.csv", *CSV_FLAGS, "--out", files / "plain.json")[0] == 0
    a, b = (json.loads((files / n).read_text()) for n in ("from-bom.json", "plain.json"))
    assert a["trips"] == b["trips"] and a["trips"][0]["id"] == "t1"


# ---------------------------------------------------------------- nesting
def test_deeply_nested_json(files, capsys):
    deep = files / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    refused(capsys, files, "cycles", deep, says=(f"{deep}", "nested too deeply"))
    refused(capsys, files, "validate", files / "inst.json", deep, says=(f"{deep}", "nested too deeply"))
    meta = json.loads((files / "inst.json").read_text())
    meta["meta"] = {"x": json.loads("[" * 200 + "]" * 200)}  # parses, but deeper than any file needs
    (files / "deep-meta.json").write_text(json.dumps(meta))
    refused(capsys, files, "convert", files / "deep-meta.json", "--out", files / "x.json",
            says=("deep-meta.json: meta.x", "nested more than 64 levels"))


# ---------------------------------------------------------------- huge and infinite numbers
@pytest.mark.parametrize("argv, flag", [
    (["cycles", "{inst}", "--max-cycles", "9" * 30], "--max-cycles"),
    (["solve", "{inst}", "--method", "greedy", "--max-cycles", "9" * 30], "--max-cycles"),
    (["solve", "{inst}", "--method", "ilp-scip", "--seed", "9" * 30], "--seed"),
    (["solve", "{inst}", "--method", "dnc", "--k", "9" * 30], "--k"),
    (["solve", "{inst}", "--method", "greedy", "--threshold", "9" * 30], "--threshold"),
    (["generate", "--trips", "10", "--stations", "3", "--days", "9" * 30, "--out", "{dir}/g.json"], "--days"),
    (["generate", "--trips", "9" * 30, "--stations", "3", "--out", "{dir}/g.json"], "--trips"),
    (["generate", "--seed", "9" * 30, "--out", "{dir}/g.json"], "--seed"),
    (["convert", "{csv}", "--stations", "HAM,BER", "--days", "9" * 30, "--out", "{dir}/x.json"], "--days"),
    (["sweep", "{dir}/sweep.toml", "--out", "{dir}/r.jsonl", "--workers", "9" * 30], "--workers"),
    (["appendix", "--seeds", "9" * 30], "--seeds"),
    (["appendix", "--trips", "9" * 30, "--no-enumerate"], "--trips"),
])
def test_huge_integer_flags(files, capsys, argv, flag):
    fill = {"inst": files / "inst.json", "csv": files / "trips.csv", "dir": files}
    refused(capsys, files, *[a.format(**fill) for a in argv], says=(flag, "expected a whole number"))


def test_a_seed_beyond_the_solvers_range_still_runs(files, capsys):
    """SCIP and HiGHS take 31-bit seeds; a method's seed may go to 2**63 - 1 (taken modulo 2**31)."""
    pytest.importorskip("pyscipopt")
    code, _, err = run(capsys, "solve", files / "inst.json", "--method", "ilp-scip", "--seed", str(2**63 - 1))
    assert code == 0 and "Traceback" not in err


@pytest.mark.parametrize("field, literal", [
    ("trips[0].departure", "1" + "0" * 30), ("trips[1].arrival", "-" + "9" * 20), ("trips[0].km", "9" * 5000),
    ("days", "1" + "0" * 17), ("params.l_max_km", "1" + "0" * 40), ("params.maintenance_minutes", "7" * 25),
    ("params.min_turnaround", "1" * 19), ("network.minutes[0][1]", "1" * 18), ("network.km[1][0]", "2" * 18),
])
def test_huge_integers_in_instance_files(files, capsys, field, literal):
    obj = json.loads((files / "inst.json").read_text())
    node, keys = obj, field.replace("[", ".").replace("]", "").split(".")
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    node[int(keys[-1]) if keys[-1].isdigit() else keys[-1]] = 987654321012345  # a marker, replaced as text
    bad = files / "huge.json"
    bad.write_text(json.dumps(obj).replace("987654321012345", literal))
    refused(capsys, files, "cycles", bad, says=(f"{bad}: {field}:", "digits"))


@pytest.mark.parametrize("cell", ["9" * 30, "4_34", "+434", "\u0664\u0663\u0664", "434.0", "1e3"])
def test_bad_minutes_in_a_csv(files, capsys, cell):
    lines = (files / "trips.csv").read_text().splitlines()
    fields = lines[1].split(",")
    fields[3] = cell
    lines[1] = ",".join(fields)
    bad = files / "bad.csv"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    refused(capsys, files, "convert", bad, *CSV_FLAGS, "--out", files / "x.json",
            says=(f"{bad}:2: departure:", "expected a whole number"))


def test_days_given_as_a_float(files, capsys):
    refused(capsys, files, "generate", "--trips", "10", "--stations", "3", "--days", "1e16", "--out", files / "g.json",
            says=("--days", "invalid int value: '1e16'"))


@pytest.mark.parametrize("argv, flag", [
    (["cycles", "{inst}", "--max-seconds", "inf"], "--max-seconds"),
    (["cycles", "{inst}", "--max-seconds", "nan"], "--max-seconds"),
    (["cycles", "{inst}", "--max-seconds", "1e400"], "--max-seconds"),
    (["solve", "{inst}", "--method", "greedy", "--time-limit", "inf"], "--time-limit"),
    (["solve", "{inst}", "--method", "colgen", "--time-limit", "inf"], "--time-limit"),
    (["solve", "{inst}", "--method", "colgen", "--time-limit", "nan"], "--time-limit"),
    (["appendix", "--max-seconds", "inf"], "--max-seconds"),
    (["appendix", "--active-hours", "nan", "--no-enumerate"], "--active-hours"),
])
def test_infinite_or_nan_seconds(files, capsys, argv, flag):
    fill = {"inst": files / "inst.json"}
    refused(capsys, files, *[a.format(**fill) for a in argv], says=(flag, "expected"))


# ---------------------------------------------------------------- paths
@pytest.mark.parametrize("command", ["sweep", "solve", "validate-instance", "validate-plan", "cycles", "convert",
                                     "report"])
def test_a_directory_given_as_a_file(files, capsys, command):
    d = files / "folder"
    d.mkdir()
    argv = {"sweep": ["sweep", d, "--out", files / "r.jsonl"], "solve": ["solve", d, "--method", "greedy"],
            "validate-instance": ["validate", d, files / "plan.json"],
            "validate-plan": ["validate", files / "inst.json", d], "cycles": ["cycles", d],
            "convert": ["convert", d, "--out", files / "x.json"], "report": ["report", d, "--out", files / "rep"]}
    refused(capsys, files, *argv[command], says=(str(d), "directory"))


@pytest.mark.parametrize("command", ["solve", "convert", "generate", "sweep", "report", "import-gtfs"])
def test_an_output_folder_that_cannot_be_written(files, locked_dir, capsys, command):
    res = results_file(files)
    argv = {
        "solve": ["solve", files / "inst.json", "--method", "greedy", "--out", locked_dir / "plan.json"],
        "convert": ["convert", files / "inst.json", "--out", locked_dir / "x.csv"],
        "generate": ["generate", "--out", locked_dir / "g.json"],
        "sweep": ["sweep", files / "sweep.toml", "--out", locked_dir / "r.jsonl", "--no-progress"],
        "report": ["report", res, "--out", locked_dir / "rep"],
        "import-gtfs": ["import-gtfs", feeds_dir() / "mini", "--hubs", "KOE,FRA,HAM",
                        "--dates", "2019-05-14", "--out", locked_dir / "g.json", "--quiet"],
    }[command]
    if command == "report":
        pytest.importorskip("matplotlib")
    refused(capsys, files, *argv, says=(str(locked_dir),))


@pytest.mark.parametrize("command", ["convert", "generate"])
def test_a_full_disk(files, capsys, command):
    """``/dev/full`` is written into (a device is never replaced by a file) and reports ENOSPC."""
    argv = {"convert": ["convert", files / "inst.json", "--out", "/dev/full"],
            "generate": ["generate", "--out", "/dev/full"]}[command]
    refused(capsys, files, *argv, says=("/dev/full", "No space left on device"))
    assert Path("/dev/full").is_char_device()


def test_device_outputs_that_are_refused(files, capsys):
    """solve writes a pair (plan and record), a sweep reads its results back: neither can go to a device."""
    refused(capsys, files, "solve", files / "inst.json", "--method", "greedy", "--out", "/dev/full",
            says=("--out /dev/full", "character device"))
    refused(capsys, files, "sweep", files / "sweep.toml", "--out", "/dev/full", "--no-progress",
            says=("/dev/full", "character device", "expected a results file"))
    refused(capsys, files, "report", "/dev/zero", "--out", files / "rep", says=("/dev/zero", "character device"))


def test_report_out_naming_the_results_file(files, capsys):
    pytest.importorskip("matplotlib")
    res = results_file(files)
    refused(capsys, files, "report", res, "--out", res, says=(f"--out {res}", "expected a folder"))
    folder = files / "rep"
    folder.mkdir()
    inside = folder / "README.md"
    inside.write_text(res.read_text())
    refused(capsys, files, "report", inside, "--out", folder, says=("README.md over the results file",))


def test_max_cycles_one_ends_without_a_traceback(files, capsys):
    """A budget too small for a single trip: exit 1 (no plan), one line, nothing written."""
    refused(capsys, files, "solve", files / "inst.json", "--method", "greedy", "--max-cycles", "1",
            "--out", files / "p.json", code=1, says=("enumeration exceeded its budget", "nothing written"))


# ---------------------------------------------------------------- data loss
@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_an_output_that_is_an_input_is_refused(files, capsys, how):
    def alias(target: Path, name: str) -> Path:
        if how == "same":
            return target
        p = files / name
        (os.symlink if how == "symlink" else os.link)(target, p)
        return p

    inst, cfg = files / "inst.json", files / "sweep.toml"
    refused(capsys, files, "solve", inst, "--method", "greedy", "--out", alias(inst, "a.json"),
            says=("is the instance",))
    refused(capsys, files, "convert", inst, "--out", alias(inst, "b.json"), says=("is the input",))
    refused(capsys, files, "sweep", cfg, "--out", alias(cfg, "c.jsonl"), says=("is the config",))
    refused(capsys, files, "sweep", cfg, "--out", alias(inst, "d.jsonl"), says=("is the instance file",))
    feed = files / "feed"
    shutil.copytree(feeds_dir() / "mini", feed)
    refused(capsys, files, "import-gtfs", feed, "--hubs", "KOE,FRA,HAM", "--dates", "2019-05-14",
            "--out", alias(feed / "stops.txt", "e.txt"), says=("is the feed file",))
    refused(capsys, files, "import-gtfs", feed, "--hubs", "KOE,FRA,HAM", "--dates", "2019-05-14",
            "--out", files / "g.json", "--report", files / "g.json", says=("the same file",))


def test_a_failed_solve_leaves_the_old_pair_alone(files, capsys, monkeypatch):
    """A run without a plan writes neither the plan nor the record: an earlier pair stays as it was."""
    out = files / "p.json"
    assert run(capsys, "solve", files / "inst.json", "--method", "greedy", "--out", out)[0] == 0
    record = files / "p.record.json"
    pair = (out.read_bytes(), record.read_bytes())
    assert json.loads(record.read_bytes())["plan_sha256"] == __import__("hashlib").sha256(pair[0]).hexdigest()
    from rsbench.solvers import api
    from rsbench.solvers.result import Result, Status

    monkeypatch.setattr(api, "solve", lambda *a, **k: Result("colgen", Status.LIMIT, termination="no plan"))
    refused(capsys, files, "solve", files / "inst.json", "--method", "colgen", "--out", out, code=1,
            says=("no plan: nothing written",))
    assert (out.read_bytes(), record.read_bytes()) == pair


def test_the_pair_is_written_both_or_neither(files, capsys, monkeypatch):
    """If the record cannot be written, the plan is not left behind either."""
    import rsbench.instances.files as fio

    real = fio._Pending.prepare

    def prepare(self, keep_backup):
        if self.path.name.endswith(".record.json"):
            raise OSError(28, "No space left on device", str(self.path))
        return real(self, keep_backup)

    monkeypatch.setattr(fio._Pending, "prepare", prepare)
    refused(capsys, files, "solve", files / "inst.json", "--method", "greedy", "--out", files / "p.json",
            says=("p.record.json", "No space left"))


# ---------------------------------------------------------------- smaller
@pytest.mark.parametrize("version", ["1.0", "true"])
def test_a_version_that_only_equals_1_in_python(files, capsys, version):
    for name in ("inst.json", "plan.json"):
        bad = files / f"v-{name}"
        bad.write_text((files / name).read_text().replace('"version": 1', f'"version": {version}', 1))
        args = ["cycles", bad] if name == "inst.json" else ["validate", files / "inst.json", bad]
        refused(capsys, files, *args, says=("version", "expected 1"))


def test_ids_with_surrounding_whitespace(files, capsys):
    """`" t1"` and `"t1"` would both load from JSON and collide after a CSV round trip (CSV trims cells)."""
    bad = files / "space.json"
    bad.write_text((files / "inst.json").read_text().replace('"id": "t2"', '"id": " t1"'))
    refused(capsys, files, "convert", bad, "--out", files / "x.csv", says=("trips[1].id", "whitespace"))


def test_validate_warns_when_the_plan_names_another_instance(files, capsys):
    plan = files / "other.json"
    plan.write_text((files / "plan.json").read_text().replace('"tiny"', '"paper-190"'))
    code, out, err = run(capsys, "validate", files / "inst.json", plan)
    assert code == 0 and out.startswith("valid")
    assert "warning" in err and "'paper-190'" in err and "'tiny'" in err
    code, out, _ = run(capsys, "validate", files / "inst.json", plan, "--json")
    assert json.loads(out)["instance_mismatch"] == {"plan": "paper-190", "instance": "tiny"}
    code, _, err = run(capsys, "validate", files / "inst.json", files / "plan.json")
    assert code == 0 and err == ""


def test_solve_takes_a_trips_csv(files, capsys):
    code, out, err = run(capsys, "solve", files / "trips.csv", "--method", "greedy", *CSV_FLAGS)
    assert code == 0 and "Traceback" not in err
    refused(capsys, files, "solve", files / "trips.csv", "--method", "greedy", says=("--stations", "--days"))


def test_a_scheduler_address_that_cannot_be_reached(files, capsys):
    pytest.importorskip("distributed")
    refused(capsys, files, "sweep", files / "sweep.toml", "--out", files / "r.jsonl", "--scheduler", "nonsense",
            says=("--scheduler nonsense", "cannot connect"))


def test_a_full_disk_during_a_sweep(files, capsys, monkeypatch):
    """The append fails with ENOSPC: one line naming the results file; the new file is not left behind."""
    import errno

    real = os.write

    def write(fd, data):
        if b'"schema"' in bytes(data):
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd, data)

    monkeypatch.setattr(os, "write", write)
    refused(capsys, files, "sweep", files / "sweep.toml", "--out", files / "r.jsonl", "--no-progress",
            says=("r.jsonl: No space left on device",))


def test_a_full_disk_while_writing_a_report(files, capsys, monkeypatch):
    """A figure that cannot be written: no README, no figure, one line."""
    import errno

    import rsbench.instances.files as fio

    pytest.importorskip("matplotlib")
    res = results_file(files)
    real = fio._write_all

    def write_all(fd, data):
        if data.startswith(b"\x89PNG"):
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(fd, data)

    monkeypatch.setattr(fio, "_write_all", write_all)
    (files / "rep").mkdir()
    refused(capsys, files, "report", res, "--out", files / "rep", says=(f"{files / 'rep'}/", ".png: No space left"))
