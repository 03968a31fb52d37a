"""Messages and help that say what they mean: located, free of numpy reprs, one line; the
summary's rows and the progress bar; the README's promises."""

from __future__ import annotations

import json
import os

import pytest

from alpha69 import cli
from alpha69.cli import options as argtypes
from alpha69.errors import UserError
from cli_helpers import ROOT, one_line_error, trace_with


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
    p = trace_with(tmp_path)
    text = p.read_text().replace(",0.5\n", ",1.05236\n", 1)
    p.write_text(text)
    with pytest.raises(UserError) as ei:
        read_trace(p)
    msg = str(ei.value)
    assert "value 1.05236 out of range (-0.05 <= throttle_1 <= 1.05)" in msg, msg
    assert "np." not in msg


def test_trace_with_bom(tmp_path):
    from alpha69.sim.world.trace import read_trace
    p = trace_with(tmp_path)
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


def test_every_option_of_every_command_has_help():
    import argparse
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [f"{name} {'/'.join(a.option_strings) or a.dest}"
               for name, p in sub.choices.items() for a in p._actions
               if not isinstance(a, argparse._HelpAction) and not (a.help or "").strip()]
    assert missing == []
    assert all((sub_action.help or "").strip() for sub_action in sub._choices_actions)


@pytest.mark.parametrize("name", ["wnc", "dda"])
def test_the_summary_on_a_narrow_terminal_drops_columns_never_the_verdict(name, capsys):
    """Once cut with ellipses on 80 columns ("+-0.2..." hid met/missed)."""
    from rich.console import Console
    from alpha69.cli.summary import summary_table
    from alpha69.sim.loop.flights import FlightSpec, fly
    from alpha69.sim.machines import machine
    m = machine(name)
    runs = [m.fly(m.program(), fly(FlightSpec(8, "doublet", 1.0)), m.engine("golden"),
                  fc=8, maneuver="doublet")]
    for width in (80, 100, 200):
        con = Console(width=width, record=True, file=open(os.devnull, "w"))
        con.print(summary_table(runs, m, "golden", width))
        text = con.export_text()
        assert "…" not in text and max(map(len, text.splitlines())) <= width, text
        assert "met" in text or "missed" in text, text
    wide = Console(width=200, record=True, file=open(os.devnull, "w"))
    wide.print(summary_table(runs, m, "golden", None))
    assert len(wide.export_text().splitlines()[2]) >= len(text.splitlines()[2])


def test_a_damaged_comparison_cache_is_measured_again(tmp_path):
    """A truncated cached section once made every later `compare` crash (JSONDecodeError)."""
    from alpha69.sim.studies import compare
    calls = []

    def measure():
        calls.append(1)
        return {"x": 1.5}
    path = tmp_path / "step-abc.json"
    path.write_text('{"x": 1.')                       # cut short by an interrupted write
    assert compare._cached(tmp_path, "step", "abc", measure) == {"x": 1.5}
    assert calls == [1] and json.loads(path.read_text()) == {"x": 1.5}
    assert compare._cached(tmp_path, "step", "abc", measure) == {"x": 1.5}
    assert calls == [1]                               # read back, not measured again
    assert [p.name for p in tmp_path.iterdir()] == ["step-abc.json"]   # no temporary left


@pytest.mark.parametrize("name", ["wnc", "dda"])
def test_the_progress_bar_moves_by_frame(name):
    """Once a step per flight: a one-flight run sat at 50 % while the machine computed."""
    from alpha69.sim.loop.flights import FlightSpec
    from alpha69.sim.loop.run import builtin_flights, fly_all
    from alpha69.sim.machines import machine

    class Bar:
        def __init__(self):
            self.done, self.whole, self.steps = 0, None, []

        def set(self, n):
            self.done = n

        def total(self, n):
            self.whole = n

        def advance(self, n=1):
            self.done += n
            self.steps.append(self.done)

        def describe(self, text):
            pass
    m, bar = machine(name), Bar()
    flights = builtin_flights([FlightSpec(3, "steady", 0.6)])
    fly_all(m, m.program(), m.engine("golden"), flights, bar=bar)
    assert bar.whole == 2 * 31 and bar.done == bar.whole          # 31 samples of 20 ms, twice
    during = [s for s in bar.steps if 31 < s < 62]
    assert len(during) >= 10, bar.steps                           # frame by frame in between
