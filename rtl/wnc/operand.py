"""Memory addressing: where the operand bit of every word time comes from (report 4.3.2, W4, W5).

- FETCH / ADDRESS: program memory at the program counter; scratchpad word 0 streams the index
  register into the index adder.
- operand phases, short form: scratchpad word ``ea`` bit by bit; the nonexistent address 31
  (reached by indexing) reads as zero.
- operand phases, extended form: a 16-bit ROM constant in two words (W5): at bit times 0-5 the
  low six bits of ROM[ea+1], at bit times 6-15 the ten bits of ROM[ea].
- STORE, short form, address not 31: the accumulator's bits are written into scratchpad word ea.

Members
-------
phase : In(Phase); bit : In(4); ea : In(8); ext_valid : In(1); pc : In(8)
rom_addr : Out(8); rom_data : In(10)           program memory read port
scratch_addr : Out(5); scratch_bit : In(1)     scratchpad CPU port
op_bit : Out(1)        operand bit at this bit time
x_bit : Out(1)         index register bit (FETCH / ADDRESS)
store_write : Out(1)   this word time writes the accumulator into scratchpad word ea
"""

from amaranth import Cat, Const, Module, Mux
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import (ADDR_FIELD_BITS, BIT_TIMES, EXTENDED, INDEX_ADDR, INSTR_BITS,
                                    ROM_ADDR_BITS, WORD_BITS, Phase)

__all__ = ["OperandPath"]

_LO_BITS = WORD_BITS - INSTR_BITS    # 6: bits of a ROM constant in its second word


class OperandPath(wiring.Component):
    phase: In(Phase)
    bit: In(range(BIT_TIMES))
    ea: In(ROM_ADDR_BITS)
    ext_valid: In(1)
    pc: In(ROM_ADDR_BITS)
    rom_addr: Out(ROM_ADDR_BITS)
    rom_data: In(INSTR_BITS)
    scratch_addr: Out(ADDR_FIELD_BITS)
    scratch_bit: In(1)
    op_bit: Out(1)
    x_bit: Out(1)
    store_write: Out(1)

    def elaborate(self, platform):
        m = Module()
        instr = (self.phase == Phase.FETCH) | (self.phase == Phase.ADDRESS)
        lo = self.bit < _LO_BITS
        word_addr = self.ea[:ADDR_FIELD_BITS]
        missing = word_addr == EXTENDED          # no scratchpad word 31
        rom_bit = Cat(self.rom_data, Const(0, BIT_TIMES)).bit_select(
            Mux(lo, self.bit, (self.bit - _LO_BITS).as_unsigned()), 1)
        m.d.comb += [
            self.rom_addr.eq(Mux(instr, self.pc, self.ea + lo)),
            self.scratch_addr.eq(Mux(instr | missing, INDEX_ADDR, word_addr)),
            self.x_bit.eq(self.scratch_bit),
            self.op_bit.eq(Mux(self.ext_valid, rom_bit, self.scratch_bit & ~missing)),
            self.store_write.eq((self.phase == Phase.STORE) & ~self.ext_valid & ~missing),
        ]
        return m
