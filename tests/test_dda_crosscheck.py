"""Property test: random valid DDA programs run on the golden model (``isa.dda.golden``, the
specification) and on the bit-serial RTL (``rtl.dda``) must give identical unit records (every
unit, every cycle, load cycles included), final states and D/A words (report Section V.3).

Programs are hypothesis data (so failures shrink): random wiring of the 32 integrators and 16
servos (``dda_strategies.programs``), random negations and trapezoidal flags, scale constants
and initial values with the extremes weighted in, D/A maps, check-point sources (D18); now and
then raw 40-bit program words (fields the unit does not use must not matter). A/D schedules are ramps, steps and random values
(``dda_strategies.ad_schedules``) plus random walks and words written at any clock, including the
power-up cycle and several at one word boundary; some runs have reload cycles, some upsets (a
flipped Y or R bit at any clock, a wrong increment at a word's end). Most examples run
on Verilator (one build per session), a few short ones on Amaranth's simulator;
``test_fault_is_caught`` proves the property has teeth. A failure shows the program as patch text
(``asm.patch_format.format_patch``), the schedule and the first differing record.

The machine's parameters (``isa.dda.params.DDAParams``: word length, integrators and servos,
clock): of the 500 examples a CI run draws, 410 are on the report's machine and 30 on each of
three variants, each parameter at one other value: a 24-bit word (``VARIANTS[0]``), 40 + 16
units (``VARIANTS[1]``: 56 units, so 7-bit increment addresses and a 45-bit program word), and a
20 MHz clock (``VARIANTS[2]``: the report's logic and build, the program a 20 MHz machine's).
The first two are each their own Verilator build.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import Phase, example, given, settings, strategies as st

from alpha69.isa.dda.tables import (CHANNELS, DT_ADDR, INTEGRATORS, REPORT, UNITS, WORD_MAX,
                                    WORD_MIN, DDAParams, DDAProgram, encode_program_word)
from alpha69.asm.dda.format import format_patch
from lockstep import agree as lockstep_agree, engine_of

from dda_strategies import ad_schedules, programs, words_of

SCALE = 10 if os.environ.get("HYPOTHESIS_PROFILE") == "long" else 1
# each parameter at one other value than the report's (see the module docstring)
VARIANTS = (DDAParams(word_bits=24), DDAParams(integrators=40, servos=16),
            DDAParams(clock_hz=20_000_000))
VARIANT_EXAMPLES = 30
DEFAULT_EXAMPLES = 500 - len(VARIANTS) * VARIANT_EXAMPLES


@st.composite
def random_walks(draw, cycles: int, params=REPORT):
    """A/D words of one or two channels stepping -1/0/+1 a few times per cycle, at any clock."""
    events = []
    for ch in draw(st.sets(st.integers(0, CHANNELS - 1), min_size=1, max_size=2)):
        v = draw(st.integers(-100, 100))
        for _ in range(draw(st.integers(1, 3 * (cycles + 1)))):
            v = max(params.word_min, min(params.word_max, v + draw(st.integers(-1, 1))))
            events.append((draw(st.integers(0, (cycles + 1) * params.cycle_clocks)), ch, v))
    return events


@st.composite
def cases(draw, max_cycles: int = 30, params=REPORT):
    cycles = draw(st.one_of(st.integers(1, 6), st.integers(1, max_cycles)))
    program = draw(programs(params=params))
    cycle_clocks, bits, units = params.cycle_clocks, params.bit_times, params.units
    if draw(st.integers(0, 4)) == 0:         # raw words: unused fields and bits set
        for u in draw(st.sets(st.integers(0, units - 1), max_size=8)):
            program.program[u] = draw(st.integers(0, (1 << params.prog_bits) - 1))
    ad = draw(ad_schedules(cycles, params=params))
    ad += draw(random_walks(cycles, params)) if draw(st.booleans()) else []
    ad += draw(st.lists(st.tuples(st.integers(0, (cycles + 1) * cycle_clocks),
                                  st.integers(0, CHANNELS - 1), words_of(params)), max_size=4))
    reload = draw(st.sets(st.integers(1, cycles), max_size=2)) if draw(st.booleans()) else set()
    # upsets (the fault experiments): Y/R bits at any clock, increments at a word's last clock
    upsets = draw(st.lists(st.one_of(
        st.tuples(st.integers(0, (cycles + 1) * cycle_clocks - 1), st.sampled_from(["y", "r"])),
        st.tuples(st.integers(0, (cycles + 1) * units - 1).map(lambda w: bits * w + bits - 1),
                  st.just("inc"))), max_size=4)) if draw(st.integers(0, 2)) == 0 else []
    return {"program": program, "cycles": cycles, "ad": ad, "reload": reload,
            "upsets": upsets}


def listing(program: DDAProgram) -> str:
    """The program as patch text, or as raw memories where the patch language cannot say it."""
    try:
        return format_patch(program)
    except ValueError:
        pass
    lines = [f"unit {u}: word 0x{w:09x} q {program.scale[u]} y0 {program.y0[u]} "
             f"r0 {program.r0[u]}" for u, w in enumerate(program.program)
             if w or program.scale[u] or program.y0[u] or program.r0[u]]
    lines.append(f"w0 {program.w0}")
    lines.append(f"da_map {program.da_map}")
    return "\n".join(lines)


def describe(case) -> str:
    return (f"program:\n{listing(case['program'])}\ncycles: {case['cycles']}, reload: "
            f"{sorted(case['reload'])}\nad: {case['ad']}\nupsets: {case.get('upsets')}")


def agree(engine, case):
    want = lockstep_agree(engine, case, describe=describe)
    assert len(want.records) == case["program"].params.units * (case["cycles"] + 1)


def _pinned() -> list[dict]:
    """Corner programs: every R overflow direction and lost increments, Y wrapping both ways,
    q at the extremes, trapezoidal with both dy inputs, servos gated by dx, a generator chasing
    an extreme A/D word."""
    out = []
    p = DDAProgram()
    dt = (DT_ADDR, False)
    p.program[0] = encode_program_word(dt, [dt, dt], True)          # R + Y + 2*(q>>1) per cycle
    p.scale[0], p.y0[0], p.r0[0] = WORD_MAX, WORD_MAX, WORD_MAX     # Y wraps, both R adders up
    p.program[1] = encode_program_word((DT_ADDR, True), [(DT_ADDR, True), (0, False)], True)
    p.scale[1], p.y0[1], p.r0[1] = WORD_MIN, WORD_MIN, WORD_MIN
    p.program[2] = encode_program_word((0, False), [(1, True)], False)
    p.scale[2], p.y0[2] = 3, -5
    p.program[INTEGRATORS] = encode_program_word((48, True), [(0, False), (1, False), dt])
    p.scale[INTEGRATORS], p.y0[INTEGRATORS] = -(1 << 19), 1
    p.program[INTEGRATORS + 1] = encode_program_word(None, [(48, False)])
    p.scale[INTEGRATORS + 1] = 1
    p.w0[0] = WORD_MIN
    p.da_map = [0, 1, 2, INTEGRATORS, INTEGRATORS + 1, 0, -1, -1]
    out.append({"program": p, "cycles": 6, "ad": [(0, 0, WORD_MAX), (3000, 0, WORD_MIN)],
                "reload": {4}})
    # three A/D words due at one boundary, two for the same channel (the later wins)
    out.append({"program": p, "cycles": 3, "ad": [(960, 0, 5), (961, 0, 7), (970, 1, -3)],
                "reload": set()})
    return out


def _with_examples(test):
    for case in _pinned():
        test = example(case=case)(test)
    return test


@settings(max_examples=DEFAULT_EXAMPLES * SCALE)
@_with_examples
@given(case=cases())
def test_verilator_matches_golden(dda_verilator, case):
    agree(dda_verilator, case)


@pytest.mark.parametrize("params", VARIANTS, ids=lambda p: p.tag)
def test_verilator_matches_golden_on_a_variant(params):
    """The same property on a variant of the machine: its own RTL and harness build."""
    engine = engine_of("dda", "verilator", params=params)

    @settings(max_examples=VARIANT_EXAMPLES * SCALE)
    @given(case=cases(params=params))
    def prop(case):
        assert case["program"].params == params
        agree(engine, case)

    prop()


def test_variants_differ_from_the_report():
    """The variants' runs are not the report's machine's: a 24-bit word wraps where a 20-bit
    one does not, and a unit number past 47 exists, so the property above tests new hardware;
    a 20 MHz clock is the report's logic on a shorter cycle."""
    assert VARIANTS[0].word_max > WORD_MAX and VARIANTS[0].cycle_clocks == 48 * 24
    assert VARIANTS[1].units > UNITS and VARIANTS[1].inc_addr_bits == 7
    assert VARIANTS[2].cycle_seconds < REPORT.cycle_seconds
    assert all(not p.is_report for p in VARIANTS)


@settings(max_examples=3 * SCALE)
@_with_examples
@given(case=cases(max_cycles=2))
def test_amaranth_matches_golden(case):
    agree(engine_of("dda", "amaranth"), {**case, "cycles": min(case["cycles"], 2)})


@pytest.mark.parametrize("engine", ["verilator", "amaranth"])
def test_fault_is_caught(engine):
    """A test-only faulty RTL (the serial adders' carry not preset for subtraction) must fail the
    property: on Verilator within a few random examples, on Amaranth on the pinned corners."""
    faulty = engine_of("dda", engine, fault="carry")
    if engine == "amaranth":
        with pytest.raises(AssertionError, match="differs"):
            agree(faulty, {**_pinned()[0], "cycles": 2})
        return

    @settings(max_examples=50, derandomize=True, phases=[Phase.generate], database=None)
    @given(case=cases(max_cycles=4))
    def prop(case):
        agree(faulty, case)

    with pytest.raises(AssertionError, match="differs"):
        prop()
