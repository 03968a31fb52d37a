"""Control flip-flops of the nonrestoring divide (report 4.3.3: "Division is accomplished using
the nonrestoring method"; W8 and golden ``_p_div_*``).

The divide runs in the arithmetic unit's one serial adder; this unit keeps what its decisions need
across word times, each set from one-bit serial information:

- ``sa``, ``sd``: dividend and divisor signs, latched in DIV_CLEAR (the divisor's sign is the last
  bit of its serial word, which is why the clear word time exists);
- ``ovf``: the quotient is out of range, from the trial A -/+ D (sign and zero-ness of the sum);
- ``s``: direction of the final correction (subtract when remainder and divisor signs agree),
  taken from the accumulator's top bit at bit time 0 of DIV_CHECK;
- ``correct``: the final remainder needs correcting (nonzero with the wrong sign, or exactly -/+ D);
- two zero detectors (OR of a serial stream: the sum, the accumulator).

The trial and check sums never overflow 16 bits (same signs subtract, different signs add), so
the sum's bit 15 is their sign.
"""

from amaranth import Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import Phase

__all__ = ["DivideControl"]


class DivideControl(wiring.Component):
    phase: In(Phase)
    first: In(1)
    last: In(1)
    op_bit: In(1)
    acc_lsb: In(1)
    acc_msb: In(1)
    sum: In(1)
    same: Out(1)       # dividend and divisor signs agree
    ovf: Out(1)
    s: Out(1)          # correction subtracts the divisor
    correct: Out(1)
    digit: Out(1)      # quotient digit of a DIV_SHIFT word time (valid at bit time 15)
    adj_pos: Out(1)    # quotient adjustment +1 / -1 (DIV_EXCHANGE)
    adj_neg: Out(1)

    def __init__(self, *, fault: str | None = None):
        # fault="correction" (tests only): the final correction misses a remainder of exactly
        # -/+ D (only the wrong-sign case corrects). The formal proof must refute it.
        self._fault = fault
        super().__init__()

    def elaborate(self, platform):
        m = Module()
        # named: the flip-flops an upset reaches are named by the design (rtl/state.py)
        sa, sd, ovf = Signal(name="sa"), Signal(name="sd"), Signal(name="ovf")
        s_r, correct = Signal(name="s_r"), Signal(name="correct")
        nz_sum, nz_acc = Signal(name="nz_sum"), Signal(name="nz_acc")
        nz_sum_now = (nz_sum & ~self.first) | self.sum
        nz_acc_now = (nz_acc & ~self.first) | self.acc_lsb
        check = self.phase == Phase.DIV_CHECK
        m.d.sync += [nz_sum.eq(nz_sum_now), nz_acc.eq(nz_acc_now)]
        m.d.comb += [
            self.same.eq(sa == sd),
            self.ovf.eq(ovf),
            self.s.eq(Mux(check & self.first, self.acc_msb == sd, s_r)),
            self.correct.eq(correct),
            # the accumulator's bit 15 passes at bit time 15 (unless held by the overflow)
            self.digit.eq(Mux(ovf, sa == sd, self.acc_lsb == sd)),
            self.adj_pos.eq(~ovf & correct & s_r),
            self.adj_neg.eq(Mux(ovf, sa != sd, correct & ~s_r)),
        ]
        with m.Switch(self.phase):
            with m.Case(Phase.DIV_CLEAR):
                with m.If(self.last):
                    m.d.sync += [sd.eq(self.op_bit), sa.eq(self.acc_msb)]
            with m.Case(Phase.DIV_TRIAL):
                with m.If(self.last):
                    m.d.sync += ovf.eq(Mux(nz_sum_now, self.sum == sa, sa == sd))
            with m.Case(Phase.DIV_CHECK):
                with m.If(self.first):
                    m.d.sync += s_r.eq(self.s)
                with m.If(self.last):
                    # acc_lsb at bit time 15 is the remainder's sign (the accumulator recirculates)
                    wrong_sign = nz_acc_now & (self.acc_lsb != sa)
                    exact = 0 if self._fault == "correction" else ~nz_sum_now
                    m.d.sync += correct.eq(~ovf & (wrong_sign | exact))
        return m
