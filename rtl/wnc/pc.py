"""The program counter of the control unit (report 4.3.2).

Advances at the end of the FETCH and ADDRESS word times. Jumps (W6): an extended JMP / JN loads
the index adder's result at the end of ADDRESS; a short JMP / JN assembles the target from the
low 8 bits of the scratchpad word as they stream past in the JUMP word time (a small shift
register) and loads it at the end. The condition of JN is the accumulator's sign, which the
accumulator holds still in those phases. The interrupt forces address 0 (W10).

Members
-------
phase : In(Phase); first, last, irq : In(1)
order : In(Order)      the order in the instruction register
negative : In(1)       accumulator sign
target_bit : In(1)     operand bit (scratchpad word) in the JUMP word time
bit : In(4)            bit time
ea : In(8)             index adder result (ROM address), complete after bit time 7 of ADDRESS
pc : Out(8)            address used for program memory reads in this word time
program_counter : Out(8)  the register itself (the architectural state at a word boundary)
pc0 : Out(8)           address of the instruction in progress (for the retirement port)
"""

from amaranth import Cat, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import BIT_TIMES, RESTART_PC, ROM_ADDR_BITS, Order, Phase

__all__ = ["ProgramCounter"]


class ProgramCounter(wiring.Component):
    phase: In(Phase)
    first: In(1)
    last: In(1)
    irq: In(1)
    order: In(Order, init=Order.LOAD)
    negative: In(1)
    target_bit: In(1)
    bit: In(range(BIT_TIMES))
    ea: In(ROM_ADDR_BITS)
    pc: Out(ROM_ADDR_BITS)
    program_counter: Out(ROM_ADDR_BITS)
    pc0: Out(ROM_ADDR_BITS)

    def elaborate(self, platform):
        m = Module()
        pc_r = Signal(ROM_ADDR_BITS, init=RESTART_PC)
        pc0 = Signal(ROM_ADDR_BITS)
        target = Signal(ROM_ADDR_BITS)      # serial-in shift register for the indirect target
        take = (self.order == Order.JMP) | ((self.order == Order.JN) & self.negative)
        m.d.comb += [
            self.pc.eq(Mux(self.irq, RESTART_PC, pc_r)),
            self.program_counter.eq(pc_r),
            self.pc0.eq(pc0),
        ]
        with m.If((self.phase == Phase.JUMP) & (self.bit < ROM_ADDR_BITS)):
            m.d.sync += target.eq(Cat(target[1:], self.target_bit))   # LSB first
        with m.If(self.last):
            with m.Switch(self.phase):
                with m.Case(Phase.FETCH):
                    m.d.sync += [pc0.eq(self.pc), pc_r.eq(self.pc + 1)]
                with m.Case(Phase.ADDRESS):
                    m.d.sync += pc_r.eq(Mux(take, self.ea, self.pc + 1))
                with m.Case(Phase.JUMP):
                    with m.If(take):
                        m.d.sync += pc_r.eq(target)
        with m.Elif(self.first & self.irq):
            m.d.sync += pc_r.eq(RESTART_PC)
        return m
