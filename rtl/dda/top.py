"""The digital differential analyzer, Figure 28 of the report: the blocks wired together (no logic
here). 32 integrators and 16 servos processed in sequence, 20-bit words, 20 clocks per unit, one
computer cycle of 960 clocks (192 us at 5 MHz).

Ports
-----
run : In(1)
    The machine advances only while high. While low every register holds (the counters too), and
    the load and A/D ports may write: the memories are loaded before start, and A/D words due at
    a word boundary are written there, between two word times.
reload : In(1)
    Sampled at the cycle boundary: the next cycle is a load cycle (3.3's periodic reset).
load_en / load_sel / load_addr / load_data : In
    Read-only memory load port (mask programming, machine held); ``load_sel`` per ``memory.ROMS``.
ad_write_en / ad_write_addr / ad_write_data : In
    A/D register write (machine held).
da_addr : In(3); da_data : Out(20)
    D/A register read, combinational.
check : Out(CheckSignature); alarm : Out(1)
    Check port: ``valid`` on the clock after each word's last bit, the unit's record
    (``isa.dda.golden.UnitRecord``); the sticky overflow / lost-increment alarm.
word_count, bit_count : Out
    The timing counters.
upset_y, upset_r, upset_inc : In(1)
    Fault experiments only (``isa.dda.golden`` "Upsets"), while running: invert the Y or R bit
    written back this clock; replace the increment written at this word's end (bit 19).
peek_addr : In(6); peek_y, peek_r, peek_w : Out(20); peek_inc : Out(3)
    Final-state readout (engines only, machine held at a cycle boundary): word ``peek_addr`` of
    the Y, R and whole-word shift registers (unit or channel ``peek_addr``; 0 while running),
    increment-memory entry ``peek_addr`` (bit 2: the check-point flag).

``DDA(params=...)``: a variant of the machine (``isa.dda.params.DDAParams``: a longer word,
more units), the same ports at its widths; the report's machine by default.
"""

from amaranth import Module
from amaranth.hdl import EnableInserter
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import CHANNELS, DA_CHANNELS, REPORT, DDAParams

from alpha69.rtl.dda.arith import ArithmeticUnit
from alpha69.rtl.dda.check import CheckPort, check_signature
from alpha69.rtl.dda.generator import IncrementGenerator
from alpha69.rtl.dda.increment import IncrementMemory
from alpha69.rtl.dda.io import IOUnit
from alpha69.rtl.dda.memory import ReadOnlyMemories
from alpha69.rtl.dda.shiftmem import ShiftMemory
from alpha69.rtl.dda.timing import Timing

__all__ = ["DDA"]


