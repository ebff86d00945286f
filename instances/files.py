"""Reading and writing files safely: clear errors in, nothing half-written or replaced out.

Reading (:func:`read_text`, :func:`load_json`):

- the path must be a regular file (a directory, a device such as
  ``/dev/zero`` or a FIFO is refused: reading them never ends or blocks);
- the bytes must be UTF-8 (a byte-order mark is accepted where asked, as
  Excel writes one before a CSV); an undecodable byte is reported with its
  line and offset;
- JSON must parse, nest at most :data:`MAX_DEPTH` levels (deeper input
  would exhaust Python's recursion limit in the parser or later) and hold
  no integer with more digits than Python converts (4300), or than the
  caller allows (``max_digits``: an instance file's numbers have at most 16
  digits, so they fit the int64 arrays they go into; the error names the
  field).

Writing (:func:`atomic_write_text`, :func:`atomic_write_files`):

- a regular file (or a new one) is written through a temporary file in the
  same folder and a rename, so a reader never sees half a file and a failed
  write leaves the old one untouched; a symlink is written *through* (the
  rename replaces its target, the link stays); an existing read-only file
  is refused rather than replaced;
- a character device (``/dev/null``, ``/dev/full``, a terminal) is written
  directly, never replaced by a regular file; anything else that is not a
  regular file (a directory, a FIFO, a socket) is refused;
- :func:`atomic_write_files` writes several files all or none: every
  temporary file is complete before the first rename, and if a later rename
  fails, the files already renamed are put back as they were.

Every failure is an :class:`OSError` whose ``filename`` is the path given
(the command line prints it in one line and exits 2).

:func:`same_file` tells whether two paths name one file (resolved path or
device and inode, so symlinks and hardlinks are caught), for refusing an
output that is one of the inputs.

Examples
--------
>>> import os, tempfile
>>> d = tempfile.mkdtemp()
>>> atomic_write_text(os.path.join(d, "a.txt"), "hello\\n")
>>> read_text(os.path.join(d, "a.txt"), error=ValueError)
'hello\\n'
>>> os.symlink("a.txt", os.path.join(d, "b.txt"))
>>> same_file(os.path.join(d, "a.txt"), os.path.join(d, "b.txt"))
True
>>> read_text(d, error=ValueError)
Traceback (most recent call last):
...
ValueError: ...: cannot read: it is a directory; expected a regular file
"""

from __future__ import annotations

import errno
import json
import os
import re
import stat
import tempfile
from pathlib import Path
from typing import Iterable, Mapping

__all__ = ["MAX_DEPTH", "read_text", "load_json", "atomic_write_text", "atomic_write_files", "same_file",
           "file_kind", "lone_surrogate"]

#: deepest nesting of arrays and objects accepted in a JSON input file
MAX_DEPTH = 64


def file_kind(mode: int) -> str:
    """``"a directory"``, ``"a character device"``, ... for a ``st_mode``."""
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "a special file"


def _line_of(data: bytes, offset: int) -> int:
    return data.count(b"\n", 0, offset) + 1


def read_text(path: str | os.PathLike, *, error: type[Exception], bom: bool = False) -> str:
    """The UTF-8 text of the regular file ``path``; ``error`` naming the file otherwise.

    With ``bom``, a leading UTF-8 byte-order mark is dropped.
    """
    path = Path(path)
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{path}: cannot read: it is {file_kind(st.st_mode)}; expected a regular file")
        data = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        return data.decode("utf-8-sig" if bom else "utf-8")
    except UnicodeDecodeError as exc:
        line = _line_of(data, exc.start)
        raise error(f"{path}:{line}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); "
                    "expected a UTF-8 file") from None


def _max_depth_bound(text: str) -> int:
    """An upper bound on the nesting depth of a JSON text (brackets in strings count too), at C speed."""
    import numpy as np

    brackets = text.encode("utf-8", "surrogatepass").translate(None, _NOT_BRACKETS)
    if not brackets:
        return 0
    a = np.frombuffer(brackets, dtype=np.uint8)
    return int(np.cumsum(np.where((a == 0x5B) | (a == 0x7B), 1, -1)).max())


_NOT_BRACKETS = bytes(c for c in range(256) if c not in b"[]{}")
_SURROGATE_ESCAPE = re.compile(r"\\u[dD][89a-fA-F][0-9a-fA-F]{2}")


