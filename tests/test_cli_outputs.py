"""Outputs a user names: written through a FIFO and a symlink with the umask's mode, an
interrupted run leaves the old outputs as they were, a one-flight run has its own folder (the
output helper itself: tests/test_files.py)."""

from __future__ import annotations

import ctypes
import os
import stat
import tempfile
import threading
import time

import pytest

from alpha69 import cli
from cli_helpers import POLY


# --- destroys what it was given -----------------------------------------------------------------

def test_asm_into_fifo_writes_through_and_keeps_it(tmp_path, fifo, capsys):
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
    reader.start()
    assert cli.main(["asm", str(POLY), "-o", str(fifo)]) == 0
    reader.join(20)
    assert got and got[0].startswith(b"// alpha69") and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_asm_through_symlink_and_umask(tmp_path, capsys):
    target = tmp_path / "real.hex"
    target.write_text("old\n")
    os.chmod(target, 0o664)
    link = tmp_path / "link.hex"
    link.symlink_to(target)
    assert cli.main(["asm", str(POLY), "-o", str(link)]) == 0
    assert link.is_symlink() and target.read_text().startswith("// alpha69")
    assert stat.S_IMODE(os.stat(target).st_mode) == 0o664
    old = os.umask(0o022)
    try:
        assert cli.main(["asm", str(POLY), "-o", str(tmp_path / "new.hex")]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new.hex").st_mode) == 0o644


def test_interrupted_run_keeps_the_old_outputs(tmp_path, monkeypatch, capsys):
    from alpha69.sim.loop import outputs
    out = tmp_path / "r"
    out.mkdir()
    (out / "frames.csv").write_text("old frames\n")
    (out / "alpha.png").write_bytes(b"old plot")

    def ctrl_c(*a, **k):
        raise KeyboardInterrupt
    monkeypatch.setattr(outputs, "plot", ctrl_c)
    assert cli.main(["run", "--engine", "golden", "--fc", "3", "--seconds", "0.6",
                     "-o", str(out)]) == 130
    assert (out / "frames.csv").read_text() == "old frames\n"
    assert (out / "alpha.png").read_bytes() == b"old plot"
    assert sorted(p.name for p in out.iterdir()) == ["alpha.png", "frames.csv"]


def test_one_flight_run_has_its_own_folder():
    from argparse import Namespace
    from alpha69.cli.run import default_output
    from alpha69.sim.machines import machine
    wnc, dda = machine("wnc"), machine("dda")
    assert default_output(Namespace(input=None, fc=None, maneuver=None), wnc) == "build/run"
    assert default_output(Namespace(input=None, fc=3, maneuver="pullup"), wnc) == \
        "build/run/fc3-pullup"
    assert default_output(Namespace(input="x/t.csv", fc=None, maneuver=None), wnc) == \
        "build/run/t"
    assert default_output(Namespace(input=None, fc=None, maneuver=None), dda) == "build/run-dda"


def test_outputs_of_a_run_appear_together_or_not_at_all(tmp_path, capsys):
    """``run --json /dev/full``: once the error was clear but frames.csv and alpha.png were
    already there; now the device is written first and nothing else lands (not even the
    folder the run would have made)."""
    out = tmp_path / "new" / "run"
    assert cli.main(["run", "--engine", "golden", "--fc", "3", "--seconds", "0.6", "-o",
                     str(out), "--json", "/dev/full"]) == 1
    assert "/dev/full: error: cannot write: No space left on device" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("machine, window", [("wnc", ["--vcd-frames", "0:50"]),
                                             ("dda", ["--vcd-cycles", "0:300"])])
def test_ctrl_c_during_a_waveform_stops_at_once_and_leaves_nothing(tmp_path, monkeypatch, capsys,
                                                                   machine, window):
    """Once 23-56 s to act and a .vcd.tmp (up to 7 MB, 3.6 GB for the DDA) left behind; now
    the harness comes back to Python every fraction of a second (Ctrl-C is seen there) and the
    run's outputs discard what they staged. The interrupt comes while the Verilated model is
    writing the waveform: the main thread is inside the harness then."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))     # the raw waveform's folder
    out = tmp_path / "out"
    out.mkdir()
    sent = []
    runner = threading.get_ident()        # the test's thread (not the main one under xdist)

    def interrupt_when_the_waveform_grows():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if any(p.is_file() and p.stat().st_size > 1_000_000
                   for p in tmp_path.rglob("*.vcd*")):
                sent.append(time.monotonic())
                # Ctrl-C as Python delivers it: a KeyboardInterrupt at that thread's next
                # bytecode, i.e. once the harness hands control back
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(runner),
                                                           ctypes.py_object(KeyboardInterrupt))
                return
            time.sleep(0.02)
    watcher = threading.Thread(target=interrupt_when_the_waveform_grows, daemon=True)
    watcher.start()
    rc = cli.main(["run", "--machine", machine, "--engine", "verilator", "--fc", "3", "--seconds",
                   "1", "--vcd", str(out / "w.vcd"), *window, "-o", str(out / "r")])
    stopped = time.monotonic() - sent[0]
    assert rc == 130 and "interrupted" in capsys.readouterr().err
    assert stopped < 1, stopped          # without the slices: 3-3.5 s here (measured)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["out"]
