"""The real-time clock (report 4.3.2: "interrupts the program and makes it return to the beginning
of the computation cycle ... once every 20 milliseconds").

A counter of word times: at the word boundary that ends word time 2,499 of a frame (clock 40,000 k)
it raises ``irq`` for bit time 0 of the next word time. The sequencer then abandons the instruction
in progress and fetches from address 0 (W10). ``irq`` is a flip-flop rather than an action at the
boundary edge so that a machine stopped exactly at a frame boundary still shows the state the golden
model shows there (the interrupt happens "at the start of" the next word time).

Members
-------
first, last : In(1)  bit-time strobes from the timing counters
irq : Out(1)         this word time starts a new frame (valid at bit time 0)
word_time : Out(12)  word times since the frame began (for waveforms)
"""

from amaranth import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import FRAME_WORD_TIMES

__all__ = ["RealTimeClock"]


class RealTimeClock(wiring.Component):
    first: In(1)
    last: In(1)
    irq: Out(1)
    word_time: Out(range(FRAME_WORD_TIMES))

    def elaborate(self, platform):
        m = Module()
        count = Signal(range(FRAME_WORD_TIMES))
        irq = Signal()
        with m.If(self.last):
            with m.If(count == FRAME_WORD_TIMES - 1):
                m.d.sync += [count.eq(0), irq.eq(1)]
            with m.Else():
                m.d.sync += count.eq(count + 1)
        with m.Elif(self.first):
            m.d.sync += irq.eq(0)
        m.d.comb += [self.irq.eq(irq), self.word_time.eq(count)]
        return m
