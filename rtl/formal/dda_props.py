"""Properties of the DDA's arithmetic unit (``rtl/dda/arith.py``, the time-shared "four serial
adder/subtractors, overflow detection logic, and zero detection logic" of Figure 28), proved
against the word-parallel specification ``dda_spec.DdaUnitSpec``.

The harness streams one unit's word time into the block: free words Y, R, q, y0, r0 (bit t at
clock t, least significant first; q's bit t + 1 beside it, the sign repeated at the last bit),
free increment codes (assumed to be codes the increment memory can hold: 00, 01, 11), free
program-word controls (servo, trapezoidal, dx connected) and free load / check-point strobes.
Every register of the block starts free (its carry and zero / compare flip-flops: the word's
first bit must clear them). After the word's last clock the bits it wrote back are Y' and R'
and, at the last bit, the increment and the flags equal the specification's.

``unit``: integrators and servos, rectangular and trapezoidal, load cycles and check-point
hits together; ``integrator`` and ``servo`` split it (smaller problems, the same claim).
"""

from __future__ import annotations

from amaranth import Cat, ClockDomain, Elaboratable, Module, Mux, Signal
from amaranth.asserts import AnyConst
from amaranth.hdl import Assert, Assume, Cover

from alpha69.isa.dda.tables import WORD_BITS
from alpha69.rtl.dda.arith import ArithmeticUnit

from alpha69.rtl.formal.dda_spec import DdaUnitSpec
from alpha69.rtl.formal.runner import Property

__all__ = ["PROPERTIES"]

FREE = ("top.dut*/w:*",)
ASSUMPTIONS = ("codes",)


class DdaUnitHarness(Elaboratable):
    def __init__(self, *, servo=None, fault=None, drop=None, word_bits=WORD_BITS):
        self.servo, self.fault, self.drop, self.w = servo, fault, drop, word_bits
        self.domain = ClockDomain("sync", reset_less=True)

    def elaborate(self, platform):
        m = Module()
        m.domains.sync = self.domain
        m.submodules.dut = dut = ArithmeticUnit(fault=self.fault)
        m.submodules.spec = spec = DdaUnitSpec(self.w)
        w = self.w
        c = m.d.comb
        t = Signal(range(w + 3))
        with m.If(t <= w + 1):
            m.d.sync += t.eq(t + 1)
        words = {n: AnyConst(w) for n in ("y", "r", "q", "y0", "r0")}
        codes = {n: AnyConst(2) for n in ("dx", "dy1", "dy2", "dy3")}
        flags = {n: AnyConst(1) for n in ("servo", "trapezoidal", "dx_en", "load", "check_hit")}
        for name, value in {**words, **codes, **flags}.items():
            c += getattr(spec, name).eq(value)
        if self.drop != "codes":
            for value in codes.values():
                c += Assume(value != 0b10)          # no "negative zero" in the memory
        if self.servo is not None:
            c += Assume(flags["servo"] == int(self.servo))
        # each word leaves a shift register least significant bit first (arithmetic shifts:
        # past the last bit the sign repeats, which is what q's "next bit" shows at bit w-1)
        bit, nxt = {}, {}
        for name, word in words.items():
            sh = Signal(w, name=f"{name}_sh")
            m.d.sync += sh.eq(Mux(t == 0, word.as_signed() >> 1, sh.as_signed() >> 1))
            bit[name] = Mux(t == 0, word[0], sh[0])
            nxt[name] = Mux(t == 0, word[1], sh[1])
        c += [
            dut.first.eq(t == 0), dut.last.eq(t == w - 1),
            dut.y_bit.eq(bit["y"]), dut.r_bit.eq(bit["r"]), dut.q_bit.eq(bit["q"]),
            dut.q_next.eq(nxt["q"]), dut.y0_bit.eq(bit["y0"]), dut.r0_bit.eq(bit["r0"]),
            dut.upset_y.eq(0), dut.upset_r.eq(0), dut.upset_inc.eq(0),
        ]
        for name in ("servo", "trapezoidal", "dx_en", "load", "check_hit"):
            c += getattr(dut, name).eq(flags[name])
        for name in codes:
            c += getattr(dut, name).eq(codes[name])
        y_out, r_out = Signal(w), Signal(w)          # the bits written back, collected
        with m.If(t < w):
            m.d.sync += [y_out.eq(Cat(y_out[1:], dut.y_in)), r_out.eq(Cat(r_out[1:], dut.r_in))]
        # the increment and flags are valid at the last bit: kept for the check after it
        flag_names = ("dz", "y_overflow", "lost", "cp", "checked")
        kept = {n: Signal(len(getattr(dut, n)), name=f"{n}_at_last") for n in flag_names}
        with m.If(t == w - 1):
            m.d.sync += [kept[n].eq(getattr(dut, n)) for n in flag_names]
        with m.If(t == w):
            c += [Assert(y_out == spec.y_out), Assert(r_out == spec.r_out)]
        # one clock later: the solver checks these with the words above already proved
        with m.If(t == w + 1):
            c += [Assert(kept[n] == getattr(spec, n)) for n in flag_names]
            c += Cover(~flags["load"] & (spec.dz != 0) & (spec.y_out != words["y"])
                       & (spec.r_out != words["r"]) if not self.servo else
                       ~flags["load"] & (spec.dz != 0) & (spec.y_out != words["y"]))
        return m


def _property(name, servo, summary, faults=(), word_bits=WORD_BITS, long=False, timeout=120):
    if word_bits != WORD_BITS:
        name, summary = f"{name}_{word_bits}bit", f"{summary}, {word_bits}-bit words"
    return Property(name=name, machine="dda", summary=summary,
                    build=lambda fault=None, drop=None: DdaUnitHarness(
                        servo=servo, fault=fault, drop=drop, word_bits=word_bits),
                    depth=word_bits + 2, checked=2, free=FREE, assumptions=ASSUMPTIONS,
                    faults=faults, long=long, timeout=timeout, solver="boolector")


PROPERTIES = {p.name: p for p in [
    _property("unit", None, f"one unit's {WORD_BITS} clocks: Y', R', dz, flags = spec (any unit)",
              faults=("carry",), long=True, timeout=1200),
    _property("integrator", False, "integrator word time (rectangular, trapezoidal) = spec",
              timeout=600),
    _property("servo", True, "servo word time = spec", timeout=600),
]}
