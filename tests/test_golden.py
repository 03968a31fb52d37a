"""Golden model of the whole-number computer: timing, arithmetic and control, against independent
formulas of the documented semantics (docs/isa.md, docs/interpretations.md W3-W11)."""

import pytest
from hypothesis import assume, example, given, settings, strategies as st

from alpha69.isa.wnc import fixed
from alpha69.isa.wnc.golden import IOSchedule, Machine, rom_constant
from alpha69.isa.wnc.tables import (BIT_TIMES, EXTENDED, FRAME_CLOCKS, ORDERS, Order, Phase,
                                    clocks, encode, phases)

words16 = st.integers(-32768, 32767)


def L(order, addr=0, index=False):
    return encode(order, addr, index)


def const_words(value):
    w = value & 0xFFFF
    return [w >> 6, w & 0x3F]


# --- independent formulas of the documented semantics ----------------------------------------

def mul_ref(a, m):
    p = a * m
    return (p >> 15) & 0xFFFF, p & 0xFFFF


def div_ref(a, d):
    same = (a < 0) == (d < 0)
    if d == 0 or not (abs(a) < abs(d) or a == -d):
        return (0x7FFF if same else 0x8000), a & 0xFFFF
    n = a * 32768
    q = abs(n) // abs(d) * (1 if (n >= 0) == (d > 0) else -1)
    return q & 0xFFFF, (n - q * d) & 0xFFFF


def run_binary(order, a, m, rom_operand=False):
    """LOAD a; <order> m; return the record of the second instruction."""
    if rom_operand:
        rom = [L(Order.LOAD, 1), L(order, EXTENDED), 4, 0] + const_words(m)
        scratch = [0, a & 0xFFFF]
    else:
        rom = [L(Order.LOAD, 1), L(order, 2)]
        scratch = [0, a & 0xFFFF, m & 0xFFFF]
    tr = Machine(rom, scratch).run(instructions=2)
    return tr[1]


# --- timing ------------------------------------------------------------------------------------

@pytest.mark.parametrize("order,expected", [
    (Order.LOAD, 32), (Order.STORE, 32), (Order.ADD, 32), (Order.SUB, 32),
    (Order.MUL, 288), (Order.DIV, 576), (Order.JMP, 32), (Order.JN, 32),
    (Order.SR, 32), (Order.SL, 32)])
def test_clock_table_matches_report(order, expected):
    # Table II / Section 4.3: add 16 us, multiply 144 us, divide 288 us at 2 MHz
    assert clocks(L(order, 3)) == expected


@pytest.mark.parametrize("order", [Order.LOAD, Order.ADD, Order.SUB, Order.MUL, Order.DIV])
def test_executed_clocks_match_table(order):
    rec = run_binary(order, 1000, 3)
    assert rec.clocks == clocks(L(order, 2))
    rec = run_binary(order, 1000, 3, rom_operand=True)
    assert rec.clocks == clocks(L(order, EXTENDED)) == clocks(L(order, 2)) + BIT_TIMES


def test_every_form_is_whole_word_times_and_extended_adds_one():
    for word in range(1024):
        ph = phases(word)
        assert ph[0] == Phase.FETCH
        assert clocks(word) == len(ph) * 16
    for info in ORDERS.values():
        short, ext = L(info.order, 5), L(info.order, EXTENDED)
        if info.extendable and info.order not in (Order.JMP, Order.JN):
            assert clocks(ext) == clocks(short) + 16


def test_undefined_orders_are_one_word_time_noops():
    rom = [encode_raw(0, 5), encode_raw(11, 31), encode_raw(15, 2), L(Order.LOAD, 1)]
    tr = Machine(rom, [0, 77]).run(instructions=4)
    assert [r.clocks for r in tr] == [16, 16, 16, 32]
    assert [r.pc for r in tr] == [0, 1, 2, 3]
    assert tr[-1].a == 77


def encode_raw(code, addr, index=0):
    return (index << 9) | (code << 5) | addr


# --- arithmetic over the whole 16-bit range -------------------------------------------------------

@settings(max_examples=3000, deadline=None)
@given(words16, words16)
@example(-32768, -32768)
@example(-32768, 32767)
@example(-1, -1)
@example(0, -32768)
def test_multiply_matches_formula(a, m):
    rec = run_binary(Order.MUL, a, m)
    assert (rec.a, rec.mq) == mul_ref(a, m)


