"""Properties of the DDA's whole cycle (report 3.6, Figure 28; 3.3, Figure 26), beside the unit's
arithmetic (``dda_props``): the recirculating shift memories stay aligned with the timing
counters, and the increment generator moves each whole word by at most one count per cycle.

``align`` (the whole top, ``rtl/dda/top.py``), an induction over clocks. Read the Y and R shift
memories (960 bits) as memories addressed by the counters: at counter value c = 20 word + bit,
location L is the bit at position (L - c) mod 960 (position 0 the head, ``dout``), so the head
is always location c; the whole-word memory (300 bits, shifting in the 15 channel word times)
likewise with c_w = c in a channel word time and 0 after (``shiftmem.ShiftView``). The step,
from any state with the counters in range (bit < 20, word < 48; assumption ``in_range``: every
register, memory and shift-memory bit otherwise free) and any inputs: after one clock the
counters are in range, c advanced by one (mod 960) exactly when ``run`` was high, and every
location L holds what it held, except location c of a running clock, which holds the bit
written back (``din``). Reset starts the counters at 0 (in range), so by induction, at every
clock of every cycle, unit u's bit b leaves the head at word time u, bit time b, and the bit
written back then is the one read there the next cycle: any initial contents, any program,
any upsets, any holds of ``run``.

``generator`` (the block ``rtl/dda/generator.py``): one channel word time from any state of
its registers and its whole-word memory: the whole word leaving the memory (W, read at the
first bit through the check port's ``w_peek`` of word 0, the head) and the word written back
(W', ``w_tail`` after the 20 bits) satisfy W' = W + the pending increment (wrapped) outside
load cycles, W' = w0 in them; so (W' - W) mod 2^20 is 0, +1 or -1. The increment and the
check-point flag are ``tables.generator_step`` / ``channel_at_check_point``'s. With ``align``
(each channel's word passes the adder once per cycle, in its word time, and is held
otherwise) a whole word moves by at most one count per cycle.
"""

from __future__ import annotations

from amaranth import Cat, ClockDomain, Const, Elaboratable, Module, Mux, Signal
from amaranth.asserts import AnyConst, AnySeq
from amaranth.hdl import Assert, Assume, Cover, Fragment
from amaranth.lib.wiring import Flow

from alpha69.isa.dda.tables import CHANNELS, REPORT
from alpha69.rtl.dda.generator import IncrementGenerator
from alpha69.rtl.dda.top import DDA

from alpha69.rtl.formal.runner import Property

__all__ = ["PROPERTIES"]

FREE = ("top.dut*/w:*",)
ALIGN_MEMORIES = ("top.dut.increments", "top.dut.roms", "top.dut.io")


def _sync_signals(fragment):
    """The registers a fragment's sync statements assign, by name (the shift memories' ``bits``
    are local to their ``elaborate``: a harness reaches them through the elaborated tree)."""
    return {s.name: s for st in fragment.statements.get("sync", []) for s in st._lhs_signals()}


def _subfragment(fragment, path):
    for name in path:
        fragment = next(f for f, n, *_ in fragment.subfragments if n == name)
    return fragment


def _component(fragment):
    return next(o for o in fragment.origins if hasattr(o, "signature"))


