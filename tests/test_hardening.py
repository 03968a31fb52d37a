"""Issue 12, case by case: every bad input one line and exit 1 (no traceback, the given path left
as it was), nothing claimed that was not done, outputs written through symlinks and into FIFOs,
help and messages that say what they mean. The fuzzing is tests/test_fuzz_readers.py, the output
helper tests/test_files.py, the waveforms tests/test_vcd.py."""

from __future__ import annotations

import os
import stat
import threading
import time
from pathlib import Path

import pytest

from alpha69 import cli
from alpha69.cli import options as argtypes
from alpha69.errors import UserError

ROOT = Path(__file__).parents[1]
POLY = ROOT / "firmware" / "wnc" / "examples" / "poly.s"


def one_line_error(capsys, argv, *, rc=1):
    got = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert got == rc, err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err and "np.float64" not in err
    return err


@pytest.fixture
def fifo(tmp_path):
    p = tmp_path / "fifo"
    os.mkfifo(p)
    return p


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


# --- tracebacks instead of errors -----------------------------------------------------------------

BAD_BYTES = b"\x00\xff\xfe binary \x80"


@pytest.mark.parametrize("make_argv, words", [
    (lambda d: ["asm", d / "fix.s", "-o", d / "o.hex"], "not a finite number"),
    (lambda d: ["run", "--aircraft", d / "bin.toml", "-o", d / "r"], "not UTF-8"),
    (lambda d: ["run", "--sensor-errors", d / "bin.toml", "-o", d / "r"], "not UTF-8"),
    (lambda d: ["fly", "--fc", "3", "--sensor-errors", d / "bin.toml", "-o", d / "t.csv"],
     "not UTF-8"),
    (lambda d: ["fit", d], "is a directory"),
    (lambda d: ["fit", d / "bin.toml", "-o", d / "x.inc"], "not UTF-8"),
    (lambda d: ["run", "--seconds", "inf"], "--seconds"),
    (lambda d: ["run", "--seconds", "0"], "--seconds"),
    (lambda d: ["run", "--seed", "-5"], "--seed"),
    (lambda d: ["fly", "--fc", "3", "--seed", "-5", "-o", d / "t.csv"], "--seed"),
    (lambda d: ["accuracy", "--seconds", "0.1", "-o", d / "a.md"], "at least 1 s"),
    (lambda d: ["run", "-o", "/proc/x"], "cannot"),
    (lambda d: ["run", "-o", d / "fifo"], "not a folder"),
    (lambda d: ["run", "-o", d / "file.hex"], "not a folder"),
    (lambda d: ["timing", "--json", "/proc/x/t.json"], "cannot write"),
    (lambda d: ["accuracy", "-o", "/proc/x/a.md"], "cannot write"),
    (lambda d: ["verilog", "-o", "/proc/x"], "cannot"),
    (lambda d: ["reproduce", "--plots", "/proc/x", "--output", d / "r.md"], "cannot"),
    (lambda d: ["reproduce", "--output", "/proc/x/r.md"], "cannot write"),
    (lambda d: ["exec", d / "file.hex", "--engine", "verilator", "--vcd", "/proc/x/a.vcd"],
     "cannot write"),
    (lambda d: ["fly", "--fc", "3", "-o", d / "t.csv", "--plot", "/proc/x/a.png"],
     "cannot write"),
    (lambda d: ["disasm", d / "file.hex", "-o", "/proc/x/a.s"], "cannot write"),
    (lambda d: ["asm", POLY, "-o", d / "o.hex", "--listing", "/proc/x/a.lst"], "cannot write"),
])
def test_bad_input_fails_fast_in_one_line(tmp_path, capsys, make_argv, words):
    (tmp_path / "fix.s").write_text(".fix 1e400, 15\n")
    (tmp_path / "bin.toml").write_bytes(BAD_BYTES)
    (tmp_path / "file.hex").write_text("not a ROM\n")
    os.mkfifo(tmp_path / "fifo")
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.perf_counter()
    err = one_line_error(capsys, make_argv(tmp_path))
    assert words in err
    assert time.perf_counter() - t0 < 20            # checked before the work, not after it
    assert sorted(p.name for p in tmp_path.iterdir()) == before     # nothing written
    assert not Path("/proc/x").exists()


