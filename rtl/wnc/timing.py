"""Timing counters of the control unit (report 4.3.2): the bit counter of the 16-clock word time.

Every phase of every instruction lasts one word time (docs/interpretations.md W3); the bit counter
says which bit of the serial words is passing. Other units use the published strobes and never
decode the counter's value for the word boundary themselves.

Members
-------
bit : Out(4)       bit time 0..15 (bit t of every serial word passes at bit time t)
first : Out(1)     bit time 0
last : Out(1)      bit time 15: the clock edge at its end is the word boundary
count : In(5)      shift count of the instruction in progress
below_count : Out(1)       bit time < count (Shift Right shifts on these clocks)
below_count_mod : Out(1)   bit time < count mod 16 (Shift Left holds on these clocks)
"""

from amaranth import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import ADDR_FIELD_BITS, BIT_TIMES

__all__ = ["TimingCounters"]


class TimingCounters(wiring.Component):
    bit: Out(range(BIT_TIMES))
    first: Out(1)
    last: Out(1)
    count: In(ADDR_FIELD_BITS)
    below_count: Out(1)
    below_count_mod: Out(1)

    def elaborate(self, platform):
        m = Module()
        count = Signal(range(BIT_TIMES))
        m.d.sync += count.eq(count + 1)      # wraps at 16 (a 4-bit counter)
        m.d.comb += [
            self.bit.eq(count),
            self.first.eq(count == 0),
            self.last.eq(count == BIT_TIMES - 1),
            self.below_count.eq(count < self.count),
            self.below_count_mod.eq(count < self.count[:4]),
        ]
        return m
