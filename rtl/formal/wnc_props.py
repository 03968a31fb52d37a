"""Properties of the whole-number computer's RTL (``rtl/wnc``, the whole machine of Figure 29),
proved against the word-parallel specification ``wnc_spec.WncSpec``.

The harness starts the machine at an instruction boundary in any state: every register of the
RTL starts free (``free`` below) except the bit counter, the sequencer's phase and step and the
real-time clock's interrupt flip-flop, which hold their reset values (bit time 0 of a FETCH, no
interrupt pending); the scratchpad and program memory contents start free. The real-time
clock's word count is free too, assumed far enough from the frame's end (``no_interrupt``).

Timeline: four clocks with ``run`` low (the machine held) write, through the program memory's
load port, the instruction word at PC, the address word at PC+1 and the two words of a ROM
constant at the effective address (the rest of the ROM stays free); then the machine runs.
The scratchpad is seen through the D/A read port at a free address ``k``: an assertion about
the operand M[ea] holds for every k, so it is stated for k = ea (``k == ea`` implies ...).

Per order form (``FORMS``), after exactly its clock count (``tables.clocks``):
A, M-Q, E, PC and every scratchpad word equal the specification, the machine is at bit time 0
of a FETCH and the retirement port shows a retirement; at every word boundary before, it is not
at a FETCH (so the order takes exactly its clock count). ``interrupt``: in the last word time of
a frame, whatever is in progress, the next word time fetches from address 0 (W10).
"""

from __future__ import annotations

from amaranth import ClockDomain, Elaboratable, Module, Mux, Signal
from amaranth.asserts import AnyConst
from amaranth.hdl import Assert, Assume, Cover

from alpha69.isa.wnc.tables import (ADDR_FIELD_BITS, BIT_TIMES, EXTENDED, FIELDS, FRAME_WORD_TIMES,
                                    INSTR_BITS, ORDERS, RESTART_PC, ROM_ADDR_BITS, WORD_BITS, Order,
                                    Phase)
from alpha69.rtl.wnc.top import WNC

from alpha69.rtl.formal.runner import Property
from alpha69.rtl.formal.wnc_spec import FORMS, WncSpec

__all__ = ["PROPERTIES", "PREAMBLE", "FREE", "FREE_MEMORIES", "ASSUMPTIONS", "is_order"]

PREAMBLE = 4                    # clocks with the machine held: the four ROM words are written
# registers that keep their reset value: bit time 0 of a FETCH, no interrupt pending
_KEPT = ("top.dut.timing/w:count", "top.dut.sequencer/w:phase_r", "top.dut.sequencer/w:step_r",
         "top.dut.rtc/w:irq")
FREE = ("top.dut*/w:* " + " ".join(f"{sel}" + (" %u" if i else "") for i, sel in enumerate(_KEPT))
        + " %d",)
FREE_MEMORIES = ("top.dut.rom", "top.dut.scratchpad")
ASSUMPTIONS = ("no_interrupt",)