def test_heavy_aircraft_is_no_trim_not_linalg(tmp_path):
    from alpha69.sim.world.aircraft import DEFAULT_PATH, load_aircraft
    from alpha69.sim.world.trim import trim
    p = tmp_path / "heavy.toml"
    p.write_text(DEFAULT_PATH.read_text().replace("mass_slug = 680.0", "mass_slug = 1e12"))
    with pytest.raises(UserError, match="no level-flight trim"):
        trim(3, load_aircraft(p))


def test_ctrl_c_during_startup_is_one_line(monkeypatch, capsys):
    def interrupted():
        raise KeyboardInterrupt
    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert cli.main(["run"]) == 130
    assert capsys.readouterr().err.strip() == "alpha69: interrupted"


# --- says it did what it did not ------------------------------------------------------------------

def test_run_golden_vcd_refused(tmp_path, capsys):
    err = one_line_error(capsys, ["run", "--engine", "golden", "--vcd", tmp_path / "b.vcd",
                                  "-o", tmp_path / "r"])
    assert "needs an engine that writes a waveform" in err and "--engine verilator" in err
    assert not (tmp_path / "b.vcd").exists()


def test_vcd_window_past_the_flight_refused(tmp_path, capsys):
    err = one_line_error(capsys, ["run", "--engine", "amaranth", "--fc", "3", "--seconds", "0.1",
                                  "--vcd", tmp_path / "w.vcd", "--vcd-frames", "100:101",
                                  "-o", tmp_path / "r"])
    assert "has only 6 frames" in err and not (tmp_path / "w.vcd").exists()


@pytest.mark.parametrize("cut", [0, 3, 200])
def test_truncated_rom_refused_by_exec_and_disasm(tmp_path, capsys, cut):
    rom = tmp_path / "p.hex"
    assert cli.main(["asm", str(POLY), "-o", str(rom)]) == 0
    lines = rom.read_text().split("\n")
    rom.write_text("\n".join(lines[:cut]) + "\n" if cut else "")
    capsys.readouterr()
    for cmd in ("exec", "disasm"):
        err = one_line_error(capsys, [cmd, rom])
        assert "@words" in err


@pytest.mark.parametrize("extra", [["--fc", "3"], ["--seconds", "5"], ["--turbulence", "heavy"],
                                   ["--maneuver", "pullup"], ["--sensor-errors", "x.toml"]])
def test_input_refuses_options_it_would_ignore(tmp_path, capsys, extra):
    err = one_line_error(capsys, ["run", "--input", tmp_path / "t.csv", *extra])
    assert "--input" in err and extra[0] in err


def test_exec_zero_instructions_refused(tmp_path, capsys):
    rom = tmp_path / "p.hex"
    assert cli.main(["asm", str(POLY), "-o", str(rom)]) == 0
    for limit in ("--instructions", "--clocks", "--frames"):
        assert "at least 1" in one_line_error(capsys, ["exec", rom, limit, "0"])


def test_empty_source_is_an_error(tmp_path, capsys):
    (tmp_path / "e.s").write_text("; a comment and nothing else\n")
    err = one_line_error(capsys, ["asm", tmp_path / "e.s", "-o", tmp_path / "e.hex"])
    assert "nothing to assemble" in err and not (tmp_path / "e.hex").exists()


def _trace_with(tmp_path, t_scale=1.0, rate="50.0"):
    import numpy as np
    from alpha69.sim.world import trace
    from alpha69.sim.world.channels import FlightRecord
    n = 5
    t = np.arange(n) * 0.02 * t_scale
    one = np.ones(n)
    rec = FlightRecord({"t": t, "ax": 0 * one, "ay": 0 * one, "az": -32.0 * one,
                        "theta": 0.05 * one, "phi": 0 * one, "vt": 800 * one, "hdot": 0 * one,
                        "mach": 0.8 * one, "rho": 0.002 * one, "qbar": 640 * one, "de": 0 * one,
                        "df": 0 * one, "throttle": 0.5 * one}, {"sensors": {"sample_rate_hz":
                                                                          float(rate)}})
    return trace.write_trace(rec, tmp_path / "t.csv")


