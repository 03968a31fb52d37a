"""The DDA's arithmetic unit (report 3.6, Figure 28): "four serial adder/subtractors, overflow
detection logic, and zero detection logic. This circuitry is time shared by all integrators and
servos."

Bits stream least significant first, one per clock, through four ``SerialAdder`` cells (the one
cell of ``rtl/serial_adder.py``); there is no multi-bit adder here. A ternary increment d times a
word x enters a cell as ``b = x & nonzero(d)``, ``sub = negative(d)`` (x + ~x + 1 = -x). The
specification is ``isa.dda.tables.integrator_step`` / ``servo_step`` (D3, D7, D8):

====================  =================================  ==================================
adder                 integrator                         servo
====================  =================================  ==================================
1                     Y1 = Y + dy1*q                     Y1 = Y + dy1*q
2                     Y' = Y1 + dy2*q                    Y2 = Y1 + dy2*q
3                     T = R + dx*Y (Y before update)     Y' = Y2 + dy3*q
4                     R' = T + c*(q >> 1), trapezoidal   (unused; R recirculates)
====================  =================================  ==================================

c = dx*(dy1 + dy2) is -2..2: |c| = 1 takes q >> 1, whose bit t is q's bit t + 1 (``q_next``,
the sign repeated at bit 19); |c| = 2 takes 2*(q >> 1), q with bit 0 cleared.

Overflow detection at bit 19: V = carry into xor carry out of the sign bit. An R adder that
overflows upwards leaves a negative sum (+1 to dz), downwards a non-negative one (-1); two in the
same direction are one increment lost (``lost``). Zero detection: a flip-flop ORs the servo's Y'
bits; the servo sends the sign of a nonzero Y', gated and signed by dx when dx is connected.

In a load cycle the write-back takes the initial-condition bits instead and dz is 0. A
check-point correction (``check_hit``, D18) writes back y0 for Y; R and dz are the computed ones.
A serial comparator (an xor and a flip-flop) sets ``cp`` when the word written back equals the
initial value: the unit's own check-point flag.

Members
-------
first, last, servo, load : In(1)    strobes of the timing unit
y_bit, r_bit : In(1)                Y and R leaving their shift memories
q_bit, q_next : In(1)               q's bit t and bit t + 1 (scale memory)
y0_bit, r0_bit : In(1)              initial-condition bits (load cycles)
dx, dy1, dy2, dy3 : In(2)           the unit's input increments (negated, gated by enable)
dx_en, trapezoidal : In(1)          from the program word
check_hit : In(1)                   the unit's check-point source is at its check point
upset_y, upset_r, upset_inc : In(1) fault experiments (golden.py "Upsets"): invert the Y / R bit
                                    written back this clock; replace the increment (bit 19)
y_in, r_in : Out(1)                 bits written back into the shift memories
dz : Out(2); y_overflow, lost, cp, checked : Out(1)   valid at bit 19 (``last``)
"""

from amaranth import Cat, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.rtl.serial_adder import SerialAdder

__all__ = ["ArithmeticUnit"]


def _code(nonzero, negative):
    """The two-bit increment code, 0 always 00."""
    return Cat(nonzero, nonzero & negative)


