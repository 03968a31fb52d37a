"""Properties of the whole-number computer's RTL that start inside an order or look at one block
(docs/formal.md): the multiply by induction over its 16 steps, the divide's last three word
times, and the sequencer against the phase table of ``isa.wnc.tables``.

A property inside an order starts the sequencer at the order's phase and table index (the
Yosys script sets their ``init``: ``_step_inits``); the rest of the invariant is assumed on the
RTL's ports, and every other register starts free, as in ``wnc_props``.
"""

from __future__ import annotations

from amaranth import ClockDomain, Elaboratable, Module, Mux, Signal
from amaranth.asserts import AnyConst
from amaranth.hdl import Assert, Assume, Cover

from alpha69.isa.wnc.tables import (ADDR_FIELD_BITS, BIT_TIMES, EXTENDED, FIELDS, FRAME_WORD_TIMES,
                                    INSTR_BITS, ORDERS, ROM_ADDR_BITS, WORD_BITS, Order, Phase,
                                    phases)
from alpha69.rtl.wnc.sequencer import STEP_BITS, Sequencer
from alpha69.rtl.wnc.top import WNC

from alpha69.rtl.formal.runner import Property
from alpha69.rtl.formal.wnc_props import (ASSUMPTIONS, FREE, FREE_MEMORIES, PREAMBLE, is_order)
from alpha69.rtl.formal.wnc_spec import FORMS, div_tail, form_word, mul_step

__all__ = ["PROPERTIES"]


