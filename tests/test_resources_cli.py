"""Bounded resources of the command line: budgets that end runs with a clear message, and progress.

The slow cases run the resource trials on a generated 5,000-trip, 13-hub
timetable in a subprocess and check the wall time and the peak RSS.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rsbench.cli import main
from rsbench.instances.io import save_instance
from tests.bench.fakes import tiny_instance

ROOT = Path(__file__).resolve().parents[1]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def tiny(tmp_path):
    path = tmp_path / "tiny.json"
    save_instance(tiny_instance(), path)
    return path


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    from rsbench.instances.generator import generate

    path = tmp_path_factory.mktemp("paper") / "paper-190.json"
    save_instance(generate("paper-190", 0), path)
    return path


def test_memory_budget_follows_the_available_memory(monkeypatch):
    import rsbench.cmd_cycles as cc

    monkeypatch.setattr(cc, "_available_bytes", lambda: 4 * 2**30)  # 4 GiB free: a quarter, 1 GiB
    assert cc.memory_budget() == (2**30 // cc.BYTES_PER_CYCLE, 1.0)
    monkeypatch.setattr(cc, "_available_bytes", lambda: 64 * 2**30)  # plenty: capped at DEFAULT_MAX_GB
    assert cc.memory_budget() == (int(cc.DEFAULT_MAX_GB * 2**30) // cc.BYTES_PER_CYCLE, cc.DEFAULT_MAX_GB)
    assert cc.memory_budget(0.5)[0] == 2**29 // cc.BYTES_PER_CYCLE


def test_cycles_stops_at_its_memory_budget(paper, capsys):
    code, out, err = run(capsys, "cycles", paper, "--max-memory-gb", "0.001")  # 2**30 / 1000 // 256 = 4194 cycles
    assert code == 1 and out == ""
    assert "budget of 4194 cycles exceeded" in err and "the memory budget: 0.001 GiB" in err
    code, out, _ = run(capsys, "cycles", paper, "--max-cycles", "100000", "--max-memory-gb", "1")
    assert code == 0 and "74442 cycles" in out


def test_dnc_k_is_capped_at_the_pool_and_warned_about(tiny, paper, capsys):
    code, _, err = run(capsys, "solve", tiny, "--method", "dnc", "--k", "500")
    assert code == 0
    assert "warning: --k 500 is above the practical subgraph size of exact-clique (about 150 nodes)" in err
    # it hung building a 74,442-node subgraph; now refused before building it
    code, _, err = run(capsys, "solve", paper, "--method", "dnc", "--k", "1000000000")
    assert code == 2 and "a subgraph of 74,442 nodes (k capped at the pool size) is too large" in err


def test_solve_progress_shows_the_rounds(tiny, capsys):
    code, _, err = run(capsys, "solve", tiny, "--method", "greedy", "--progress")
    assert code == 0 and "round 0: mode 2, 2 unserviced, pool 4" in err
    code, _, err = run(capsys, "solve", tiny, "--method", "greedy", "--no-progress")
    assert code == 0 and "round 0" not in err


def _child_run(argv: list[str], timeout: float) -> tuple[int, str, float, float]:
    """Run ``rsbench ARGV`` in a subprocess: (exit status, stderr, wall seconds, peak RSS in GB of children)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "rsbench", *argv], capture_output=True, text=True, cwd=ROOT,
                          timeout=timeout)
    wall = time.perf_counter() - t0
    peak = max(before, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss) * 1024 / 1e9
    return proc.returncode, proc.stderr, wall, peak


@pytest.fixture(scope="module")
def big(tmp_path_factory):
    from rsbench.instances.generator import generate_sized

    path = tmp_path_factory.mktemp("big") / "g5000.json"
    save_instance(generate_sized(5000, 13, seed=0), path)
    return path


@pytest.mark.slow
def test_cycles_on_5000_trips_ends_within_60_s_under_4_gb(big):
    """The resource trial: it used to pass 6 GB RSS in 100 s with no output."""
    code, err, wall, peak = _child_run(["cycles", str(big)], timeout=120)
    assert code == 1 and "the memory budget" in err, err
    assert wall < 60 and peak < 4.0, (wall, peak)


@pytest.mark.slow
def test_greedy_on_5000_trips_shows_progress(big, tmp_path):
    """It used to run 300 s with no output; now the enumeration bars and each budget hit show within a minute."""
    proc = subprocess.Popen([sys.executable, "-m", "rsbench", "solve", str(big), "--method", "greedy", "--progress"],
                            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True, cwd=ROOT)
    lines = []
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not any("over budget" in line for line in lines):
            lines.append(proc.stderr.readline())
    finally:
        proc.kill()
        proc.wait(timeout=10)
    assert any("cycles (mode 1)" in line for line in lines), lines[-3:]
    assert any("mode-1 pool of 5000 trips over budget" in line and "halving" in line for line in lines), lines[-3:]