def test_implausible_traces_warn(tmp_path):
    from alpha69.sim.world.trace import read_trace
    said = []
    read_trace(_trace_with(tmp_path), warn=said.append)
    assert said == []
    read_trace(_trace_with(tmp_path, t_scale=1000 * 20000), warn=said.append)  # milliseconds
    assert any("milliseconds" in s for s in said)
    said.clear()
    read_trace(_trace_with(tmp_path, t_scale=7), warn=said.append)
    assert len(said) == 1 and "7 times the declared spacing" in said[0]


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


def test_run_golden_summary_plot_and_progress(tmp_path, monkeypatch, capsys):
    """A short run: the summary's rows on one line each when not a terminal, the plot's target
    line labelled with the flight's own target, and a progress bar when on a terminal."""
    from alpha69 import progress
    from alpha69.sim.loop import outputs
    figures = []
    real_save = outputs.save_figure
    monkeypatch.setattr(outputs, "save_figure",
                        lambda fig, path, dpi=100: (figures.append(fig), real_save(fig, path, dpi)))
    monkeypatch.setattr(progress, "on_terminal", lambda: True)
    assert cli.main(["run", "--engine", "golden", "--fc", "10", "--maneuver", "gentle",
                     "--seconds", "0.6", "-o", str(tmp_path / "r")]) == 0
    out, err = capsys.readouterr()
    row = next(line for line in out.splitlines() if "FC-10 gentle" in line)
    assert "+-0.5" in row and "/" in row                          # one line, not wrapped
    assert "FC-10 gentle" in err                                  # the bar's description
    labels = figures[0].axes[1].get_legend_handles_labels()[1]    # the error panel
    assert any("+-0.5 deg" in lab for lab in labels)


# --- messages and help ----------------------------------------------------------------------------

def test_trace_range_message_has_no_numpy_repr(tmp_path):
    from alpha69.sim.world.trace import read_trace
    p = _trace_with(tmp_path)
    text = p.read_text().replace(",0.5\n", ",1.05236\n", 1)
    p.write_text(text)
    with pytest.raises(UserError) as ei:
        read_trace(p)
    msg = str(ei.value)
    assert "value 1.05236 out of range (-0.05 <= throttle_1 <= 1.05)" in msg, msg
    assert "np." not in msg


def test_trace_with_bom(tmp_path):
    from alpha69.sim.world.trace import read_trace
    p = _trace_with(tmp_path)
    p.write_bytes(b"\xef\xbb\xbf" + p.read_bytes())
    assert len(read_trace(p)) == 5


def test_assembly_messages(tmp_path):
    from alpha69.asm import AsmError, assemble_text
    from alpha69.asm.wnc.assembler import assemble_file
    with pytest.raises(AsmError) as ei:
        assemble_text(".fix 1e300, 15\n", "x.s")
    assert len(str(ei.value)) < 200 and "1e+300" in str(ei.value)
    with pytest.raises(AsmError) as ei:
        assemble_text(".word " + "9" * 400 + "\n", "x.s")
    assert len(str(ei.value)) < 100 and "e+399" in str(ei.value)
    with pytest.raises(AsmError, match="already holds an instruction"):
        assemble_text("LOAD 1\n.org 0\nLOAD 2\n", "x.s")
    p = tmp_path / "u.s"
    p.write_bytes(b"LOAD 1\n; caf\xe9\n")
    with pytest.raises(AsmError, match=r"u.s:2:6: error: not UTF-8"):
        assemble_file(p)
    p.write_bytes(b"\xef\xbb\xbfLOAD 1\n")
    assert assemble_file(p).rom[0] != 0 or assemble_file(p).words[0] is not None