def lone_surrogate(obj, text: str) -> str | None:
    """Where the parsed JSON ``obj`` (of ``text``) holds a lone surrogate, as a message; None if nowhere.

    ``"\\ud800"`` is valid JSON but no Unicode text: it could be neither
    printed nor written as UTF-8. Only texts with such an escape are walked.
    """
    if not _SURROGATE_ESCAPE.search(text):
        return None
    for where, node, _ in _walk(obj, ()):
        for t in (node, *(node.keys() if isinstance(node, dict) else ())):
            code = _surrogate(t) if isinstance(t, str) else None
            if code is not None:
                return f"{where or 'top level'}: a lone surrogate \\u{code:04x}; expected text that is valid Unicode"
    return None


def _surrogate(text: str) -> int | None:
    """The code point of the first lone surrogate of ``text`` (which UTF-8 cannot encode), or None."""
    try:
        text.encode("utf-8")
        return None
    except UnicodeEncodeError as exc:
        return ord(text[exc.start])


def _walk(obj, skip: tuple[str, ...]):
    """Every ``(path, value, depth)`` of a parsed document, iteratively (top-level keys in ``skip`` left out)."""
    stack = [("", obj, 0)]
    while stack:
        where, node, depth = stack.pop()
        yield where, node, depth
        if isinstance(node, dict):
            stack.extend((f"{where}.{k}" if where else str(k), v, depth + 1) for k, v in node.items()
                         if not (depth == 0 and k in skip))
        elif isinstance(node, list):
            stack.extend((f"{where}[{i}]", v, depth + 1) for i, v in enumerate(node))


class _TooLong(Exception):
    """An integer literal with more digits than allowed (not a ValueError, which json would report)."""


class _Literal(str):
    """An integer literal kept as text while the offending field is looked for."""


def load_json(path: str | os.PathLike, *, error: type[Exception], max_digits: int | None = None,
              skip: tuple[str, ...] = ()) -> object:
    """Parse the JSON file ``path`` (see the module docstring); ``error`` naming the file, line and column.

    With ``max_digits``, an integer with more digits is refused, naming its
    field (``trips[3].km``); the top-level keys in ``skip`` (free-form
    provenance such as ``meta``) may hold any integer of up to 4300 digits.
    """
    text = read_text(path, error=error)

    def too_long(literal: str) -> bool:
        return len(literal) - literal.startswith("-") > max_digits

    def whole(literal: str) -> int:
        if too_long(literal):
            raise _TooLong
        return int(literal)

    bad = None
    try:
        try:
            obj = json.loads(text, parse_int=whole if max_digits else None)
        except _TooLong:  # again, keeping long literals as text, to name the field
            obj = json.loads(text, parse_int=lambda s: _Literal(s) if too_long(s) else int(s))
            hits = [(w, v) for w, v, _ in _walk(obj, ()) if isinstance(v, _Literal)]
            outside = [(w, v) for w, v in hits if w.split(".")[0].split("[")[0] not in skip]
            if outside:
                bad = outside[-1]  # the walk is last-in first-out: the last hit comes first in the file
            else:
                obj = json.loads(text)  # the long numbers are all in the free-form part
    except json.JSONDecodeError as exc:
        raise error(f"{path}:{exc.lineno}:{exc.colno}: malformed JSON: {exc.msg}") from None
    except RecursionError:
        raise error(f"{path}: malformed JSON: nested too deeply for the parser; expected at most "
                    f"{MAX_DEPTH} levels") from None
    except ValueError:  # an integer of more than 4300 digits
        raise error(f"{path}: malformed JSON: an integer of more than 4300 digits") from None
    if bad is not None:
        raise error(f"{path}: {bad[0]}: {_short(bad[1])} has more than {max_digits} digits; "
                    f"expected a whole number below 10**{max_digits}")
    found = lone_surrogate(obj, text)
    if found is not None:
        raise error(f"{path}: {found}")
    if _max_depth_bound(text) > MAX_DEPTH:
        for where, node, depth in _walk(obj, ()):  # exact, only when the cheap bound says it may be too deep
            if depth >= MAX_DEPTH and isinstance(node, (dict, list)):
                raise error(f"{path}: {where}: nested more than {MAX_DEPTH} levels deep; expected a flatter "
                            "document")
    return obj


def _short(v) -> str:
    text = str(v)
    return text if len(text) <= 24 else f"{text[:10]}...{text[-4:]} ({len(text.lstrip('-'))} digits)"


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """Whether ``a`` and ``b`` name one file: same device and inode, or the same resolved path."""
    try:
        if os.path.samefile(a, b):
            return True
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _oserror(code: int, path, why: str) -> OSError:
    exc = OSError(code, why)
    exc.filename = str(path)
    return exc


