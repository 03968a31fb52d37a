"""The DDA's interface equipment (report 3.6, Figure 28): "a multiplexer capable of handling a
minimum of eight inputs, an A/D converter, an increment generator, and a D/A converter. The A/D
converter can be time shared for D/A conversions if used with sample-and-hold output amplifiers."

The A/D side: 15 input registers, one per channel (the converter's words), written through the
``ad_write_*`` port while the machine is held between word times; in channel word time ``c`` the
increment generator reads register ``c`` one bit per bit time (``a_bit``).

The D/A side: 8 sample-and-hold registers. Channel ``j`` whose map entry names unit ``u`` latches
the Y word unit ``u`` writes back, on the last clock of word time ``u`` (the 19 bits already in
the Y memory's tail and the one entering now), in load cycles too (Y then is the initial value).
``da_addr``/``da_data``: combinational read.

Members
-------
run : In(1); last : In(1); word : In(range(48)); bit : In(range(20)); channel : In(1)
ad_write_en : In(1); ad_write_addr : In(range(15)); ad_write_data : In(20); a_bit : Out(1)
y_tail : In(20); y_in : In(1)           the Y memory's tail and the bit entering it
da_map0 .. da_map7 : In(7)              from the D/A map (enable bit 6, unit bits 0-5)
da_addr : In(3); da_data : Out(20)

A variant (``params``): its words, units and unit numbers' width.
"""

from amaranth import Array, Cat, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import CHANNELS, DA_CHANNELS, REPORT, DDAParams

__all__ = ["IOUnit"]


class IOUnit(wiring.Component):
    def __init__(self, params: DDAParams = REPORT):
        self.params = params
        UNITS, BIT_TIMES, WORD_BITS = params.units, params.bit_times, params.word_bits
        members = {
            "run": In(1), "last": In(1), "word": In(range(UNITS)), "bit": In(range(BIT_TIMES)),
            "channel": In(1), "ad_write_en": In(1), "ad_write_addr": In(range(CHANNELS)),
            "ad_write_data": In(WORD_BITS), "a_bit": Out(1), "y_tail": In(WORD_BITS),
            "y_in": In(1), "da_addr": In(range(DA_CHANNELS)), "da_data": Out(WORD_BITS),
        }
        for j in range(DA_CHANNELS):
            members[f"da_map{j}"] = In(params.da_map_bits)
        super().__init__(members)

    def elaborate(self, platform):
        m = Module()
        WORD_BITS, INC_ADDR_BITS = self.params.word_bits, self.params.inc_addr_bits
        m.submodules.ad = ad = Memory(shape=WORD_BITS, depth=CHANNELS, init=[])
        rd, wr = ad.read_port(domain="comb"), ad.write_port()
        m.d.comb += [
            rd.addr.eq(Mux(self.channel, self.word, 0)),
            self.a_bit.eq(rd.data.bit_select(self.bit, 1)),
            wr.addr.eq(self.ad_write_addr), wr.data.eq(self.ad_write_data),
            wr.en.eq(self.ad_write_en & ~self.run),
        ]
        y_word = Cat(self.y_tail[1:], self.y_in)        # the word written back, complete
        da = Array(Signal(WORD_BITS, name=f"da{j}") for j in range(DA_CHANNELS))
        for j in range(DA_CHANNELS):
            entry = getattr(self, f"da_map{j}")
            hit = entry[INC_ADDR_BITS] & (entry[:INC_ADDR_BITS] == self.word)
            with m.If(self.run & self.last & hit):
                m.d.sync += da[j].eq(y_word)
        m.d.comb += self.da_data.eq(da[self.da_addr])
        return m
