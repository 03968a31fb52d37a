"""The index register's adder (report 4.3.2: "an index register, an index adder").

The index register is scratchpad word 0 (W4). Its bits stream out of the scratchpad during FETCH
(and ADDRESS, for the extended form) and pass through a one-bit serial adder together with the
address: the effective address shifts, least significant bit first, into the 8-bit ``ea`` shift
register. FETCH adds the 5-bit address field (result mod 32: scratchpad address or shift count);
ADDRESS adds the address word (mod 256: a ROM address). Without the index bit the X bits are
gated off and the field passes through unchanged.

Members
-------
phase : In(Phase); first : In(1); bit : In(4)
word : In(10)      instruction (decode view): its address field and index bit
rom_data : In(10)  program memory output: the address word in ADDRESS
x_bit : In(1)      index register bit at this bit time
ea : Out(8)        effective address / shift count
"""

from amaranth import Cat, Const, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import ADDR_FIELD_BITS, BIT_TIMES, INSTR_BITS, ROM_ADDR_BITS, Phase

from alpha69.rtl.wnc.fields import field
from alpha69.rtl.serial_adder import SerialAdder

__all__ = ["IndexAdder"]


class IndexAdder(wiring.Component):
    phase: In(Phase)
    first: In(1)
    bit: In(range(BIT_TIMES))
    word: In(INSTR_BITS)
    rom_data: In(INSTR_BITS)
    x_bit: In(1)
    ea: Out(ROM_ADDR_BITS)

    def elaborate(self, platform):
        m = Module()
        m.submodules.adder = adder = SerialAdder()
        ea = Signal(ROM_ADDR_BITS)
        fetch = self.phase == Phase.FETCH
        address = self.phase == Phase.ADDRESS
        # FETCH sums 5 bits, ADDRESS 8; the bits above are zeros so ea holds the sum modulo
        width_ok = Mux(fetch, self.bit < ADDR_FIELD_BITS, self.bit < ROM_ADDR_BITS)
        source = Mux(fetch, field(self.word, "address"), self.rom_data)
        a_bit = Cat(source, Const(0, BIT_TIMES)).bit_select(self.bit, 1)
        m.d.comb += [
            adder.first.eq(self.first),
            adder.a.eq(a_bit & width_ok),
            adder.b.eq(self.x_bit & field(self.word, "index") & width_ok),
            self.ea.eq(ea),
        ]
        with m.If((fetch | address) & (self.bit < ROM_ADDR_BITS)):
            m.d.sync += ea.eq(Cat(ea[1:], adder.sum & width_ok))
        return m
