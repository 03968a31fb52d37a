"""Clock-accurate upsets on the whole-number computer's RTL (report Section V.4.1; the rules in
docs/interpretations.md R3): any flip-flop or scratchpad bit inverted right after the clock edge
that ends any clock, on Verilator and on Amaranth's simulator, the golden model matching wherever
it has the state the flip lands on.

On random programs (hypothesis, ``test_crosscheck.cases``): golden == Verilator for flips of the
accumulator, M-Q register, extension, program counter and scratchpad at the ends of word times
(frame boundaries included); Verilator == Amaranth for flips of every register and memory at
every clock, where the golden model has no state. The table of targets is read from the design
and must be every flip-flop of the gate netlist; the ``--inject`` forms read back, misspelt
names get the close ones, and what an engine cannot take is one line naming those that can.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from alpha69.errors import UserError
from alpha69.isa.wnc.tables import FRAME_CLOCKS, Order, encode
from alpha69.rtl.export import verilog_text
from alpha69.rtl.state import clocked_variables, targets, verilator_names
from alpha69.rtl.synth import synthesise
from alpha69.rtl.wnc import MACHINE as RTL
from alpha69.sim.engines.wnc.golden import STATE
from alpha69.sim.machines import machine
from alpha69.sim.machines.wnc.upsets import random_state_upset, target_table
from lockstep import agree, engine_of, run_case
from test_crosscheck import cases, describe

TABLE = {t.name: t for t in targets(RTL)}
ACC = "arith.acc.accumulator"
SCRATCH = "scratchpad.storage"


@pytest.fixture(scope="module")
def verilator():
    engine = engine_of("wnc", "verilator")
    engine.upset_library()                    # built before any example's time counts
    return engine


@st.composite
def golden_upsets(draw, clocks: int):
    """Flips the golden model takes: its state, at the end of a word time (-1: the start)."""
    ends = st.one_of(st.integers(0, clocks // 16).map(lambda k: 16 * k - 1),
                     st.integers(0, clocks // FRAME_CLOCKS).map(lambda k: FRAME_CLOCKS * k - 1))
    out = []
    for _ in range(draw(st.integers(1, 4))):
        t = TABLE[draw(st.sampled_from(sorted(STATE)))]
        clock = draw(ends)
        if clock < clocks:
            out.append((clock, t.name, draw(st.integers(0, t.words - 1)),
                        draw(st.integers(0, t.width - 1))))
    return out


@st.composite
def any_upsets(draw, clocks: int):
    """Flips of any register or memory bit at any clock, two at one clock now and then."""
    out = []
    for _ in range(draw(st.integers(1, 4))):
        t = TABLE[draw(st.sampled_from(sorted(TABLE)))]
        out.append((draw(st.integers(-1, clocks - 1)), t.name,
                    draw(st.integers(0, t.words - 1)), draw(st.integers(0, t.width - 1))))
    if draw(st.booleans()):
        out.append((out[0][0],) + out[-1][1:])
    return out


@settings(max_examples=100)
@given(case=cases(max_clocks=3000), data=st.data())
def test_golden_and_verilator_agree_on_flips_of_the_golden_state(verilator, case, data):
    ups = data.draw(golden_upsets(case["clocks"]))
    agree(verilator, case, describe=lambda c: f"{describe(c)}\nupsets: {ups}", upsets=ups)


@settings(max_examples=8)
@given(case=cases(max_clocks=4000, max_words=40), data=st.data())
def test_golden_and_verilator_agree_across_frame_boundaries(verilator, case, data):
    """The interrupt, the D/A readout and the A/D words at a frame boundary after a flip."""
    case = {**case, "clocks": 2 * FRAME_CLOCKS + case["clocks"]}
    ups = data.draw(golden_upsets(case["clocks"]))
    agree(verilator, case, describe=lambda c: f"{describe(c)}\nupsets: {ups}", upsets=ups,
          readout=[1, 2, 30])


@settings(max_examples=20)
@given(case=cases(max_clocks=1200, max_words=12), data=st.data())
def test_verilator_and_amaranth_agree_on_any_flip(verilator, case, data):
    ups = data.draw(any_upsets(case["clocks"]))
    agree(verilator, case, engine_of("wnc", "amaranth"),
          describe=lambda c: f"{describe(c)}\nupsets: {ups}", upsets=ups)


def test_a_flip_lands_right_after_the_edge_that_ends_its_clock(verilator):
    """LOAD 1 retires at clock 32 (FETCH, LOAD): a flip of A after the edge ending clock 31 is
    in its record, one after clock 32 in the next one's; a scratchpad flip before the first
    clock is what the LOAD reads. The same on all three engines."""
    case = {"rom": [encode(Order.LOAD, 1), encode(Order.ADD, 2)], "scratch": [0, 0x0100, 1],
            "clocks": 64, "io": []}
    for engine in ("golden", "verilator", "amaranth"):
        eng = verilator if engine == "verilator" else engine_of("wnc", engine)
        clean = run_case(eng, case).records
        assert [r.a for r in clean] == [0x0100, 0x0101]
        if engine != "golden":           # clock 32 is inside a word time
            late = run_case(eng, case, upsets=[(32, ACC, 0, 3)]).records
            assert [r.a for r in late] == [0x0100, 0x0109], engine
        at = run_case(eng, case, upsets=[(31, ACC, 0, 3)]).records
        assert [r.a for r in at] == [0x0108, 0x0109], engine
        first = run_case(eng, case, upsets=[(-1, SCRATCH, 1, 0)]).records
        assert [r.a for r in first] == [0x0101, 0x0102], engine


def test_a_flip_inside_the_sequencer_changes_the_run(verilator):
    """A flip the golden model cannot take does something on the RTL (the step counter skips
    the LOAD's operand word time): the cross-check above is not comparing two no-ops."""
    case = {"rom": [encode(Order.LOAD, 1)] * 4, "scratch": [0, 7], "clocks": 160, "io": []}
    clean = run_case(verilator, case)
    hit = run_case(verilator, case, upsets=[(20, "sequencer.step_r", 0, 0)])
    assert clean.records != hit.records


def test_the_targets_are_every_flip_flop_and_writable_memory_of_the_design():
    text = verilog_text(RTL)
    names = verilator_names(RTL, text)
    # every variable the Verilog assigns at a clock edge is a target, but the program ROM
    assert clocked_variables(text) - set(names.values()) == {("top.rom", "storage")}
    assert len(set(names.values())) == len(names)
    flops = sum(t.bits for t in TABLE.values() if t.kind == "ff")
    stat = (synthesise(RTL).folder / "stat.txt").read_text()
    assert f"{flops}   DFF" in stat                   # the netlist's flip-flops, one for one
    assert TABLE[SCRATCH].words == 31 and TABLE[SCRATCH].width == 16
    assert {t.kind for t in TABLE.values()} == {"ff", "mem"} and "rom.storage" not in TABLE


def test_the_docs_table_of_targets_is_current():
    doc = (Path(__file__).resolve().parent.parent / "docs" / "interpretations.md").read_text()
    assert target_table() in doc, "regenerate R3's table in docs/interpretations.md"


def test_the_golden_model_refuses_what_it_has_no_state_for():
    golden = engine_of("wnc", "golden")
    case = {"rom": [encode(Order.LOAD, 1)], "scratch": [0, 1], "clocks": 64, "io": []}
    for u, why in (((20, ACC, 0, 1), "inside a word time"),
                   ((31, "sequencer.step_r", 0, 1), "has no sequencer.step_r")):
        with pytest.raises(UserError, match=why) as err:
            run_case(golden, case, upsets=[u])
        assert "--engine verilator or amaranth" in str(err.value)
        assert "\n" not in str(err.value)


@pytest.mark.parametrize("engine", ["golden", "verilator", "amaranth"])
def test_an_upset_after_the_run_is_refused(verilator, engine):
    eng = verilator if engine == "verilator" else engine_of("wnc", engine)
    case = {"rom": [encode(Order.LOAD, 1)], "scratch": [0, 1], "clocks": 32, "io": []}
    with pytest.raises(ValueError, match="after the run's end"):
        run_case(eng, case, upsets=[(47, ACC, 0, 1)])
    with pytest.raises(ValueError, match="2 bits|31 word"):
        run_case(eng, case, upsets=[(15, SCRATCH, 31, 1)])


def test_the_inject_forms():
    m = machine("wnc")
    prog = m.program()
    alpha = int(prog.image.symbols["ALPHA"].value)
    forms = {
        "ff:sequencer.step_r:1234:5": (1234, "sequencer.step_r", 0, 5),
        "ff:arith.acc.accumulator:0:15": (0, ACC, 0, 15),
        "mem:scratchpad.storage:ALPHA:999:2": (999, SCRATCH, alpha, 2),
        "mem:scratchpad.storage:30:7:0": (7, SCRATCH, 30, 0),
        "word:ALPHA:3:4": (3 * FRAME_CLOCKS - 1, SCRATCH, alpha, 4),
        "reg:MQ:100:1": (111, "arith.mq.mq", 0, 1),          # the boundary at clock 112
        "reg:A:0:1": (-1, ACC, 0, 1),
    }
    for text, form in forms.items():
        u = m.parse_upset(text, prog)
        assert u.engine_form == form and m.parse_upset(u.text, prog) == u, text
    bad = {
        "ff:arith.acc.acumulator:5:3": "did you mean 'arith.acc.accumulator'",
        "ff:scratchpad.storage:5:3": "is a memory: mem:scratchpad.storage:WORD:CLOCK:BIT",
        "mem:arith.mq.mq:0:5:3": "is a register: ff:arith.mq.mq:CLOCK:BIT",
        "ff:rtc.irq:5:1": "BIT 0..0",
        "ff:pc.pc_r:-2:1": "CLOCK >= 0",
        "mem:scratchpad.storage:31:5:1": "WORD 0..30",
        "mem:scratchpad.storage:NOSUCH:5:1": "scratchpad word of alpha.s",
        "ff:pc.pc_r:x:1": "are integers",
        "mem:scratchpad.storage:1:5": "expected mem:NAME:WORD:CLOCK:BIT",
        "flip:a:1:1": "expected ff:NAME:CLOCK:BIT, mem:NAME:WORD:CLOCK:BIT",
    }
    for text, words in bad.items():
        with pytest.raises(UserError, match=words.replace(".", r"\.")) as err:
            m.parse_upset(text, prog)
        assert "\n" not in str(err.value), text
    with pytest.raises(UserError, match="after the flight's end"):
        m.check_upsets([m.parse_upset("ff:pc.pc_r:2000000:1", prog)], samples=10)


def test_a_state_bit_is_drawn_by_its_share_and_reads_back():
    m = machine("wnc")
    prog = m.program()
    rng = random.Random(5)
    drawn = [random_state_upset(rng) for _ in range(3000)]
    total = sum(t.bits for t in TABLE.values())
    share = sum(d["target"] == SCRATCH for d in drawn) / len(drawn)
    assert abs(share - TABLE[SCRATCH].bits / total) < 0.05
    assert len({d["target"] for d in drawn}) == len(TABLE)        # every register reached
    for d in drawn[:200]:
        u = m.parse_upset(m.upset_text({**d, "t_fault": rng.random() * 0.3}), prog)
        assert u.engine_form[1:] == (d["target"], d["word"], d["bit"])
