"""The sweep runner: config checks, resume, corrupt lines, the lock, SIGKILL, pools, Dask."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from rsbench.records import Record
from rsbench.sweep import (
    ConfigError,
    ResultsFile,
    SweepLockedError,
    load_config,
    parse_config,
    read_records,
    run_sweep,
)

ROOT = Path(__file__).resolve().parents[2]


def _config(instance_file, **block) -> dict:
    b = {"instances": [{"file": str(instance_file)}], "methods": ["greedy", "dnc"],
         "subgraph_solvers": ["exact-clique", "random"], "k": [5, 10], "seeds": {"start": 0, "count": 3}}
    if "dnc" not in block.get("methods", ["dnc"]):  # dnc-only keys are refused otherwise
        b = {k: v for k, v in b.items() if k not in ("subgraph_solvers", "k")}
    b.update(block)
    return {"name": "t", "runs": [b]}


def test_expansion_is_the_cartesian_product(instance_file):
    cfg = parse_config(_config(instance_file))
    # greedy x 3 seeds + dnc x 2 solvers x 2 k x 3 seeds
    assert len(cfg.runs) == 3 + 12
    assert len({r.key for r in cfg.runs}) == len(cfg.runs)
    assert {r.option("subgraph_solver") for r in cfg.runs if r.method == "greedy"} == {None}
    assert cfg.runs[0].instance["sha256"]


def test_sized_and_preset_instances_expand(tmp_path):
    cfg = parse_config({"runs": [{"instances": [{"trips": [10, 20], "stations": 3, "seed": [0, 1]},
                                                {"preset": "paper-190"}], "methods": ["enumerate"]}]})
    assert [r.instance for r in cfg.runs][:2] == [{"trips": 10, "stations": 3, "seed": 0, "days": 2},
                                                  {"trips": 10, "stations": 3, "seed": 1, "days": 2}]
    assert cfg.runs[-1].instance == {"preset": "paper-190", "seed": 0}
    assert cfg.runs[0].options == {"mode": 1}


@pytest.mark.parametrize(
    "change, match",
    [
        ({"methods": ["greedy", "gready"]}, r"methods: unknown name 'gready'; valid: greedy, dnc"),
        ({"subgraph_solvers": ["exact"]}, r"subgraph_solvers: unknown name 'exact'; valid: exact-clique"),
        ({"kk": [3]}, r"unknown key 'kk'; valid: name, instances"),
        ({"select": ["best"]}, r"select: unknown name 'best'; valid: full-trips"),
        ({"instances": [{"preset": "paper-191"}]}, r"unknown instance 'paper-191'; valid: .*paper-190"),
        ({"instances": [{"file": "nope.json"}]}, r"unknown instance: no such file"),
        ({"instances": [{"trips": 10}]}, r"need 'stations'"),
        ({"instances": [{"preset": "paper-190", "size": 3}]}, r"unknown key 'size'; valid: preset, seed"),
        ({"k": [0]}, r"k: expected whole numbers >= 1"),
        ({"seeds": {"first": 0}}, r"unknown key 'first'; valid: start, count"),
        ({"methods": ["greedy"], "k": [5], "subgraph_solvers": None}, r"only for the methods dnc"),
    ],
)
def test_config_errors_name_the_key_and_list_valid(instance_file, change, match):
    block = {k: v for k, v in change.items() if v is not None}
    cfg = _config(instance_file, **block)
    for k, v in change.items():
        if v is None:
            cfg["runs"][0].pop(k, None)
    with pytest.raises(ConfigError, match=match):
        parse_config(cfg)


def test_top_level_and_toml_errors(tmp_path):
    with pytest.raises(ConfigError, match="unknown key 'run'; valid: name, description, defaults, runs"):
        parse_config({"run": []})
    p = tmp_path / "bad.toml"
    p.write_text("[[runs]\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(p)
    p.write_text('[[runs]]\ninstances = [{file = "x.json"}]\nmethods = ["dnc"]\nsubgraph_solvers=["random"]\n')
    with pytest.raises(ConfigError, match="no such file"):  # relative to the config's folder
        load_config(p)


def test_sweep_runs_resumes_and_records_errors(tmp_path, instance_file, fake):
    out = tmp_path / "r.jsonl"
    cfg = parse_config(_config(instance_file))
    s = run_sweep(cfg, out, progress=False)
    assert (s.total, s.ran, s.skipped, s.errors) == (15, 15, 0, 0)
    recs, problems = read_records(out)
    assert not problems and len(recs) == 15
    r = next(r for r in recs if r.spec.option("k") == 5 and r.spec.seed == 2)
    assert (r.status, r.empty_km, r.trains, r.valid) == ("feasible", 100 + 20 - 5, 5, True)
    assert r.extra["rounds"] == 2 and "big" not in r.extra
    assert r.instance_info["trips"] == 2 and r.commit and r.versions["python"]
    s2 = run_sweep(cfg, out, progress=False)
    assert (s2.ran, s2.skipped) == (0, 15)
    # a failing run is a record with status error and the message
    cfg3 = parse_config(_config(instance_file, methods=["fake"], seeds=[7], options={"fail": True}))
    s3 = run_sweep(cfg3, out, progress=False)
    assert (s3.ran, s3.errors) == (1, 1)
    err = read_records(out)[0][-1]
    assert err.status == "error" and "planned failure for seed 7" in err.message
    assert run_sweep(cfg3, out, progress=False).ran == 0
    assert run_sweep(cfg3, out, progress=False, retry_errors=True).ran == 1


def test_unavailable_solver_is_recorded_with_reason(tmp_path, instance_file, fake, monkeypatch):
    import rsbench.solvers.registry as registry

    real = registry.availability
    monkeypatch.setattr(registry, "availability",
                        lambda n: registry.Availability(False, "no IQM credentials") if n == "qaoa-iqm" else real(n))
    out = tmp_path / "r.jsonl"
    s = run_sweep(parse_config(_config(instance_file, methods=["dnc"], subgraph_solvers=["qaoa-iqm"], k=[5],
                                       seeds=[0])), out, progress=False)
    assert s.unavailable == 1
    rec = read_records(out)[0][0]
    assert rec.status == "unavailable" and rec.message == "qaoa-iqm: no IQM credentials"


def test_corrupt_line_is_reported_with_its_number_and_skipped(tmp_path, instance_file, fake):
    out = tmp_path / "r.jsonl"
    cfg = parse_config(_config(instance_file, methods=["greedy"]))
    run_sweep(cfg, out, progress=False)
    lines = out.read_text().splitlines(keepends=True)
    lines[1] = '{"schema": 1, "this is": not json\n'
    out.write_text("".join(lines) + lines[2][: len(lines[2]) // 2])  # and a torn tail without newline
    seen = []
    s = run_sweep(cfg, out, progress=False, report_problem=seen.append)
    assert [p.line for p in seen] == [2, 4]
    assert "not JSON" in seen[0].message and f"{out}:2:" in str(seen[0])
    assert s.ran == 1 and s.skipped == 2  # only the run of the corrupt line is redone
    recs, problems = read_records(out)
    assert sorted(r.spec.seed for r in recs) == [0, 1, 2]
    assert [p.line for p in problems] == [2, 4]  # never silently dropped: still reported


def test_two_sweeps_on_one_file_are_refused(tmp_path, instance_file, fake):
    out = tmp_path / "r.jsonl"
    with ResultsFile(out):
        with pytest.raises(SweepLockedError, match="another sweep"):
            run_sweep(parse_config(_config(instance_file)), out, progress=False)
        # a second process is refused too (flock is per open file description)
        code = f"from rsbench.sweep import ResultsFile\nwith ResultsFile({str(out)!r}): pass\n"
        proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
        assert proc.returncode != 0 and "SweepLockedError" in proc.stderr
    with ResultsFile(out):  # released after use
        pass


DRIVER = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, {root!r})
    import rsbench.execute as execute
    import rsbench.sweep as sweep
    from tests.bench.fakes import fake_solve, register_fake
    execute._solve = fake_solve
    register_fake()
    cfg = sweep.parse_config({cfg!r})
    sweep.run_sweep(cfg, {out!r}, progress=False, workers={workers})
    """
)


