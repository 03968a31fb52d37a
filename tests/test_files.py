"""alpha69.files: output paths (regular file, symlink, FIFO, folder, modes, output sets) and the
readers' one-line errors. Never a real device: a regression would replace it."""

from __future__ import annotations

import os
import stat
import threading
import time

import pytest

from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder, check_writable, write_text_atomic
from alpha69.readers import read_text, read_toml


def test_new_file_mode_follows_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "a.txt", "x")
        os.umask(0o077)
        write_text_atomic(tmp_path / "b.txt", "x")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "a.txt").st_mode) == 0o644
    assert stat.S_IMODE(os.stat(tmp_path / "b.txt").st_mode) == 0o600


def test_existing_file_keeps_its_mode(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("old")
    os.chmod(p, 0o640)
    write_text_atomic(p, "new")
    assert p.read_text() == "new"
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o640


def test_symlink_is_written_through(tmp_path):
    target = tmp_path / "real.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    write_text_atomic(link, "new")
    assert link.is_symlink()
    assert target.read_text() == "new"


def test_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "link.txt"
    link.symlink_to(tmp_path / "later.txt")
    write_text_atomic(link, "x")
    assert link.is_symlink() and (tmp_path / "later.txt").read_text() == "x"


def test_fifo_is_written_directly(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
    reader.start()
    write_text_atomic(fifo, "through the pipe")
    reader.join(10)
    assert got == [b"through the pipe"]
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)          # still a FIFO, not a regular file


def test_fifo_without_a_reader_waits_and_says_so(tmp_path, capsys):
    """Once it blocked for ever in silence: now the wait is said on stderr, and the write goes
    through when a reader comes."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []

    def late_reader():
        time.sleep(2.5)
        got.append(open(fifo, "rb").read())
    reader = threading.Thread(target=late_reader, daemon=True)
    reader.start()
    write_text_atomic(fifo, "after a while")
    reader.join(10)
    assert got == [b"after a while"]
    assert "pipe: waiting for a reader of the FIFO (Ctrl-C to stop)" in capsys.readouterr().err


def test_symlink_to_fifo(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    link = tmp_path / "link"
    link.symlink_to(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
    reader.start()
    write_text_atomic(link, "abc")
    reader.join(10)
    assert got == [b"abc"] and link.is_symlink() and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_folder_refused(tmp_path):
    with pytest.raises(UserError, match="is a directory"):
        check_writable(tmp_path)
    with pytest.raises(UserError, match="does not exist"):
        check_writable(tmp_path / "no" / "x.txt")


def test_unwritable_folder_refused(tmp_path):
    with pytest.raises(UserError, match="cannot write"):
        check_writable("/proc/x/a.vcd")
    with pytest.raises(UserError):
        check_folder("/proc/x")
    (tmp_path / "f").write_text("")
    with pytest.raises(UserError, match="not a folder"):
        check_folder(tmp_path / "f")
    with pytest.raises(UserError, match="not a folder"):
        check_folder(tmp_path / "f" / "sub")
    assert check_folder(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"


def test_output_set_all_or_nothing(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("old a")
    b.write_text("old b")
    outs = OutputSet()
    oa, ob = outs.add(a), outs.add(b)
    with pytest.raises(ZeroDivisionError):
        with outs:
            oa.stage().write_text("new a")
            ob.stage().write_text("new b")
            1 / 0
    assert a.read_text() == "old a" and b.read_text() == "old b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]   # no temp files
    with outs:
        oa.stage().write_text("new a")
        ob.stage().write_text("new b")
    assert a.read_text() == "new a" and b.read_text() == "new b"


def test_output_set_makes_folder_at_commit(tmp_path):
    folder = tmp_path / "run" / "fc3"
    outs = OutputSet()
    o = outs.add(folder / "x.csv", folder=folder)
    assert not folder.exists()
    with outs:
        o.stage().write_text("1")
    assert (folder / "x.csv").read_text() == "1"


def test_read_text_errors(tmp_path):
    bad = tmp_path / "bad.s"
    bad.write_bytes(b"ok\nalso ok\n\xff\xfe nope\n")
    with pytest.raises(UserError, match=r"bad.s:3:1: error: not UTF-8"):
        read_text(bad)
    with pytest.raises(UserError, match="is a directory"):
        read_text(tmp_path)
    bom = tmp_path / "bom.txt"
    bom.write_bytes(b"\xef\xbb\xbfhello")
    assert read_text(bom) == "hello"


def test_read_toml_errors(tmp_path):
    p = tmp_path / "a.toml"
    p.write_bytes(b"\x00\xff\x80")
    with pytest.raises(UserError, match="not UTF-8"):
        read_toml(p)
    p.write_text("x = 1\ny = \n")
    with pytest.raises(UserError, match=r"a.toml:2:5: error: not valid TOML"):
        read_toml(p)
    with pytest.raises(UserError, match="is a directory"):
        read_toml(tmp_path)
    p.write_bytes(b"\xef\xbb\xbfx = 1\n")
    assert read_toml(p) == {"x": 1}


def test_read_only_file_refused(tmp_path, monkeypatch):
    """As a shell's `>` would; os.access is patched because root may write anything."""
    import alpha69.files as files
    p = tmp_path / "ro.txt"
    p.write_text("keep")
    real = os.access
    monkeypatch.setattr(files.os, "access",
                        lambda path, mode: False if str(path) == str(p) else real(path, mode))
    with pytest.raises(UserError, match="read-only"):
        write_text_atomic(p, "new")
    assert p.read_text() == "keep"
