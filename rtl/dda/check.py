"""The DDA's check port (for checking only, like the whole-number computer's retirement port):
what each word time did, shown on the clock after the word's last bit, and the sticky alarm of
the overflow detection logic (report 3.6; D8).

At the word boundary the record registers take the word's unit number, output increment, flags,
the channel's increment and whether the cycle is a load cycle; the Y and R words come from the
shift memories' tails (the words just written back), the whole word from the whole-word memory's
tail in channel word times (0 otherwise): ``isa.dda.golden.UnitRecord`` field for field.

Members
-------
last, channel, load : In(1); word : In(range(48))
dz, channel_dz : In(2); y_overflow, lost, checked, cp, channel_cp : In(1)   at bit 19
y_tail, r_tail, w_tail : In(20)
check : Out(CheckSignature); alarm : Out(1)

A variant (``params``) has its words' width and units: ``check_signature(params)``.
"""

from amaranth import Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import REPORT, DDAParams

__all__ = ["CheckPort", "CheckSignature", "check_signature"]


def check_signature(p: DDAParams = REPORT) -> wiring.Signature:
    w = p.word_bits
    return wiring.Signature({
        "valid": Out(1), "unit": Out(range(p.units)), "y": Out(w), "r": Out(w),
        "dz": Out(2), "y_overflow": Out(1), "lost": Out(1), "w": Out(w), "ch_dz": Out(2),
        "load": Out(1), "checked": Out(1), "cp": Out(1), "ch_cp": Out(1),
    })


CheckSignature = check_signature()


class CheckPort(wiring.Component):
    def __init__(self, params: DDAParams = REPORT):
        w = params.word_bits
        super().__init__({
            "last": In(1), "channel": In(1), "load": In(1), "word": In(range(params.units)),
            "dz": In(2), "channel_dz": In(2), "y_overflow": In(1), "lost": In(1),
            "checked": In(1), "cp": In(1), "channel_cp": In(1), "y_tail": In(w),
            "r_tail": In(w), "w_tail": In(w), "check": Out(check_signature(params)),
            "alarm": Out(1)})

    def elaborate(self, platform):
        m = Module()
        ck = self.check
        channel_r = Signal()
        alarm = Signal()
        m.d.sync += ck.valid.eq(self.last)
        with m.If(self.last):
            m.d.sync += [ck.unit.eq(self.word), ck.dz.eq(self.dz), ck.lost.eq(self.lost),
                         ck.y_overflow.eq(self.y_overflow), ck.load.eq(self.load),
                         ck.ch_dz.eq(Mux(self.channel, self.channel_dz, 0)),
                         ck.checked.eq(self.checked), ck.cp.eq(self.cp),
                         ck.ch_cp.eq(self.channel & self.channel_cp),
                         channel_r.eq(self.channel),
                         alarm.eq(alarm | self.y_overflow | self.lost)]
        m.d.comb += [ck.y.eq(self.y_tail), ck.r.eq(self.r_tail),
                     ck.w.eq(Mux(channel_r, self.w_tail, 0)), self.alarm.eq(alarm)]
        return m
