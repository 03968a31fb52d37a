"""The DDA's read-only memories (report 3.6, Figure 28): "The program memory and scale constant
memory are solid-state, read-only types. The program memory provides addresses to the increment
memory at the proper times ... Scale constants are also gated by timing signals into the
arithmetic unit as needed"; and the initial-condition constants "stored in the machine so that
when power is initially applied these numbers are automatically set into the registers" (3.3).

Six read-only memories, read at the word time's unit: the program (48 x 33, the word layout of
``isa.dda.tables``), the scale constants q (48 x 20), the initial Y and R (48 x 20 each), the
initial whole words of the increment generator (15 x 20) and the D/A map (8 x 7: enable bit 6,
unit bits 0-5; all eight entries are visible at once, as eight registers). The scale and
initial-condition words are gated out one bit per bit time: ``q_bit`` (bit t), ``q_next``
(bit t + 1, the sign repeated at bit 19, for q >> 1), ``y0_bit``, ``r0_bit``, ``w0_bit``.

A load port stands for mask programming: it writes only while the machine is held (before start),
so one compiled simulator runs any program. ``load_sel`` picks the memory (``ROMS`` order).

Members
-------
run : In(1); word : In(range(48)); bit : In(range(20)); channel : In(1)
program : Out(33)
q_bit, q_next, y0_bit, r0_bit, w0_bit : Out(1)
da_map : Out(7) x 8 (``da_map0`` .. ``da_map7``)
load_en : In(1); load_sel : In(3); load_addr : In(6); load_data : In(33)

A variant (``params``): its units, words and program-word width.
"""

from amaranth import Cat, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import CHANNELS, DA_CHANNELS, REPORT, DDAParams

__all__ = ["ReadOnlyMemories", "ROMS"]

ROMS = ("program", "scale", "y0", "r0", "w0", "da_map")     # load_sel values 0-5


class ReadOnlyMemories(wiring.Component):
    def __init__(self, params: DDAParams = REPORT):
        self.params = p = params
        UNITS, BIT_TIMES, PROG_BITS, INC_ADDR_BITS = (p.units, p.bit_times, p.prog_bits,
                                                      p.inc_addr_bits)
        members = {
            "run": In(1), "word": In(range(UNITS)), "bit": In(range(BIT_TIMES)),
            "channel": In(1), "program": Out(PROG_BITS), "q_bit": Out(1), "q_next": Out(1),
            "y0_bit": Out(1), "r0_bit": Out(1), "w0_bit": Out(1),
            "load_en": In(1), "load_sel": In(3), "load_addr": In(INC_ADDR_BITS),
            "load_data": In(PROG_BITS),
        }
        for j in range(DA_CHANNELS):
            members[f"da_map{j}"] = Out(p.da_map_bits)
        super().__init__(members)

    def elaborate(self, platform):
        m = Module()
        p = self.params
        UNITS, PROG_BITS, WORD_BITS, DA_MAP_BITS = (p.units, p.prog_bits, p.word_bits,
                                                    p.da_map_bits)
        load = self.load_en & ~self.run

        def rom(name, width, depth, addr):
            m.submodules[name] = mem = Memory(shape=width, depth=depth, init=[])
            rd, wr = mem.read_port(domain="comb"), mem.write_port()
            m.d.comb += [rd.addr.eq(addr), wr.addr.eq(self.load_addr),
                         wr.data.eq(self.load_data[:width]),
                         wr.en.eq(load & (self.load_sel == ROMS.index(name)))]
            return rd.data

        program = rom("program", PROG_BITS, UNITS, self.word)
        q = rom("scale", WORD_BITS, UNITS, self.word)
        y0 = rom("y0", WORD_BITS, UNITS, self.word)
        r0 = rom("r0", WORD_BITS, UNITS, self.word)
        w0 = rom("w0", WORD_BITS, CHANNELS, Mux(self.channel, self.word, 0))
        q_shifted = Cat(q[1:], q[-1])                     # q >> 1, arithmetic
        m.d.comb += [
            self.program.eq(program),
            self.q_bit.eq(q.bit_select(self.bit, 1)),
            self.q_next.eq(q_shifted.bit_select(self.bit, 1)),
            self.y0_bit.eq(y0.bit_select(self.bit, 1)),
            self.r0_bit.eq(r0.bit_select(self.bit, 1)),
            self.w0_bit.eq(w0.bit_select(self.bit, 1)),
        ]
        for j in range(DA_CHANNELS):
            entry = Signal(DA_MAP_BITS, name=f"da_map_r{j}")
            with m.If(load & (self.load_sel == ROMS.index("da_map")) & (self.load_addr == j)):
                m.d.sync += entry.eq(self.load_data[:DA_MAP_BITS])
            m.d.comb += getattr(self, f"da_map{j}").eq(entry)
        return m
