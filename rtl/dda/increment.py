"""The increment memory of the DDA (report 3.6, Figure 28): "The increment memory stores the
outputs from the increment generator and each DDA integrator and servo", read at "addresses" the
program memory provides "at the proper times to select outputs from integrators as inputs to
other integrators".

64 two-bit registers (the ternary increment code of ``isa.dda.tables``: bit 0 nonzero, bit 1
negative) at the address map of D5: 0-31 integrators, 32-47 servos, 48-62 A/D channels 0-14,
63 the constant +1 per cycle ("dt"), which is not stored: its read multiplexers give +1 always.
Four read multiplexers serve the unit's inputs (dx, dy1, dy2, dy3) at the addresses of its
program word, each followed by the field's negate and enable gates (an unconnected input reads
0); a fifth serves the increment generator (the channel's own last increment), a sixth the
engines' final-state readout.

Beside each increment the memory keeps its source's check-point flag (D18: the unit's Y' equals
its initial value, the channel's increments add up to its initial whole word), a third bit per
entry written with the increment. A seventh read multiplexer serves the unit's check-point
source (program bits 33-38, enable bit 39): ``check_hit`` while that source is at its check
point. The constant "dt" is never at a check point.

Writes happen at the end of a word time only (the clock edge ending bit 19): the unit's dz at
address ``unit``, and in channel word times the channel's increment at 48 + ``unit``. A unit
therefore reads every increment as it was at the start of its word time (D6). In load cycles the
same writes store zeros, so after one load cycle every entry is 0 (and "dt" still +1).

Members
-------
program : In(33)                      the unit's program word
dx, dy1, dy2, dy3 : Out(2)            its inputs, negated and gated; dx_en : Out(1)
check_hit : Out(1)                    the check-point source is at its check point
channel_data : Out(2)                 entry 48 + ``unit`` (the channel's pending increment)
peek_addr : In(6); peek_data : Out(3) any entry (bit 2: its check-point flag)
unit : In(6)                          the word time
write : In(1)                         the word's last clock: write ``dz`` (and ``channel_dz``)
channel : In(1)                       a channel word time (unit < 15)
clear : In(1)                         a load cycle: write zeros
dz, channel_dz : In(2); cp, channel_cp : In(1)   what is written, with the flags

On a variant with more units (``params``) the map is ``params``' (``isa.dda.params``: the
channels after the units, "dt" at the last address) and the addresses are wider.
"""

from amaranth import Cat, Const, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import REPORT, DDAParams, encode_increment, input_fields

__all__ = ["IncrementMemory"]
_PLUS_ONE = encode_increment(1)


class IncrementMemory(wiring.Component):
    def __init__(self, params: DDAParams = REPORT):
        self.params = p = params
        members = {"program": In(p.prog_bits), "dx_en": Out(1), "check_hit": Out(1)}
        for f in input_fields(p):
            members[f.name] = Out(2)
        members.update({
            "channel_data": Out(2), "peek_addr": In(p.inc_addr_bits), "peek_data": Out(3),
            "unit": In(p.inc_addr_bits), "write": In(1), "channel": In(1), "clear": In(1),
            "dz": In(2), "channel_dz": In(2), "cp": In(1), "channel_cp": In(1),
        })
        super().__init__(members)

    def elaborate(self, platform):
        m = Module()
        p = self.params
        INC_ADDR_BITS, INPUTS = p.inc_addr_bits, input_fields(p)
        # bits 0-1 the increment code, bit 2 the source's check-point flag
        m.submodules.storage = storage = Memory(shape=3, depth=p.inc_addrs, init=[])

        def read(addr, data):
            port = storage.read_port(domain="comb")
            m.d.comb += [port.addr.eq(addr),
                         data.eq(Mux(addr == p.dt_addr, _PLUS_ONE, port.data))]

        for f in INPUTS:
            field = self.program[f.lsb:f.lsb + f.WIDTH]
            raw = Signal(3, name=f"{f.name}_raw")
            read(field[f.ADDR:f.ADDR + INC_ADDR_BITS], raw)
            nonzero = raw[0] & field[f.EN]
            m.d.comb += getattr(self, f.name).eq(Cat(nonzero, nonzero & (raw[1] ^ field[f.NEG])))
        m.d.comb += self.dx_en.eq(self.program[INPUTS[0].lsb + INPUTS[0].EN])
        check_raw = Signal(3)
        read(self.program[p.check_lsb:p.check_lsb + INC_ADDR_BITS], check_raw)
        m.d.comb += self.check_hit.eq(self.program[p.check_en] & check_raw[2])
        channel_addr = self.unit + p.channel_base
        channel_raw = Signal(3)
        read(channel_addr, channel_raw)
        m.d.comb += self.channel_data.eq(channel_raw[:2])
        read(self.peek_addr, self.peek_data)
        unit_w = storage.write_port()
        channel_w = storage.write_port()
        m.d.comb += [
            unit_w.addr.eq(self.unit), unit_w.en.eq(self.write),
            unit_w.data.eq(Cat(Mux(self.clear, Const(0, 2), self.dz), self.cp)),
            channel_w.addr.eq(channel_addr), channel_w.en.eq(self.write & self.channel),
            channel_w.data.eq(Cat(Mux(self.clear, Const(0, 2), self.channel_dz), self.channel_cp)),
        ]
        return m
