"""The safe reader and writer of rsbench.instances.files: what a write may and may not replace."""

from __future__ import annotations

import errno
import os
import stat
import subprocess

import pytest

from rsbench.instances.files import atomic_write_files, atomic_write_text, load_json, read_text, same_file


def test_a_symlink_is_written_through(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
    dangling = tmp_path / "dangling.json"
    dangling.symlink_to(tmp_path / "sub" / "made.json")
    atomic_write_text(dangling, "x")
    assert dangling.is_symlink() and (tmp_path / "sub" / "made.json").read_text() == "x"


def test_a_character_device_is_written_into_never_replaced():
    before = os.stat("/dev/null")
    atomic_write_text("/dev/null", "discarded")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev
    with pytest.raises(OSError) as exc:
        atomic_write_text("/dev/full", "x")
    assert exc.value.errno == errno.ENOSPC and exc.value.filename == "/dev/full"
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_other_special_files_and_read_only_files_are_refused(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(OSError, match="FIFO"):
        atomic_write_text(fifo, "x")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    with pytest.raises(OSError, match="directory"):
        atomic_write_text(tmp_path, "x")
    ro = tmp_path / "ro.txt"
    ro.write_text("keep")
    ro.chmod(0o444)
    immutable = os.access(ro, os.W_OK)  # root may write anything: make it immutable instead
    if immutable and subprocess.run(["chattr", "+i", str(ro)], capture_output=True).returncode:
        pytest.skip("running as root without chattr: no file is read-only")
    try:
        with pytest.raises(OSError, match="read-only"):
            atomic_write_text(ro, "x")
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(ro)], capture_output=True)
    assert ro.read_text() == "keep"


def test_the_mode_of_an_existing_file_is_kept(tmp_path):
    p = tmp_path / "script.sh"
    p.write_text("old")
    p.chmod(0o750)
    atomic_write_text(p, "new")
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o750 and p.read_text() == "new"


def test_several_files_are_written_all_or_none(tmp_path, monkeypatch):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text("old a")
    atomic_write_files({a: "new a", b: b"new b"})
    assert (a.read_text(), b.read_text()) == ("new a", "new b")
    # the second rename fails: the first is put back, the second untouched, no temporary file left
    real = os.replace
    calls = []

    def replace(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(errno.EIO, "simulated failure", str(dst))
        return real(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(OSError, match="simulated"):
        atomic_write_files({a: "newer a", b: "newer b"})
    monkeypatch.setattr(os, "replace", real)
    assert (a.read_text(), b.read_text()) == ("new a", "new b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.json"]


def test_reading_refuses_what_is_not_a_utf8_regular_file(tmp_path):
    p = tmp_path / "x.json"
    p.write_bytes(b'{"a":\n "\xe9"}')
    with pytest.raises(ValueError, match=r"x.json:2: not UTF-8 text \(byte 0xe9 at offset 8\)"):
        read_text(p, error=ValueError)
    with pytest.raises(ValueError, match="character device"):
        read_text("/dev/zero", error=ValueError)
    p.write_bytes(b"\xef\xbb\xbfid")
    assert read_text(p, error=ValueError, bom=True) == "id"


def test_json_digits_nesting_and_the_free_form_part(tmp_path):
    p = tmp_path / "x.json"
    p.write_text('{"trips": [{"km": 12345678901234567}], "meta": {"seed": 9223372036854775807}}')
    with pytest.raises(ValueError, match=r"trips\[0\].km: 12345678901234567 has more than 16 digits"):
        load_json(p, error=ValueError, max_digits=16, skip=("meta",))
    p.write_text('{"trips": [{"km": 5}], "meta": {"seed": 9223372036854775807, "s": "[[[[[[[[[["}}')
    assert load_json(p, error=ValueError, max_digits=16, skip=("meta",))["meta"]["seed"] == 2**63 - 1
    p.write_text('{"a": ' + "[" * 70 + "]" * 70 + "}")
    with pytest.raises(ValueError, match="nested more than 64 levels"):
        load_json(p, error=ValueError)


def test_same_file_sees_through_links(tmp_path):
    a = tmp_path / "a"
    a.write_text("x")
    os.link(a, tmp_path / "hard")
    (tmp_path / "soft").symlink_to(a)
    assert same_file(a, tmp_path / "hard") and same_file(a, tmp_path / "soft")
    assert same_file(tmp_path / "new", tmp_path / "." / "new")  # neither exists: the resolved paths
    assert not same_file(a, tmp_path / "new")
