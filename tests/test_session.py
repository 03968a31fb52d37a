"""The stepping sessions (sim/session): the same machine state on every engine after the same
steps, stepping by instruction, clock, unit, cycle and frame, breakpoints, watches, A/D words
fed as the run goes, upsets in the --inject language, and the refusals (the gate engine, the
golden model inside a word time)."""

from __future__ import annotations

import numpy as np
import pytest

from alpha69.asm.wnc.assembler import assemble_text
from alpha69.errors import UserError
from alpha69.firmware.dda.classic import compiled
from alpha69.firmware.wnc.interface import build
from alpha69.isa.wnc.golden import IOSchedule
from alpha69.sim.engines.wnc.golden import GoldenEngine
from alpha69.sim.session import open_session
from alpha69.sim.session.alpha import AlphaLink

PROGRAM = """
        .input  U, 1
        .output Y, 2
        .input  K, 3
start:  LOAD    U
        ADD     K
        STORE   Y
idle:   JMP     idle
"""
LEVEL = dict(az=-32.174, ax=0.5, vt=600.0, hdot=0.0, mach=0.6, qbar=300.0, de=-0.03, df=0.0,
             throttle=0.6)


def _same(states) -> None:
    """Every key but the engine's name alike (``rtl``, the RTL's registers, where all have it)."""
    keys = set.intersection(*(set(s) for s in states)) - {"engine"}
    strip = [{k: s[k] for k in keys} for s in states]
    for s in strip[1:]:
        assert s == strip[0], {k: (strip[0][k], s[k]) for k in s if s[k] != strip[0][k]}


@pytest.fixture(scope="module")
def alpha():
    p = build()
    vals = {n: np.array([v, v * 1.1]) for n, v in (("AZ", 1.0), ("AX", 0.02), ("VT", 600.0),
                                                    ("HD", 1.0), ("MA", 0.6), ("QB", 300.0),
                                                    ("DE", -0.03), ("DF", 0.0), ("TH", 0.5))}
    words = p.input_words(vals)
    return p, words, p.initial_scratchpad(words)


def test_wnc_golden_and_verilator_alike_instruction_by_instruction(alpha):
    p, words, scratch = alpha
    ss = [open_session("wnc", e, p.image.rom, scratch, p.image) for e in ("golden", "verilator")]
    for _ in range(150):
        for s in ss:
            s.step()
        _same([s.state() for s in ss])
    assert ss[0].state()["retired"] == 150
    for s in ss:                            # frame 1's words, at its boundary, then to its end
        s.feed({a: int(words[n][1]) for n, (a, _) in p.inputs.items()})
        s.frame(2)
    _same([s.state() for s in ss])
    ref = GoldenEngine().run(p.image.rom, scratch, frames=2, trace=False,
                             io=IOSchedule(p.schedule(words, 40000)))
    got = ss[1].state()
    assert (got["clock"], got["pc"], got["a"], got["mem"]) == (
        ref.state["clock"], ref.state["pc"], ref.state["a"], ref.state["mem"])


def test_wnc_amaranth_alike_by_clock_and_upset(alpha):
    p, _, scratch = alpha
    ss = [open_session("wnc", e, p.image.rom, scratch, p.image) for e in ("verilator",
                                                                          "amaranth")]
    for s in ss:
        s.step(12)
        s.clocks(7)                          # inside a word time
    _same([s.state() for s in ss])
    assert ss[0].state()["fetch_pc"] is None
    for s in ss:
        s.upset("ff:sequencer.step_r:now:0")     # no golden model has it
        s.step(2)
    _same([s.state() for s in ss])


@pytest.mark.parametrize("engine", ["golden", "verilator"])
def test_wnc_step_break_watch(engine):
    image = assemble_text(PROGRAM)
    s = open_session("wnc", engine, image.rom, [0, 40, 0, 3], image)
    labels = image.rom_labels()
    st0 = s.state()
    s.step()                                  # LOAD U
    st1 = s.state()
    s.step()                                  # ADD K: PC one on, A + 3
    st = s.state()
    assert st0["pc"] + 1 == st1["pc"] and (st["pc"], st["a"]) == (st1["pc"] + 1, 43)
    s.set_breaks({labels["idle"]})
    stop = s.cont()
    assert (stop.reason, s.state()["fetch_pc"]) == ("break", labels["idle"])
    assert s.read_word(2) == 43
    s.set_breaks(set())
    s.write("mem:1", 100)                     # U: read by the next frame
    s.set_watches(["mem:2"])
    stop = s.cont()
    assert (stop.reason, stop.watch, s.read_word(2)) == ("watch", "mem:2", 103)
    assert s.clock > 40000