class WncMulStepHarness(Elaboratable):
    """The multiply by induction over its steps (W7). The invariant at the boundary before step
    j (0-16) of a short-form MUL: the sequencer at MUL_STEP, step 2 + j (the table's index);
    the instruction register holds the MUL word, no address word was read, the effective
    address register holds ea; A, E, M-Q are the spec's partial results. ``step=None``: from
    any instruction boundary, FETCH and MUL_TRANSFER establish it for j = 0 (A = 0, E = 0,
    M-Q = the multiplier). ``step=j``: from any state satisfying it (A, E, M-Q free, every
    register but the sequencer's free), one word time gives ``wnc_spec.mul_step``'s words and
    the invariant at j + 1 (for j = 15: a FETCH at the next boundary, the order retired)."""

    def __init__(self, step, *, fault=None, drop=None):
        self.step, self.fault, self.drop = step, fault, drop
        self.domain = ClockDomain("sync", reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = dut = WNC(fault=self.fault)
        head = self.step is None
        pre, n = (PREAMBLE, 2 * BIT_TIMES) if head else (0, BIT_TIMES)
        end = pre + n
        cyc = Signal(range(end + 2))
        with m.If(cyc <= end):
            m.d.sync += cyc.eq(cyc + 1)
        c = m.d.comb
        w, a0, mq0, mk0 = AnyConst(INSTR_BITS), *(AnyConst(WORD_BITS) for _ in range(3))
        e0, pc0, k = AnyConst(1), AnyConst(ROM_ADDR_BITS), AnyConst(ADDR_FIELD_BITS)
        wt0 = AnyConst(range(FRAME_WORD_TIMES))
        field = w[:ADDR_FIELD_BITS]
        c += [Assume(w[FIELDS["order"].lsb:][:FIELDS["order"].width] == Order.MUL.value),
              Assume(field != EXTENDED)]
        if self.drop != "no_interrupt":
            c += Assume(wt0 + 2 < FRAME_WORD_TIMES)
        x0 = Signal(WORD_BITS)
        ea = Signal(ADDR_FIELD_BITS)             # (field + X) mod 32, as FETCH computes it
        c += ea.eq(field + Mux(w[FIELDS["index"].lsb], x0, 0))
        with m.If(cyc == 0):
            c += [Assume(dut.accumulator == a0), Assume(dut.mq == mq0),
                  Assume(dut.extension == e0), Assume(dut.program_counter == pc0),
                  Assume(dut.da_data == mk0), Assume(dut.word_time == wt0),
                  Assume(dut.retire.x == x0)]
            if not head:                         # the invariant's control part
                c += [Assume(dut.retire.word == w), Assume(~dut.retire.ext_valid),
                      Assume(dut.retire.write_addr == ea)]
        c += [dut.run.eq(cyc >= pre), dut.da_addr.eq(k), dut.io_write_en.eq(0)]
        if head:
            with m.If(cyc == 0):
                c += [dut.rom_load_en.eq(1), dut.rom_load_addr.eq(pc0), dut.rom_load_data.eq(w)]
        with m.If(cyc == end):
            # the invariant at the next step, and the data path's words
            last = self.step == WORD_BITS - 1
            c += [Assert(dut.bit_count == 0), Assert(dut.da_data == mk0),
                  Assert(dut.phase == (Phase.FETCH if last else Phase.MUL_STEP))]
            if last:
                c += Assert(dut.retire.valid & ~dut.retire.interrupt)
            else:
                c += [Assert(dut.retire.word == w), Assert(~dut.retire.ext_valid),
                      Assert(dut.retire.write_addr == ea),
                      Assert(dut.program_counter == (pc0 + (1 if head else 0))[:8])]
            if head:
                c += [Assert(dut.accumulator == 0), Assert(dut.extension == 0),
                      Assert(dut.mq == a0)]
            else:
                op = Mux(ea == EXTENDED, 0, mk0)      # (no scratchpad word 31)
                spec_m = Module()
                m.submodules.step = spec_m
                a1, e1, mq1 = mul_step(spec_m, a0, e0, mq0, op.as_signed(), last, self.step)
                with m.If((k == ea) | (ea == EXTENDED)):
                    c += [Assert(dut.accumulator == a1), Assert(dut.extension == e1),
                          Assert(dut.mq == mq1)]
                c += Cover((k == ea) & mq0[0] & (dut.accumulator != a0))
            if head:
                c += Cover(dut.mq != 0)
        return m


class WncDivTailHarness(Elaboratable):
    """The divide's last three word times (DIV_CHECK, DIV_CORRECT, DIV_EXCHANGE) from the
    boundary before DIV_CHECK of a short-form DIV: the sequencer there, the divide-control
    flip-flops sa, sd, ovf at the given constants (they are not ports: one property per
    combination), everything else free (A: the partial remainder, M-Q: the 15 digits, the
    divisor). After 48 clocks A, M-Q = ``wnc_spec.div_tail``, the order retired."""

    def __init__(self, sa, sd, ovf, *, fault=None, drop=None):
        self.sa, self.sd, self.ovf, self.fault = sa, sd, ovf, fault
        self.domain = ClockDomain("sync", reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = dut = WNC(fault=self.fault)
        end = 3 * BIT_TIMES
        cyc = Signal(range(end + 2))
        with m.If(cyc <= end):
            m.d.sync += cyc.eq(cyc + 1)
        c = m.d.comb
        w, a0, mq0, mk0 = AnyConst(INSTR_BITS), *(AnyConst(WORD_BITS) for _ in range(3))
        e0, pc0, k = AnyConst(1), AnyConst(ROM_ADDR_BITS), AnyConst(ADDR_FIELD_BITS)
        x0, wt0, ea = AnyConst(WORD_BITS), AnyConst(range(FRAME_WORD_TIMES)), Signal(5)
        field = w[:ADDR_FIELD_BITS]
        c += [Assume(w[FIELDS["order"].lsb:][:FIELDS["order"].width] == Order.DIV.value),
              Assume(field != EXTENDED), Assume(wt0 + 3 <= FRAME_WORD_TIMES),
              ea.eq(field + Mux(w[FIELDS["index"].lsb], x0, 0))]
        with m.If(cyc == 0):
            c += [Assume(dut.accumulator == a0), Assume(dut.mq == mq0),
                  Assume(dut.extension == e0), Assume(dut.program_counter == pc0),
                  Assume(dut.da_data == mk0), Assume(dut.word_time == wt0),
                  Assume(dut.retire.x == x0), Assume(dut.retire.word == w),
                  Assume(~dut.retire.ext_valid), Assume(dut.retire.write_addr == ea)]
        c += [dut.run.eq(1), dut.da_addr.eq(k), dut.io_write_en.eq(0)]
        op = Mux(ea == EXTENDED, 0, mk0)
        spec = Module()
        m.submodules.spec = spec
        q, rem = div_tail(spec, a0, mq0, op, self.sa, self.sd, self.ovf)
        with m.If(cyc == end):
            c += [Assert(dut.bit_count == 0), Assert(dut.phase == Phase.FETCH),
                  Assert(dut.retire.valid & ~dut.retire.interrupt), Assert(dut.da_data == mk0),
                  Assert(dut.program_counter == pc0), Assert(dut.extension == e0)]
            with m.If((k == ea) | (ea == EXTENDED)):
                c += [Assert(dut.accumulator == q), Assert(dut.mq == rem)]
            # non-trivial: a correction made, or (overflow: nothing to correct) a quotient
            c += Cover((k == ea) & ((dut.accumulator != a0) if self.ovf else (rem != a0)))
        return m


class SequencerHarness(Elaboratable):
    """The sequencer alone (``rtl/wnc/sequencer.py``), its phase and step registers starting at
    a boundary (FETCH, step 0), the other flip-flop free, any instruction word held (as the
    instruction register holds it), no interrupt: at every word time k it shows phase
    ``tables.phases(word)[k]`` and step k, ``final`` in the last one only, and after the last
    it is at FETCH, step 0, with ``ended``. So it never enters a state the table does not list
    and always returns to FETCH (and the multiply's step k is table index k, mul_step*)."""

    def __init__(self, fault=None, drop=None):
        self.domain = ClockDomain("sync", reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = seq = Sequencer()
        longest = max(FORMS.values()) // BIT_TIMES
        cyc = Signal(range((longest + 1) * BIT_TIMES + 1))
        m.d.sync += cyc.eq(cyc + 1)
        bit = cyc[:4]
        word_time = cyc[4:]
        w = AnyConst(INSTR_BITS)
        c = m.d.comb
        c += [seq.word.eq(w), seq.irq.eq(0), seq.first.eq(bit == 0),
              seq.last.eq(bit == BIT_TIMES - 1)]
        code, field = w[FIELDS["order"].lsb:][:FIELDS["order"].width], w[:ADDR_FIELD_BITS]
        # a difference from the table at any clock sets a sticky flag, asserted clear at the
        # end (the solver then checks one step, not six hundred)
        bad, done = Signal(), Signal()
        for (order, ext), clocks in FORMS.items():
            cond = ~is_order(code) if order is None else (code == order.value)
            if order is not None and ORDERS[order].extendable:
                cond = cond & ((field == EXTENDED) == ext)
            seq_phases = phases(form_word(order, ext))
            with m.If(cond):
                for k, phase in enumerate(seq_phases):
                    with m.If((word_time == k) & ((seq.phase != phase) | (seq.step != k) | (
                            seq.final != (k == len(seq_phases) - 1)))):
                        m.d.sync += bad.eq(1)
                with m.If((word_time == len(seq_phases)) & (bit == 0)):
                    m.d.sync += done.eq(1)
                    with m.If((seq.phase != Phase.FETCH) | (seq.step != 0) | ~seq.ended):
                        m.d.sync += bad.eq(1)
        with m.If(cyc == longest * BIT_TIMES + 1):
            c += [Assert(~bad), Assert(done)]
            c += Cover(done & (w[FIELDS["order"].lsb:][:4] == Order.DIV.value))
        return m


def _step_inits(step, phase=Phase.MUL_STEP):
    """The sequencer inside an order: ``phase`` at table index ``step``."""
    return (("top.dut.sequencer/w:phase_r", f"5'b{phase.value:05b}"),
            ("top.dut.sequencer/w:step_r", f"{STEP_BITS}'b{step:0{STEP_BITS}b}"))


def _properties():
    props = []
    # the multiply at full width, by induction over its 16 steps (WncMulStepHarness)
    for step in [None, *range(WORD_BITS)]:
        name = "mul_head" if step is None else f"mul_step{step}"
        what = ("FETCH + MUL_TRANSFER establish the step invariant" if step is None else
                f"MUL_STEP {step}: invariant kept, A/E/M-Q = spec step")
        pre, n = (PREAMBLE, 2 * BIT_TIMES) if step is None else (0, BIT_TIMES)
        props.append(Property(
            name=name, machine="wnc", summary=what,
            build=lambda fault=None, drop=None, step=step: WncMulStepHarness(step, fault=fault,
                                                                             drop=drop),
            depth=pre + n + 1, free=FREE, free_memories=FREE_MEMORIES, long=step not in (None, 0),
            timeout=600, inits=() if step is None else _step_inits(2 + step),
            assumptions=ASSUMPTIONS,
            faults=("carry",) if step == WORD_BITS - 1 else ()))     # the sign step subtracts
    # the divide's tail, for each value of the divide-control flip-flops it reads
    check = phases(form_word(Order.DIV, False)).index(Phase.DIV_CHECK)
    for sa, sd, ovf in [(sa, sd, ovf) for ovf in (0, 1) for sa in (0, 1) for sd in (0, 1)]:
        props.append(Property(
            name=f"div_tail_{sa}{sd}{ovf}", machine="wnc",
            summary=f"DIV_CHECK..EXCHANGE with sa={sa} sd={sd} ovf={ovf}: A, M-Q = spec",
            build=lambda fault=None, drop=None, f=(sa, sd, ovf): WncDivTailHarness(
                *f, fault=fault, drop=drop),
            depth=3 * BIT_TIMES + 1, free=FREE, free_memories=FREE_MEMORIES, timeout=600,
            long=(sa, sd, ovf) != (0, 0, 0), faults=("correction",) if not ovf else (),
            inits=_step_inits(check, Phase.DIV_CHECK) + tuple(
                (f"top.dut.arith.div/w:{n}", f"1'b{v}")
                for n, v in (("sa", sa), ("sd", sd), ("ovf", ovf)))))
    longest = max(FORMS.values())
    props.append(Property(
        name="sequencer", machine="wnc",
        summary="every instruction word: the table's phases, one per word time, back to FETCH",
        build=lambda fault=None, drop=None: SequencerHarness(), depth=longest + 2, checked=1,
        free=("top.dut/w:ended_r",), timeout=900))
    return props


PROPERTIES = {p.name: p for p in _properties()}
