"""The accumulator (report 4.3.3: one of the "two arithmetic shift registers"), with the extension
flip-flop E that multiply and divide use as a 17th bit (W7, W8).

A 16-bit shift register that shifts right, one place per enabled clock, taking ``serial_in`` at the
top. A word streams through it least significant bit first: after 16 shifts it holds the 16 bits
that entered. It has no parallel load: everything it receives comes one bit at a time from the
serial adder or a one-bit path.

Members
-------
shift : In(1); serial_in : In(1)     shift right one place, serial_in entering bit 15
e_load : In(1); e_in : In(1)         load the extension flip-flop
value : Out(16)                      contents (for the retirement port and waveforms)
lsb, tap, msb : Out(1)               bits 0, 1 and 15 (the multiply taps bit 1: the partial product
                                     is kept one place early)
e : Out(1)
"""

from amaranth import Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import WORD_BITS

__all__ = ["Accumulator"]


class Accumulator(wiring.Component):
    shift: In(1)
    serial_in: In(1)
    e_load: In(1)
    e_in: In(1)
    value: Out(WORD_BITS)
    lsb: Out(1)
    tap: Out(1)
    msb: Out(1)
    e: Out(1)

    def elaborate(self, platform):
        m = Module()
        accumulator = Signal(WORD_BITS)
        extension = Signal()
        with m.If(self.shift):
            m.d.sync += accumulator.eq(Cat(accumulator[1:], self.serial_in))
        with m.If(self.e_load):
            m.d.sync += extension.eq(self.e_in)
        m.d.comb += [
            self.value.eq(accumulator), self.e.eq(extension),
            self.lsb.eq(accumulator[0]), self.tap.eq(accumulator[1]),
            self.msb.eq(accumulator[-1]),
        ]
        return m
