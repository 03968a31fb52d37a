"""The M-Q (multiplier-quotient) register (report 4.3.3: the second "arithmetic shift register").

A 16-bit shift register, right or left one place per enabled clock, with a one-bit serial input.
Multiply: it receives the multiplier from the accumulator bit by bit (MUL_TRANSFER), then shifts
right once per step word time, the product's low bits entering at the top. Divide: it shifts left
once per DIV_SHIFT word time, the quotient digit entering at the bottom; DIV_EXCHANGE streams the
remainder in from the accumulator while the digits stream out.

Members
-------
shift_right, shift_left : In(1); serial_in : In(1)
value : Out(16); lsb : Out(1)
"""

from amaranth import Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import WORD_BITS

__all__ = ["MQRegister"]


class MQRegister(wiring.Component):
    shift_right: In(1)
    shift_left: In(1)
    serial_in: In(1)
    value: Out(WORD_BITS)
    lsb: Out(1)

    def elaborate(self, platform):
        m = Module()
        mq = Signal(WORD_BITS)
        with m.If(self.shift_right):
            m.d.sync += mq.eq(Cat(mq[1:], self.serial_in))
        with m.Elif(self.shift_left):
            m.d.sync += mq.eq(Cat(self.serial_in, mq[:-1]))
        m.d.comb += [self.value.eq(mq), self.lsb.eq(mq[0])]
        return m