class _Pending:
    """One file being written: its final target and temporary file, or a direct write to a device."""

    def __init__(self, path: str | os.PathLike, data: bytes):
        self.path = Path(path)
        self.data = data
        self.tmp: str | None = None
        self.target: Path | None = None  # the regular file the rename replaces (symlinks resolved)
        self.existed = False
        self.backup: str | None = None
        self.direct = False
        self.committed = False

    def prepare(self, keep_backup: bool) -> None:
        """Check the target and write the complete temporary file (nothing yet for a device)."""
        try:
            st = os.stat(self.path)  # follows symlinks
        except FileNotFoundError:
            st = None
        if st is not None and not stat.S_ISREG(st.st_mode):
            if stat.S_ISCHR(st.st_mode):
                self.direct = True  # /dev/null, /dev/full: written into, never replaced
                return
            raise _oserror(errno.EINVAL, self.path, f"it is {file_kind(st.st_mode)}; expected a regular file to write")
        if st is not None and not os.access(self.path, os.W_OK):
            raise _oserror(errno.EACCES, self.path, "the file is read-only; not replacing it")
        self.existed = st is not None
        self.target = Path(os.path.realpath(self.path))
        self.target.parent.mkdir(parents=True, exist_ok=True)
        fd, self.tmp = tempfile.mkstemp(prefix=f".{self.target.name}.", suffix=".tmp", dir=self.target.parent)
        try:
            mode = stat.S_IMODE(st.st_mode) if st is not None else 0o666 & ~_umask()
            os.fchmod(fd, mode)  # mkstemp makes 0600: keep the old file's mode, or the usual one
            _write_all(fd, self.data)
            os.fsync(fd)
        finally:
            os.close(fd)
        if keep_backup and self.existed:  # the old content, to put back if a later file fails
            backup = self.tmp + ".old"
            try:
                os.link(self.target, backup)
                self.backup = backup
            except OSError:  # no hardlinks on this file system: the set is then all-or-none up to renames
                pass

    def commit(self) -> None:
        if self.direct:
            fd = os.open(self.path, os.O_WRONLY)
            try:
                _write_all(fd, self.data)
            finally:
                os.close(fd)
        else:
            os.replace(self.tmp, self.target)
            self.tmp = None
        self.committed = True

    def undo(self) -> None:
        """Put the old file back after a commit (a device write cannot be undone)."""
        if not self.committed or self.direct:
            return
        if self.backup is not None:
            os.replace(self.backup, self.target)
            self.backup = None
        elif not self.existed:
            _unlink(self.target)

    def cleanup(self) -> None:
        for p in (self.tmp, self.backup):
            if p is not None:
                _unlink(p)
        self.tmp = self.backup = None


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _unlink(p) -> None:
    try:
        os.unlink(p)
    except FileNotFoundError:
        pass


def _as_bytes(content: str | bytes) -> bytes:
    return content.encode("utf-8") if isinstance(content, str) else bytes(content)


def atomic_write_files(files: Mapping[str | os.PathLike, str | bytes] | Iterable[tuple]) -> None:
    """Write every ``path -> content`` (text as UTF-8, or bytes), all of them or none.

    Raises
    ------
    OSError
        With ``filename`` set to the path that failed; no file of the set
        has changed then (a device written directly cannot be undone, so
        devices are written last).
    """
    items = list(files.items() if isinstance(files, Mapping) else files)
    pending = [_Pending(p, _as_bytes(c)) for p, c in items]
    done: list[_Pending] = []
    current = None
    try:
        for current in pending:
            current.prepare(keep_backup=len(pending) > 1)
        for current in sorted(pending, key=lambda w: w.direct):
            current.commit()
            done.append(current)
    except OSError as exc:
        for w in reversed(done):
            try:
                w.undo()
            except OSError:
                pass
        for w in pending:
            w.cleanup()
        if current is not None and not exc.filename:
            exc.filename = str(current.path)
        raise
    except BaseException:
        for w in pending:
            w.cleanup()
        raise
    for w in pending:
        w.cleanup()


def atomic_write_text(path: str | os.PathLike, text: str | bytes) -> None:
    """Write ``text`` to ``path`` atomically (see the module docstring)."""
    atomic_write_files([(path, text)])
