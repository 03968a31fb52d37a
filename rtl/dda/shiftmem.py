"""The DDA's recirculating shift-register memories (report 3.6, Figure 28): "The MOS data memory is
a pair of long shift registers containing all the Y and R registers of the integrators and servos.
The increment generator, whole-word memory is a long shift register storing the whole-word
digital inputs from the A/D converter."

A shift register of ``length`` bits: every clock (every enabled clock, for the whole-word memory,
which shifts only in the word times of the 15 channels) one bit leaves at the head (``dout``) and
one enters at the tail (``din``), least significant bit of each word first. A word that leaves
during its word time re-enters (updated) during the same word time, so after ``length`` shifts
every word is back at the head: unit ``u``'s word passes at clocks ``20u .. 20u + 19`` of every
cycle. The Y and R memories are 48 x 20 = 960 bits, the whole-word memory 15 x 20 = 300.

It is a shift register, not an addressable memory: one Signal shifted one place per clock.
Parallel taps exist only where the checking ports need them: ``tail`` (the word that entered
last), and ``contents`` (the whole register, read by the engines at a cycle boundary for the
final state; at a cycle boundary word ``k`` is bits ``20k .. 20k + 19``).

Members
-------
din : In(1); dout : Out(1)   bit entering at the tail / bit leaving at the head
shift : In(1)                shift this clock (tied high for the Y and R memories)
tail : Out(20)               the last 20 bits that entered (the word just written back)
contents : Out(length)       the whole register (check port only)
"""

from amaranth import Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import WORD_BITS

__all__ = ["ShiftMemory"]


class ShiftMemory(wiring.Component):
    def __init__(self, length: int):
        if length % WORD_BITS:
            raise ValueError("a shift memory holds whole 20-bit words")
        self.length = length
        super().__init__({"din": In(1), "dout": Out(1), "shift": In(1, init=1),
                          "tail": Out(WORD_BITS), "contents": Out(length)})

    def elaborate(self, platform):
        m = Module()
        bits = Signal(self.length)
        with m.If(self.shift):
            m.d.sync += bits.eq(Cat(bits[1:], self.din))
        m.d.comb += [
            self.dout.eq(bits[0]),
            self.tail.eq(bits[-WORD_BITS:]),
            self.contents.eq(bits),
        ]
        return m
