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
(not JSON, or not a record of the schema: a wrong type, a number out of
range) with its number and skips it, and appends the rest. A second sweep
on the same file is refused: the sweep holds ``fcntl.flock`` on the results
file itself, so the lock is the file's (its inode's), whichever name,
symlink or hardlink reaches it. The results file must be a regular file (or
not exist yet); it must not be the config or an instance file of the sweep
(checked by ``rsbench sweep``).

Processes: every process forked while a results file is open closes its
copy of the descriptor (:func:`os.register_at_fork`), so only the sweep
holds the lock; pool workers and run children die with their parent
(:func:`rsbench.execute.die_with_parent`), so ``kill -9`` of a sweep leaves
no process behind and the rerun resumes at once. A pool worker that dies
(the kernel's OOM killer) stops the sweep with :class:`WorkerDiedError`; the
runs it had not finished have no record and run on the next resume.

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

from .execute import die_with_parent, execute
from .records import LineProblem, Record, RunSpec, read_records
from .sources import ConfigError, build_instance
from .sweep_config import SweepConfig, load_config, parse_config

__all__ = [
    "ConfigError",
    "SweepLockedError",
    "WorkerDiedError",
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


class WorkerDiedError(RuntimeError):
    """A process-pool worker died (killed, out of memory); the runs without a record run on resume."""


#: descriptors of the open results files of this process, closed in every forked child
_OPEN_FDS: set[int] = set()


def _close_in_child() -> None:
    for fd in list(_OPEN_FDS):
        try:
            os.close(fd)
        except OSError:
            pass
    _OPEN_FDS.clear()


os.register_at_fork(after_in_child=_close_in_child)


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
    """An append-only JSONL results file held under an exclusive lock on the file itself.

    Use as a context manager; :meth:`append` writes one record as one line
    with a single ``os.write`` (``O_APPEND``) followed by ``fsync``.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._fd: int | None = None
        self._created = False

    def __enter__(self) -> "ResultsFile":
        import stat

        from .instances.files import file_kind

        try:
            st = os.stat(self.path)
        except FileNotFoundError:
            st = None
        if st is not None and not stat.S_ISREG(st.st_mode):
            raise ConfigError(f"{self.path}: it is {file_kind(st.st_mode)}; expected a results file (JSONL)")
        self._created = st is None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise SweepLockedError(f"{self.path}: another sweep is writing to this file (it is locked)") from None
            raise
        self._fd = fd
        _OPEN_FDS.add(fd)
        try:
            # a last line without its newline must not swallow the next record
            size = os.fstat(fd).st_size
            if size:
                with open(self.path, "rb") as fh:
                    fh.seek(size - 1)
                    if fh.read(1) != b"\n":
                        self._write(b"\n")
        except BaseException:
            self.__exit__()
            raise
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            if self._created and os.fstat(self._fd).st_size == 0:  # nothing written: leave nothing behind
                try:
                    os.unlink(os.path.realpath(self.path))
                except OSError:
                    pass
            _OPEN_FDS.discard(self._fd)
            os.close(self._fd)  # releases the lock
            self._fd = None

    def _write(self, data: bytes) -> None:
        try:
            n = os.write(self._fd, data)
        except OSError as exc:
            exc.filename = str(self.path)
            raise
        if n != len(data):  # only on a full disk; a torn tail is then reported on read
            raise OSError(errno.ENOSPC, f"short write ({n} of {len(data)} bytes)", str(self.path))
        os.fsync(self._fd)

    @property
    def descriptors(self) -> tuple[int, ...]:
        """The open descriptor (the results file and its lock), which forked children close."""
        return () if self._fd is None else (self._fd,)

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


def _worker_init(parent: int) -> None:
    """Pool initializer: die with the sweep (the results file was closed at the fork)."""
    _close_in_child()
    die_with_parent(parent)


def _iter_pool(specs: list[RunSpec], workers: int):
    from concurrent.futures.process import BrokenProcessPool

    with ProcessPoolExecutor(max_workers=workers, initializer=_worker_init, initargs=(os.getpid(),)) as ex:
        futures = [ex.submit(execute, s.to_dict()) for s in specs]
        try:
            for fut in as_completed(futures):
                try:
                    yield fut.result()
                except BrokenProcessPool:
                    raise WorkerDiedError(
                        "a worker process died (killed, or out of memory: see dmesg); the runs without a record "
                        "run again on resume (options.max_memory_gb and options.timeout isolate such runs)"
                    ) from None
        finally:
            for fut in futures:
                fut.cancel()


def _connect(scheduler: str):
    """A Dask client of ``scheduler``; ConfigError naming it when it cannot be reached."""
    from distributed import Client

    try:
        return Client(scheduler, timeout="30s")
    except (OSError, ValueError, TypeError) as exc:  # a malformed address, nobody listening, a timeout
        raise ConfigError(f"--scheduler {scheduler}: cannot connect: {exc}") from None


def _iter_dask(specs: list[RunSpec], client):
    from distributed import as_completed as dask_completed

    futures = [client.submit(execute, s.to_dict(), key=f"rsbench-run-{s.key}", pure=False) for s in specs]
    try:
        for fut in dask_completed(futures):
            yield fut.result()
    finally:
        client.cancel(futures)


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
    own = client is None and scheduler is not None
    if own:
        client = _connect(scheduler)  # before the results file is created or locked
    try:
        _run(config, out, summary, workers, client, progress, retry_errors, report_problem)
    finally:
        if own:
            client.close()
    summary.seconds = time.perf_counter() - t0
    return summary


def _run(config, out, summary: SweepSummary, workers, client, progress, retry_errors, report_problem) -> None:
    """The sweep inside its locked results file (see :func:`run_sweep`); fills ``summary``."""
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
        if client is not None:
            stream = _iter_dask(pending, client)
        elif workers > 1 and len(pending) > 1:
            stream = _iter_pool(pending, workers)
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
