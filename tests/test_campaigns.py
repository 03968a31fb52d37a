"""The fault campaigns on the gate lanes (issue 17; docs/faults.md): ``alpha69 faults`` (stuck-at,
collapsed) and ``alpha69 upsets`` (single-bit flips) over short flights with a few lanes, their
JSON-lines files (Ctrl-C leaves them valid, a resumed campaign gives the same file; one of
another campaign or of an older alpha69 refused), the upsets drawn by share of the state and
written in the RTL engines' ``--inject`` language (Verilator flies them as the lanes do), the
page ``alpha69 fault-report`` writes, the Wilson intervals, and the one-line refusals of bad
input."""

from __future__ import annotations

import ctypes
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from alpha69.cli import main
from alpha69.rtl.upset_names import parse, text_of
from alpha69.sim.engines.lanes.targets import lane_targets
from alpha69.sim.machines import machine
from alpha69.sim.studies import lane_flights as lf, stuck_at, upset_campaign as uc
from alpha69.sim.studies.upset_report import percentiles, verdict, wilson
from cli_helpers import one_line_error

SHORT = ["--seconds", "0.1"]          # 6 samples: the WNC flies 7 frames, the DDA 523 cycles


def faults(path, machine, *extra):
    return main(["faults", "--machine", machine, *SHORT, "--lanes", "8", "--workers", "1",
                 "--results", str(path), *extra])


def results(path) -> dict:
    return lf.load_campaign(path)[1]


def lines(path) -> list[dict]:
    """The file's entries without the passes' timings (which differ from run to run)."""
    out = []
    for line in path.read_text().splitlines():
        row = json.loads(line)                       # every line parses
        for k in ("wall_s", "lane_clocks_per_second"):
            row["result"].pop(k, None)
        out.append(row)
    return out


# --- stuck-at faults ----------------------------------------------------------------------------

@pytest.mark.parametrize("machine, expect", [
    ("wnc", {"out:12/0": "stuck", "out:12/1": "overrun", "pin:40/1": "alpha wrong",
             "out:786/0": "no effect"}),
    # the check port exists for the simulation; a stuck timing flip-flop stops the machine
    ("dda", {"out:158/0": "no effect", "out:1641/1": "stuck", "out:1642/1": "alpha wrong"}),
])
def test_known_faults_fall_in_their_classes(tmp_path, capsys, machine, expect):
    path = tmp_path / "r.jsonl"
    sites = [a for k in expect for a in ("--site", k)]
    assert faults(path, machine, *sites) == 0
    got = stuck_at.expand(machine, results(path))
    assert {k: got[k]["class"] for k in expect} == expect
    for k, cls in expect.items():
        first = got[k]["first_wrong_s"]
        assert (first is None) == (cls == "no effect")
        assert first is None or 0 < first <= 0.12       # the step at which alpha went off
    out = capsys.readouterr().out
    assert all(f"{k} (" in out for k in expect)          # each chosen fault printed with its cell


def test_collapsed_faults_share_their_result():
    """NOR2 arith.acc.g1: either input stuck at 1 is the output stuck at 0 (rule 3); run side by
    side in one pass they give the same result, which the campaign gives every member."""
    rep, members = stuck_at.classes("wnc")
    cls = members[("out", 2, 0)]
    assert set(cls) == {("out", 2, 0), ("pin", 3, 1), ("pin", 4, 1)}
    assert all(rep[f] == ("out", 2, 0) for f in cls)
    task = {"machine": "wnc", "fc": 3, "maneuver": "pullup", "seconds": 0.1,
            "faults": [list(f) for f in cls] + [["pin", 3, 0]]}
    got = stuck_at.run_batch(task)["faults"]
    first = got["out:2/0"]
    assert got["pin:3/1"] == first and got["pin:4/1"] == first
    assert first["class"] != "no effect"
    assert got["pin:3/0"] != first                          # not of the class: different
    expanded = stuck_at.expand("wnc", {"out:2/0": first})
    assert set(expanded) == {"out:2/0", "pin:3/1", "pin:4/1"}


def _interrupt_when(path, lines_wanted, runner):
    def watch():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if path.exists() and len(path.read_text().splitlines()) >= lines_wanted:
                # Ctrl-C as Python delivers it: a KeyboardInterrupt in the campaign's thread
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(runner),
                                                           ctypes.py_object(KeyboardInterrupt))
                return
            time.sleep(0.01)
    t = threading.Thread(target=watch, daemon=True)
    t.start()
    return t