class WncOrderHarness(Elaboratable):
    """One order form from any boundary state; ``bits``: operands restricted to values that
    are sign extensions of ``bits``-bit numbers (the measured limits of MUL and DIV)."""

    def __init__(self, order: Order | None, extended: bool, *, fault=None, drop=None,
                 bits: int = WORD_BITS, interrupt: bool = False):
        self.order, self.extended, self.fault, self.drop = order, extended, fault, drop
        self.bits, self.interrupt = bits, interrupt
        self.n = BIT_TIMES if interrupt else FORMS[(order, extended)]
        self.domain = ClockDomain("sync", reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = dut = WNC(fault=self.fault)
        m.submodules.spec = spec = WncSpec(() if self.order is None else (self.order,))
        n, end = self.n, PREAMBLE + self.n
        cyc = Signal(range(end + 3))
        with m.If(cyc <= end + 1):
            m.d.sync += cyc.eq(cyc + 1)
        c = m.d.comb

        # the state at the boundary, free: the RTL is assumed to hold it at the start
        w, ext, c_hi, c_lo = (AnyConst(INSTR_BITS) for _ in range(4))
        a0, mq0, x0, mk0 = (AnyConst(WORD_BITS) for _ in range(4))
        e0, pc0, k = AnyConst(1), AnyConst(ROM_ADDR_BITS), AnyConst(ADDR_FIELD_BITS)
        wt0 = AnyConst(range(FRAME_WORD_TIMES))
        c += [spec.word.eq(w), spec.ext.eq(ext), spec.a.eq(a0), spec.mq.eq(mq0), spec.e.eq(e0),
              spec.pc.eq(pc0), spec.x.eq(x0), spec.mem_ea.eq(mk0),
              spec.rom_const.eq(_rom_view(spec.ea, pc0, w, ext, c_hi, c_lo))]
        with m.If(cyc == 0):
            c += [Assume(dut.accumulator == a0), Assume(dut.mq == mq0), Assume(dut.extension == e0),
                  Assume(dut.program_counter == pc0), Assume(dut.retire.x == x0),
                  Assume(dut.da_data == mk0), Assume(dut.word_time == wt0)]
        if self.interrupt:
            c += Assume(wt0 == FRAME_WORD_TIMES - 1)     # the frame's last word time
        elif self.drop != "no_interrupt":
            # the instruction ends at or before the frame's end (W10: then it retires first)
            c += Assume(wt0 + (n // BIT_TIMES) <= FRAME_WORD_TIMES)
        c += Assume(wt0 < FRAME_WORD_TIMES)
        if not self.interrupt:
            code = w[FIELDS["order"].lsb:][:FIELDS["order"].width]
            field = w[:ADDR_FIELD_BITS]
            if self.order is None:
                c += Assume(~is_order(code))
            else:
                c += Assume(code == self.order.value)
                if ORDERS[self.order].extendable:
                    c += Assume((field == EXTENDED) == self.extended)
        for v in (a0, mq0, mk0, spec.rom_const):
            self._narrow(m, v)

        # preamble: the machine held while the program memory's load port writes four words
        writes = [(spec.ea + 1, c_lo), (spec.ea, c_hi), (pc0 + 1, ext), (pc0, w)]
        c += [dut.run.eq(cyc >= PREAMBLE), dut.da_addr.eq(k), dut.io_write_en.eq(0)]
        for i, (addr, data) in enumerate(writes):
            with m.If(cyc == i):
                c += [dut.rom_load_en.eq(1), dut.rom_load_addr.eq(addr),
                      dut.rom_load_data.eq(data)]

        boundary = dut.bit_count == 0
        if self.interrupt:
            with m.If(cyc == end):
                c += [Assert(dut.phase == Phase.FETCH), Assert(boundary)]
                c += Cover(dut.retire.valid & dut.retire.interrupt)
            with m.If(cyc == end + 1):       # the restart address is in the PC from bit time 1
                c += Assert(dut.program_counter == RESTART_PC)
            return m
        # a FETCH at a word boundary before the end (sticky, asserted at the end: the solver
        # checks the assertions in the last step only)
        early = Signal()
        with m.If((cyc > PREAMBLE + BIT_TIMES) & (cyc < end) & boundary
                  & (dut.phase == Phase.FETCH)):
            m.d.sync += early.eq(1)
        # the operand word is M[ea]: the assertions on the result are made where k = ea
        seen = ~spec.reads_mem | (k == spec.ea[:ADDR_FIELD_BITS])
        mem_expect = Mux(spec.store & (k == spec.ea[:ADDR_FIELD_BITS]), a0, mk0)
        with m.If(cyc == end):
            c += [Assert(dut.phase == Phase.FETCH), Assert(boundary), Assert(spec.clocks == n),
                  Assert(~early),
                  Assert(dut.retire.valid & ~dut.retire.interrupt),
                  Assert(dut.da_data == mem_expect)]
            with m.If(seen):
                c += [Assert(dut.accumulator == spec.a_out), Assert(dut.mq == spec.mq_out),
                      Assert(dut.extension == spec.e_out),
                      Assert(dut.program_counter == spec.pc_out)]
            c += Cover(seen & (dut.accumulator != a0) | (spec.store & (k == spec.ea[:5]))
                       | (dut.program_counter != pc0 + 1))
        return m

    def _narrow(self, m, v):
        """Restrict a word to a sign-extended ``bits``-bit value (reduced-width proofs)."""
        if self.bits < WORD_BITS:
            top = v[self.bits - 1:]
            m.d.comb += Assume((top == 0) | (top == (1 << len(top)) - 1))

def _rom_view(ea, pc, w, ext, c_hi, c_lo):
    """The ROM constant at ``ea`` as the preamble left it (later writes win, W5 layout)."""
    def word(addr):
        return Mux(addr == pc, w, Mux(addr == (pc + 1)[:8], ext,
                                      Mux(addr == (ea + 1)[:8], c_lo, c_hi)))
    lo_bits = WORD_BITS - INSTR_BITS
    return (word(ea) << lo_bits) | word((ea + 1)[:8])[:lo_bits]

def is_order(code):
    out = 0
    for order in ORDERS:
        out = out | (code == order.value)
    return out


def _property(order, extended, *, bits=WORD_BITS, long=False, timeout=None, faults=()):
    name = ("nop" if order is None else order.name.lower()) + ("_ext" if extended else "")
    if bits < WORD_BITS:
        name += f"_{bits}bit"
    clocks = FORMS[(order, extended)]
    # measured (docs/formal.md): up to 110 s for a short form, 490 s for an extended one
    timeout = timeout or (900 if extended else 300)
    what = "undefined order code" if order is None else ORDERS[order].name
    return Property(
        name=name, machine="wnc",
        summary=f"{what}{' (extended)' if extended else ''}: {clocks} clocks, state = spec"
                + (f", operands of {bits} bits" if bits < WORD_BITS else ""),
        build=lambda fault=None, drop=None: WncOrderHarness(order, extended, fault=fault,
                                                            drop=drop, bits=bits),
        depth=PREAMBLE + clocks + 1, free=FREE, free_memories=FREE_MEMORIES, timeout=timeout,
        long=long, assumptions=ASSUMPTIONS, faults=faults)


def _properties():
    props = []
    for (order, ext), clocks in FORMS.items():
        if order in (Order.MUL, Order.DIV):
            continue
        faults = ("carry",) if order == Order.SUB else ()
        props.append(_property(order, ext, faults=faults))
    # multiply and divide as whole orders (_property(Order.DIV, False, bits=4)) are beyond the
    # solver even for 4-bit operands (docs/formal.md): wnc_steps proves them by steps instead
    props.append(Property(
        name="interrupt", machine="wnc",
        summary="last word time of a frame: the next word time fetches from address 0",
        build=lambda fault=None, drop=None: WncOrderHarness(None, False, fault=fault, drop=drop,
                                                            interrupt=True),
        depth=PREAMBLE + BIT_TIMES + 2, free=FREE, free_memories=FREE_MEMORIES))
    return props


PROPERTIES = {p.name: p for p in _properties()}
