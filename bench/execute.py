"""One run of a sweep: a spec in, a record out, never an exception.

:func:`execute` is top-level and dict-in / dict-out, so it pickles to
process pools and Dask workers. The method runs through
:func:`rsbench.solvers.api.solve` (registry, availability, options, the
validator); every plan figure of the record comes from
:func:`rsbench.solvers.api.judge`.

A run whose options hold ``timeout = S`` or ``max_memory_gb = G`` runs in a
forked child: killed ``S`` wall seconds after it *starts* (record status
``limit``, "run timeout"), or refused memory past ``G`` GiB of address space
(a ``MemoryError`` becomes an ``error`` record). The child first imports the
method and compiles its kernels on a tiny instance
(:func:`rsbench.solvers.warmup.warm_up`) and only then caps its memory and
starts the clock, so neither a timeout nor the memory cap counts imports
or JIT compilation (on an empty numba cache, LLVM under a 2 GiB cap aborted
with "Unable to allocate section memory"). A child that dies (say,
killed by the kernel's OOM killer) gives an ``error`` record with its exit
code, never a crash of the sweep.

Every process the harness forks (this child, and the sweep's pool workers)
calls :func:`die_with_parent` first: on Linux the kernel sends it SIGKILL
when its parent dies (``PR_SET_PDEATHSIG``), elsewhere a thread watching
the parent's pid ends it within a second. So ``kill -9`` of a sweep leaves
no worker behind, with its memory and its copy of the results file.
"""

from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time
import traceback
from pathlib import Path

from .records import Record, RunSpec, utc_now
from .sources import build_instance
from .sweep_config import HARNESS_OPTIONS, MEMORY_OPTION, TIMEOUT_OPTION

__all__ = ["execute", "die_with_parent", "WARM_UP_TIMEOUT"]

#: seconds a child may spend on imports and compilation before its run starts
WARM_UP_TIMEOUT = 900.0


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _watch_parent(parent: int, interval: float) -> None:
    while True:
        time.sleep(interval)
        if os.getppid() != parent:
            os._exit(1)


def die_with_parent(parent: int, *, interval: float = 0.5) -> str:
    """End this (forked) process when the process ``parent`` dies; returns how (``"pdeathsig"`` or ``"watch"``).

    Linux: ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` through ctypes, then a check
    that the parent did not die before the call. Elsewhere, or if prctl
    fails: a daemon thread that polls :func:`os.getppid` every ``interval``
    seconds and exits when the parent is gone (the process was reparented).
    """
    how = "watch"
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0:
                how = "pdeathsig"
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before we could ask
        os._exit(1)
    if how == "watch":
        threading.Thread(target=_watch_parent, args=(parent, interval), daemon=True, name="rsbench-parent-watch").start()
    return how


def _solve(instance, method: str, *, seed: int = 0, **options):
    """Indirection to :func:`rsbench.solvers.api.solve` (tests replace it)."""
    from .solvers.api import solve

    return solve(instance, method, seed=seed, **options)


def _instance_info(inst) -> dict:
    tt = inst.timetable
    return {"name": inst.name, "trips": int(tt.n_trips), "stations": int(tt.network.n_stations), "days": int(tt.days)}


def _scalar_extras(raw: dict, limit: int = 30) -> dict:
    out = {}
    for k, v in (raw or {}).items():
        if isinstance(v, (bool, int, float, str)) and not (isinstance(v, str) and len(v) > 200):
            if isinstance(v, float) and not math.isfinite(v):
                continue  # NaN / inf are not JSON (records are written with allow_nan=False)
            out[str(k)] = v
        if len(out) >= limit:
            break
    return out


def _num(v):
    if v is None:
        return None
    if isinstance(v, bool):
        return v
    try:
        f = float(v)
    except (TypeError, ValueError):
        return None
    if f != f or f in (float("inf"), float("-inf")):
        return None
    return int(f) if f.is_integer() and not isinstance(v, float) else f


def _method_options(spec: RunSpec) -> dict:
    return {k: v for k, v in spec.options.items() if k not in HARNESS_OPTIONS}


def _check_available(spec: RunSpec) -> str:
    """Empty string if the run can start, else why not (the method, or a solver an option names)."""
    import dataclasses

    from .solvers import registry

    names = [spec.method]
    cls = registry.get_method(spec.method).options_class()
    if cls is not None:
        for f in dataclasses.fields(cls):
            if f.metadata.get("registry") == "subgraph_solvers":
                names.append(spec.options.get(f.name, f.default))
    for name in names:
        av = registry.availability(name)
        if not av:
            return f"{name}: {av.reason or 'unavailable'}"
    return ""


