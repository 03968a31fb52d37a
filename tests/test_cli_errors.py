"""Bad input is one line and exit 1, never a traceback, the given path left as it was; nothing
claimed that was not done (the fuzzing: tests/test_fuzz_readers.py)."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from alpha69 import cli
from alpha69.sim.machines import machine
from cli_helpers import POLY, ROOT, one_line_error, trace_with


# --- tracebacks instead of errors -----------------------------------------------------------------

BAD_BYTES = b"\x00\xff\xfe binary \x80"


@pytest.mark.parametrize("make_argv, words", [
    (lambda d: ["asm", d / "fix.s", "-o", d / "o.hex"], "real value overflows (beyond 1.8e308)"),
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


HEAVY = ("mass_slug = 680.0", "mass_slug = 1e12")


@pytest.mark.parametrize("command", ["fit", "run"])
@pytest.mark.parametrize("edits, words", [
    # 10^12 slugs: once fitted with exit 0, then "no level-flight trim" from run
    ([HEAVY], "W_lb': 21889 lb is not mass_slug x g = 3.2174e+13 lb"),
    ([("W_lb = 21889.0", "W_lb = 3.2e13")], "W_lb': 3.2e+13 lb is not mass_slug x g"),
    # heavy and consistent: no weight window (issue 19), but no scale of the alpha program's
    # words holds W/S = 8e10 lb/ft^2: a measured limit, with its number
    ([HEAVY, ("W_lb = 21889.0", "W_lb = 3.2174e13")],
     "limit 0.49: the program cannot represent this aircraft"),
])
def test_an_impossible_aircraft_is_refused_with_its_reason(tmp_path, capsys, command, edits,
                                                           words):
    from alpha69.sim.world.aircraft import DEFAULT_PATH
    text = DEFAULT_PATH.read_text()
    for old, new in edits:
        assert old in text
        text = text.replace(old, new)
    p = tmp_path / "heavy.toml"
    p.write_text(text)
    argv = ["fit", p, "-o", tmp_path / "x.inc"] if command == "fit" else \
        ["run", "--aircraft", p, "--engine", "golden", "-o", tmp_path / "r"]
    err = one_line_error(capsys, argv)
    assert words in err and "heavy.toml" in err
    assert sorted(q.name for q in tmp_path.iterdir()) == ["heavy.toml"]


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


@pytest.mark.parametrize("command", [["run", "--fc", "3", "--seconds", "0.1"], ["timing"]])
def test_an_engine_the_machine_does_not_offer_is_refused(tmp_path, capsys, monkeypatch,
                                                         command):
    """The check that a machine has the engine asked for can fail (it once tested against every
    engine name, so it never did): a DDA without a Verilator build refuses --engine verilator,
    naming the engines it has, before any work."""
    dda = machine("dda")
    monkeypatch.setattr(type(dda), "engines", {"golden": dda.engines["golden"]})
    err = one_line_error(capsys, [*command, "--machine", "dda", "--engine", "verilator",
                                  "-o" if command[0] == "run" else "--json",
                                  tmp_path / ("r" if command[0] == "run" else "t.json")])
    assert "the DDA has no 'verilator' engine (choose golden)" in err
    assert not list(tmp_path.iterdir())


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


def test_implausible_traces_warn(tmp_path):
    from alpha69.sim.world.trace import read_trace
    said = []
    read_trace(trace_with(tmp_path), warn=said.append)
    assert said == []
    read_trace(trace_with(tmp_path, t_scale=1000 * 20000), warn=said.append)  # milliseconds
    assert any("milliseconds" in s for s in said)
    said.clear()
    read_trace(trace_with(tmp_path, t_scale=7), warn=said.append)
    assert len(said) == 1 and "7 times the declared spacing" in said[0]


@pytest.mark.parametrize("argv, words", [
    (["faults", "--results", "{d}/dir", "--sample", "1"], "is a folder, not a results file"),
    (["faults", "--results", "{d}/bin.jsonl", "--sample", "1"], "not UTF-8 text (byte 0xff)"),
    (["faults", "--results", "/proc/x/r.jsonl", "--sample", "1"], "cannot"),
    (["faults", "--scheduler", "bogus://x", "--sample", "1"], "not a scheduler address"),
    (["accuracy", "--sweep-file", "{d}/dir", "-o", "{d}/a.md"], "is a folder"),
    (["accuracy", "--sweep-file", "{d}/bin.jsonl", "-o", "{d}/a.md"], "not UTF-8 text"),
    (["accuracy", "--scheduler", "tcp://127.0.0.1:abc", "-o", "{d}/a.md"],
     "--scheduler 'tcp://127.0.0.1:abc': not a scheduler address"),
    (["accuracy", "--scheduler", "bogus://x", "-o", "{d}/a.md"], "unknown address scheme"),
    (["compare", "--work", "{d}/bin.jsonl", "-o", "{d}/c.md"], "is not a folder"),
    (["compare", "--work", "/proc/x", "-o", "{d}/c.md"], "cannot"),
])
def test_sweep_files_and_schedulers_refused_before_the_work(tmp_path, capsys, argv, words):
    (tmp_path / "dir").mkdir()
    (tmp_path / "bin.jsonl").write_bytes(b"\xff\xfe{}\n")
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.perf_counter()
    err = one_line_error(capsys, [a.format(d=tmp_path) for a in argv])
    assert words in err and time.perf_counter() - t0 < 10
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_an_unreachable_scheduler_fails_fast_and_leaves_no_file(tmp_path, capsys):
    """Once 32-42 s and an empty results file; now the scheduler is asked first (5 s)."""
    sweep = tmp_path / "s" / "sweep.jsonl"
    t0 = time.perf_counter()
    err = one_line_error(capsys, ["accuracy", "--scheduler", "tcp://127.0.0.1:1",
                                  "--sweep-file", sweep, "-o", tmp_path / "a.md"])
    assert "tcp://127.0.0.1:1" in err and "no Dask scheduler answered within 5 s" in err
    assert time.perf_counter() - t0 < 15
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def _long_trace(tmp_path):
    """A 1 s trace of level flight at 50 Hz, as `alpha69 fly` writes it."""
    p = tmp_path / "fc3.csv"
    assert cli.main(["fly", "--fc", "3", "--seconds", "1.0", "-o", str(p)]) == 0
    return p


def _rows(p):
    lines = p.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if not line.startswith("#")) + 1
    return lines[:head], lines[head:]


@pytest.mark.parametrize("shape, words", [
    ("one row", "spans 0 s (1 row): too short to fly"),
    ("short", "spans 0.08 s (5 rows): too short to fly"),
    ("milliseconds", "samples are 20000 ms apart, but the trace declares 50 Hz: is the time "
                     "column in milliseconds?"),
    ("gap", "a gap of 1e+15 s after t = 1 s (row 51"),
])
def test_a_trace_the_loop_cannot_fly_is_refused_before_the_work(tmp_path, capsys, shape,
                                                               words):
    """Once "nan / nan" for a one-row trace, a MemoryError for a 10^15 s gap, and a run of
    more than 5 minutes after a warning for a trace in milliseconds."""
    if shape == "short":
        p = trace_with(tmp_path)
    elif shape == "milliseconds":
        p = trace_with(tmp_path, t_scale=1000)
    else:
        p = _long_trace(tmp_path)
        head, rows = _rows(p)
        if shape == "one row":
            rows = rows[:1]
        else:
            last = rows[-1].split(",")
            rows.append(",".join(["1e15"] + last[1:]))
        p.write_text("\n".join(head + rows) + "\n")
    out = tmp_path / "r"
    t0 = time.perf_counter()
    err = one_line_error(capsys, ["run", "--input", p, "--engine", "golden", "-o", out])
    assert words in err and p.name in err, err
    assert time.perf_counter() - t0 < 10 and not out.exists()
    assert "warning" not in capsys.readouterr().err


def test_a_trace_beyond_this_computers_memory_is_refused(tmp_path, capsys, monkeypatch):
    from alpha69.sim.loop import traces
    monkeypatch.setattr(traces, "_memory", lambda: 100_000)       # 100 kB
    err = one_line_error(capsys, ["run", "--input", _long_trace(tmp_path), "--engine", "golden",
                                  "-o", tmp_path / "r"])
    assert "spans 1 s: 50 frames of 20 ms, about 0.205 MB to fly, more than half this " \
           "computer's memory (0.1 MB)" in err


@pytest.mark.parametrize("argv, words", [
    (["exec", "{d}/c.img"], "this is a DDA image, for the DDA; the whole-number computer runs a "
                            "ROM file: pass --machine dda"),
    (["exec", "--machine", "dda", "{d}/p.hex"], "this is a ROM file, for the whole-number "
                                                "computer; the DDA runs a DDA image: pass "
                                                "--machine wnc"),
    (["exec", "--machine", "dda", "{d}/c.img", "--cycles", "1e20"],
     "--cycles: expected a whole number, got '1e20'"),
    (["exec", "--machine", "dda", "{d}/c.img", "--cycles", "1000000000000"],
     "--cycles 1000000000000: the run would keep its D/A words (about 512 B a cycle)"),
    (["exec", "{d}/p.hex", "--frames", "100000000000"],
     "the run would keep its trace (a record an instruction, about 256 B)"),
    (["run", "--machine", "dda", "--vcd", "{d}/w.vcd", "--vcd-cycles", "-1:2"],
     "--vcd-cycles '-1:2': need 0 <= FIRST < LAST"),
    (["run", "--vcd", "{d}/w.vcd", "--vcd-frames", "0:100000000"], "frames of VCD, about"),
    (["compare", "--seconds", "nan", "-o", "{d}/c.md"], "argument --seconds: must be more than 0"),
    (["compare", "--seconds", "-1", "-o", "{d}/c.md"], "argument --seconds: must be more than 0"),
])
def test_runs_refused_before_the_work_with_the_reason(tmp_path, capsys, argv, words):
    assert cli.main(["dda-asm", str(ROOT / "firmware" / "dda" / "circle.dda"), "-o",
                     str(tmp_path / "c.img")]) == 0
    assert cli.main(["asm", str(POLY), "-o", str(tmp_path / "p.hex")]) == 0
    capsys.readouterr()
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.perf_counter()
    err = one_line_error(capsys, [a.format(d=tmp_path) for a in argv])
    assert words in err and time.perf_counter() - t0 < 10, err
    if "the run would keep" in err:                       # the cap is in the message
        assert "more than half this computer's memory" in err and ": at most --" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == before
