"""Named upsets: one ``--inject`` language (``ff:NAME:CLOCK:BIT``, ``mem:NAME:WORD:CLOCK:BIT``)
for both machines' RTL and their gate lanes (issue 17 item 3; report Section V.4.1 and V.3.3;
docs/interpretations.md R3).

The DDA: on random programs (hypothesis, ``dda_strategies``), Verilator == Amaranth for flips
of every register, memory and shift-register bit at any clock (with the upset inputs now and
then), golden == Verilator for flips of the golden state at the ends of word times; a shift
register's bit is named by its word (the final state shows it there); the golden model refuses
what it has no state for, in one line naming the engines that take it; the forms read back and
bad ones are one line. The gate lanes: every flip target maps to a name and back, every
flip-flop of both netlists is a register bit (or a read-only one), a bit synthesis dropped is
refused in one line; and for a sample of named flips on each machine the lane engine gives
the records, D/A words and final state the Verilator RTL gives on the same ``--inject`` text.
"""

from __future__ import annotations

import functools
import random
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from alpha69.errors import UserError
from alpha69.isa.dda.tables import CYCLE_CLOCKS, UNITS, signed, unsigned
from alpha69.isa.wnc.golden import IOSchedule
from alpha69.isa.wnc.tables import FRAME_CLOCKS
from alpha69.rtl.dda import MACHINE as DDA_RTL
from alpha69.rtl.upset_names import names, resolve, text_of
from alpha69.sim.engines.dda.common import first_difference as dda_difference
from alpha69.sim.engines.dda.golden import STATE
from alpha69.sim.engines.lanes import sites
from alpha69.sim.engines.lanes.dda import DDALaneEngine
from alpha69.sim.engines.lanes.runtime import netlist_texts
from alpha69.sim.engines.lanes.targets import LaneTargets, lane_targets
from alpha69.sim.engines.lanes.wnc import WNCLaneEngine
from alpha69.sim.engines.wnc.common import first_difference as wnc_difference
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly, frame_samples
from alpha69.sim.machines import machine
from alpha69.sim.machines.dda.upsets import target_table
from alpha69.sim.machines.wnc.fly import input_words
from lockstep import agree, engine_of, run_case

from dda_strategies import ad_schedules, programs

TABLE = names(DDA_RTL)
GOLDEN = [n for n in TABLE.values() if n.target in STATE]


@pytest.fixture(scope="module")
def dda_upsets():
    engine = engine_of("dda", "verilator")
    engine.upset_library()                    # built before any example's time counts
    return engine


@st.composite
def dda_cases(draw, max_cycles: int):
    cycles = draw(st.integers(1, max_cycles))
    return {"program": draw(programs()), "cycles": cycles, "ad": draw(ad_schedules(cycles)),
            "reload": draw(st.sets(st.integers(1, cycles), max_size=1))}


def _flip(draw, n, clock):
    return resolve(n, draw(st.integers(0, n.words - 1)), draw(st.integers(0, n.width - 1)), clock)


@st.composite
def any_flips(draw, clocks: int):
    """Flips of any name at any clock, two at one clock now and then, an upset input too."""
    out = [_flip(draw, draw(st.sampled_from(list(TABLE.values()))),
                 draw(st.integers(-1, clocks - 1))) for _ in range(draw(st.integers(1, 3)))]
    if draw(st.booleans()):
        out.append((out[0][0],) + out[-1][1:])
    if draw(st.booleans()):
        out.append((draw(st.integers(0, clocks - 1)), draw(st.sampled_from(["y", "r"]))))
    return out