def _fill_from_result(rec: Record, result) -> None:
    from .solvers.result import relative_gap

    rec.status = getattr(result.status, "value", str(result.status))
    rec.termination = str(result.termination or "")
    if rec.status in ("error", "unavailable"):
        rec.message = rec.termination
    m = dict(result.metrics or {})
    for name in ("empty_km", "full_km", "trains", "weight"):
        v = _num(m.get(name))
        setattr(rec, name, int(v) if name == "trains" and v is not None else v)
    for name in ("complete", "valid"):
        if name in m:
            setattr(rec, name, bool(m[name]))
    if m.get("violations") and not rec.message:
        rec.message = "plan rejected by the validator: " + "; ".join(map(str, m["violations"][:3]))[:1000]
    rec.objective = _num(result.objective)
    rec.bound = _num(result.bound)
    objective_name = str(m.get("objective_name", "empty-km"))  # what objective and bound measure
    rec.extra["objective_name"] = objective_name
    obj = rec.empty_km if rec.empty_km is not None and objective_name == "empty-km" else rec.objective
    rec.gap = relative_gap(obj, rec.bound) if rec.bound is not None else None
    cycles = (result.raw or {}).get("cycles")
    if isinstance(cycles, int) and not isinstance(cycles, bool):
        rec.cycles = cycles
    qpu = getattr(result, "qpu_seconds", 0.0)
    rec.qpu_seconds = None if qpu is None else (_num(qpu) or 0.0)  # None: a quantum backend that did not say
    if getattr(result, "cpu_seconds", 0.0):
        rec.cpu_seconds = _num(result.cpu_seconds)
    rec.extra.update(_scalar_extras(result.raw))
    ids = (result.raw or {}).get("job_ids")
    if isinstance(ids, list) and ids:
        rec.extra["job_ids"] = [str(j) for j in ids[:1000]]
    rounds = (result.raw or {}).get("rounds")
    if isinstance(rounds, list) and rounds and all(isinstance(r, dict) for r in rounds):
        # totals over the outer loop's rounds (subgraph iterations, pool sizes, seconds per stage)
        numeric = {k for r in rounds for k, v in r.items() if isinstance(v, (int, float))}
        for key in sorted(numeric - {"round", "mode"}):
            vals = [r[key] for r in rounds if isinstance(r.get(key), (int, float)) and not isinstance(r[key], bool)]
            if vals:
                rec.extra[f"total_{key}"] = _num(sum(vals))
    rec.extra["solver_seconds"] = _num(result.seconds)
    if result.version:
        rec.extra["solver_version"] = str(result.version)[:200]


def execute(spec_dict: dict) -> dict:
    """Run one spec and return its record as a dict; never raises for a failed run."""
    spec = RunSpec.from_dict(spec_dict)
    if not any(k in spec.options for k in HARNESS_OPTIONS):
        return _execute_here(spec)
    return _execute_in_child(spec)


def _child(spec_dict: dict, conn, parent: int) -> None:
    try:
        die_with_parent(parent)
        spec = RunSpec.from_dict(spec_dict)
        if not _check_available(spec):
            try:
                from .solvers.warmup import warm_up

                warm_up(spec.method, _method_options(spec))
            except Exception:  # noqa: BLE001 - the run itself reports what fails
                pass
        gb = spec.options.get(MEMORY_OPTION)
        if gb is not None:  # after the warm-up: LLVM compiling numba kernels is not the run's memory
            import resource

            cap = int(float(gb) * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
        conn.send("ready")
        conn.send(_execute_here(spec))
    finally:
        conn.close()


def _execute_in_child(spec: RunSpec) -> dict:
    import multiprocessing as mp

    timeout = spec.options.get(TIMEOUT_OPTION)
    timeout = None if timeout is None else float(timeout)
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    started = utc_now()
    proc = ctx.Process(target=_child, args=(spec.to_dict(), send, os.getpid()), daemon=False)
    proc.start()
    send.close()
    out, timed_out, t0 = None, False, time.perf_counter()
    try:
        if recv.poll(WARM_UP_TIMEOUT) and recv.recv() == "ready":
            t0 = time.perf_counter()  # the run's clock starts after imports and compilation
            if recv.poll(timeout):
                out = recv.recv()
            else:
                timed_out = True
    except EOFError:  # the child died without sending its record
        pass
    finally:
        recv.close()
    if proc.is_alive():
        proc.kill()
    proc.join()
    if out is not None:
        return out
    rec = Record(spec=spec, status="limit", wall_seconds=time.perf_counter() - t0, started_at=started)
    rec.provenance()
    if timed_out:
        rec.termination = f"run timeout: killed after {timeout:g} s wall"
        rec.message = f"did not finish within the run timeout of {timeout:g} s (killed)"
    else:
        code = proc.exitcode
        why = " (SIGKILL: out of memory?)" if code == -9 else ""
        rec.status = "error"
        rec.termination = "run process died"
        rec.message = f"the run's process died with exit code {code}{why} after {rec.wall_seconds:.0f} s"
    rec.cpu_seconds = None
    rec.qpu_seconds = 0.0
    return rec.to_dict()


def _execute_here(spec: RunSpec) -> dict:
    rec = Record(spec=spec, status="error", wall_seconds=0.0, started_at=utc_now())
    rec.provenance()
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        why = _check_available(spec)
        if why:
            rec.status, rec.message, rec.termination = "unavailable", why, "not run"
        else:
            inst = build_instance(spec.instance)
            rec.instance_info = _instance_info(inst)
            if "file" in spec.instance:
                rec.instance_info["sha256"] = spec.instance["sha256"]
            result = _solve(inst, spec.method, seed=spec.seed, **_method_options(spec))
            if result.plan is not None and "valid" not in (result.metrics or {}):
                from .solvers.api import judge

                judge(result, inst)
            _fill_from_result(rec, result)
    except Exception as exc:  # a failed run is a record, not a crash
        rec.status = "error"
        rec.message = f"{type(exc).__name__}: {exc}"[:2000]
        tb = traceback.extract_tb(exc.__traceback__)[-3:]
        rec.extra["traceback"] = " | ".join(f"{Path(f.filename).name}:{f.lineno} in {f.name}" for f in tb)
    rec.wall_seconds = time.perf_counter() - t0
    if rec.cpu_seconds is None:
        rec.cpu_seconds = time.process_time() - c0
    if rec.qpu_seconds is None and rec.status in ("error", "unavailable"):
        rec.qpu_seconds = 0.0  # nothing ran on a QPU
    return rec.to_dict()