def test_ctrl_c_leaves_a_valid_file_and_the_resumed_campaign_is_the_same(tmp_path, capsys):
    args = ["--sample", "9", "--seed", "4", "--lanes", "4"]     # 3 passes of 3 faults
    whole, cut = tmp_path / "whole.jsonl", tmp_path / "cut.jsonl"
    assert faults(whole, "wnc", *args) == 0
    watcher = _interrupt_when(cut, 2, threading.get_ident())   # the description + one pass
    assert faults(cut, "wnc", *args) == 130
    watcher.join()
    assert "interrupted" in capsys.readouterr().err
    kept = lines(cut)                                          # valid JSON, line by line
    assert kept[0]["key"] == "meta" and 2 <= len(kept) < len(lines(whole))
    assert faults(cut, "wnc", *args) == 0                      # resumed
    assert lines(cut) == lines(whole)
    assert faults(cut, "wnc", *args) == 0                      # nothing left to run
    assert lines(cut) == lines(whole)
    assert "0 passes" in capsys.readouterr().out


def test_ctrl_c_stops_the_worker_processes_at_once(tmp_path):
    """Ctrl-C in a terminal reaches the command and its worker processes: it stops within a
    second or two (the passes in progress abandoned), the file valid; the campaign resumed
    gives what an uninterrupted one gives."""
    path = tmp_path / "r.jsonl"
    args = ["--sample", "9", "--seed", "4", "--lanes", "4"]     # as above: its libraries
    argv = [sys.executable, "-m", "alpha69", "faults", "--machine", "wnc", *SHORT, *args,
            "--workers", "2", "--results", str(path)]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True, env={**os.environ,
                                                         "OPENBLAS_NUM_THREADS": "1"})
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if path.exists() and len(path.read_text().splitlines()) >= 2:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGINT)                   # what the terminal's Ctrl-C does
    t0 = time.monotonic()
    assert proc.wait(30) == 130 and b"interrupted" in proc.stderr.read()
    assert time.monotonic() - t0 < 5
    kept = lines(path)
    assert kept[0]["key"] == "meta"
    assert faults(path, "wnc", *args) == 0
    again = tmp_path / "again.jsonl"
    assert faults(again, "wnc", *args) == 0
    assert stuck_at.expand("wnc", results(path)) == stuck_at.expand("wnc", results(again))


def test_the_same_campaign_on_a_dask_cluster(tmp_path):
    import distributed
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        here, there = tmp_path / "here.jsonl", tmp_path / "there.jsonl"
        sites = ["--site", "out:12", "--site", "pin:40/1", "--site", "out:786/0"]
        assert faults(here, "wnc", *sites) == 0
        assert faults(there, "wnc", *sites, "--scheduler", cluster.scheduler_address) == 0
        assert results(there) == results(here) and len(lines(there)) == 2


# --- upsets --------------------------------------------------------------------------------------

def upsets(path, machine, *extra):
    return main(["upsets", "--machine", machine, *SHORT, "--observe", "0.3", "--lanes", "4",
                 "--workers", "1", "--results", str(path), *extra])


def test_an_upset_campaign_grows_and_each_upset_runs_again_alone(tmp_path, capsys):
    path = tmp_path / "u.jsonl"
    assert upsets(path, "wnc", "--count", "6") == 0
    got = results(path)
    assert sorted(got) == [f"u{i}" for i in range(6)]
    assert all(r["class"] in uc.CLASSES for r in got.values())
    n = len(lines(path))
    assert upsets(path, "wnc", "--count", "9") == 0            # extended: one pass more
    assert len(lines(path)) == n + 1 and results(path)["u0"] == got["u0"]
    capsys.readouterr()
    for r in list(got.values())[:2]:
        assert upsets(path, "wnc", "--inject", r["text"]) == 0
        assert capsys.readouterr().out.startswith(f"{r['text']}: {r['class']} ")