@settings(max_examples=3000, deadline=None)
@given(words16, words16)
@example(0, 0)
@example(1, 0)
@example(-1, 0)
@example(-32768, -32768)
@example(-32768, 32767)
@example(16384, -16384)
@example(-16384, 16384)
@example(-16384, -16384)
@example(32767, -32768)
@example(-4, 8)
@example(-8, 16)
def test_divide_matches_formula(a, d):
    rec = run_binary(Order.DIV, a, d)
    assert (rec.a, rec.mq) == div_ref(a, d)


@settings(max_examples=1500, deadline=None)
@given(st.integers(0, 15), st.data())
def test_divide_exact_quotients(j, data):
    # exact divisions are where nonrestoring division needs its correction step (zero remainder)
    d = data.draw(st.integers(-(1 << (15 - j)), (1 << (15 - j)) - 1).filter(bool)) << j
    q = data.draw(st.integers(-(1 << j), (1 << j) - 1)) << (15 - j)
    a = (q * d) >> 15
    assume(a <= 32767)          # -1 x -1 = +1 is not a quotient the machine can hold
    rec = run_binary(Order.DIV, a, d)
    assert (rec.a, rec.mq) == div_ref(a, d)
    assert fixed.signed(rec.a) == q and rec.mq == 0


def test_divide_fraction_example():
    # 0.25 / 0.5 = 0.5 in Q15
    rec = run_binary(Order.DIV, 8192, 16384)
    assert rec.a == 16384 and rec.mq == 0


@settings(max_examples=500, deadline=None)
@given(words16, words16)
def test_add_sub_wrap(a, b):
    assert run_binary(Order.ADD, a, b).a == (a + b) & 0xFFFF
    assert run_binary(Order.SUB, a, b).a == (a - b) & 0xFFFF
    assert run_binary(Order.ADD, a, b, rom_operand=True).a == (a + b) & 0xFFFF


@settings(max_examples=500, deadline=None)
@given(words16, st.integers(0, 31))
def test_shifts(a, n):
    rom = [L(Order.LOAD, 1), L(Order.SR, n), L(Order.LOAD, 1), L(Order.SL, n)]
    tr = Machine(rom, [0, a & 0xFFFF]).run(instructions=4)
    assert fixed.signed(tr[1].a) == a >> min(n, 16)
    w, k = a & 0xFFFF, n % 16
    assert tr[3].a == ((w << k) | (w >> (16 - k))) & 0xFFFF
    assert tr[1].clocks == tr[3].clocks == 32


# --- memory, index, ROM constants ----------------------------------------------------------------

def test_rom_constant_two_words():
    rom = [0] * 256
    rom[10], rom[11] = 0b1010101010, 0b1111_110011   # top 4 bits of the low word are ignored
    assert rom_constant(rom, 10) == (0b1010101010 << 6) | 0b110011
    rom[255], rom[0] = 0x3FF, 0x3F                     # wraps at the end of the ROM
    assert rom_constant(rom, 255) == 0xFFFF


def test_store_and_index_register():
    # X <- 3; STORE,X 2 writes word 5; LOAD,X 2 reads it back; indexed shift count
    rom = [L(Order.LOAD, 1), L(Order.STORE, 0), L(Order.LOAD, 4), L(Order.STORE, 2, True),
           L(Order.LOAD, 2, True), L(Order.SR, 1, True)]
    m = Machine(rom, [0, 3, 0, 0, -64 & 0xFFFF])
    tr = m.run(instructions=6)
    assert tr[1].write == (0, 3) and tr[1].x == 3
    assert tr[3].write == (5, 0xFFC0) and m.mem[5] == 0xFFC0
    assert tr[4].a == 0xFFC0
    assert fixed.signed(tr[5].a) == -64 >> 4


def test_indexed_address_31_does_not_exist():
    # field 30 + X 1 = 31: reads zero, a store is lost (W4)
    rom = [L(Order.LOAD, 1), L(Order.STORE, 0), L(Order.LOAD, 2), L(Order.STORE, 30, True),
           L(Order.LOAD, 30, True)]
    m = Machine(rom, [0, 1, 1234])
    tr = m.run(instructions=5)
    assert tr[3].write is None and tr[4].a == 0
    assert m.mem[30] == 0


