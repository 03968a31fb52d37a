"""The `alpha69` command line: subcommands work, bad input gives one line and a non-zero exit,
never a traceback."""

import subprocess
import sys

import pytest

from alpha69.cli import main


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "alpha69", *args], capture_output=True, text=True)


def test_demo_runs_poly_example(capsys):
    assert main(["demo"]) == 0
    out = capsys.readouterr().out
    assert "ROM " in out and "scratchpad " in out
    # p(0.5) = 0.05 + 0.3 - 0.0625 + 0.0125 - 0.003125 = 0.296875 (within Q15 rounding)
    line = next(l for l in out.splitlines() if l.strip().startswith("2 P"))
    assert abs(float(line.split()[-1]) - 0.296875) < 4e-4


def test_asm_then_exec(tmp_path, capsys):
    src = tmp_path / "t.s"
    src.write_text("    .var R\n    LOAD K\n    MUL K\n    STORE R\nidle: JMP idle\nK: .fix 0.5, 15\n")
    hexf = tmp_path / "t.hex"
    assert main(["asm", str(src), "-o", str(hexf)]) == 0
    assert main(["exec", str(hexf), "--instructions", "3", "--trace"]) == 0
    out = capsys.readouterr().out
    assert "MUL @" in out and "M[1]<-2000" in out     # 0.5 * 0.5 = 0.25 = 0x2000


@pytest.mark.parametrize("args,needle", [
    (["exec", "/nonexistent.hex"], "/nonexistent.hex"),
    (["exec", "{src}", "--set", "NOPE=1"], "NOPE"),
    (["exec", "{src}", "--set", "3=70000"], "16-bit"),
    (["demo", "--example", "missing.s"], "missing.s"),
])
def test_bad_input_is_one_line_no_traceback(tmp_path, args, needle):
    hexf = tmp_path / "ok.hex"
    src = tmp_path / "ok.s"
    src.write_text("idle: JMP idle\n")
    assert main(["asm", str(src), "-o", str(hexf)]) == 0
    r = run_cli(*[a.replace("{src}", str(hexf)) for a in args])
    assert r.returncode == 1
    assert "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and needle in r.stderr


def test_bad_hex_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.hex"
    bad.write_text("000\n001\nxyz\n")
    r = run_cli("exec", str(bad))
    assert r.returncode == 1 and f"{bad}:3" in r.stderr and "Traceback" not in r.stderr
