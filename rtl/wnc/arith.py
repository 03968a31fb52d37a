"""The arithmetic unit (report 4.3.3): accumulator, M-Q register and ONE serial adder/subtractor.

Every operation is a stream of single bits, least significant first, one per clock: the steering
below chooses, for each phase, which one-bit signals enter the serial adder and which bit enters
each shift register. There is no multi-bit adder here; the only arithmetic is the one-bit cell
``SerialAdder`` and its carry flip-flop (plus the one-bit ``delay`` flip-flop of the left shifts).

Phase by phase (golden ``_p_*`` is the specification; ``t`` is the bit time):

- LOAD A <- op; STORE A recirculates (its bits go to the scratchpad); ADD/SUB A <- A +/- op.
- SHIFT_R: arithmetic shift right on the first n clocks (the sign re-enters), held after;
  SHIFT_L: rotate right on the last 16 - (n mod 16) clocks = rotate left n mod 16.
- MUL_TRANSFER: MQ <- A, A <- 0, E <- 0.
- MUL_STEP: T = {E, A[15:1]}: the adder takes A[1] at t = 0..14 and E at t = 15 while A shifts
  right taking the sum; op is added when MQ[0] is one (subtracted on the last step: the sign bit
  of the multiplier weighs -2^15); E <- bit 16 of the sum; at t = 15 the sum's bit 0 (now A[1])
  enters the M-Q register as it shifts right one place.
- DIV_*: see ``divider.py``; SHIFT doubles A through the one-bit delay (bit 15 -> E) and shifts
  the digit into MQ; STEP A <- A -/+ op by MQ[0]; EXCHANGE A <- ((MQ << 1) | 1) ^ 0x8000 +/- adj
  (the delay again, and the carry preset for +1) while MQ <- A.
"""

from amaranth import Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import WORD_BITS, Phase

from alpha69.rtl.wnc.accumulator import Accumulator
from alpha69.rtl.wnc.divider import DivideControl
from alpha69.rtl.wnc.mq import MQRegister
from alpha69.rtl.serial_adder import SerialAdder

__all__ = ["ArithmeticUnit"]


class ArithmeticUnit(wiring.Component):
    phase: In(Phase)
    first: In(1)
    last: In(1)
    final: In(1)                  # last word time of the instruction (the multiply's sign step)
    op_bit: In(1)
    below_count: In(1)            # bit time < shift count (from the timing counters)
    below_count_mod: In(1)        # bit time < shift count mod 16
    accumulator: Out(WORD_BITS)
    mq: Out(WORD_BITS)
    negative: Out(1)
    lsb: Out(1)                   # the accumulator bit passing now (stored by STORE)
    extension: Out(1)

    def __init__(self, *, fault: str | None = None):
        self._fault = fault
        super().__init__()

    def elaborate(self, platform):
        m = Module()
        m.submodules.acc = acc = Accumulator()
        m.submodules.mq = mq = MQRegister()
        m.submodules.adder = add = SerialAdder(fault=self._fault)
        m.submodules.div = div = DivideControl(fault=self._fault)
        delay = Signal()                       # one-bit delay: a left shift by one place
        op = self.op_bit

        m.d.comb += [
            add.first.eq(self.first),
            div.phase.eq(self.phase), div.first.eq(self.first), div.last.eq(self.last),
            div.op_bit.eq(op), div.acc_lsb.eq(acc.lsb), div.acc_msb.eq(acc.msb),
            div.sum.eq(add.sum),
            self.accumulator.eq(acc.value), self.mq.eq(mq.value), self.negative.eq(acc.msb),
            self.lsb.eq(acc.lsb), self.extension.eq(acc.e),
        ]

        def take(bit):                         # A shifts right, `bit` entering at the top
            m.d.comb += [acc.shift.eq(1), acc.serial_in.eq(bit)]

        def adder(a, b, sub=0, inc=0):
            m.d.comb += [add.a.eq(a), add.b.eq(b), add.sub.eq(sub), add.inc.eq(inc)]

        with m.Switch(self.phase):
            with m.Case(Phase.LOAD):
                take(op)
            with m.Case(Phase.STORE):
                take(acc.lsb)
            with m.Case(Phase.ADD, Phase.SUB):
                adder(acc.lsb, op, sub=self.phase == Phase.SUB)
                take(add.sum)
            with m.Case(Phase.SHIFT_R):
                m.d.comb += [acc.shift.eq(self.below_count), acc.serial_in.eq(acc.msb)]
            with m.Case(Phase.SHIFT_L):
                m.d.comb += [acc.shift.eq(~self.below_count_mod), acc.serial_in.eq(acc.lsb)]
            with m.Case(Phase.MUL_TRANSFER):
                take(0)
                m.d.comb += [mq.shift_right.eq(1), mq.serial_in.eq(acc.lsb),
                             acc.e_load.eq(1), acc.e_in.eq(0)]
            with m.Case(Phase.MUL_STEP):
                mbit = mq.lsb                  # MQ shifts only at the end: steady all word time
                adder(Mux(self.last, acc.e, acc.tap), mbit & op, sub=mbit & self.final)
                take(add.sum)
                m.d.comb += [
                    acc.e_load.eq(self.last), acc.e_in.eq(add.sum ^ add.carry_in ^ add.carry_out),
                    mq.shift_right.eq(self.last), mq.serial_in.eq(acc.tap),
                ]
            with m.Case(Phase.DIV_CLEAR):
                m.d.comb += [mq.shift_right.eq(1), mq.serial_in.eq(0)]
            with m.Case(Phase.DIV_TRIAL):
                adder(acc.lsb, op, sub=div.same)
                take(acc.lsb)
            with m.Case(Phase.DIV_SHIFT):
                with m.If(~div.ovf):
                    take(delay & ~self.first)
                    m.d.sync += delay.eq(acc.lsb)
                    m.d.comb += [acc.e_load.eq(self.last), acc.e_in.eq(acc.lsb)]
                m.d.comb += [mq.shift_left.eq(self.last), mq.serial_in.eq(div.digit)]
            with m.Case(Phase.DIV_STEP):
                with m.If(~div.ovf):
                    adder(acc.lsb, op, sub=mq.lsb)
                    take(add.sum)
            with m.Case(Phase.DIV_CHECK):
                adder(acc.lsb, op, sub=div.s)
                take(acc.lsb)
            with m.Case(Phase.DIV_CORRECT):
                with m.If(div.correct):
                    adder(acc.lsb, op, sub=div.s)
                    take(add.sum)
            with m.Case(Phase.DIV_EXCHANGE):
                # quotient bit t: 1 at t = 0, else MQ bit t-1 (through the delay), bit 15 inverted
                q = Mux(self.first, 1, delay ^ self.last)
                m.d.sync += delay.eq(mq.lsb)
                adder(q, div.adj_neg, inc=div.adj_pos)
                take(add.sum)
                m.d.comb += [mq.shift_right.eq(1), mq.serial_in.eq(acc.lsb)]
        return m
