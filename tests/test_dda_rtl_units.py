"""Directed checks of the DDA's RTL blocks (``rtl/dda``, report Section V.3.6, Figure 28), one
by one in Amaranth's simulator: the timing strobes and the load cycle, the shift memories (really
shift registers, no addressable memory for Y, R or the whole words), the arithmetic unit against
``tables.integrator_step``/``servo_step`` bit-serially, the increment generator against
``generator_step``, the increment memory, the I/O unit, and the absence of multi-bit adders.
"""

from __future__ import annotations

import re

import pytest
from amaranth.back import rtlil
from amaranth.sim import Simulator
from hypothesis import example, given, settings, strategies as st

from alpha69.isa.dda.tables import (CYCLE_CLOCKS, DT_ADDR, INTEGRATORS, WORD_MAX, WORD_MIN,
                                    decode_increment, encode_increment, encode_program_word,
                                    generator_step, integrator_step, servo_step, signed,
                                    unsigned)
from alpha69.rtl.dda.arith import ArithmeticUnit
from alpha69.rtl.dda.generator import IncrementGenerator
from alpha69.rtl.dda.increment import IncrementMemory
from alpha69.rtl.dda.shiftmem import ShiftMemory
from alpha69.rtl.dda.timing import Timing

from dda_strategies import words

tern = st.sampled_from([-1, 0, 1])


def simulate(dut, bench):
    sim = Simulator(dut)
    sim.add_clock(200e-9)
    sim.add_testbench(bench)
    sim.run()


# --- timing ------------------------------------------------------------------------------------