def test_known_upsets_recover_or_stay():
    """The WNC's ALPHA word flipped after the program wrote it, just before the readout:
    wrong in that frame and the next (the seed of its iteration), then right. A high bit of
    the DDA's Y memory flipped at 49.5 ms: alpha runs off at the slew rate (32.6 deg/s, 6.9 deg
    by the end) and stays off; an R bit: the state
    differs, alpha not yet; with a reset every 60 ms both gone."""
    prog = lf.scenario({"machine": "wnc", "fc": 3, "maneuver": "pullup", "seconds": 0.4,
                        "check_points": False})[1]
    alpha = prog.outputs["ALPHA"][0]
    spec = {"machine": "wnc", "fc": 3, "maneuver": "pullup", "seconds": 0.4}
    flip = lambda bit: f"mem:scratchpad.storage:{alpha}:{3 * 40000 - 50}:{bit}"
    got = uc.run_batch({**spec, "upsets": [["a", flip(14)], ["b", flip(3)]]})["upsets"]
    r = got["a"]
    # read out wrong at the end of frame 2; frame 3's one-step iteration starts from it (2 deg
    # off), frame 4 is right again
    assert r["class"] == "recovered" and r["recovered_steps"] == 2
    assert 0.02 < r["recovered_s"] <= 0.041 and r["peak_deg"] > 10
    assert got["b"]["class"] == "no effect" and 0 < got["b"]["peak_deg"] < 0.1
    spec = {"machine": "dda", "fc": 3, "maneuver": "pullup", "seconds": 0.25}
    # the sign bit of unit sum3's Y and R at 49.5 ms (unit 37, by its name and by number)
    y, r_ = "mem:y_memory:sum3:247330:19", "mem:r_memory:37:247330:19"
    plain = uc.run_batch({**spec, "upsets": [["y", y], ["r", r_]]})["upsets"]
    slewed = 32.6 * (0.25 - 0.0495)                         # deg: the slew rate, to the end
    assert plain["y"]["class"] == "not recovered" and plain["y"]["peak_deg"] > 0.8 * slewed
    assert plain["r"]["class"] == "latent"                  # a remainder: in, not yet seen
    reset = uc.run_batch({**spec, "reload_every_s": 0.06, "upsets": [["y", y], ["r", r_]]})
    y_, r2 = reset["upsets"]["y"], reset["upsets"]["r"]
    assert y_["class"] == "recovered" and y_["state_restored"]      # the reset at 60 ms
    assert 0.0105 < y_["recovered_s"] < 0.05 and r2["class"] == "no effect"


@pytest.mark.parametrize("machine", ["wnc", "dda"])
def test_the_campaigns_upsets_are_the_rtl_engines_inject_too(machine):
    """The texts a campaign draws, run on the Verilator RTL by the machine's own --inject
    (``alpha69 run --inject``), move alpha exactly as on the gate lanes: a register's ff: and a
    memory's mem: (the DDA's Y and R shift registers among them)."""
    spec = {"machine": machine, "fc": 3, "maneuver": "pullup", "seconds": 0.2}
    m, prog, raw = lf.scenario(spec)
    texts = uc.draw(machine, 63, 5, int(0.1 * m.clock_hz))
    lanes = lf.fly_batch(spec, [("flip",) + uc.parse(spec, t) for t in texts])
    moved = [k for k, run in enumerate(lanes[1:]) if not np.array_equal(
        run.outputs["ALPHA"], lanes[0].outputs["ALPHA"])]
    kinds = {t.split(":")[0] if t.startswith("ff:") else t.split(":")[1] for t in texts}
    assert {"ff", "scratchpad.storage" if machine == "wnc" else "y_memory"} <= kinds
    ffs = [k for k in range(len(texts)) if texts[k].startswith("ff:")]
    # a register (one that moved alpha if any did), a memory that moved it, one that did not
    chosen = ([([k for k in ffs if k in moved] or ffs)[0],
               next(k for k in moved if texts[k].startswith("mem:"))]
              + [k for k in range(len(texts)) if k not in moved][:1])
    eng = m.engine("verilator")
    for k in chosen:
        rtl = m.fly(prog, raw, eng, upsets=[m.parse_upset(texts[k], prog)])
        assert np.array_equal(rtl.outputs["ALPHA"], lanes[k + 1].outputs["ALPHA"]), texts[k]


