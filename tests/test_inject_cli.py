"""``--inject`` end to end from the command line (issue 17 item 3; docs/interpretations.md R3):
the one language of both machines (``ff:NAME:CLOCK:BIT``, ``mem:NAME:WORD:CLOCK:BIT``) flown by
``alpha69 run`` on the Verilator RTL of the WNC and of the DDA over a short flight, each upset
moving alpha where it should (and only there); the same texts run alone on the gate lanes by
``alpha69 upsets --inject``; ``alpha69 run --help`` states every machine's forms; bad texts are
one line and exit 1."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from alpha69.cli import build_parser, main
from alpha69.sim.machines import NAMES, machine
from cli_helpers import one_line_error

FLIGHT = ["--fc", "3", "--maneuver", "pullup", "--seconds", "0.1"]     # 6 samples of 20 ms


def run(tmp_path, m, text, engine="verilator"):
    """alpha (deg) and the float twin's at each sample of a short flight with ``text``."""
    out = tmp_path / "run"
    assert main(["run", "--machine", m, "--engine", engine, *FLIGHT, "--inject", text,
                 "-o", str(out)]) == 0
    with open(out / "frames.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return (np.array([float(r["alpha_deg"]) for r in rows]),
            np.array([float(r["alpha_float_deg"]) for r in rows]))


# (machine, text, the samples at which alpha is more than 0.1 deg (the campaigns' threshold)
# from the float twin's): the twin takes no upsets, the machine without one is within 0.01 deg
@pytest.mark.parametrize("m, text, off", [
    # D/A 0 flipped after its unit wrote it in cycle 105, read at that cycle's end (sample 1);
    # the unit writes it again the next cycle
    ("dda", "ff:io.da0:101300:18", [1]),
    # alpha's own Y (unit alpha, by name): the DDA's "when an error goes in, it remains in"
    ("dda", "mem:y_memory:alpha:50000:18", [1, 2, 3, 4, 5]),
    # the accumulator mid-computation in frame 2 (read out at the end of frame 2, sample 2),
    # the scratchpad's ALPHA word (by name) just before frame 2's readout: both gone within a
    # few frames (the iteration of alpha starts from the last frame's, firmware/wnc/alpha.s)
    ("wnc", "ff:arith.acc.accumulator:83600:14", [2, 3, 4]),
    ("wnc", "mem:scratchpad.storage:ALPHA:119950:14", [2, 3]),
])
def test_run_inject_moves_alpha_where_it_lands(tmp_path, m, text, off):
    alpha, twin = run(tmp_path, m, text)
    wrong = np.flatnonzero(np.abs(alpha - twin) > 0.1)
    assert list(wrong) == off, (alpha, twin)
    assert np.abs(alpha - twin)[off].max() > 10          # a high bit: degrees, not rounding


@pytest.mark.parametrize("argv, words", [
    (["--machine", "dda", "--inject", "ff:io.da0:999999999:3"], "is after the flight's end"),
    (["--machine", "dda", "--engine", "golden", "--inject", "ff:io.da0:5000:3"],
     "clock 5000 is inside a word time, where the golden model has no state"),
    (["--machine", "dda", "--engine", "gates", "--inject", "mem:y_memory:alpha:5000:3"],
     "the gates engine takes the upset inputs (inc:, y:, r:), not flips"),
    (["--machine", "dda", "--inject", "ff:roms.da_map_r0:5:1"], "is read-only in operation"),
    (["--machine", "dda", "--inject", "mem:y_memory:nosuch:5:1"],
     "WORD is a number 0..47 or a unit name of alpha.dda, not 'nosuch'"),
    (["--machine", "dda", "--inject", "ff:y_memory.bits:5:1"], "mem:y_memory:WORD:CLOCK:BIT"),
    (["--machine", "wnc", "--inject", "ff:arith.acc.accumulator:5:16"], "BIT 0..15"),
    (["--machine", "wnc", "--inject", "dff:arith.acc.g40:5"], "on the WNC expected ff:NAME"),
])
def test_run_inject_bad_text_is_one_line(tmp_path, capsys, argv, words):
    err = one_line_error(capsys, ["run", *FLIGHT, *argv, "-o", tmp_path / "run"])
    assert words in err, err


def test_the_lanes_take_the_run_texts(capsys):
    """``alpha69 upsets --inject`` runs the texts ``alpha69 run --inject`` takes, WORD names
    too (printed with the number the campaigns write), with the class the flights above show."""
    lanes = ["--fc", "3", "--maneuver", "pullup", "--seconds", "0.1", "--observe", "0.3"]
    assert main(["upsets", "--machine", "dda", *lanes, "--inject",
                 "mem:y_memory:alpha:50000:18"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("mem:y_memory:alpha:50000:18 (mem:y_memory:17:50000:18): not "
                          "recovered (alpha off by up to 12.8"), out
    assert main(["upsets", "--machine", "dda", *lanes, "--inject", "ff:io.da0:101300:18"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("ff:io.da0:101300:18: recovered (alpha off by up to 12.8"), out
    assert main(["upsets", "--machine", "wnc", *lanes, "--inject",
                 "ff:arith.acc.accumulator:83600:14"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("ff:arith.acc.accumulator:83600:14: recovered (alpha off by up to "
                          "30."), out
    err = one_line_error(capsys, ["upsets", "--machine", "dda", *lanes, "--inject",
                                  "inc:alpha:3"])
    assert "the gate lanes flip bits of the state: give ff:NAME:CLOCK:BIT or " \
           "mem:NAME:WORD:CLOCK:BIT" in err


def test_run_help_states_every_machines_forms(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for name in NAMES:                            # each descriptor's own words, as it has them
        assert " ".join(machine(name).upset_help.split()) in text, name
    assert "mem:NAME:WORD:CLOCK:BIT (a bit of word WORD of memory NAME: increments.storage, " \
           "io.ad, or a shift register y_memory" in text
