"""Directed scenarios for the bit-serial whole-number computer (report Section V.4): each one runs
on the golden model and on an RTL engine (Amaranth simulator, Verilator), which must agree on the
retirement trace, the final state and the frame readouts. Written once, bound to both engines.
"""

from __future__ import annotations

import pytest

from alpha69.isa.wnc.golden import IOSchedule
from alpha69.isa.wnc.tables import EXTENDED, FRAME_CLOCKS, Order, encode
from alpha69.sim.engines.wnc.common import format_program
from lockstep import agree

O = Order
EDGE = [0x8000, 0xFFFF, 0, 1, 0x7FFF, 0x4000, 0xC000, 0x1234, 0xFEDC, 0x0003]


def E(order, addr=0, index=False):
    return encode(order, addr, index)


def check(engine, rom, scratch=None, **run):
    run.setdefault("instructions", 200)
    return agree(engine, {"rom": rom, "scratch": scratch, **run},
                 describe=lambda c: f"program:\n{format_program(rom)}\nscratch: {scratch}")


def const(value):
    """A ROM constant (W5): two words, bits 15..6 then bits 5..0."""
    return [value >> 6, value & 0x3F]


def test_load_store_add_sub(rtl_engine):
    rom = []
    for i in range(1, 6):
        rom += [E(O.LOAD, i), E(O.ADD, i + 1), E(O.STORE, 20 + i), E(O.SUB, i + 2),
                E(O.STORE, 25 + i)]
    check(rtl_engine, rom, [0] + EDGE)


def test_rom_constants_and_store_to_rom(rtl_engine):
    base = 200
    rom = [E(O.LOAD, EXTENDED), base, E(O.ADD, EXTENDED), base + 2, E(O.SUB, EXTENDED), base + 4,
           E(O.STORE, EXTENDED), base, E(O.STORE, 3), E(O.MUL, EXTENDED), base + 6,
           E(O.DIV, EXTENDED), base + 8, E(O.LOAD, EXTENDED), 255]
    rom += [0] * (base - len(rom))
    rom += const(0x8001) + const(0x7FFF) + const(0x0040) + const(0xC03F) + const(0x2000)
    rom += [0] * (255 - len(rom)) + [0x3FF]      # ROM[255], ROM[0] is the constant at 255
    check(rtl_engine, rom, instructions=9)


def test_indexed_addresses_wrap(rtl_engine):
    # X = 3: field 29 -> 0 (mod 32), field 28 -> 31 (reads zero, store lost); X = -1 counts down
    rom = [E(O.LOAD, 29, True), E(O.STORE, 28, True), E(O.LOAD, 28, True), E(O.ADD, 1, True),
           E(O.STORE, 5, True), E(O.LOAD, 10), E(O.STORE, 0), E(O.LOAD, 2, True),
           E(O.STORE, 0, True), E(O.LOAD, EXTENDED, True), 254, E(O.SR, 30, True),
           E(O.SL, 31, True)]
    scratch = [3, 0x1111, 0x2222, 0x3333, 0x4444, 0x5555, 0, 0, 0, 0, 0xFFFF]
    check(rtl_engine, rom, scratch)


def test_multiply_edges(rtl_engine):
    rom = []
    pairs = [(1, 1), (1, 2), (2, 2), (3, 4), (2, 5), (6, 1), (7, 8), (9, 10), (5, 5), (4, 4)]
    for a, b in pairs:
        rom += [E(O.LOAD, a), E(O.MUL, b), E(O.STORE, 20), E(O.LOAD, 3)]
    check(rtl_engine, rom, [0, 0x8000, 0xFFFF, 0x7FFF, 0, 1, 0x8001, 0x5555, 0xAAAA, 0x0002,
                            0xFFFE])


def test_divide_edges(rtl_engine):
    rom = []
    # (dividend, divisor): zero divisor, overflow both signs, exact, -32768 cases, remainders
    pairs = [(1, 3), (1, 4), (2, 1), (3, 1), (3, 5), (1, 2), (6, 7), (7, 6), (8, 9), (9, 8),
             (2, 6), (4, 2), (10, 1), (1, 10), (5, 4)]
    for a, b in pairs:
        rom += [E(O.LOAD, a), E(O.DIV, b)]
    scratch = [0, 0x8000, 0xFFFF, 0, 0x7FFF, 0x2000, 0xC000, 0x4000, 0x1234, 0xF000, 0x0001]
    check(rtl_engine, rom, scratch)