def test_the_draw_is_uniform_over_the_writable_state():
    """Each part of the state is drawn by its share of the bits: the WNC's 126 flip-flops and
    496 scratchpad bits; the DDA's 260 flip-flops less the check port's 19 and the D/A map's 56
    (read-only, as the ROMs), its Y, R, increment memory and whole words; no ROM, no A/D word,
    no check port. Every text is one the RTL reads back to the same bit."""
    assert uc.state_parts("wnc") == [("flip-flops", 126), ("scratchpad.storage", 496)]
    assert uc.state_parts("dda") == [("flip-flops", 185), ("y_memory", 960), ("r_memory", 960),
                                     ("increments.storage", 192),
                                     ("generator.whole_words", 300)]
    d = lf.design("dda")
    t = lane_targets("dda")
    assert len(d.dffs) == 260 and len(t.read_only) == 56
    assert sum(p.bits for p in t.parts(("check",))) == 19
    for name in ("wnc", "dda"):
        parts = dict(uc.state_parts(name))
        n = 10_000
        texts = uc.draw(name, n, 2, 10**6)
        rtl = lane_targets(name).machine
        assert all(text_of(rtl, parse(rtl, x)) == x for x in texts[:500])
        got = {p: 0 for p in parts}
        for x in texts:
            got["flip-flops" if x.startswith("ff:") else x.split(":")[1]] += 1
        total = sum(parts.values())
        for p, bits in parts.items():               # within 4.5 standard deviations
            share = bits / total
            assert abs(got[p] - n * share) < 4.5 * (n * share * (1 - share)) ** 0.5, (p, got)
        names = {x.split(":")[1] for x in texts}
        assert not any(x.startswith(("roms.", "rom.", "check_port.")) or x == "io.ad"
                       for x in names)
        assert len(names) > 10                      # many registers, not one


def test_wilson_intervals_and_percentiles():
    assert wilson(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)
    lo, hi = wilson(9990, 10000)
    assert 0.998 < lo < 0.999 < hi < 0.9995
    assert percentiles([0.02, 0.04, 0.06, None]) == {50: 0.04, 90: pytest.approx(0.056),
                                                     99: pytest.approx(0.0596)}
    assert percentiles([None]) is None
    share = lambda k, n: {"k": k, "n": n, "ci": list(wilson(k, n))}
    assert verdict(share(995, 1000)) == "confirmed" and verdict(share(10, 100)) == "refuted"
    assert verdict(share(60, 100)) == "partly" and verdict(share(0, 0)).startswith("not")


# --- the page ------------------------------------------------------------------------------------

def test_fault_report_writes_one_page_for_both_kinds(tmp_path, capsys):
    f, u = tmp_path / "f.jsonl", tmp_path / "u.jsonl"
    assert faults(f, "wnc", "--site", "out:12", "--site", "out:786/0") == 0
    assert upsets(u, "wnc", "--count", "3") == 0
    md = tmp_path / "docs" / "faults.md"
    md.parent.mkdir()
    assert main(["fault-report", "--results", str(f), str(u), "-o", str(md)]) == 0
    text = md.read_text()
    assert "`alpha69 faults --machine wnc --fc 3 --maneuver pullup --seconds 0.1`" in text
    assert "`alpha69 upsets --machine wnc --fc 3 --maneuver pullup --seconds 0.1 --observe " \
           "0.3 --seed 1`" in text
    # 3 faults chosen, their classes' 6 members counted: out:12/0 stuck, out:12/1 overrun (and
    # a pin of its class), out:786/0 no effect (and two pins); alpha off in the first frame
    assert "3 classes run, covering 6 faults" in text
    assert "| **All** | **6** | **3** | **0** | **1** | **2** | **0.020** |" in text
    assert "collapse into 4698 classes" in text and "7554 faults" in text
    assert "| WNC | 3 |" in text and "[" in text                           # intervals
    assert (md.parent / "faults-first-off.png").stat().st_size > 1000
    assert (md.parent / "faults-recovery.png").stat().st_size > 1000