class DdaAlignHarness(Elaboratable):
    def __init__(self, *, fault=None, drop=None):
        self.fault, self.drop = fault, drop
        self.domain = ClockDomain("sync", reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        p = REPORT
        dut = DDA(fault=self.fault)
        tree = Fragment.get(dut, platform)
        m.submodules.dut = tree
        c = m.d.comb
        for name, member in dut.signature.members.items():      # every input free, every clock
            if member.is_port and member.flow == Flow.In:
                c += getattr(dut, name).eq(AnySeq(member.shape))
        cyc = Signal(2)
        with m.If(cyc < 2):
            m.d.sync += cyc.eq(cyc + 1)
        cycle = p.units * p.word_bits
        bit, word, run = dut.bit_count, dut.word_count, dut.run
        count = Signal(range(64 * 32))
        c += count.eq(word * p.word_bits + bit)
        in_range = (bit < p.word_bits) & (word < p.units)
        if self.drop != "in_range":
            with m.If(cyc == 0):
                c += Assume(in_range)
        next_count = Signal.like(count)
        m.d.sync += next_count.eq(Mux(run, Mux(count == cycle - 1, 0, count + 1), count))
        channel_count = Signal.like(count)
        c += channel_count.eq(Mux(word < CHANNELS, count, 0))
        memories = [("y", ("y_memory",), count, cycle, run),
                    ("r", ("r_memory",), count, cycle, run),
                    ("w", ("generator", "whole_words"), channel_count, CHANNELS * p.word_bits,
                     run & (word < CHANNELS))]
        with m.If(cyc == 1):
            c += [Assert(in_range), Assert(count == next_count)]
        for name, path, addr, length, shifting in memories:
            frag = _subfragment(tree, path)
            bits, din = _sync_signals(frag)["bits"], _component(frag).din
            loc = AnyConst(range(length))
            c += Assume(loc < length)
            pos = Signal(range(length), name=f"{name}_position")    # where location loc is
            c += pos.eq(Mux(loc >= addr, loc - addr, loc + length - addr))
            here = bits.bit_select(pos, 1)
            expect = Signal(name=f"{name}_expected")
            written = shifting & (addr == loc)
            m.d.sync += expect.eq(Mux(written, din, here))
            # non-vacuity: the location rewritten with a new bit as the cycle wraps
            wrap = Signal(name=f"{name}_wrapped")
            m.d.sync += wrap.eq(written & (addr == length - 1) & (din != here))
            with m.If(cyc == 1):
                c += [Assert(here == expect), Cover(wrap)]
        return m


class DdaGeneratorHarness(Elaboratable):
    def __init__(self, *, fault=None, drop=None):
        self.fault, self.drop = fault, drop
        self.domain = ClockDomain("sync", reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        w = REPORT.word_bits
        m.submodules.dut = dut = IncrementGenerator(fault=self.fault)
        c = m.d.comb
        t = Signal(range(w + 2))
        with m.If(t <= w):
            m.d.sync += t.eq(t + 1)
        a, w0 = AnyConst(w), AnyConst(w)
        pending, load = AnyConst(2), AnyConst(1)
        a_sh, w0_sh = Signal(w), Signal(w)
        m.d.sync += [a_sh.eq(Mux(t == 0, a >> 1, a_sh >> 1)),
                     w0_sh.eq(Mux(t == 0, w0 >> 1, w0_sh >> 1))]
        c += [dut.first.eq(t == 0), dut.last.eq(t == w - 1), dut.channel.eq(1),
              dut.load.eq(load), dut.pending.eq(pending),
              dut.a_bit.eq(Mux(t == 0, a[0], a_sh[0])), dut.w0_bit.eq(Mux(t == 0, w0[0], w0_sh[0])),
              dut.peek_en.eq(t == 0), dut.peek_addr.eq(0)]
        old = Signal(w)                       # W: the word at the head as its word time starts
        with m.If(t == 0):
            m.d.sync += old.eq(dut.w_peek)
        step = Mux(pending[0], Mux(pending[1], Const(-1, w), Const(1, w)), Const(0, w))
        w_new = Signal(w)
        c += w_new.eq(Mux(load, w0, old + step))
        d = Signal(w + 1)                      # A - W', exact
        c += d.eq(a.as_signed() - w_new.as_signed())
        dz = Signal(2)
        c += dz.eq(Mux(load | (d == 0), 0, Cat(Const(1, 1), d[w])))
        dz_value = Mux(dz[0], Mux(dz[1], Const(-1, w), Const(1, w)), Const(0, w))
        cp = Signal()
        c += cp.eq(((w_new + dz_value)[:w]) == w0)
        moved = Signal(w)
        c += moved.eq(dut.w_tail - old)
        with m.If(t == w - 1):
            c += [Assert(dut.channel_dz == dz), Assert(dut.cp == cp)]
        with m.If(t == w):
            c += [Assert(dut.w_tail == w_new),
                  Assert(load | (moved == 0) | (moved == 1) | (moved == (1 << w) - 1)),
                  Cover(~load & (moved == (1 << w) - 1) & (a != w_new)),
                  Cover(~load & (moved == 1) & (a == w_new))]
        return m


PROPERTIES = {p.name: p for p in [
    Property(name="align", machine="dda",
             summary="Y, R, whole-word shift memories = memories at the counters' address "
                     "(induction step)",
             build=lambda fault=None, drop=None: DdaAlignHarness(fault=fault, drop=drop),
             depth=2, checked=2, free=FREE, free_memories=ALIGN_MEMORIES,
             assumptions=("in_range",), timeout=600, solver="boolector"),
    Property(name="generator", machine="dda",
             summary="generator word time: W' = W + pending (one count at most), dz, cp",
             build=lambda fault=None, drop=None: DdaGeneratorHarness(fault=fault, drop=drop),
             depth=REPORT.word_bits + 1, checked=2, free=FREE, faults=("carry",),
             timeout=600, solver="boolector"),
]}
