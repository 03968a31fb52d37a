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

It is a shift register, not an addressable memory: a chain of 60-bit registers (three words
each), every one shifting one place per clock and taking the next one's first bit (why a chain
and not one 960-bit Signal: Verilator simulates the chain in 64-bit machine words with no wide
temporaries, about N times faster; see bench/run.py). Parallel taps exist only where the
checking ports need them: ``tail`` (the word that entered last) and ``peek`` (word ``peek_addr``
of the register, read by the engines at a cycle boundary for the final state: word ``k`` is then
unit ``k``'s, or channel ``k``'s).

Members
-------
din : In(1); dout : Out(1)   bit entering at the tail / bit leaving at the head
shift : In(1)                shift this clock (tied high for the Y and R memories)
tail : Out(20)               the last 20 bits that entered (the word just written back)
peek_en : In(1); peek_addr : In(6); peek : Out(20)
                             word ``peek_addr`` while ``peek_en`` (check port only), else 0
"""

from amaranth import Array, Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import WORD_BITS

__all__ = ["ShiftMemory"]


SEGMENT_WORDS = 3                 # words per register of the chain


class ShiftMemory(wiring.Component):
    def __init__(self, length: int):
        if length % (WORD_BITS * SEGMENT_WORDS):
            raise ValueError("a shift memory holds whole 60-bit segments")
        self.length = length
        self.words = length // WORD_BITS
        super().__init__({"din": In(1), "dout": Out(1), "shift": In(1, init=1),
                          "tail": Out(WORD_BITS), "peek_en": In(1), "peek_addr": In(range(64)),
                          "peek": Out(WORD_BITS)})

    def elaborate(self, platform):
        m = Module()
        width = WORD_BITS * SEGMENT_WORDS
        segs = [Signal(width, name=f"segment{k}") for k in range(self.length // width)]
        with m.If(self.shift):
            for k, seg in enumerate(segs):
                nxt = segs[k + 1][0] if k + 1 < len(segs) else self.din
                m.d.sync += seg.eq(Cat(seg[1:], nxt))
        words = Array(segs[u // SEGMENT_WORDS][u % SEGMENT_WORDS * WORD_BITS:][:WORD_BITS]
                      for u in range(self.words))
        m.d.comb += [
            self.dout.eq(segs[0][0]),
            self.tail.eq(segs[-1][-WORD_BITS:]),
        ]
        with m.If(self.peek_en):        # a cheap branch for the simulators on every other clock
            m.d.comb += self.peek.eq(words[self.peek_addr])
        return m