def test_usage_errors_exit_1_as_readme_says(capsys):
    assert "exit with status 1" in (ROOT / "README.md").read_text()
    assert one_line_error(capsys, ["run", "--engine", "nope"])
    assert one_line_error(capsys, ["nosuchcommand"])
    assert cli.main([]) == 1


@pytest.mark.parametrize("argv, words", [
    (["accuracy", "--help"], ["1 percent", "--engine", "verilator (the RTL", "FILE.md"]),
    (["run", "--help"], ["bank-sideslip", "very-heavy", "--seed", "golden (the Python"]),
    (["fly", "--help"], ["pullup", "pushover", "--seed"]),
    (["exec", "--help"], ["golden (the Python", "500 ns"]),
    (["docs", "--help"], ["Regenerate the tables of docs/isa.md"]),
    (["timing", "--help"], ["static_worst_case", "requirement"]),
])
def test_help_texts(capsys, argv, words):
    assert cli.main(argv) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "%%" not in text
    for w in words:
        assert w in text, w


def test_choice_lists_match_the_simulation():
    from alpha69.sim.world.maneuvers import MANEUVERS
    from alpha69.sim.world.turbulence import INTENSITY_FPS
    assert tuple(MANEUVERS) == argtypes.MANEUVER_NAMES
    assert tuple(INTENSITY_FPS) == argtypes.TURBULENCE_NAMES


def test_timing_states_the_requirement_and_counts_every_class(capsys):
    from alpha69.cli.summary import console
    from alpha69.firmware.wnc.interface import build
    from alpha69.firmware.wnc.timing import report
    from alpha69.sim.machines.wnc.timing import print_timing, requirement
    prog = build()
    rep = report(prog.image, prog.idle)
    rep["requirement"] = requirement(rep)
    assert rep["requirement"]["pass"] is (rep["static_worst_case"]["clocks"] <= 40000)
    print_timing(rep, console())
    out = capsys.readouterr().out
    assert "shifts" in out and "jumps" in out
    assert "requirement" in out and ("PASS" in out or "FAIL" in out) and ">= 50 frames/s" in out
    wc = rep["static_worst_case"]
    assert sum(wc["counts"].values()) == wc["instructions"]     # the columns add up


def test_readme_current():
    text = (ROOT / "README.md").read_text()
    assert "later the α program" not in text
    assert "--json" in text and "500 ns" in text


def test_progress_only_on_a_terminal(monkeypatch, capsys):
    from alpha69 import progress
    with progress.progress("quiet work", total=2) as bar:
        bar.advance()
        bar.line("step")
    assert capsys.readouterr() == ("", "")                       # not a terminal: nothing
    monkeypatch.setattr(progress, "on_terminal", lambda: True)
    with progress.progress("loud work", total=2) as bar:
        bar.line("verilating the WNC RTL")                     # build.py's progress= lines
        bar.advance()
    out, err = capsys.readouterr()
    assert out == "" and "verilating the WNC RTL" in err


def test_trace_is_streamed_not_read_whole(tmp_path):
    """5,000 rows of 14 columns: the reader that held the whole file (lines, lists of floats)
    peaked at 9.3 MB, the streamed one at 3.6 MB (8 bytes a value, the columns, numpy)."""
    import tracemalloc
    import numpy as np
    from alpha69.sim.world import trace
    from alpha69.sim.world.channels import FlightRecord
    n = 5000
    one = np.ones(n)
    rec = FlightRecord({"t": np.arange(n) * 0.02, "ax": 0.1 * one, "ay": 0.1 * one,
                        "az": -32.1234567 * one, "theta": 0.0512345 * one, "phi": 0.01 * one,
                        "vt": 812.345678 * one, "hdot": 1.2345678 * one, "mach": 0.8123456 * one,
                        "rho": 0.00212345 * one, "qbar": 640.123456 * one, "de": 0.0123 * one,
                        "df": 0 * one, "throttle": 0.5123456 * one}, {})
    path = trace.write_trace(rec, tmp_path / "t.csv")
    tracemalloc.start()
    try:
        back = trace.read_trace(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(back) == n
    assert peak < 6e6, peak                  # the whole-file reader: 9.3 MB