# --- bad input -----------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, words", [
    (["faults", "--site", "out:99999"], "no such fault site (the WNC netlist has output sites "
                                        "out:1 to out:1193"),
    (["faults", "--machine", "dda", "--site", "pin:0"], "pin:1 to pin:3737"),
    (["faults", "--site", "gate7"], "expected out:K, pin:K"),
    (["faults", "--lanes", "1"], "--lanes 1: give 2 to 512 (lane 0 is the fault-free copy"),
    (["faults", "--lanes", "513"], "the lane engine's widest word is 512 bits"),
    (["upsets", "--lanes", "0"], "--lanes 0: give 2 to 512"),
    (["upsets", "--inject", "ff:arith.acc.accumulator:99999999:4"], "is after the flight's end"),
    (["upsets", "--seconds", "0.1", "--observe", "0.1", "--inject",
      "mem:scratchpad.storage:3:480000:1"], "clock 480000 is after the flight's end (FC-3 "
     "pullup, 0.2 s: 480000 clocks, 0 to 479999)"),
    (["upsets", "--machine", "dda", "--inject", "y:alpha:3:1"], "the gate lanes flip bits of "
     "the state: give ff:NAME:CLOCK:BIT or mem:NAME:WORD:CLOCK:BIT"),
    (["upsets", "--inject", "mem:rom.storage:0:5:1"], "rom.storage is read-only in operation"),
    (["upsets", "--inject", "dff:arith.acc.g40:5"], "on the WNC expected ff:NAME:CLOCK:BIT"),
    (["upsets", "--inject", "ff:nosuch:5:1"], "the WNC RTL has no register 'nosuch'"),
    (["upsets", "--inject", "mem:scratchpad.storage:NOSUCH:5:1"], "a scratchpad word of alpha.s"),
    (["upsets", "--reload-every", "1"], "--reload-every is an option of the DDA"),
    (["upsets", "--machine", "dda", "--reload-every", "0"], "--reload-every 0: give 0.001"),
    (["upsets", "--scheduler", "bogus://x"], "not a scheduler address"),
    (["fault-report", "--results", "{d}/none.jsonl", "-o", "{d}/f.md"], "no such results file"),
])
def test_bad_input_is_one_line(tmp_path, capsys, argv, words):
    err = one_line_error(capsys, [a.format(d=tmp_path) for a in argv])
    assert words in err, err


def test_a_results_file_of_another_campaign_is_refused(tmp_path, capsys):
    path = tmp_path / "r.jsonl"
    assert faults(path, "wnc", "--site", "out:786/0") == 0
    err = one_line_error(capsys, ["faults", "--seconds", "0.2", "--site", "out:786/0",
                                  "--results", path])
    assert "holds another campaign (seconds 0.1, not 0.2)" in err
    err = one_line_error(capsys, ["upsets", "--results", path, "--count", "1"])
    assert "holds another campaign (kind 'stuck-at', not 'upsets')" in err


def test_an_upset_file_of_the_netlists_names_is_refused(tmp_path, capsys):
    """A results file written before the upsets were named in the RTL's language (dff:CELL:CLOCK,
    shift:NAME:CLOCK:BIT): its description lacks ``inject``; the campaign and the page refuse
    it, one line each, rather than mix its texts with the new."""
    path = tmp_path / "old.jsonl"
    new = uc.meta("wnc", 3, "pullup", 0.1, 0.3, 1)
    old = {k: v for k, v in new.items() if k != "inject"}
    lf.check_meta(path, old)
    err = one_line_error(capsys, ["upsets", *SHORT, "--observe", "0.3", "--results", path,
                                  "--count", "1"])
    assert "holds a campaign of an older alpha69 (its description has no 'inject')" in err
    row = {"upsets": {"u0": {"text": "dff:arith.acc.g40:5", "clock": 5, "class": "no effect"}}}
    with open(path, "a") as f:                      # a pass of it, as the sweep writes one
        f.write(json.dumps({"key": "pass:u0+1", "result": row}) + "\n")
    err = one_line_error(capsys, ["fault-report", "--results", path, "-o", tmp_path / "f.md"])
    assert "in the netlist's names of an older alpha69" in err


def test_a_machine_without_a_lane_engine_is_refused(capsys, monkeypatch):
    """The campaigns run on a machine's lane engine (its descriptor's ``lane_engine``): a machine
    without one is one line naming those with one."""
    monkeypatch.setattr(type(machine("dda")), "lane_engine", "")
    for cmd in ("faults", "upsets"):
        err = one_line_error(capsys, [cmd, "--machine", "dda", "--lanes", "4"])
        assert ("the DDA has no lane-parallel gate engine, which the fault campaigns run on: "
                "--machine wnc") in err, err
