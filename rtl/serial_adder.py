"""The one-bit serial adder/subtractor cell with its carry flip-flop, shared by both machines:
the whole-number computer's "serial adder/subtractor" (report 4.3.3) and index adder (4.3.2), and
the DDA's "four serial adder/subtractors" and increment-generator adder and comparator (3.3, 3.6).

Operands stream in least significant bit first, one bit per clock. Subtraction is a + ~b + 1:
``sub`` inverts b and presets the carry at the first bit (as SERV's ``serv_alu``). ``inc`` presets
the carry without inverting (a + b + 1).

Members
-------
a, b, sub, inc : In(1)   operand bits and mode for the current bit time
first : In(1)            bit time 0 of a word time: the carry flip-flop's content is ignored
sum : Out(1)             sum bit
carry_in, carry_out : Out(1)
                         the carry into and out of this bit; at the most significant bit (15 in
                         the WNC, 19 in the DDA) their XOR is the two's-complement overflow, and
                         ``sum ^ carry_in ^ carry_out`` the sign of the exact (one bit longer) sum
"""

from amaranth import Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

__all__ = ["SerialAdder"]


class SerialAdder(wiring.Component):
    a: In(1)
    b: In(1)
    sub: In(1)
    inc: In(1)
    first: In(1)
    sum: Out(1)
    carry_in: Out(1)
    carry_out: Out(1)

    def __init__(self, *, fault: str | None = None):
        # fault="carry" (tests only): the carry is not preset for subtraction, so A - B
        # comes out as A - B - 1. The cross-check must catch it.
        self._fault = fault
        super().__init__()

    def elaborate(self, platform):
        m = Module()
        carry_cy = Signal()               # the carry flip-flop
        preset = self.inc if self._fault == "carry" else (self.sub | self.inc)
        b = self.b ^ self.sub
        m.d.comb += [
            self.carry_in.eq(Mux(self.first, preset, carry_cy)),
            self.sum.eq(self.a ^ b ^ self.carry_in),
            # majority: at least two of the three inputs are ones
            self.carry_out.eq((self.a & b) | (self.carry_in & (self.a | b))),
        ]
        m.d.sync += carry_cy.eq(self.carry_out)
        return m