def test_indexed_rom_operand_and_store_to_rom_writes_nothing():
    table = const_words(111) + const_words(222) + const_words(333)
    rom = [L(Order.LOAD, 1), L(Order.STORE, 0), L(Order.LOAD, EXTENDED, True), 8,
           L(Order.STORE, EXTENDED), 8, 0, 0] + table
    m = Machine(rom, [0, 4])
    tr = m.run(instructions=4)
    assert tr[2].a == 333 and tr[2].ext == 8 and tr[2].clocks == 48
    assert tr[3].write is None and m.rom[8] == table[0]


def test_jumps():
    rom = [L(Order.LOAD, 1), L(Order.JN, EXTENDED), 6, L(Order.LOAD, 2), L(Order.JN, EXTENDED), 9,
           0, 0, 0, L(Order.JMP, 3)]   # indirect: word 3 holds the target 0
    m = Machine(rom, [0, 5, -5 & 0xFFFF, 0])
    tr = m.run(instructions=6)
    assert [r.pc for r in tr] == [0, 1, 3, 4, 9, 0]
    assert all(r.clocks == 32 for r in tr)


# --- interrupt and I/O -----------------------------------------------------------------------------

def test_interrupt_every_40000_clocks_even_mid_multiply():
    # a loop of multiplies never aligned to the frame: every interrupt abandons something
    rom = [L(Order.LOAD, 1), L(Order.MUL, 2), L(Order.DIV, 2), L(Order.JMP, EXTENDED), 1]
    m = Machine(rom, [0, 1234, 20000])
    tr = m.run(frames=6)
    irq = [r for r in tr if r.kind == "interrupt"]
    restarts = [r.clock for r in tr if r.pc == 0 and r.kind == "retire"]
    assert restarts == [k * FRAME_CLOCKS for k in range(6)]
    assert [r.clock + r.clocks for r in irq] == [k * FRAME_CLOCKS for k in range(1, 6)]
    assert any(r.word == L(Order.MUL, 2) for r in irq) or any(r.word == L(Order.DIV, 2) for r in irq)
    assert m.clock == 6 * FRAME_CLOCKS


def test_abandoned_multiply_leaves_partial_product():
    # fire the interrupt after k step word times of a multiply: A, MQ hold the partial state
    m = Machine([L(Order.LOAD, 1), L(Order.MUL, 2)], [0, 0x7FFF, 0x4000])
    m.clock = FRAME_CLOCKS - 32 - 16 * 5          # LOAD, then fetch + transfer + 3 steps
    tr = m.run(clocks=32 + 16 * 5 + 16)
    abandoned = [r for r in tr if r.kind == "interrupt"][0]
    assert abandoned.clocks == 16 * 5
    # after 3 steps with multiplier bits 1,1,1: T = 0x4000*(1/2+1/4+1/8) in the early layout
    # T = 0x4000 * (1/2 + 1/4 + 1/8) = 0x3800, held one place early: A = 0x7000; the M-Q
    # register has shifted out three multiplier bits and taken three (zero) product bits
    assert (abandoned.a, abandoned.mq) == (0x7000, 0x0FFF)


def test_io_words_land_between_word_times():
    # an I/O write due in the middle of the first LOAD's operand word time (clocks 16-31) lands
    # at the boundary 32: that LOAD still reads the old word, the next one the new word
    rom = [L(Order.LOAD, 5), L(Order.LOAD, 5), L(Order.LOAD, 5)]
    io = IOSchedule([(17, 5, 999), (64, 5, 7)])
    tr = Machine(rom, [0] * 6).run(instructions=3, io=io)
    assert [r.a for r in tr] == [0, 999, 7]


def test_frame_hook_reads_and_writes():
    seen = []
    rom = [L(Order.LOAD, 1), L(Order.ADD, 2), L(Order.STORE, 3), L(Order.JMP, EXTENDED), 3]

    def hook(k, mach):
        seen.append(mach.read(3))
        mach.io_write(1, k * 10)

    Machine(rom, [0, 0, 1]).run(frames=3, frame_hook=hook)
    assert seen == [0, 1, 11]
