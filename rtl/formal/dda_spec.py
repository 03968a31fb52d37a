"""One DDA unit's word time as word-parallel logic (report 3.1 and 3.6, Figures 25 and 28): the
specification the bit-serial arithmetic unit (``rtl/dda/arith.py``) is proved against.

``isa.dda.tables.integrator_step`` and ``servo_step`` written with whole-word adders: Y' and R'
through the four adders in cascade (each a signed sum two bits wider than the word, so its
overflow is visible), the output increment from the R adders' overflows (integrator) or the
sign of Y' (servo), the Y overflow and lost-increment flags; and what the RTL adds around them
at the write-back: a load cycle writes the initial condition and sends no increment, a
check-point hit writes y0 for Y, and the check-point flag says whether the Y written equals y0
(D18). ``tests/test_formal.py`` checks this model against the table's functions by hypothesis.

Increments are the machine's two-bit codes (``tables.encode_increment``: bit 0 nonzero, bit 1
negative).
"""

from __future__ import annotations

from amaranth import Cat, Elaboratable, Module, Mux, Signal

from alpha69.isa.dda.tables import WORD_BITS

__all__ = ["DdaUnitSpec"]


def _plus(a, code, x):
    """a + d * x for a ternary increment code d: a case split, a + x or a - x (a signed value
    two bits wider than the words; no negation chained before an adder: the solver proves a
    serial a + ~x + 1 against a - x at once, against a + (-x) only slowly)."""
    a, x = a.as_signed(), x.as_signed()
    return Mux(code[0], Mux(code[1], a - x, a + x), a)


class DdaUnitSpec(Elaboratable):
    """Inputs: ``y``, ``r``, ``q``, ``y0``, ``r0`` (words), ``dx``, ``dy1``, ``dy2``, ``dy3``
    (codes), ``servo``, ``trapezoidal``, ``dx_en``, ``load``, ``check_hit``. Outputs: ``y_out``,
    ``r_out``, ``dz`` (code), ``y_overflow``, ``lost``, ``cp``, ``checked``."""

    def __init__(self, word_bits: int = WORD_BITS):
        self.w = w = word_bits
        self.y, self.r, self.q, self.y0, self.r0 = (Signal(w, name=n)
                                                   for n in ("y", "r", "q", "y0", "r0"))
        self.dx, self.dy1, self.dy2, self.dy3 = (Signal(2, name=n)
                                                 for n in ("dx", "dy1", "dy2", "dy3"))
        self.servo, self.trapezoidal, self.dx_en = Signal(), Signal(), Signal()
        self.load, self.check_hit = Signal(), Signal()
        self.y_out, self.r_out = Signal(w), Signal(w)
        self.dz = Signal(2)
        self.y_overflow, self.lost, self.cp, self.checked = Signal(), Signal(), Signal(), Signal()

    def elaborate(self, platform):
        m = Module()
        w = self.w
        lo, hi = -(1 << (w - 1)), (1 << (w - 1)) - 1

        def adder(name, a, code, x):
            """A whole-word a + d*x: the wrapped word, whether it overflowed, and which way."""
            total = Signal(range(2 * lo, 2 * hi + 2), name=name)
            m.d.comb += total.eq(_plus(a, code, x))
            return total[:w], (total > hi) | (total < lo), total > hi, total < lo

        y1, v1, _, _ = adder("y1", self.y, self.dy1, self.q)
        y2, v2, _, _ = adder("y2", y1, self.dy2, self.q)
        # integrator: R + dx*Y (Y before the update), then the trapezoidal term
        # dx*(dy1 + dy2)*(q >> 1): (dy1 + dy2) is -2..2, so the term is 0, +-(q >> 1) or
        # +-2*(q >> 1), its sign dx's xor the sum's
        t, _, up3, dn3 = adder("t", self.r, self.dx, self.y)
        one = self.dy1[0] ^ self.dy2[0]
        two = self.dy1[0] & self.dy2[0] & (self.dy1[1] == self.dy2[1])
        sum_neg = (self.dy1[0] & self.dy1[1]) | (self.dy2[0] & self.dy2[1])
        half_q = Signal(w, name="half_q")
        m.d.comb += half_q.eq(self.q.as_signed() >> 1)
        scaled = Mux(two, half_q << 1, half_q)[:w]
        trap = Cat(self.trapezoidal & self.dx[0] & (one | two), sum_neg ^ self.dx[1])
        r2, _, up4, dn4 = adder("r2", t, trap, scaled)
        k = Signal(range(-2, 3))              # net overflows of adders 3 and 4
        m.d.comb += k.eq(Mux(up3, 1, Mux(dn3, -1, 0)) + Mux(up4, 1, Mux(dn4, -1, 0)))
        int_dz = Mux(k > 0, 0b01, Mux(k < 0, 0b11, 0b00))
        # servo: three dy inputs into Y; the output is Y's sign, gated and signed by dx
        y3, v3, _, _ = adder("y3", y2, self.dy3, self.q)
        sign_nz = y3 != 0
        sign_neg = y3[w - 1]
        gate = ~self.dx_en | self.dx[0]
        sv_dz = Mux(sign_nz & gate, Cat(1, sign_neg ^ (self.dx_en & self.dx[1])), 0)

        y_new = Mux(self.servo, y3, y2)
        r_new = Mux(self.servo, self.r, r2)
        dz = Mux(self.servo, sv_dz, int_dz)
        y_written = Mux(self.load | self.check_hit, self.y0, y_new)
        m.d.comb += [
            self.y_out.eq(y_written),
            self.r_out.eq(Mux(self.load, self.r0, r_new)),
            self.dz.eq(Mux(self.load, 0, dz)),
            self.y_overflow.eq(~self.load & (v1 | v2 | (self.servo & v3))),
            self.lost.eq(~self.load & ~self.servo & (((k == 2) | (k == -2)))),
            self.cp.eq(y_written == self.y0),
            self.checked.eq(self.check_hit & ~self.load),
        ]
        return m
