"""The instruction register of the control unit (report 4.3.2), with the address-word register.

The instruction word is taken from the program memory output at the end of FETCH; during FETCH the
decode view ``word`` is the memory output itself, so the sequencer knows at the end of the fetch
word time what comes next. The extended form's address word (W5) is kept for the retirement port,
as is whether the instruction wrote the scratchpad.

Members
-------
phase : In(Phase); last : In(1)
rom_data : In(10)      program memory output
store_write : In(1)    this word time writes a scratchpad word (a STORE)
word : Out(10)         the instruction being executed (decode view)
order : Out(Order)     its order field
ir, ext : Out(10)      instruction word, address word
ext_valid : Out(1)     the address word was read (extended form)
write_valid : Out(1)   the instruction wrote the scratchpad
"""

from amaranth import Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import INSTR_BITS, Order, Phase, decode

from alpha69.rtl.wnc.fields import order_of

__all__ = ["InstructionRegister", "disassemble_word"]


def disassemble_word(word: int) -> str:
    """Waveform decoder: the instruction word as ``ADD 5,X`` (field 31: ``@``)."""
    d = decode(word)
    if d.order is None:
        return f"nop {word:03x}"
    return f"{d.info.mnemonic} {d.address}{',X' if d.index else ''}"


class InstructionRegister(wiring.Component):
    phase: In(Phase)
    last: In(1)
    rom_data: In(INSTR_BITS)
    store_write: In(1)
    word: Out(INSTR_BITS)
    order: Out(Order, init=Order.LOAD)     # (the enum has no 0 member)
    ir: Out(INSTR_BITS)
    ext: Out(INSTR_BITS)
    ext_valid: Out(1)
    write_valid: Out(1)

    def elaborate(self, platform):
        m = Module()
        ir = Signal(INSTR_BITS, decoder=disassemble_word)
        ext = Signal(INSTR_BITS)
        ext_valid = Signal()
        write_valid = Signal()
        fetch = self.phase == Phase.FETCH
        m.d.comb += [
            self.word.eq(Mux(fetch, self.rom_data, ir)),
            self.order.eq(order_of(self.word)),
            self.ir.eq(ir), self.ext.eq(ext),
            self.ext_valid.eq(ext_valid), self.write_valid.eq(write_valid),
        ]
        with m.If(self.last):
            with m.If(fetch):
                m.d.sync += [ir.eq(self.rom_data), ext_valid.eq(0), write_valid.eq(0)]
            with m.If(self.phase == Phase.ADDRESS):
                m.d.sync += [ext.eq(self.rom_data), ext_valid.eq(1)]
            with m.If(self.store_write):
                m.d.sync += write_valid.eq(1)
        return m
