"""``alpha69 debug`` as a person uses it: scripts of commands (``-x``) on both machines and
engines, bad input answered in one line with the prompt back, and one session at a terminal
(a pseudo-terminal: the prompt, tab completion, the history kept)."""

from __future__ import annotations

import os
import pty
import re
import select
import sys
import time

import pytest

from alpha69 import cli

PROGRAM = """
        .input  U, 1
        .output Y, 2
        .input  K, 3
start:  LOAD    U
        ADD     K
        STORE   Y
idle:   JMP     idle
"""


def _debug(capsys, tmp_path, script: str, *args, rc=0) -> list[str]:
    path = tmp_path / "script.dbg"
    path.write_text(script)
    got = cli.main(["debug", *map(str, args), "-x", str(path)])
    out, err = capsys.readouterr()
    assert got == rc, out + err
    assert "Traceback" not in out + err
    return out.splitlines()


@pytest.fixture
def prog(tmp_path):
    path = tmp_path / "add.s"
    path.write_text(PROGRAM)
    return path


def _value(lines, name: str) -> list[int]:
    """The decimal values ``print`` showed for ``name`` (``A = 0x002b  43 ...``)."""
    out = []
    for line in lines:
        m = re.match(rf"{name} = (0x[0-9a-f]+)\s+(-?\d+)|{name} = (\d+)  \(0x", line)
        if m:
            out.append(int(m.group(2) if m.group(2) else m.group(3)))
    return out


@pytest.mark.parametrize("engine", ["golden", "verilator"])
def test_step_an_add_and_break_at_a_label(capsys, tmp_path, prog, engine):
    script = "set U 40\nset K 3\nstep\nprint pc a\nstep\nprint pc a\nbreak idle\ncont\n" \
             "print Y\ndisasm\n"
    lines = _debug(capsys, tmp_path, script, prog, "--engine", engine)
    pcs, accs = _value(lines, "PC"), _value(lines, "A")
    assert pcs[1] == pcs[0] + 1 and accs[1] == accs[0] + 3 == 43       # ADD K: PC + 1, A + K
    stop = lines.index("(a69) cont") + 1
    assert lines[stop].startswith("breakpoint at clock")
    assert "<idle>" in lines[stop + 2] and lines[stop + 2].startswith("=>")
    assert "add.s:" in lines[stop + 2] and "JMP" in lines[stop + 2]     # the source line
    assert _value(lines, r"Y \[2\]") == [43]


def test_golden_and_verilator_show_the_same_machine(capsys, tmp_path):
    """The alpha program (the built-in one), 400 instructions in, on both engines."""
    script = "set AZ -1.0\nset VT 600.0\nset QB 300.0\nstep 400\ninfo\nx 0-30\n"
    got = [_debug(capsys, tmp_path, script, "--engine", e) for e in ("golden", "verilator")]
    assert got[0] == got[1]
    assert any(line.startswith("clock ") and "400 instructions" in line for line in got[0])
    az = next(line for line in got[0] if line.startswith(" 1 AZ"))
    assert "-4096" in az and "= -1 (x AZ_FS 8)" in az      # -1 g: -1/8 of full scale


def test_bad_input_is_one_line_and_the_debugger_carries_on(capsys, tmp_path, prog):
    script = ("break nosuch\nbreak 300\nx 5-2\nprint 99\nfrobnicate\nstep -1\nset a\n"
              "print \"open\nupset ff:nothing.here:now:1\ncont\nstepi 3\nprint a\n")
    lines = _debug(capsys, tmp_path, script, prog, "--engine", "golden", rc=1)
    errors = [line for line in lines if line.startswith("error: ")]
    assert len(errors) == 11                        # one line each, stepi inside a word too
    assert "no label 'nosuch'" in errors[0] and "out of range" in errors[1]
    assert "runs for ever" in errors[9] and "verilator or amaranth" in errors[10]
    assert lines[-2] == "(a69) print a" and lines[-1].startswith("A = 0x")


def test_unknown_engine_and_file_are_one_line(capsys, tmp_path, prog):
    assert cli.main(["debug", str(prog), "--engine", "gates"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--engine verilator" in err
    assert cli.main(["debug", str(tmp_path / "none.hex")]) == 1
    assert "no such file" in capsys.readouterr().err


def test_dda_script(capsys, tmp_path):
    from alpha69.firmware.dda.classic import PATCHES
    script = ("break cos\ncont\nprint sin\ndelete\nwatch sin > 1000\ncont\nprint sin\n"
              "watch\nstepi 3\ndisasm\nframe\ninfo\nupset y:sin:200:4\n")
    lines = _debug(capsys, tmp_path, script, "--machine", "dda", PATCHES / "circle.dda")
    i = lines.index("(a69) cont")
    assert lines[i + 1] == "breakpoint at clock 960"           # cos, unit 0, of cycle 1
    j = lines.index("(a69) cont", i + 1)
    assert lines[j + 1].startswith("watch sin > 1000 changed")
    sin = [int(line.split()[2]) for line in lines if line.startswith("sin = ")]
    assert sin[0] == 0 and sin[1] >= 1000
    assert any("bit 3" in line for line in lines)
    assert "upset y:sin:200:4: due at clock 192024" in lines      # sin: unit 1, bit 4


def test_at_a_terminal(tmp_path, prog):
    env = dict(os.environ, ALPHA69_DEBUG_HISTORY=str(tmp_path / "history"), TERM="dumb")
    pid, fd = pty.fork()
    if pid == 0:                                    # the child: the debugger at a terminal
        os.execve(sys.executable, [sys.executable, "-m", "alpha69", "debug", str(prog),
                                   "--engine", "golden"], env)

    def until(text: str, timeout: float = 30.0) -> str:
        seen, end = b"", time.monotonic() + timeout
        while text.encode() not in seen and time.monotonic() < end:
            if select.select([fd], [], [], 0.5)[0]:
                try:
                    seen += os.read(fd, 4096)
                except OSError:
                    break
        return seen.decode(errors="replace")

    try:
        assert "(a69) " in until("(a69) ")
        os.write(fd, b"brea\tidle\n")             # tab completes the command
        assert "breakpoint at idle" in until("(a69) ")
        os.write(fd, b"print nothing\n")
        got = until("(a69) ")
        assert "error: no scratchpad word 'nothing'" in got and got.rstrip().endswith("(a69)")
        os.write(fd, b"cont\n")
        assert "<idle>" in until("(a69) ")
        os.write(fd, b"quit\n")
        until("\n", 10)
    finally:
        _, status = os.waitpid(pid, 0)
        os.close(fd)
    assert os.waitstatus_to_exitcode(status) == 0
    assert "break idle" in (tmp_path / "history").read_text()
