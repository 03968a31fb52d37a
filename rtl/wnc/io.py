"""The input/output unit (report 4.3.5: "accesses the data memory directly, putting in words as they
are converted and taking out data as needed for the D/A converter").

A/D words are written into the scratchpad between word times (W11): the unit takes a memory cycle
only while the machine is held (``run`` low), which is how the harness applies every A/D word due at
a word boundary before the next word time begins; a word written there replaces whatever the CPU
stored in the word time just ended. D/A words are read combinationally at any time.

Members
-------
run : In(1)
write_en, write_addr, write_data : In     an A/D word (or a scratchpad preload before start)
ready : Out(1)                             a write is taken at this clock (machine held)
da_addr : In(5); da_data : Out(16)         D/A word read
mem_en, mem_addr, mem_data, mem_da_addr : Out; mem_da_data : In   to the scratchpad
"""

from amaranth import Module
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import ADDR_FIELD_BITS, WORD_BITS

__all__ = ["IOUnit"]


class IOUnit(wiring.Component):
    run: In(1)
    write_en: In(1)
    write_addr: In(ADDR_FIELD_BITS)
    write_data: In(WORD_BITS)
    ready: Out(1)
    da_addr: In(ADDR_FIELD_BITS)
    da_data: Out(WORD_BITS)
    mem_en: Out(1)
    mem_addr: Out(ADDR_FIELD_BITS)
    mem_data: Out(WORD_BITS)
    mem_da_addr: Out(ADDR_FIELD_BITS)
    mem_da_data: In(WORD_BITS)

    def elaborate(self, platform):
        m = Module()
        m.d.comb += [
            self.ready.eq(~self.run),
            self.mem_en.eq(self.write_en & ~self.run),
            self.mem_addr.eq(self.write_addr), self.mem_data.eq(self.write_data),
            self.mem_da_addr.eq(self.da_addr), self.da_data.eq(self.mem_da_data),
        ]
        return m