def test_timing_strobes_and_load_cycle():
    dut = Timing()
    seen = []

    async def bench(ctx):
        for clock in range(3 * CYCLE_CLOCKS):
            ctx.set(dut.reload, clock // CYCLE_CLOCKS == 1)     # asked during cycle 1
            seen.append((ctx.get(dut.bit), ctx.get(dut.word), ctx.get(dut.first),
                         ctx.get(dut.last), ctx.get(dut.servo), ctx.get(dut.channel),
                         ctx.get(dut.cycle_last), ctx.get(dut.load)))
            await ctx.tick()

    simulate(dut, bench)
    for clock, (bit, word, first, last, servo, channel, cycle_last, load) in enumerate(seen):
        k, t = divmod(clock, CYCLE_CLOCKS)
        assert (bit, word) == (t % 20, t // 20)
        assert (first, last) == (bit == 0, bit == 19)
        assert servo == (word >= INTEGRATORS) and channel == (word < 15)
        assert cycle_last == (t == CYCLE_CLOCKS - 1)
        assert load == (k in (0, 2)), clock        # power-up; reload sampled at cycle 1's end


# --- shift memories ----------------------------------------------------------------------------

@pytest.mark.parametrize("length", [60, 300, 960])
def test_shift_memory_is_a_delay_line(length):
    """A bit entering at the tail leaves at the head exactly ``length`` shifts later; a held
    clock (shift low) moves nothing; the tail shows the last 20 bits in; peek shows word k."""
    dut = ShiftMemory(length)
    pattern = [(i * 7919 >> 3) & 1 for i in range(2 * length)]

    async def bench(ctx):
        out = []
        for i, b in enumerate(pattern):
            ctx.set(dut.din, b)
            out.append(ctx.get(dut.dout))
            if i == length + 5:                      # one held clock: nothing moves
                ctx.set(dut.shift, 0)
                await ctx.tick()
                assert ctx.get(dut.dout) == out[-1]
                ctx.set(dut.shift, 1)
            await ctx.tick()
        assert out[length:] == pattern[:length]
        tail = sum(b << i for i, b in enumerate(pattern[-20:]))
        assert ctx.get(dut.tail) == tail
        ctx.set(dut.peek_en, 1)
        for k in range(length // 20):
            ctx.set(dut.peek_addr, k)
            want = pattern[length + 20 * k:length + 20 * k + 20]
            assert ctx.get(dut.peek) == sum(b << i for i, b in enumerate(want))

    simulate(dut, bench)


def test_data_memories_are_shift_registers_not_memories():
    """The elaborated DDA has no addressable memory for Y, R or the whole words: its only
    memories are the read-only ones (program, scale, y0, r0, w0), the increment memory and the
    A/D registers, none 960 entries deep; the Y, R and whole-word memories are modules of
    flip-flops only (a chain of registers shifting every clock)."""
    from alpha69.rtl.dda import DDA
    text = rtlil.convert(DDA())
    modules = dict(re.findall(r"^module \\(\S+)\n(.*?)^end$", text, re.M | re.S))
    mems = {(mod, name.split("$")[0], int(width), int(size))
            for mod, body in modules.items()
            for width, size, name in re.findall(r"memory width (\d+) size (\d+) \\(\S+)", body)}
    assert mems == {("top.increments", "storage", 3, 64), ("top.roms", "program", 40, 48),
                    ("top.roms", "scale", 20, 48), ("top.roms", "y0", 20, 48),
                    ("top.roms", "r0", 20, 48), ("top.roms", "w0", 20, 15),
                    ("top.io", "ad", 20, 15)}, mems
    for mod in ("top.y_memory", "top.r_memory", "top.generator.whole_words"):
        cells = set(re.findall(r"cell \\?\$(\w+)", modules[mod]))
        assert "memory" not in modules[mod] and "mem" not in " ".join(cells), cells
        assert "dff" in cells
        flops = re.findall(r"cell \\?\$dff \S+\n(?:.*\n)*?\s*parameter \\WIDTH (\d+)",
                           modules[mod])
        assert flops == ["960" if mod != "top.generator.whole_words" else "300"], flops


# --- arithmetic unit ---------------------------------------------------------------------------

def run_arith(y, r, q, dx, dy1, dy2, dy3, trap, servo, dx_en=True, fault=None):
    """Stream one word time through the arithmetic unit; return (Y', R', dz, y_ov, lost)."""
    dut = ArithmeticUnit(fault=fault)
    out = {}
    yu, ru, qu = unsigned(y), unsigned(r), unsigned(q)

    async def bench(ctx):
        ctx.set(dut.servo, servo)
        for name, v in (("dx", dx), ("dy1", dy1), ("dy2", dy2), ("dy3", dy3)):
            ctx.set(getattr(dut, name), encode_increment(v))
        ctx.set(dut.dx_en, dx_en)
        ctx.set(dut.trapezoidal, trap)
        y_new = r_new = 0
        for t in range(20):
            ctx.set(dut.first, t == 0)
            ctx.set(dut.last, t == 19)
            ctx.set(dut.y_bit, yu >> t & 1)
            ctx.set(dut.r_bit, ru >> t & 1)
            ctx.set(dut.q_bit, qu >> t & 1)
            ctx.set(dut.q_next, qu >> min(t + 1, 19) & 1)
            y_new |= ctx.get(dut.y_in) << t
            r_new |= ctx.get(dut.r_in) << t
            if t == 19:
                out["r"] = (signed(y_new), signed(r_new), decode_increment(ctx.get(dut.dz)),
                            bool(ctx.get(dut.y_overflow)), bool(ctx.get(dut.lost)))
            await ctx.tick()

    simulate(dut, bench)
    return out["r"]


@settings(max_examples=40)
@example(WORD_MAX, WORD_MAX, WORD_MAX, 1, 1, 1, True)
@example(WORD_MIN, WORD_MIN, WORD_MIN, -1, -1, -1, True)
@example(WORD_MIN, 0, WORD_MIN, -1, 1, 0, False)
@example(5, 3, -7, 1, 1, -1, True)              # dy1 + dy2 = 0: no trapezoidal term
@example(1000, 0, 1001, -1, 1, 1, True)         # |c| = 2 with an odd q
@given(words, words, words, tern, tern, tern, st.booleans())
def test_arith_integrator_is_integrator_step(y, r, q, dx, dy1, dy2, trap):
    want = integrator_step(y, r, q, dx, dy1, dy2, trap)
    got = run_arith(y, r, q, dx, dy1, dy2, 1, trap, servo=False)
    assert got == (want.y, want.r, want.dz, want.y_overflow, want.lost)


@settings(max_examples=30)
@example(0, 0, 1, 0, 0, 0, None)
@example(WORD_MAX, 9, WORD_MAX, 1, 1, 1, -1)
@example(-1, 9, 1, 1, 0, 0, 0)                  # gated off by a zero dx
@given(words, words, words, tern, tern, tern, st.one_of(st.none(), tern))
def test_arith_servo_is_servo_step(y, r, q, dy1, dy2, dy3, dx):
    want = servo_step(y, r, q, dx, dy1, dy2, dy3)
    got = run_arith(y, r, q, dx or 0, dy1, dy2, dy3, True, servo=True, dx_en=dx is not None)
    assert got == (want.y, want.r, want.dz, want.y_overflow, want.lost)


def test_arith_fault_changes_a_subtraction():
    good = run_arith(100, 0, 7, 0, -1, 0, 0, False, servo=False)
    bad = run_arith(100, 0, 7, 0, -1, 0, 0, False, servo=False, fault="carry")
    assert good[0] == 93 and bad[0] == 92


@pytest.mark.parametrize("unit", [ArithmeticUnit, IncrementGenerator])
def test_arithmetic_has_no_multibit_adder(unit):
    """Only one-bit logic, multiplexers and flip-flops in the arithmetic unit and the increment
    generator: no $add/$sub/$lt... cells (the serial adder cells are all the arithmetic)."""
    text = rtlil.convert(unit())
    cells = set(re.findall(r"cell \\?\$(\w+)", text))
    assert cells <= {"and", "or", "xor", "not", "mux", "eq", "ne", "dff", "pmux", "reduce_or",
                     "reduce_and", "reduce_bool", "logic_not", "logic_and", "logic_or"}, cells
    assert not cells & {"add", "sub", "mul", "lt", "le", "gt", "ge", "shl", "shr", "sshr"}


# --- increment generator -----------------------------------------------------------------------

@settings(max_examples=25)
@example(WORD_MAX, 1, WORD_MIN)
@example(WORD_MIN, -1, WORD_MAX)
@example(7, 0, 7)
@given(words, tern, words)
def test_generator_is_generator_step(w, pending, a):
    """Channel 0's word time with W = w in the whole-word memory (loaded by a load cycle)."""
    dut = IncrementGenerator()
    got = {}

    async def bench(ctx):
        ctx.set(dut.pending, encode_increment(pending))
        for load in (1, 0):                       # one load word time, then a computing one
            ctx.set(dut.load, load)
            ctx.set(dut.channel, 1)
            for t in range(300):                  # 15 channel word times: back to channel 0
                word_t = t % 20
                ctx.set(dut.first, word_t == 0)
                ctx.set(dut.last, word_t == 19)
                ctx.set(dut.w0_bit, unsigned(w) >> word_t & 1)
                ctx.set(dut.a_bit, unsigned(a) >> word_t & 1)
                if not load and t == 19:
                    got["inc"] = decode_increment(ctx.get(dut.channel_dz))
                await ctx.tick()
                if not load and t == 19:
                    got["w"] = signed(ctx.get(dut.w_tail))

    simulate(dut, bench)
    assert (got["w"], got["inc"]) == generator_step(w, pending, a)


# --- increment memory --------------------------------------------------------------------------

def test_increment_memory_reads_negates_gates_and_writes_at_word_end():
    dut = IncrementMemory()

    async def bench(ctx):
        async def write(unit, dz, channel_dz=0, clear=0):
            ctx.set(dut.unit, unit)
            ctx.set(dut.dz, encode_increment(dz))
            ctx.set(dut.channel_dz, encode_increment(channel_dz))
            ctx.set(dut.channel, unit < 15)
            ctx.set(dut.clear, clear)
            ctx.set(dut.write, 1)
            await ctx.tick()
            ctx.set(dut.write, 0)

        await write(5, -1, channel_dz=1)          # unit 5 and channel 5 (address 53)
        await write(40, 1)
        prog = encode_program_word((5, True), [(53, False), (DT_ADDR, True), (40, False)])
        ctx.set(dut.program, prog)
        assert [decode_increment(ctx.get(getattr(dut, f))) for f in
                ("dx", "dy1", "dy2", "dy3")] == [1, 1, -1, 1]
        assert ctx.get(dut.dx_en)
        ctx.set(dut.program, encode_program_word(None, [None, (5, False)]))
        assert [decode_increment(ctx.get(getattr(dut, f))) for f in
                ("dx", "dy1", "dy2", "dy3")] == [0, 0, -1, 0]
        assert not ctx.get(dut.dx_en)
        ctx.set(dut.unit, 5)
        assert decode_increment(ctx.get(dut.channel_data)) == 1
        await write(5, -1, channel_dz=-1, clear=1)   # a load cycle stores zeros
        for a, v in ((5, 0), (53, 0), (40, 1), (DT_ADDR, 1)):
            ctx.set(dut.peek_addr, a)
            assert decode_increment(ctx.get(dut.peek_data)) == v

    simulate(dut, bench)


# --- the whole machine -------------------------------------------------------------------------

def test_io_unit_latches_da_and_writes_ad_only_while_held():
    """Two D/A channels showing one unit both latch its Y' on the word's last clock (the 19
    bits in the Y memory's tail and the one entering); an unmapped or disabled channel keeps
    its word; an A/D write while the machine runs is refused."""
    from alpha69.rtl.dda.io import IOUnit
    dut = IOUnit()
    y_word = 0xABCDE

    async def bench(ctx):
        ctx.set(dut.da_map0, 64 | 7)
        ctx.set(dut.da_map3, 64 | 7)
        ctx.set(dut.da_map5, 7)                      # enable bit clear
        ctx.set(dut.run, 1)
        ctx.set(dut.word, 7)
        ctx.set(dut.y_tail, (y_word << 1) & 0xFFFFF)
        ctx.set(dut.y_in, y_word >> 19)
        ctx.set(dut.last, 1)
        ctx.set(dut.ad_write_en, 1)                  # refused: the machine runs
        ctx.set(dut.ad_write_addr, 2)
        ctx.set(dut.ad_write_data, 0x12345)
        await ctx.tick()
        ctx.set(dut.last, 0)
        got = []
        for j in range(8):
            ctx.set(dut.da_addr, j)
            got.append(ctx.get(dut.da_data))
        assert got == [y_word, 0, 0, y_word, 0, 0, 0, 0]
        ctx.set(dut.channel, 1)
        ctx.set(dut.word, 2)
        assert ctx.get(dut.a_bit) == 0
        ctx.set(dut.run, 0)                          # held: written
        await ctx.tick()
        ctx.set(dut.ad_write_en, 0)
        bits = []
        for t in range(20):
            ctx.set(dut.bit, t)
            bits.append(ctx.get(dut.a_bit))
        assert sum(b << t for t, b in enumerate(bits)) == 0x12345

    simulate(dut, bench)
