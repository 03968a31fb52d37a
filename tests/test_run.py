"""The main job `alpha69 run` and `alpha69 timing` (the engines' agreement on a flight:
tests/test_machines.py)."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from alpha69.cli import main

def test_run_cli_writes_summary_csv_and_plot(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--engine", "golden", "--fc", "8", "--maneuver", "doublet",
                 "--seconds", "1.5", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "FC-8 doublet" in text and "frames/s possible" in text
    rows = list(csv.DictReader(open(out / "frames.csv")))
    assert len(rows) == 76
    err = [abs(float(r["alpha_deg"]) - float(r["alpha_true_deg"])) for r in rows[25:]]
    assert max(err) < 0.2
    assert (out / "alpha.png").stat().st_size > 10000


def test_run_from_a_users_trace(tmp_path, capsys):
    trace = tmp_path / "fc10.csv"
    assert main(["fly", "--fc", "10", "--maneuver", "gentle", "--seconds", "1.5",
                 "-o", str(trace)]) == 0
    assert main(["run", "--engine", "golden", "--input", str(trace), "-o",
                 str(tmp_path / "r")]) == 0
    assert "fc10.csv" in capsys.readouterr().out


@pytest.mark.parametrize("args,needle", [
    (["run", "--maneuver", "pullup"], "--maneuver needs --fc"),
    (["run", "--engine", "golden", "--fc", "2", "--seconds", "1"], "flight condition 2"),
    (["run", "--engine", "golden", "--fc", "3", "--maneuver", "loop", "--seconds", "1"],
     "invalid choice: 'loop'"),
    (["run", "--input", "/nonexistent.csv"], "nonexistent.csv"),
])
def test_run_bad_input_is_one_line(args, needle):
    r = subprocess.run([sys.executable, "-m", "alpha69", *args], capture_output=True, text=True)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert needle in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_timing_json(tmp_path):
    path = tmp_path / "t.json"
    assert main(["timing", "--engine", "verilator", "--seconds", "0.3", "--json",
                 str(path)]) == 0
    rep = json.loads(path.read_text())
    wc, obs = rep["static_worst_case"], rep["observed"]
    assert wc["fits_frame"] and wc["clocks"] < 40000
    assert 0 < obs["worst_clocks"] <= wc["clocks"]
    assert rep["report_estimate"]["us"] == 15600
    assert rep["instructions"][4]["clocks"] == 288 and rep["instructions"][5]["clocks"] == 576


def test_run_with_a_users_aircraft_table(tmp_path, capsys):
    """A user's aircraft with C_z as a table: the firmware is refitted and rebuilt from it."""
    import math
    from alpha69.sim.world import aero
    from alpha69.sim.world.aircraft import DEFAULT_PATH, default_aircraft
    ac, d = default_aircraft(), 180 / math.pi
    alphas = np.arange(-10.0, 24.01, 2.0)
    rows = [[float(aero.cz(a / d, m, 0.0)) for a in alphas] for m in ac.cz.mach]
    base = DEFAULT_PATH.read_text()
    table = ("[cz]\nmodel = \"table\"\nalpha_deg = [" + ", ".join(f"{a:.1f}" for a in alphas)
             + "]\nmach = [" + ", ".join(repr(float(m)) for m in ac.cz.mach) + "]\ncz = [\n"
             + "".join("  [" + ", ".join(repr(v) for v in r) + "],\n" for r in rows) + "]\n\n")
    path = tmp_path / "mine.toml"
    path.write_text(base[:base.index("[cz]")] + table + base[base.index("[flap]"):])
    inc = tmp_path / "mine.inc"
    assert main(["fit", str(path), "-o", str(inc)]) == 0
    assert "CZ_M2:" in inc.read_text() and "CZ_P2:" in inc.read_text()
    assert main(["run", "--engine", "golden", "--aircraft", str(path), "--fc", "8",
                 "--maneuver", "doublet", "--seconds", "1.5", "-o", str(tmp_path / "r")]) == 0
    out = capsys.readouterr().out
    assert "C_z fit for" in out and "FC-8 doublet" in out


def test_timing_on_the_dda_runs_the_engine_asked_for(tmp_path, capsys):
    """``timing --machine dda --engine gates`` measures the slew on the gate netlist (it was once
    silently replaced by Verilator)."""
    path = tmp_path / "t.json"
    assert main(["timing", "--machine", "dda", "--engine", "gates", "--json", str(path)]) == 0
    slew = json.loads(path.read_text())["slew"]
    assert slew["engine"] == "gates" and "measured on gates" in capsys.readouterr().out
    assert abs(slew["ratio"] - 1) < 0.05
