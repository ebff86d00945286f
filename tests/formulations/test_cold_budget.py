"""An enumeration budget never counts JIT compilation, also on a cold numba cache."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_budget_holds_on_an_empty_numba_cache(tmp_path):
    """Compiling the kernels takes seconds; a 2 s budget must still see the whole (tiny) enumeration."""
    code = textwrap.dedent(
        """
        import time
        from rsbench.formulations.enumerate import enumerate_cycles
        from rsbench.instances.generator import generate_sized
        inst = generate_sized(20, 5, seed=0)
        t0 = time.perf_counter()
        pool = enumerate_cycles(inst.timetable, inst.params, 1, max_seconds=2.0)
        print(len(pool), round(time.perf_counter() - t0, 1))
        """
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, env=env, timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    cycles, seconds = p.stdout.split()
    assert int(cycles) > 0
    assert (tmp_path / "numba-cache").exists(), "the kernels were not compiled into the fresh cache"