def test_jumps(rtl_engine):
    rom = [E(O.LOAD, 1), E(O.JN, EXTENDED), 6, E(O.JMP, EXTENDED), 9, 0,   # JN not taken
           E(O.LOAD, 2), E(O.JMP, 3), 0,                                   # indirect via word 3
           E(O.LOAD, 2), E(O.JN, EXTENDED), 14, 0, 0,                      # JN taken -> 14
           E(O.JN, 4), E(O.JMP, 30, True),                                 # X=1: 30+1 = 31 -> 0
           ]
    check(rtl_engine, rom, [1, 5, 0xFFFF, 9, 0x100 + 15], instructions=12)


def test_shifts(rtl_engine):
    rom = []
    for n in (0, 1, 7, 15, 16, 17, 31):
        rom += [E(O.LOAD, 1), E(O.SR, n), E(O.STORE, 2), E(O.LOAD, 1), E(O.SL, n),
                E(O.LOAD, 3), E(O.SR, n)]
    check(rtl_engine, rom, [0, 0x8421, 0, 0x4321])


def test_undefined_orders_are_one_word_time(rtl_engine):
    rom = [code << 5 | addr for code in (0, 11, 12, 13, 14, 15) for addr in (0, EXTENDED)]
    rom += [E(O.LOAD, 1)]
    check(rtl_engine, rom, [0, 77])


def test_io_words_between_word_times(rtl_engine):
    # I/O words due at the same boundary, one into the word a STORE just wrote (the I/O word wins)
    rom = [E(O.LOAD, 1), E(O.STORE, 4), E(O.LOAD, 4), E(O.ADD, 5), E(O.STORE, 6), E(O.JMP, 31), 0]
    io = IOSchedule([(64, 4, 0xAAAA), (63, 5, 0x0101), (0, 1, 0x1111), (200, 1, 0x2222),
                     (200, 5, 0x0F0F), (201, 30, 0xBEEF)])
    check(rtl_engine, rom, [0, 5], clocks=600, io=io)


def test_stop_exactly_at_a_frame_boundary(verilator_engine):
    # the interrupt is pending but not yet taken: PC still that of the instruction in progress
    rom = [E(O.LOAD, 1), E(O.MUL, 2), E(O.JMP, 31), 0]
    check(verilator_engine, rom, [0, 0x7001, 0x8003], frames=1, readout=[1, 2])
    check(verilator_engine, rom, [0, 0x7001, 0x8003], clocks=FRAME_CLOCKS)


@pytest.mark.parametrize("order", [O.MUL, O.DIV])
def test_interrupt_mid_instruction(verilator_engine, order):
    """The 20 ms interrupt lands mid-multiply / mid-divide: abandoned at exactly 40,000 k."""
    rom = [E(O.LOAD, 1), E(order, 2), E(O.STORE, 3), E(O.JMP, 31), 0]
    want = check(verilator_engine, rom, [0, 0x3001, 0x7003], frames=3, readout=[3],
                 instructions=None)
    cut = [r for r in want.records if r.kind == "interrupt"]
    assert [r.clock + r.clocks for r in cut] == [FRAME_CLOCKS, 2 * FRAME_CLOCKS]
    assert all(r.word == E(order, 2) for r in cut)
    after = [want.records[want.records.index(r) + 1] for r in cut]
    assert all(r.pc == 0 and r.clock % FRAME_CLOCKS == 0 for r in after)


def test_interrupt_on_amaranth(amaranth_engine):
    """One frame boundary (mid-multiply) in Amaranth's simulator too."""
    rom = [E(O.LOAD, 1), E(O.MUL, 2), E(O.JMP, 31), 0]
    want = check(amaranth_engine, rom, [0, 0x3001, 0x7003], clocks=FRAME_CLOCKS + 64,
                 instructions=None, readout=[1])
    assert any(r.kind == "interrupt" for r in want.records)


def _examples():
    from alpha69.firmware.wnc import EXAMPLES
    return sorted(p.name for p in EXAMPLES.glob("*.s"))


@pytest.mark.parametrize("name", _examples())
def test_firmware_examples(verilator_engine, name):
    """The shipped example programs, two frames, with every scratchpad word read out."""
    from alpha69.asm.wnc.assembler import assemble_file
    from alpha69.firmware.wnc import EXAMPLES
    image = assemble_file(EXAMPLES / name)
    scratch = [0, 0x4000, 0x1234, 0xC000] + [0x0101 * i for i in range(4, 31)]
    check(verilator_engine, image.rom, scratch, frames=2, instructions=None,
          readout=list(range(31)), io=IOSchedule([(50_000, 1, 0x2000), (90_000, 2, 0x7000)]))
