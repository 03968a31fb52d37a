"""The memories (report 4.3.4): "256 Words, 10-Bit, Read-Only" and "31 Words, 16-Bit, Scratchpad".

``ProgramMemory``: the read-only program memory with one read port (address -> word,
combinational) and a load port that stands for mask programming: it writes only while the machine
is held before start, so one compiled simulator runs any program.

``Scratchpad``: the data memory. The CPU side is bit-serial: at bit time t it reads or writes bit t
of the addressed word. The word-wide side belongs to the I/O unit (A/D words in, D/A words out,
W11) and writes only while the machine is held between word times; ``x`` is word 0, the index
register, shown on the retirement port.
"""

from amaranth import Const, Module, Mux
from amaranth.lib import wiring
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import (ADDR_FIELD_BITS, BIT_TIMES, INDEX_ADDR, INSTR_BITS,
                                    ROM_ADDR_BITS, ROM_WORDS, SCRATCH_WORDS, WORD_BITS)

__all__ = ["ProgramMemory", "Scratchpad"]


class ProgramMemory(wiring.Component):
    """Members: ``addr`` -> ``data`` (combinational); ``load_en``/``load_addr``/``load_data``."""
    addr: In(ROM_ADDR_BITS)
    data: Out(INSTR_BITS)
    load_en: In(1)
    load_addr: In(ROM_ADDR_BITS)
    load_data: In(INSTR_BITS)

    def elaborate(self, platform):
        m = Module()
        m.submodules.storage = storage = Memory(shape=INSTR_BITS, depth=ROM_WORDS, init=[])
        rd = storage.read_port(domain="comb")
        wr = storage.write_port()
        m.d.comb += [
            rd.addr.eq(self.addr), self.data.eq(rd.data),
            wr.addr.eq(self.load_addr), wr.data.eq(self.load_data), wr.en.eq(self.load_en),
        ]
        return m


class Scratchpad(wiring.Component):
    """Members
    -------
    run : In(1)           the machine is running (the CPU may write)
    bit : In(4)           bit time
    cpu_addr : In(5)      word the CPU reads or writes this word time
    cpu_bit : Out(1)      bit ``bit`` of that word
    cpu_write : In(1)     write ``cpu_data`` into bit ``bit`` of that word at this clock
    cpu_data : In(1)
    io_en, io_addr, io_data : In  word write (I/O unit, machine held)
    da_addr : In(5); da_data : Out(16)   word read (I/O unit, combinational)
    x : Out(16)           word 0 (the index register)
    """
    run: In(1)
    bit: In(range(BIT_TIMES))
    cpu_addr: In(ADDR_FIELD_BITS)
    cpu_bit: Out(1)
    cpu_write: In(1)
    cpu_data: In(1)
    io_en: In(1)
    io_addr: In(ADDR_FIELD_BITS)
    io_data: In(WORD_BITS)
    da_addr: In(ADDR_FIELD_BITS)
    da_data: Out(WORD_BITS)
    x: Out(WORD_BITS)

    def elaborate(self, platform):
        m = Module()
        m.submodules.storage = storage = Memory(shape=WORD_BITS, depth=SCRATCH_WORDS, init=[])
        cpu = storage.read_port(domain="comb")
        da = storage.read_port(domain="comb")
        xr = storage.read_port(domain="comb")
        wr = storage.write_port()
        # The CPU changes one bit per clock: the addressed word goes back with bit `bit` replaced
        # (one write lane instead of sixteen bit lanes: the same function, faster to simulate).
        bit_mask = (Const(1, WORD_BITS) << self.bit)[:WORD_BITS]
        cpu_word = (cpu.data & ~bit_mask) | Mux(self.cpu_data, bit_mask, 0)
        io = self.io_en & ~self.run
        m.d.comb += [
            cpu.addr.eq(self.cpu_addr), self.cpu_bit.eq(cpu.data.bit_select(self.bit, 1)),
            da.addr.eq(self.da_addr), self.da_data.eq(da.data),
            xr.addr.eq(INDEX_ADDR), self.x.eq(xr.data),
            wr.addr.eq(Mux(io, self.io_addr, self.cpu_addr)),
            wr.data.eq(Mux(io, self.io_data, cpu_word)),
            wr.en.eq(io | (self.run & self.cpu_write)),
        ]
        return m