@pytest.mark.parametrize("engine", ["golden", "verilator"])
def test_wnc_upsets(engine):
    image = assemble_text(PROGRAM)
    s = open_session("wnc", engine, image.rom, [0, 40, 0, 3], image)
    s.step(2)
    a = s.state()["a"]
    s.upset("reg:A:now:4")
    assert s.state()["a"] == a ^ 16
    s.upset(f"mem:scratchpad.storage:U:{s.clock + 160 - 1}:0")     # a word time later: made
    assert s.read_word(1) == 40                                     # when the run gets there
    stop = s.run(320)
    assert s.read_word(1) == 41 and stop.upsets
    with pytest.raises(UserError, match="has passed"):
        s.upset("reg:MQ:3:0")


def test_golden_refuses_inside_a_word_time():
    image = assemble_text(PROGRAM)
    s = open_session("wnc", "golden", image.rom, None, image)
    with pytest.raises(UserError, match="verilator or amaranth"):
        s.clocks(3)
    s.step()
    with pytest.raises(UserError, match="verilator or amaranth"):
        s.upset("ff:sequencer.step_r:now:0")
    with pytest.raises(UserError, match="verilator"):
        open_session("wnc", "gates", image.rom)


def test_dda_engines_alike_unit_by_unit():
    cp = compiled("circle.dda")
    ss = [open_session("dda", e, cp.program) for e in ("golden", "verilator", "amaranth")]
    for _ in range(50):
        for s in ss:
            s.step()
    _same([s.state() for s in ss])
    for s in ss:
        s.write("y:1", 777)                    # sin
        s.upset("y:sin:2:2")
        s.cycle()
    _same([s.state() for s in ss])
    assert ss[0].state()["unit"] == 0 and ss[0].state()["cycle"] == 2     # 50 units: cycle 1


@pytest.mark.parametrize("engine", ["golden", "verilator"])
def test_dda_watch_crossing_and_break(engine):
    cp = compiled("circle.dda")
    slot = {u.name: u.slot for u in cp.units}
    s = open_session("dda", engine, cp.program)
    s.set_watches([f"y:{slot['sin']}=100000"])
    stop = s.cont(2_000_000)
    st = s.state()
    assert stop.reason == "watch" and st["last"]["unit"] == slot["sin"]
    assert st["y"][slot["sin"]] >= 100000 > st["y"][slot["sin"]] - 1024   # just crossed
    s.set_watches([])
    s.set_breaks({slot["cos"]})
    s.cont()
    assert s.state()["unit"] == slot["cos"] and s.clock % 20 == 0


@pytest.mark.parametrize("engine", ["golden", "verilator"])
def test_dda_watch_overflow(engine):
    cp = compiled("circle.dda")
    sin = {u.name: u.slot for u in cp.units}["sin"]
    s = open_session("dda", engine, cp.program)
    s.cycle()
    s.write(f"y:{sin}", (1 << 19) - 5)             # cos's increments push sin over the top
    s.set_watches([f"ovf:{sin}"])
    stop = s.cont(200_000)
    st = s.state()
    assert stop.reason == "watch" and st["last"]["y_overflow"] and st["last"]["unit"] == sin
    assert st["y"][sin] < 0 and st["alarm"]                 # wrapped, and the alarm is up


def test_alpha_link_alike_on_golden_and_verilator():
    """The WNC's (the DDA's builds the Appendix fit, half a minute: bench/session.py flies it)."""
    links = [AlphaLink("wnc", e, LEVEL) for e in ("golden", "verilator")]
    outs = [[link.advance(LEVEL) for _ in range(3)] for link in links]
    assert outs[0] == outs[1]
    assert [o["clock"] for o in outs[0]] == [40000, 80000, 120000]
    assert 0.02 < outs[0][-1]["alpha"] < 0.12        # a few degrees in level flight


@pytest.mark.parametrize("machine,engine", [("wnc", "golden"), ("wnc", "verilator"),
                                            ("dda", "golden"), ("dda", "verilator")])
def test_a_clone_goes_on_alike(machine, engine, alpha):
    """The panel's fault-free twin: a clone in the same state, A/D words and upsets to come."""
    if machine == "wnc":
        p, _, scratch = alpha
        s = open_session("wnc", engine, p.image.rom, scratch, p.image)
        s.step(30)
        s.feed({1: 1234})
        s.upset(f"reg:A:{s.clock + 1000}:3")
    else:
        s = open_session("dda", engine, compiled("circle.dda").program)
        s.step(70)
        s.feed({0: 55})
        s.upset("y:sin:3:4")
    twin = s.clone()
    for x in (s, twin):
        x.frame()
        x.step(5)
    assert s.state() == twin.state()
    assert s.state()["clock"] > (40000 if machine == "wnc" else 100000)
    assert (s.state()["mem"][1] == 1234) if machine == "wnc" else s.state()["ad"][0] == 55
