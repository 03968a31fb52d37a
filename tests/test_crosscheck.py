"""Property test: random valid programs run on the golden model and on the bit-serial RTL must give
identical retirement traces, final states and frame readouts (report Section V.4; golden ``_p_*``
is the specification of every word time).

Programs are hypothesis data (so failures shrink): every order in short, indexed and extended
form, undefined order codes, forward and backward jumps (runs are bounded by clocks), shift counts
0-31, edge operands, zero and overflowing divisors, ROM constants, indexed addresses wrapping to
31, random scratchpad contents and A/D words. On a mismatch the failure shows the program listing
and the first differing trace record. Most examples run on Verilator (one build per session), a
smaller sample on Amaranth's simulator; ``test_fault_is_caught`` proves the property has teeth.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import Phase, example, given, settings, strategies as st

from alpha69.isa.wnc.tables import (EXTENDED, FRAME_CLOCKS, ORDERS, ROM_WORDS, SCRATCH_WORDS,
                                    OperandKind, Order, encode)
from alpha69.sim.engines.wnc.common import format_program
from lockstep import agree as lockstep_agree, engine_of


SCALE = 10 if os.environ.get("HYPOTHESIS_PROFILE") == "long" else 1
CONST_BASE = 224                          # ROM words 224-255: sixteen two-word constants
EDGE = [0x8000, 0xFFFF, 0x0000, 0x0001, 0x7FFF, 0x8001, 0xFFFE, 0x4000, 0xC000]
UNDEFINED = [0, 11, 12, 13, 14, 15]

words16 = st.one_of(st.sampled_from(EDGE), st.integers(0, 0xFFFF))
index_values = st.one_of(st.integers(0, 4), st.sampled_from([0xFFFF, 0xFFFE, 31, 32, 255, 256]),
                         words16)


@st.composite
def instruction(draw, length):
    """One instruction (one or two ROM words) of a program of about ``length`` words."""
    if draw(st.integers(0, 11)) == 0:
        code = draw(st.sampled_from(UNDEFINED))
        return [code << 5 | draw(st.integers(0, 31)) | draw(st.integers(0, 1)) << 9]
    order = draw(st.sampled_from(list(Order)))
    info = ORDERS[order]
    index = draw(st.integers(0, 3)) == 0
    if info.operand == OperandKind.COUNT:
        return [encode(order, draw(st.one_of(st.integers(0, 17), st.integers(0, 31))), index)]
    if draw(st.integers(0, 2)) == 0:                       # extended form
        if info.operand == OperandKind.TARGET:
            target = draw(st.integers(0, length + 2))      # backward or forward
        else:
            target = draw(st.one_of(st.integers(0, 15).map(lambda k: CONST_BASE + 2 * k),
                                    st.integers(0, ROM_WORDS - 1)))
        return [encode(order, EXTENDED, index), target]
    return [encode(order, draw(st.integers(0, EXTENDED - 1)), index)]


@st.composite
def cases(draw, max_clocks=6000, max_words=24):
    length = draw(st.integers(1, max_words))
    rom: list[int] = []
    while len(rom) < length:
        rom += draw(instruction(length))
    # the program repeats up to the constants, so that jumps to any address (indirect ones go
    # through random scratchpad words) and running off the end still execute code
    rom = (rom * (CONST_BASE // len(rom) + 1))[:CONST_BASE]
    constants = draw(st.lists(words16, min_size=16, max_size=16))
    for c in constants:
        rom += [c >> 6, c & 0x3F]
    scratch = [draw(index_values)] + draw(st.lists(words16, min_size=SCRATCH_WORDS - 1,
                                                   max_size=SCRATCH_WORDS - 1))
    clocks = draw(st.integers(16, max_clocks))
    events = draw(st.lists(st.tuples(st.integers(0, clocks), st.integers(0, SCRATCH_WORDS - 1),
                                     words16), max_size=6))
    return {"rom": rom, "scratch": scratch, "clocks": clocks, "io": events}


def _pinned(words, scratch, clocks=3000, io=()):
    rom = list(words) + [0] * (ROM_WORDS - len(words))
    return {"rom": rom, "scratch": list(scratch) + [0] * (SCRATCH_WORDS - len(scratch)),
            "clocks": clocks, "io": list(io)}


E = encode
O = Order
PINNED = [
    # -1 x -1 (the only multiply overflow), -32768 / -32768, zero divisor, overflow both signs
    _pinned([E(O.LOAD, 1), E(O.MUL, 1), E(O.LOAD, 1), E(O.DIV, 1), E(O.LOAD, 2), E(O.DIV, 3),
             E(O.LOAD, 4), E(O.DIV, 1), E(O.LOAD, 1), E(O.DIV, 4)], [0, 0x8000, 0x7FFF, 0, 1]),
    # indexed address wrapping to the nonexistent word 31, store lost; X negative
    _pinned([E(O.LOAD, 30, True), E(O.STORE, 30, True), E(O.ADD, 2, True), E(O.SR, 31, True)],
            [1, 0xFFFF, 5, 7]),
    _pinned([E(O.LOAD, 3, True), E(O.SL, 1, True), E(O.JMP, EXTENDED, True), 254], [0xFFFF, 9, 3]),
    # a backward loop with an A/D word written into the operand every few word times
    _pinned([E(O.ADD, 1), E(O.STORE, 2), E(O.JMP, EXTENDED), 0], [0, 3],
            io=[(c, 1, c & 0xFFFF) for c in range(0, 3000, 40)]),
    # the divisor's word rewritten by the I/O unit between DIV_CLEAR and DIV_TRIAL: its sign no
    # longer the latched one, the trial sum wraps in the 16-bit serial adder (found by a fresh
    # CI run: the golden model had used the exact sum)
    _pinned([E(O.LOAD, 2), E(O.DIV, 1), E(O.LOAD, 2), E(O.DIV, 3)],
            [0, 0x8000, 0x8000, 0x8000], clocks=1400, io=[(60, 1, 1), (670, 3, 1)]),
]


def describe(case) -> str:
    """A case as a failure shows it: the program listing, its constants, scratchpad and A/D."""
    return (f"program:\n{format_program(case['rom'][:CONST_BASE])}\n"
            f"constants: {case['rom'][CONST_BASE:]}\nscratch: {case['scratch']}\n"
            f"io: {case['io']}, clocks: {case['clocks']}")


def agree(engine, case, want=None, **extra):
    """``case`` on ``want`` (default: the golden model) and ``engine``: the same run."""
    return lockstep_agree(engine, case, want, describe, **extra)


def _with_examples(test):
    for case in PINNED:
        test = example(case=case)(test)
    return test


@settings(max_examples=1000 * SCALE)
@_with_examples
@given(case=cases())
def test_verilator_matches_golden(verilator_engine, case):
    agree(verilator_engine, case)


@settings(max_examples=100 * SCALE)
@given(case=cases(max_clocks=2 * FRAME_CLOCKS + 4000, max_words=40))
def test_verilator_matches_golden_over_frames(verilator_engine, case):
    """Runs across two or three frame boundaries, with frame readouts of a few D/A words."""
    case = {**case, "clocks": 2 * FRAME_CLOCKS + case["clocks"] % 4000}
    agree(verilator_engine, case, readout=[1, 2, 30])


@settings(max_examples=25 * SCALE)
@_with_examples
@given(case=cases(max_clocks=1200, max_words=12))
def test_amaranth_matches_golden(amaranth_engine, case):
    agree(amaranth_engine, case)


@pytest.mark.parametrize("engine", ["amaranth", "verilator"])
def test_fault_is_caught(engine):
    """A test-only faulty RTL (the carry not preset for subtraction) must fail the property."""
    faulty = engine_of("wnc", engine, fault="carry")

    @settings(max_examples=100, derandomize=True, phases=[Phase.generate], database=None)
    @given(case=cases(max_clocks=800, max_words=12))
    def prop(case):
        agree(faulty, case)

    with pytest.raises(AssertionError, match="differs"):
        prop()