class DDA(wiring.Component):
    def __init__(self, *, fault: str | None = None, params: DDAParams = REPORT):
        self.fault = fault          # tests only: see rtl/serial_adder.py
        self.params = p = params
        w, a = p.word_bits, p.inc_addr_bits
        super().__init__({
            "run": In(1), "reload": In(1), "load_en": In(1), "load_sel": In(3),
            "load_addr": In(a), "load_data": In(p.prog_bits), "ad_write_en": In(1),
            "ad_write_addr": In(range(CHANNELS)), "ad_write_data": In(w),
            "da_addr": In(range(DA_CHANNELS)), "da_data": Out(w),
            "check": Out(check_signature(p)), "alarm": Out(1),
            "word_count": Out(range(p.units)), "bit_count": Out(range(p.bit_times)),
            "upset_y": In(1), "upset_r": In(1), "upset_inc": In(1), "peek_addr": In(a),
            "peek_y": Out(w), "peek_r": Out(w), "peek_w": Out(w), "peek_inc": Out(3)})

    def elaborate(self, platform):
        m = Module()
        p = self.params
        held = EnableInserter(self.run)     # the machine's registers advance only while running
        y_r_bits = p.units * p.word_bits
        units = {
            "timing": Timing(p), "y_memory": ShiftMemory(y_r_bits, p),
            "r_memory": ShiftMemory(y_r_bits, p), "arith": ArithmeticUnit(fault=self.fault),
            "increments": IncrementMemory(p), "generator": IncrementGenerator(params=p),
            "check_port": CheckPort(p),
        }
        for name, unit in units.items():
            m.submodules[name] = held(unit)
        tm, ym, rm, au, inc, gen, ck = units.values()
        m.submodules.roms = rom = ReadOnlyMemories(p)
        m.submodules.io = io = IOUnit(p)

        c = m.d.comb
        for unit in (au, gen):
            c += [unit.first.eq(tm.first), unit.load.eq(tm.load)]
        for unit in (gen, ck, io):
            c += [unit.last.eq(tm.last), unit.channel.eq(tm.channel)]
        c += [
            tm.reload.eq(self.reload), ck.load.eq(tm.load), ck.word.eq(tm.word),
            au.last.eq(tm.last), au.servo.eq(tm.servo),
            # read-only memories, loaded with the machine held
            rom.run.eq(self.run), rom.word.eq(tm.word), rom.bit.eq(tm.bit),
            rom.channel.eq(tm.channel), rom.load_en.eq(self.load_en),
            rom.load_sel.eq(self.load_sel), rom.load_addr.eq(self.load_addr),
            rom.load_data.eq(self.load_data),
            # increment memory: inputs at the program word's addresses, written at the word's end
            inc.program.eq(rom.program), inc.unit.eq(tm.word), inc.write.eq(tm.last),
            inc.channel.eq(tm.channel), inc.clear.eq(tm.load), inc.dz.eq(au.dz),
            inc.channel_dz.eq(gen.channel_dz), inc.peek_addr.eq(self.peek_addr),
            inc.cp.eq(au.cp), inc.channel_cp.eq(gen.cp), au.check_hit.eq(inc.check_hit),
            au.upset_y.eq(self.upset_y), au.upset_r.eq(self.upset_r),
            au.upset_inc.eq(self.upset_inc),
            self.peek_inc.eq(inc.peek_data),
            # arithmetic unit between the Y and R shift memories
            au.y_bit.eq(ym.dout), au.r_bit.eq(rm.dout), ym.din.eq(au.y_in), rm.din.eq(au.r_in),
            au.q_bit.eq(rom.q_bit), au.q_next.eq(rom.q_next), au.y0_bit.eq(rom.y0_bit),
            au.r0_bit.eq(rom.r0_bit), au.dx.eq(inc.dx), au.dy1.eq(inc.dy1), au.dy2.eq(inc.dy2),
            au.dy3.eq(inc.dy3), au.dx_en.eq(inc.dx_en), au.trapezoidal.eq(rom.program[p.trap_bit]),
            # increment generator and the interface equipment
            gen.pending.eq(inc.channel_data), gen.w0_bit.eq(rom.w0_bit), gen.a_bit.eq(io.a_bit),
            io.run.eq(self.run), io.word.eq(tm.word), io.bit.eq(tm.bit),
            io.ad_write_en.eq(self.ad_write_en), io.ad_write_addr.eq(self.ad_write_addr),
            io.ad_write_data.eq(self.ad_write_data), io.y_tail.eq(ym.tail), io.y_in.eq(au.y_in),
            io.da_addr.eq(self.da_addr), self.da_data.eq(io.da_data),
            # check port and views
            ck.dz.eq(au.dz), ck.channel_dz.eq(gen.channel_dz), ck.y_overflow.eq(au.y_overflow),
            ck.lost.eq(au.lost), ck.checked.eq(au.checked), ck.cp.eq(au.cp),
            ck.channel_cp.eq(gen.cp), ck.y_tail.eq(ym.tail), ck.r_tail.eq(rm.tail),
            ck.w_tail.eq(gen.w_tail),
            self.alarm.eq(ck.alarm), self.word_count.eq(tm.word), self.bit_count.eq(tm.bit),
            ym.peek_addr.eq(self.peek_addr), rm.peek_addr.eq(self.peek_addr),
            gen.peek_addr.eq(self.peek_addr), ym.peek_en.eq(~self.run), rm.peek_en.eq(~self.run),
            gen.peek_en.eq(~self.run), self.peek_y.eq(ym.peek), self.peek_r.eq(rm.peek),
            self.peek_w.eq(gen.w_peek),
        ]
        for name in check_signature(p).members:
            c += getattr(self.check, name).eq(getattr(ck.check, name))
        for j in range(DA_CHANNELS):
            c += getattr(io, f"da_map{j}").eq(getattr(rom, f"da_map{j}"))
        return m
