"""The whole-number computer, Figure 29 of the report: the units wired together (no logic here).

Ports
-----
run : In(1)
    The machine runs while high. While low every register of the machine holds (the timing
    counters too), and the load and I/O ports may write: the program is loaded before start, and
    A/D words due at a word boundary are written there, between two word times.
rom_load_en / rom_load_addr / rom_load_data : In
    Program memory load port (mask programming, machine held).
io_write_en / io_write_addr / io_write_data : In
    A/D word write (machine held; also preloads the scratchpad).
da_addr : In(5); da_data : Out(16)
    D/A word read, combinational.
retire : Out(RetireSignature)
    Retirement port (for checking only): ``valid`` at bit time 0 after the word boundary where an
    instruction retired, or where the real-time interrupt abandoned one (``interrupt``).
accumulator, mq, program_counter, phase, bit_count, extension, word_time : Out
    The machine's registers, named as in the report, for waveforms and the final-state readout.
"""

from amaranth import Module
from amaranth.hdl import EnableInserter
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import (ADDR_FIELD_BITS, BIT_TIMES, FRAME_WORD_TIMES, INSTR_BITS,
                                    ROM_ADDR_BITS, WORD_BITS, Phase)

from alpha69.rtl.wnc.arith import ArithmeticUnit
from alpha69.rtl.wnc.index import IndexAdder
from alpha69.rtl.wnc.io import IOUnit
from alpha69.rtl.wnc.ir import InstructionRegister
from alpha69.rtl.wnc.memory import ProgramMemory, Scratchpad
from alpha69.rtl.wnc.operand import OperandPath
from alpha69.rtl.wnc.pc import ProgramCounter
from alpha69.rtl.wnc.rtc import RealTimeClock
from alpha69.rtl.wnc.sequencer import Sequencer
from alpha69.rtl.wnc.timing import TimingCounters

__all__ = ["WNC", "RetireSignature"]

RetireSignature = wiring.Signature({
    "valid": Out(1), "interrupt": Out(1), "pc": Out(ROM_ADDR_BITS), "word": Out(INSTR_BITS),
    "ext_valid": Out(1), "ext": Out(INSTR_BITS), "write_valid": Out(1),
    "write_addr": Out(ADDR_FIELD_BITS), "x": Out(WORD_BITS),
})


class WNC(wiring.Component):
    run: In(1)
    rom_load_en: In(1)
    rom_load_addr: In(ROM_ADDR_BITS)
    rom_load_data: In(INSTR_BITS)
    io_write_en: In(1)
    io_write_addr: In(ADDR_FIELD_BITS)
    io_write_data: In(WORD_BITS)
    da_addr: In(ADDR_FIELD_BITS)
    da_data: Out(WORD_BITS)
    retire: Out(RetireSignature)
    accumulator: Out(WORD_BITS)
    mq: Out(WORD_BITS)
    extension: Out(1)
    program_counter: Out(ROM_ADDR_BITS)
    phase: Out(Phase)
    bit_count: Out(range(BIT_TIMES))
    word_time: Out(range(FRAME_WORD_TIMES))

    def __init__(self, *, fault: str | None = None):
        self.fault = fault          # tests only: see SerialAdder
        super().__init__()

    def elaborate(self, platform):
        m = Module()
        held = EnableInserter(self.run)    # the machine's registers advance only while running
        units = {
            "timing": TimingCounters(), "rtc": RealTimeClock(), "sequencer": Sequencer(),
            "pc": ProgramCounter(), "ir": InstructionRegister(), "index": IndexAdder(),
            "arith": ArithmeticUnit(fault=self.fault),
        }
        for name, unit in units.items():
            m.submodules[name] = held(unit)
        tm, rtc, seq, pc, ir, ix, au = units.values()
        m.submodules.rom = rom = ProgramMemory()
        m.submodules.scratchpad = sp = Scratchpad()
        m.submodules.operand = op = OperandPath()
        m.submodules.io = io = IOUnit()

        c = m.d.comb
        for unit in (rtc, seq, pc, ix, au, ir):
            if "last" in unit.signature.members:
                c += unit.last.eq(tm.last)
            if "first" in unit.signature.members:
                c += unit.first.eq(tm.first)
        for unit in (pc, ix, op, sp):
            c += unit.bit.eq(tm.bit)
        for unit in (pc, ir, ix, au, op):
            c += unit.phase.eq(seq.phase)
        c += [
            seq.irq.eq(rtc.irq), pc.irq.eq(rtc.irq), seq.word.eq(ir.word),
            # program memory
            rom.addr.eq(op.rom_addr), op.rom_data.eq(rom.data), ir.rom_data.eq(rom.data),
            ix.rom_data.eq(rom.data),
            rom.load_en.eq(self.rom_load_en & ~self.run),
            rom.load_addr.eq(self.rom_load_addr), rom.load_data.eq(self.rom_load_data),
            # operand path, index adder, program counter
            op.pc.eq(pc.pc), op.ea.eq(ix.ea), op.ext_valid.eq(ir.ext_valid),
            sp.cpu_addr.eq(op.scratch_addr), op.scratch_bit.eq(sp.cpu_bit),
            ix.word.eq(ir.word), ix.x_bit.eq(op.x_bit),
            pc.order.eq(ir.order), pc.negative.eq(au.negative), pc.target_bit.eq(op.op_bit),
            pc.ea.eq(ix.ea),
            # arithmetic unit
            au.final.eq(seq.final), au.op_bit.eq(op.op_bit), tm.count.eq(ix.ea[:ADDR_FIELD_BITS]),
            au.below_count.eq(tm.below_count), au.below_count_mod.eq(tm.below_count_mod),
            # scratchpad: CPU store, I/O unit
            sp.run.eq(self.run), sp.cpu_write.eq(op.store_write), sp.cpu_data.eq(au.lsb),
            ir.store_write.eq(op.store_write),
            io.run.eq(self.run), io.write_en.eq(self.io_write_en),
            io.write_addr.eq(self.io_write_addr), io.write_data.eq(self.io_write_data),
            sp.io_en.eq(io.mem_en), sp.io_addr.eq(io.mem_addr), sp.io_data.eq(io.mem_data),
            sp.da_addr.eq(io.mem_da_addr), io.mem_da_data.eq(sp.da_data),
            io.da_addr.eq(self.da_addr), self.da_data.eq(io.da_data),
            # retirement port and register views
            self.retire.valid.eq(seq.ended | seq.abandoned), self.retire.interrupt.eq(~seq.ended),
            self.retire.pc.eq(pc.pc0), self.retire.word.eq(ir.ir),
            self.retire.ext_valid.eq(ir.ext_valid), self.retire.ext.eq(ir.ext),
            self.retire.write_valid.eq(ir.write_valid),
            self.retire.write_addr.eq(ix.ea[:ADDR_FIELD_BITS]), self.retire.x.eq(sp.x),
            self.accumulator.eq(au.accumulator), self.mq.eq(au.mq),
            self.extension.eq(au.extension), self.program_counter.eq(pc.program_counter),
            self.phase.eq(seq.phase), self.bit_count.eq(tm.bit), self.word_time.eq(rtc.word_time),
        ]
        return m