def _session_members(sid: int) -> list[int]:
    """Live (not zombie) processes of session ``sid``, read from /proc."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2:].split()  # state ppid pgrp session ...
        if int(fields[3]) == sid and fields[0] != "Z":
            out.append(int(entry))
    return out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to find the sweep's processes")
@pytest.mark.parametrize("workers", [1, 2])
def test_sigkill_then_resume_loses_nothing_and_repeats_nothing(tmp_path, instance_file, fake, workers):
    """``kill -9`` of the sweep alone (not its process group): within 10 s no worker of it is left,
    the file holds whole records only, and the rerun does exactly the runs that are missing."""
    out = tmp_path / "r.jsonl"
    cfg_obj = _config(instance_file, methods=["fake"], seeds={"start": 0, "count": 40}, options={"delay": 0.02})
    script = tmp_path / "driver.py"
    script.write_text(DRIVER.format(root=str(ROOT), cfg=cfg_obj, out=str(out), workers=workers))
    proc = subprocess.Popen([sys.executable, str(script)], cwd=ROOT, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if out.exists() and out.read_text().count("\n") >= 8:
                break
            time.sleep(0.005)
        members = _session_members(proc.pid)
        assert len(members) == workers + (1 if workers > 1 else 0), members  # the sweep and its pool
        os.kill(proc.pid, signal.SIGKILL)  # the sweep only: its workers must follow by themselves
        proc.wait(timeout=10)
        deadline = time.monotonic() + 10
        while _session_members(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _session_members(proc.pid) == [], "pool workers outlived the killed sweep by 10 s"
    finally:
        try:  # never leave a process behind, whatever failed above
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(timeout=10)
    before, problems = read_records(out)
    assert not problems, problems
    assert 8 <= len(before) < 40, "the kill came too late to test anything"
    s = run_sweep(parse_config(cfg_obj), out, progress=False)  # nothing holds the lock: resume at once
    assert s.skipped == len(before) and s.ran == 40 - len(before)
    after, problems = read_records(out)
    assert not problems
    keys = [r.key for r in after]
    assert len(keys) == len(set(keys)) == 40
    assert sorted(r.spec.seed for r in after) == list(range(40))


def test_die_with_parent_ends_an_orphan(tmp_path):
    """The fallback (parent-pid watch) works too: a grandchild whose parent dies exits within a second."""
    code = textwrap.dedent(
        f"""
        import os, sys, time
        sys.path.insert(0, {str(ROOT)!r})
        from rsbench.execute import die_with_parent
        parent = os.getpid()
        if os.fork() == 0:  # the child: watch the parent by polling only
            import rsbench.execute as ex
            ex.sys.platform = "watch-only"
            assert die_with_parent(parent, interval=0.05) == "watch"
            time.sleep(30)
            os._exit(0)
        time.sleep(0.5)
        os._exit(0)  # the parent dies at once, leaving the child an orphan
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, start_new_session=True)
    try:
        proc.wait(timeout=30)
        deadline = time.monotonic() + 10
        while _session_members(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _session_members(proc.pid) == []
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def test_process_pool_gives_the_same_records(tmp_path, instance_file, fake):
    cfg = parse_config(_config(instance_file))
    a, b = tmp_path / "a.jsonl", tmp_path / "b.jsonl"
    run_sweep(cfg, a, progress=False)
    run_sweep(cfg, b, progress=False, workers=2)
    fig = lambda path: sorted((r.key, r.status, r.empty_km, r.trains) for r in read_records(path)[0])  # noqa: E731
    assert fig(a) == fig(b)
    assert len({r.worker for r in read_records(b)[0]}) >= 1


def test_dask_local_cluster(tmp_path, instance_file, fake):
    distributed = pytest.importorskip("distributed")
    cfg = parse_config(_config(instance_file, seeds=[0]))
    out = tmp_path / "d.jsonl"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cl:
        s = run_sweep(cfg, out, scheduler=cl.scheduler_address, progress=False)
    assert (s.ran, s.errors) == (5, 0)
    recs = read_records(out)[0]
    assert sorted(r.empty_km for r in recs) == sorted([100 - 20, 95, 90, 95, 90])
    assert all(json.loads(r.to_json())["status"] == "feasible" for r in recs)


def test_record_lines_are_single_writes(tmp_path, instance_file, fake, monkeypatch):
    """Every record reaches the file in one os.write call of one whole line."""
    import rsbench.sweep as sweep

    calls = []
    real = os.write
    monkeypatch.setattr(sweep.os, "write", lambda fd, data: calls.append(bytes(data)) or real(fd, data))
    run_sweep(parse_config(_config(instance_file, methods=["greedy"])), tmp_path / "r.jsonl", progress=False)
    assert len(calls) == 3
    for c in calls:
        assert c.endswith(b"\n") and c.count(b"\n") == 1
        Record.from_json(c.decode())


@pytest.mark.parametrize("stop, valid", [(0, True), (1, False)])
def test_plan_figures_come_from_the_validator(tmp_path, instance_file, fake, stop, valid):
    out = tmp_path / "r.jsonl"
    run_sweep(parse_config(_config(instance_file, methods=["fake"], seeds=[0], options={"plan_only": stop})), out,
              progress=False)
    rec = read_records(out)[0][0]
    assert (rec.valid, rec.complete, rec.trains, rec.empty_km, rec.full_km) == (valid, valid, 1, 0, 580)
    assert ("maintenance at 'BER'" in rec.message) == (not valid)


def _toml(tmp_path, instance_file, rest: str) -> Path:
    """``s.toml`` with one block over ``instance_file`` and the TOML lines ``rest``."""
    cfg = tmp_path / "s.toml"
    cfg.write_text(f'name = "cli"\n[[runs]]\ninstances = [{{file = "{instance_file.name}"}}]\n{rest}')
    return cfg


def test_cli_sweep_and_report(tmp_path, instance_file, fake, capsys):
    from rsbench.cli import main

    cfg = _toml(tmp_path, instance_file, 'methods = ["greedy"]\nseeds = [0, 1]\n')
    out = tmp_path / "r.jsonl"
    assert main(["sweep", str(cfg), "--out", str(out), "--no-progress"]) == 0
    assert "2 ran now (0 errors" in capsys.readouterr().out
    assert main(["sweep", str(cfg), "--out", str(out), "--no-progress"]) == 0
    assert "2 already done, 0 ran now" in capsys.readouterr().out
    with ResultsFile(out):
        assert main(["sweep", str(cfg), "--out", str(out), "--no-progress"]) == 2
        assert "another sweep" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text(cfg.read_text().replace('"greedy"', '"greedy", "nope"'))
    assert main(["sweep", str(bad), "--out", str(tmp_path / "x.jsonl")]) == 2
    assert "unknown name 'nope'; valid: greedy" in capsys.readouterr().err
    assert not (tmp_path / "x.jsonl").exists()  # nothing ran, nothing written
    assert main(["sweep", str(cfg), "--out", str(out), "--workers", "0"]) == 2
    assert main(["report", str(out), "--out", str(tmp_path / "rep")]) == 0
    assert (tmp_path / "rep" / "README.md").read_text().count("greedy") >= 2
    assert main(["report", str(tmp_path / "none.jsonl"), "--out", str(tmp_path / "rep")]) == 2


@pytest.mark.parametrize("name", ["demo", "paper-190"])
def test_committed_sweep_configs_parse(name):
    cfg = load_config(ROOT / "reports" / name / "sweep.toml")
    labels = {r.label for r in cfg.runs}
    assert {"greedy", "dnc/exact-clique", "dnc/qaoa-p1", "enumerate"} <= labels
    if name == "paper-190":
        for lab in ("greedy", "dnc/random", "dnc/exact-clique", "dnc/qaoa-p1", "dnc/qaoa-p5", "dnc/qaoa-iqm"):
            seeds = {r.seed for r in cfg.runs if r.label == lab and r.option("k") in (None, 20, 8)}
            assert seeds >= set(range(20)), lab
        assert "colgen" in labels and len({r.option("k") for r in cfg.runs if r.label == "dnc/exact-clique"}) >= 5


def test_only_selects_named_blocks():
    cfg = load_config(ROOT / "reports" / "paper-190" / "sweep.toml", only=["bound", "fig2-iqm"])
    assert {r.label for r in cfg.runs} == {"colgen", "dnc/qaoa-iqm"} and len(cfg.runs) == 21
    with pytest.raises(ConfigError, match="unknown block name 'fig9'; valid: fig2, fig2-iqm, bound"):
        load_config(ROOT / "reports" / "paper-190" / "sweep.toml", only=["fig9"])


def test_non_finite_raw_values_never_reach_a_record():
    """A bound without a plan gives colgen an infinite gap in ``raw``: the record
    must still serialise (records are strict JSON, allow_nan=False)."""
    from rsbench import execute

    extras = execute._scalar_extras({"gap": float("inf"), "nan": float("nan"), "lp": 1.5, "n": 3})
    assert extras == {"lp": 1.5, "n": 3}


def test_run_timeout_kills_a_run_and_records_a_limit(tmp_path, instance_file, fake):
    """A run that outlives ``options.timeout`` is killed and recorded as a limit;
    a run that finishes in time is recorded as usual (timeout not passed on)."""
    slow = parse_config(_config(instance_file, methods=["fake"], seeds=[0], options={"timeout": 1, "delay": 30}))
    quick = parse_config(_config(instance_file, methods=["greedy"], seeds=[1], options={"timeout": 30}))
    out = tmp_path / "r.jsonl"
    run_sweep(slow, out, progress=False)
    run_sweep(quick, out, progress=False)
    recs, problems = read_records(out)
    assert not problems
    by_seed = {r.spec.seed: r for r in recs}
    # killed at its 1 s timeout, long before the fake's 30 s delay (the child's imports and
    # kernel warm-up come before the timeout's clock, so the sweep's own wall time is not bounded)
    assert by_seed[0].status == "limit" and "timeout" in by_seed[0].termination
    assert by_seed[0].wall_seconds < 15
    assert by_seed[1].status == "feasible" and by_seed[1].empty_km is not None


def test_run_timeout_must_be_positive(instance_file):
    with pytest.raises(ConfigError, match="timeout"):
        parse_config(_config(instance_file, methods=["greedy"], options={"timeout": 0}))


def test_a_run_whose_process_dies_is_an_error_record_not_a_crash(tmp_path, instance_file, fake):
    cfg = parse_config(_config(instance_file, methods=["fake"], seeds=[0, 1], options={"timeout": 60, "die": True}))
    out = tmp_path / "r.jsonl"
    s = run_sweep(cfg, out, workers=2, progress=False)
    recs, _ = read_records(out)
    assert s.ran == 2 and len(recs) == 2
    assert all(r.status == "error" and "exit code -9" in r.message for r in recs)


def test_memory_cap_turns_an_oversized_run_into_an_error(tmp_path, instance_file, fake):
    cfg = parse_config(_config(instance_file, methods=["fake"], seeds=[0],
                               options={"max_memory_gb": 2, "alloc_gb": 4}))
    out = tmp_path / "r.jsonl"
    run_sweep(cfg, out, progress=False)
    (rec,), _ = read_records(out)
    assert rec.status == "error" and "MemoryError" in rec.message


def test_wrong_typed_records_are_skipped_on_resume(tmp_path, instance_file, fake):
    """Valid JSON of the wrong type (options a string, a 5000-digit seed) is a corrupt line, not a crash."""
    out = tmp_path / "r.jsonl"
    cfg = parse_config(_config(instance_file, methods=["greedy"]))
    run_sweep(cfg, out, progress=False)
    lines = out.read_text().splitlines()
    d = json.loads(lines[0])
    lines[0] = json.dumps({**d, "options": "x"})
    lines.insert(1, json.dumps(d).replace(f'"seed": {d["seed"]}', '"seed": ' + "9" * 5000))
    out.write_text("\n".join(lines) + "\n")
    seen = []
    s = run_sweep(cfg, out, progress=False, report_problem=seen.append)
    assert [p.line for p in seen] == [1, 2]
    assert "options: expected dict" in seen[0].message and "4300 digits" in seen[1].message
    assert (s.ran, s.skipped) == (1, 2)  # the run of the bad first line is redone
    assert sorted(r.spec.seed for r in read_records(out)[0]) == [0, 1, 2]


@pytest.mark.parametrize("how", ["symlink", "hardlink"])
def test_the_lock_is_the_files_not_the_names(tmp_path, instance_file, fake, how):
    out = tmp_path / "r.jsonl"
    out.write_text("")
    other = tmp_path / "other.jsonl"
    (os.symlink if how == "symlink" else os.link)(out, other)
    with ResultsFile(out):
        with pytest.raises(SweepLockedError, match="another sweep"):
            run_sweep(parse_config(_config(instance_file, methods=["greedy"])), other, progress=False)
    assert run_sweep(parse_config(_config(instance_file, methods=["greedy"])), other, progress=False).ran == 3
    assert len(read_records(out)[0]) == 3  # written through the link, into the one file
    if how == "symlink":
        assert other.is_symlink()


@pytest.mark.parametrize(
    "block, match",
    [
        ({"methods": ["greedy"], "options": {"bogus": 1}}, r"method 'greedy': unknown option\(s\) bogus; valid: "),
        ({"methods": ["greedy"], "options": {"threshold": -5}}, r"threshold: expected None or a whole number >= 0"),
        ({"methods": ["enumerate"], "options": {"mode": 3}}, r"mode: expected 1 or 2, got 3"),
        ({"methods": ["dnc"], "options": {"solver_options": {"shots": 0}}, "subgraph_solvers": ["random"]},
         r"solver_options: subgraph solver 'random': .*shots"),
        ({"methods": ["dnc"], "options": {"solver_options": {"nope": 1}}}, r"subgraph solver 'exact-clique'"),
        ({"methods": ["greedy"], "options": {"timeout": float("inf")}}, r"options.timeout: expected finite seconds"),
        ({"methods": ["greedy"], "options": {"max_memory_gb": -1}}, r"options.max_memory_gb: expected finite GiB"),
        ({"methods": ["greedy"], "instances": [{"trips": 20, "stations": 14}]}, r"stations: .*<= 13, got 14"),
        ({"methods": ["greedy"], "instances": [{"trips": 1, "stations": 5}]}, r"trips: .*>= 2"),
        ({"methods": ["greedy"], "instances": [{"trips": 20, "stations": 5, "days": 10**9}]}, r"days: .*<= 3660"),
        ({"methods": ["greedy"], "seeds": [2**70]}, r"seeds: .*<= 9223372036854775807"),
        ({"methods": ["greedy"], "seeds": {"start": 0, "count": 100_000_000}}, r"seeds.count: .*<= 100000"),
        ({"methods": ["greedy"], "seeds": {"start": 0, "count": 60_000},
          "instances": [{"preset": "paper-190", "seed": [0, 1]}]}, r"more than 100,000 runs"),
    ],
)
def test_options_and_values_are_checked_before_anything_runs(tmp_path, instance_file, fake, block, match):
    cfg = _config(instance_file, **block)
    with pytest.raises(ConfigError, match=match):
        parse_config(cfg)


def test_a_malformed_instance_file_is_a_config_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(ConfigError, match=r"instances\[0\].file: .*bad.json:1:2: malformed JSON"):
        parse_config({"runs": [{"instances": [{"file": str(bad)}], "methods": ["greedy"]}]})


def test_cli_sweep_checks_options_up_front(tmp_path, instance_file, fake, capsys):
    from rsbench.cli import main

    cfg = _toml(tmp_path, instance_file, 'methods = ["greedy"]\noptions = {bogus = 1}\n')
    out = tmp_path / "r.jsonl"
    assert main(["sweep", str(cfg), "--out", str(out), "--dry-run"]) == 2
    assert "unknown option(s) bogus" in capsys.readouterr().err
    assert not out.exists()
    big = tmp_path / "big.toml"
    big.write_text(cfg.read_text().replace("options = {bogus = 1}", "seeds = {count = 100000000}"))
    assert main(["sweep", str(big), "--out", str(out), "--dry-run"]) == 2
    assert "seeds.count" in capsys.readouterr().err