class ArithmeticUnit(wiring.Component):
    first: In(1)
    last: In(1)
    servo: In(1)
    load: In(1)
    y_bit: In(1)
    r_bit: In(1)
    q_bit: In(1)
    q_next: In(1)
    y0_bit: In(1)
    r0_bit: In(1)
    dx: In(2)
    dy1: In(2)
    dy2: In(2)
    dy3: In(2)
    dx_en: In(1)
    trapezoidal: In(1)
    check_hit: In(1)
    upset_y: In(1)
    upset_r: In(1)
    upset_inc: In(1)
    y_in: Out(1)
    r_in: Out(1)
    dz: Out(2)
    y_overflow: Out(1)
    lost: Out(1)
    cp: Out(1)
    checked: Out(1)

    def __init__(self, *, fault: str | None = None):
        self._fault = fault
        super().__init__()

    def elaborate(self, platform):
        m = Module()
        add = [SerialAdder(fault=self._fault) for _ in range(4)]
        for k, cell in enumerate(add, 1):
            m.submodules[f"adder{k}"] = cell
        a1, a2, a3, a4 = add
        dx, dy1, dy2, dy3 = self.dx, self.dy1, self.dy2, self.dy3

        def term(cell, a, x, d):
            """cell <- a + d*x, d a ternary code (bit 0 nonzero, bit 1 negative)."""
            m.d.comb += [cell.a.eq(a), cell.b.eq(x & d[0]), cell.sub.eq(d[0] & d[1]),
                         cell.inc.eq(0), cell.first.eq(self.first)]

        # trapezoidal term c = dx*(dy1 + dy2): |dy1 + dy2| is 1 (one input), 2 (both, same sign)
        one = dy1[0] ^ dy2[0]
        two = dy1[0] & dy2[0] & ~(dy1[1] ^ dy2[1])
        s_neg = (dy1[0] & dy1[1]) | (dy2[0] & dy2[1])
        trap_on = self.trapezoidal & ~self.servo & dx[0] & (one | two)
        half_q = Mux(two, self.q_bit & ~self.first, self.q_next)     # 2*(q >> 1) or q >> 1

        term(a1, self.y_bit, self.q_bit, dy1)
        term(a2, a1.sum, self.q_bit, dy2)
        with m.If(self.servo):
            term(a3, a2.sum, self.q_bit, dy3)
        with m.Else():
            term(a3, self.r_bit, self.y_bit, dx)
        term(a4, a3.sum, half_q, _code(trap_on, s_neg ^ dx[1]))

        # overflow detection (meaningful at bit 19)
        v = [cell.carry_in ^ cell.carry_out for cell in add]
        up3, dn3 = v[2] & a3.sum, v[2] & ~a3.sum
        up4, dn4 = v[3] & a4.sum, v[3] & ~a4.sum
        int_pos = (up3 | up4) & ~dn3 & ~dn4
        int_neg = (dn3 | dn4) & ~up3 & ~up4

        # zero detection of the servo's Y' (bits 0-18 in the flip-flop, bit 19 passing now)
        nonzero_cy = Signal()
        m.d.sync += nonzero_cy.eq(a3.sum | (nonzero_cy & ~self.first))
        nonzero = a3.sum | (nonzero_cy & ~self.first)
        sv_nz = nonzero & (~self.dx_en | dx[0])
        sv_neg = a3.sum ^ (self.dx_en & dx[1])

        y_new = Mux(self.servo, a3.sum, a2.sum)
        r_new = Mux(self.servo, self.r_bit, a4.sum)
        dz = Mux(self.servo, _code(sv_nz, sv_neg), _code(int_pos | int_neg, int_neg))
        initial = self.load | self.check_hit          # write back the initial condition
        y_in = Signal()
        differ_cy = Signal()                           # Y' != y0 in bits 0..t-1
        m.d.sync += differ_cy.eq((y_in ^ self.y0_bit) | (differ_cy & ~self.first))
        dz_out = Mux(self.load, 0, dz)
        m.d.comb += [
            y_in.eq(Mux(initial, self.y0_bit, y_new) ^ self.upset_y),
            self.y_in.eq(y_in),
            self.r_in.eq(Mux(self.load, self.r0_bit, r_new) ^ self.upset_r),
            self.cp.eq(~((y_in ^ self.y0_bit) | (differ_cy & ~self.first))),
            self.checked.eq(self.check_hit & ~self.load),
            # an upset increment: +1 where 0 or -1 was sent, 0 where +1
            self.dz.eq(Mux(self.upset_inc, Mux(dz_out == 0b01, 0b00, 0b01), dz_out)),
            self.y_overflow.eq(~self.load & (v[0] | v[1] | (self.servo & v[2]))),
            self.lost.eq(~self.load & ~self.servo & ((up3 & up4) | (dn3 & dn4))),
        ]
        return m