@st.composite
def golden_flips(draw, clocks: int):
    """Flips the golden model takes: its state at the end of a word time (-1: the start)."""
    return [_flip(draw, draw(st.sampled_from(GOLDEN)),
                  20 * draw(st.integers(0, clocks // 20)) - 1) for _ in range(draw(st.integers(1, 4)))]


def _describe(case, ups):
    return lambda c: f"cycles {c['cycles']}, ad {c['ad']}, reload {c['reload']}\nupsets: {ups}"


@settings(max_examples=6)
@given(case=dda_cases(max_cycles=1), data=st.data())
def test_dda_verilator_and_amaranth_agree_on_any_flip(dda_upsets, case, data):
    ups = data.draw(any_flips((case["cycles"] + 1) * CYCLE_CLOCKS))
    try:
        agree(dda_upsets, case, engine_of("dda", "amaranth"), describe=_describe(case, ups),
              upsets=ups)
    except RuntimeError as exc:     # a flip of a counter moved a word boundary off the port's
        assert "no record" in str(exc)                 # clock: Verilator says so, and the
        got = run_case(engine_of("dda", "amaranth"), case, upsets=ups)   # bench saw a gap
        assert len(got.records) < UNITS * (case["cycles"] + 1)


@settings(max_examples=60)
@given(case=dda_cases(max_cycles=4), data=st.data())
def test_dda_golden_and_verilator_agree_on_flips_of_the_golden_state(dda_upsets, case, data):
    ups = data.draw(golden_flips((case["cycles"] + 1) * CYCLE_CLOCKS))
    agree(dda_upsets, case, describe=_describe(case, ups), upsets=ups)


def _alpha_patch(cycles: int) -> dict:
    p = machine("dda").program().nominal()[1].program
    ad = [(CYCLE_CLOCKS * k + 37, 0, 100 + k) for k in range(1, cycles + 1)]
    return {"program": p, "cycles": cycles, "ad": ad, "reload": set()}


@pytest.mark.parametrize("engine", ["golden", "verilator", "amaranth"])
def test_a_shift_register_bit_is_named_by_its_word(dda_upsets, engine):
    """``mem:y_memory:U:CLOCK:B`` at the run's last clock is bit B of unit U's Y in the final
    state; so does a whole word's bit named in a word time the whole-word memory does not shift
    in (a servo's), and an R bit of a unit already done this cycle, far from the tail."""
    eng = dda_upsets if engine == "verilator" else engine_of("dda", engine)
    case = _alpha_patch(1)
    end = 2 * CYCLE_CLOCKS - 1
    clean = run_case(eng, case).state
    for name, word, bit, clock in (("y_memory", 5, 3, end),
                                   ("generator.whole_words", 2, 7, CYCLE_CLOCKS + 40 * 20 - 1),
                                   ("r_memory", 2, 19, CYCLE_CLOCKS + 45 * 20 - 1)):
        up = resolve(TABLE[name], word, bit, clock)
        got = run_case(eng, case, upsets=[up]).state
        part = {"y_memory": "y", "r_memory": "r", "generator.whole_words": "w"}[name]
        want = list(clean[part])
        want[word] = signed(unsigned(want[word]) ^ (1 << bit))
        assert got[part] == want, (engine, name)


def test_the_dda_golden_model_refuses_what_it_has_no_state_for():
    case = _alpha_patch(1)
    for up, why in (((100, "y_memory.bits", 0, 1), "inside a word time"),
                    ((19, "timing.word", 0, 1), "has no timing.word")):
        with pytest.raises(UserError, match=why) as err:
            run_case(engine_of("dda", "golden"), case, upsets=[up])
        assert "--engine verilator or amaranth" in str(err.value) and "\n" not in str(err.value)


def test_the_dda_inject_forms():
    m = machine("dda")
    prog = m.program()
    slots = {u.name: u.slot for u in prog.nominal()[1].units}
    unit = next(iter(slots))
    y = TABLE["y_memory"]
    forms = {
        "ff:io.da3:1234:19": (1234, "io.da3", 0, 19),
        "ff:timing.word:0:5": (0, "timing.word", 0, 5),
        "mem:increments.storage:63:5000:2": (5000, "increments.storage", 63, 2),
        "mem:io.ad:14:999:0": (999, "io.ad", 14, 0),
        f"mem:y_memory:{unit}:7000:4": resolve(y, slots[unit], 4, 7000),
        "mem:y_memory:0:0:0": (0, "y_memory.bits", 0, 959),       # one shift: the tail
        "mem:generator.whole_words:14:959:19": (959, "generator.whole_words.bits", 0, 299),
    }
    for text, form in forms.items():
        u = m.parse_upset(text, prog)
        assert u.engine_form == form and u.detail["cycle"] == form[0] // CYCLE_CLOCKS, text
        assert m.parse_upset(text_of(DDA_RTL, u.engine_form), prog).engine_form == form, text
    bad = {
        "ff:y_memory.bits:5:3": "MOS shift register y_memory, its bits named by word: "
                                "mem:y_memory:WORD:CLOCK:BIT",
        "mem:roms.program:0:5:3": "read-only in operation",
        "ff:roms.da_map_r0:5:3": "read-only in operation",
        "ff:io.da8:5:3": "did you mean 'io.da",
        "mem:io.da0:0:5:3": "is a register: ff:io.da0:CLOCK:BIT",
        "ff:io.da0:5:20": "BIT 0..19",
        "mem:y_memory:48:5:1": "WORD 0..47",
        "mem:y_memory:nosuch:5:1": "a unit name of alpha.dda",
        "mem:io.ad:alpha:5:1": r"WORD is a number 0\.\.14, not 'alpha'",
        "ff:io.da0:-1:1": "CLOCK >= 0",
        "flip:a:1": "on the DDA expected ff:NAME:CLOCK:BIT, mem:NAME:WORD:CLOCK:BIT",
    }
    for text, words in bad.items():
        with pytest.raises(UserError, match=words) as err:
            m.parse_upset(text, prog)
        assert "\n" not in str(err.value), text
    with pytest.raises(UserError, match="after the flight's end"):
        m.check_upsets([m.parse_upset("ff:io.da0:2000000:1", prog)], samples=10)


def test_the_dda_docs_table_of_targets_is_current():
    doc = (Path(__file__).resolve().parent.parent / "docs" / "interpretations.md").read_text()
    assert target_table() in doc, "regenerate R3's DDA table in docs/interpretations.md"


# --- the gate lanes ------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["wnc", "dda"])
def test_every_lane_target_maps_to_a_name_and_back(name):
    t = lane_targets(name)
    d = t.design
    assert not t.unnamed and not t.missing and not t.merged
    assert len(t.dff) + len(t.read_only) == len(d.dffs)
    assert len(t.read_only) == (56 if name == "dda" else 0)        # the DDA's D/A map
    groups = {g.name: g for g in sites.state_groups(d)}
    targets = [("dff", s) for s in t.dff] + [
        g.target(i) for g in groups.values() if g.kind != "dff"
        and (g.name in t.mem or g.name in t.shift) for i in range(g.bits)]
    assert len(targets) == t.state_size()
    for k, target in enumerate(targets):
        clock = 37 * k % 5000
        form = t.engine_form(target, clock)
        assert t.lane_target(form) == target
        text = t.text(("flip", target, clock))
        assert t.flip(text) == ("flip", target, clock), text
    # the draw by share: state bit i of 0 .. state_size - 1 is each lane target once
    drawn = [t.flip_of(t.state_bit(i, 900))[1] for i in range(t.state_size())]
    assert sorted(drawn, key=repr) == sorted(targets, key=repr)


def test_a_register_bit_synthesis_dropped_is_refused():
    """A flip-flop whose Q net names no register (as if synthesis had merged it away): its
    register bit has no lane target, and its ``ff:`` text is one line saying so."""
    text, mos = netlist_texts("wnc")
    t = LaneTargets("wnc", text.replace(".Q(accumulator[4])", ".Q(_lost_)"), mos)
    assert t.missing == [("arith.acc.accumulator", 4)] and len(t.unnamed) == 1
    with pytest.raises(UserError, match="synthesis removed bit 4") as err:
        t.flip("ff:arith.acc.accumulator:100:4")
    assert "\n" not in str(err.value)
    assert t.flip("ff:arith.acc.accumulator:100:5")[0] == "flip"


@functools.lru_cache(maxsize=1)
def _wnc_flight():
    prog = machine("wnc").program()
    rec = frame_samples(fly(FlightSpec(3, "pullup", 3 * SAMPLE_S + 0.1)))
    rec = type(rec)({k: v[:2] for k, v in rec.data.items()}, dict(rec.meta))
    words = input_words(prog, rec)
    return prog, prog.initial_scratchpad(words), dict(
        frames=2, io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)), readout=prog.readout)


@pytest.mark.parametrize("name", ["wnc", "dda"])
def test_lanes_and_verilator_agree_on_the_same_inject_text(name):
    """63 named flips drawn by share of the state, each written as ``--inject`` text: the lane
    engine (one lane each) and the Verilator RTL (parsing the same text) give the same run."""
    m, t = machine(name), lane_targets(name)
    rng = random.Random(17)
    if name == "wnc":
        prog, scratch, args = _wnc_flight()
        end = 2 * FRAME_CLOCKS
        run = lambda eng, **kw: eng.run(prog.image.rom, scratch, **args, **kw)
        lanes, same = WNCLaneEngine(lanes=64), wnc_difference
    else:
        prog = m.program()
        case = _alpha_patch(10)
        end = 11 * CYCLE_CLOCKS
        run = lambda eng, **kw: run_case(eng, case, **kw)
        lanes, same = DDALaneEngine(lanes=64), dda_difference
    texts = [text_of(t.machine, t.state_bit(rng.randrange(t.state_size()), rng.randrange(end)))
             for _ in range(63)]
    forms = [m.parse_upset(text, prog).engine_form for text in texts]
    results = run(lanes, faults=[None] + [t.flip_of(f) for f in forms])
    rtl = engine_of(name, "verilator")
    changed = 0
    for text, form, got in zip(texts, forms, results[1:]):
        try:
            want = run(rtl, upsets=[form])
        except RuntimeError as exc:            # the check port lost its record (DDA)
            assert got.error and "no record" in str(exc), text
            continue
        assert same(want, got) is None, f"{text}: {same(want, got)}"
        changed += same(results[0], got) is not None
    assert changed > 20                        # the flips do something
