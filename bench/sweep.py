"""Sweeps: run every spec of a config, locally or on Dask, one JSONL record per run.

The config format is :mod:`rsbench.sweep_config`, the instance sources
:mod:`rsbench.sources`, one run :mod:`rsbench.execute`, the records
:mod:`rsbench.records`; this module schedules the runs and owns the
results file.

Results file: one JSON object per line (:class:`rsbench.records.Record`).
Each record is encoded first and written with a single ``os.write`` on a
descriptor opened with ``O_APPEND``, then ``fsync``-ed, so a kill (even
SIGKILL) leaves either the whole line or nothing. A rerun reads the file,
skips every run whose key is already there, reports every unreadable line
with its number (and skips it), and appends the rest. A second sweep on the
same file is refused: the sweep holds ``fcntl.flock`` on ``RESULTS.lock``.

Execution: serial in this process (``workers=1``), a local process pool
(``workers=N``), or a Dask distributed cluster (``scheduler=ADDRESS`` or a
``client``); the workers must have ``rsbench`` installed. A run that raises
becomes a record with status ``error`` and the message; an unavailable
method or subgraph solver becomes a record with status ``unavailable`` and
the reason, without running.
"""

from __future__ import annotations

import errno
import fcntl
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from .execute import execute
from .records import LineProblem, Record, RunSpec, read_records
from .sources import ConfigError, build_instance
from .sweep_config import SweepConfig, load_config, parse_config

__all__ = [
    "ConfigError",
    "SweepLockedError",
    "SweepConfig",
    "SweepSummary",
    "LineProblem",
    "load_config",
    "parse_config",
    "read_records",
    "ResultsFile",
    "build_instance",
    "execute",
    "run_sweep",
]


class SweepLockedError(RuntimeError):
    """Another sweep holds the lock on this results file."""


@dataclass
class SweepSummary:
    """Counts of a sweep: total runs, skipped as done, ran now, of which errors."""

    total: int = 0
    skipped: int = 0
    ran: int = 0
    errors: int = 0
    unavailable: int = 0
    problems: list[LineProblem] = field(default_factory=list)
    seconds: float = 0.0


# ---------------------------------------------------------------- results file


class ResultsFile:
    """An append-only JSONL results file held under an exclusive lock.

    Use as a context manager; :meth:`append` writes one record as one line
    with a single ``os.write`` (``O_APPEND``) followed by ``fsync``.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.lock_path = self.path.with_name(self.path.name + ".lock")
        self._lock_fd: int | None = None
        self._fd: int | None = None

    def __enter__(self) -> "ResultsFile":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise SweepLockedError(
                    f"{self.path}: another sweep is writing to this file (lock {self.lock_path} is held)"
                ) from None
            raise
        self._lock_fd = fd
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        # a last line without its newline must not swallow the next record
        size = os.fstat(self._fd).st_size
        if size:
            with open(self.path, "rb") as fh:
                fh.seek(size - 1)
                if fh.read(1) != b"\n":
                    self._write(b"\n")
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        if self._lock_fd is not None:
            fcntl.flock(self._lock_fd, fcntl.LOCK_UN)
            os.close(self._lock_fd)
            self._lock_fd = None

    def _write(self, data: bytes) -> None:
        n = os.write(self._fd, data)
        if n != len(data):  # only on a full disk; a torn tail is then reported on read
            raise OSError(errno.ENOSPC, f"{self.path}: short write ({n} of {len(data)} bytes)")
        os.fsync(self._fd)

    @property
    def descriptors(self) -> tuple[int, ...]:
        """The open descriptors (lock and results), for forked children to close."""
        return tuple(fd for fd in (self._lock_fd, self._fd) if fd is not None)

    def read(self) -> tuple[list[Record], list[LineProblem]]:
        return read_records(self.path)

    def append(self, record: Record) -> None:
        if self._fd is None:
            raise RuntimeError("ResultsFile.append outside its context manager")
        self._write((record.to_json() + "\n").encode("utf-8"))


# ---------------------------------------------------------------- the sweep


def _progress(total: int, enabled: bool, desc: str):
    from tqdm import tqdm

    return tqdm(total=total, unit="run", desc=desc, disable=not enabled, file=sys.stderr, dynamic_ncols=True)


def _iter_serial(specs: list[RunSpec]):
    for s in specs:
        yield execute(s.to_dict())


def _close_inherited(fds: tuple[int, ...]) -> None:
    """Pool initializer: a forked worker must not keep the results file's lock alive."""
    for fd in fds:
        try:
            os.close(fd)
        except OSError:
            pass


def _iter_pool(specs: list[RunSpec], workers: int, inherited: tuple[int, ...] = ()):
    with ProcessPoolExecutor(max_workers=workers, initializer=_close_inherited, initargs=(inherited,)) as ex:
        futures = [ex.submit(execute, s.to_dict()) for s in specs]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:
                fut.cancel()


def _iter_dask(specs: list[RunSpec], scheduler: str | None, client):
    from distributed import Client, as_completed as dask_completed

    own = client is None
    if own:
        client = Client(scheduler, timeout="30s")
    try:
        futures = [client.submit(execute, s.to_dict(), key=f"rsbench-run-{s.key}", pure=False) for s in specs]
        try:
            for fut in dask_completed(futures):
                yield fut.result()
        finally:
            client.cancel(futures)
    finally:
        if own:
            client.close()


def run_sweep(
    config: SweepConfig,
    out: str | os.PathLike,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    client: Any = None,
    progress: bool = True,
    retry_errors: bool = False,
    report_problem: Callable[[LineProblem], None] | None = None,
) -> SweepSummary:
    """Run every spec of ``config`` whose key is not yet in ``out``; append one record each.

    Parameters
    ----------
    workers : int
        1 runs in this process; N > 1 a local process pool of N.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); ``client`` an
        existing ``distributed.Client`` (takes precedence).
    retry_errors : bool
        Run again the runs whose only records have status ``error``.
    report_problem : callable, optional
        Called with each corrupt line found (default: print to stderr).

    Raises
    ------
    SweepLockedError
        If another sweep holds the results file.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers: expected a whole number >= 1, got {workers!r}")
    report_problem = report_problem or (lambda p: print(f"rsbench sweep: warning: {p}", file=sys.stderr))
    t0 = time.perf_counter()
    summary = SweepSummary(total=len(config.runs))
    with ResultsFile(out) as rf:
        done_records, problems = rf.read()
        summary.problems = problems
        for p in problems:
            report_problem(p)
        done: set[str] = set()
        for r in done_records:
            if not (retry_errors and r.status == "error"):
                done.add(r.key)
        pending = [s for s in config.runs if s.key not in done]
        summary.skipped = summary.total - len(pending)
        if scheduler is not None or client is not None:
            stream = _iter_dask(pending, scheduler, client)
        elif workers > 1 and len(pending) > 1:
            stream = _iter_pool(pending, workers, rf.descriptors)
        else:
            stream = _iter_serial(pending)
        with _progress(len(pending), progress, config.name or "sweep") as bar:
            for obj in stream:
                rec = Record.from_dict(obj)
                rf.append(rec)
                summary.ran += 1
                summary.errors += rec.status == "error"
                summary.unavailable += rec.status == "unavailable"
                bar.update(1)
                bar.set_postfix(errors=summary.errors, refresh=False)
    summary.seconds = time.perf_counter() - t0
    return summary
