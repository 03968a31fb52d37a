"""The increment generator of the DDA (report 3.3, Figure 26): "storage space for each input
variable in a data memory, an adder/subtractor, and a comparator. An analog input to the A/D
converter is compared to the accumulated value of the increments of that quantity held in storage.
If they are not equal an increment is generated, positive if the input is larger and negative if
the input is smaller than the stored value. The increment is then added to the stored value."

The specification is ``isa.dda.tables.generator_step``. Channel ``c`` is served in word time
``c`` (0-14), beside unit ``c``: its whole word W leaves the whole-word shift memory (15 x 20
bits, shifting only in channel word times), the adder/subtractor adds the increment sent last
cycle (the increment memory's entry 48 + c, ``pending``) and W' goes back; the comparator (a
second serial subtractor) forms A - W', its zero detection ORs the difference's bits and its sign
is the difference's sign bit xor the overflow. The increment (valid at bit 19) is written to entry
48 + c at the word's end. In load cycles W' is the initial whole word w0 and the increment 0.

The check-point flag (D18, ``tables.channel_at_check_point``: W' plus the new increment equals
w0) comes from a third serial subtractor, E = W' - w0, and three flip-flops (E's bit 0; bits 1..t
all zero; all one): at bit 19 E is 0, +1 or -1, to be matched against minus the increment.

The A/D input registers are in ``io.py`` (the interface equipment): they are written while the
machine is held, and everything here advances only while it runs.

Members
-------
first, last, channel, load : In(1)        timing strobes
a_bit : In(1)                             the channel's A/D word, bit t (I/O unit)
pending : In(2)                           the channel's last increment
w0_bit : In(1)                            initial whole word bit (load cycles)
channel_dz : Out(2)                       the channel's new increment (at bit 19)
cp : Out(1)                               the channel's check-point flag (at bit 19)
w_tail : Out(20)                          whole-word memory tail (check port)
peek_en, peek_addr : In; w_peek : Out(20) channel ``peek_addr``'s word (check port)

On a variant (``params``) the words are ``word_bits`` wide and bit 19 is its last bit.
"""

from amaranth import Cat, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import CHANNELS, REPORT, DDAParams
from alpha69.rtl.serial_adder import SerialAdder

from alpha69.rtl.dda.shiftmem import ShiftMemory

__all__ = ["IncrementGenerator"]


class IncrementGenerator(wiring.Component):
    def __init__(self, *, fault: str | None = None, params: DDAParams = REPORT):
        self._fault = fault
        self.params = params
        w = params.word_bits
        super().__init__({
            "first": In(1), "last": In(1), "channel": In(1), "load": In(1), "a_bit": In(1),
            "pending": In(2), "w0_bit": In(1), "channel_dz": Out(2), "cp": Out(1),
            "w_tail": Out(w), "peek_en": In(1), "peek_addr": In(params.inc_addr_bits),
            "w_peek": Out(w)})

    def elaborate(self, platform):
        m = Module()
        m.submodules.whole_words = mem = ShiftMemory(CHANNELS * self.params.word_bits,
                                                     self.params)
        m.submodules.adder = add = SerialAdder(fault=self._fault)
        m.submodules.comparator = cmp = SerialAdder(fault=self._fault)
        m.submodules.check_point = chk = SerialAdder(fault=self._fault)
        pend_nz, pend_neg = self.pending[0], self.pending[1]
        diff_nz_cy = Signal()            # zero detection: OR of A - W' bits 0..18
        m.d.sync += diff_nz_cy.eq(cmp.sum | (diff_nz_cy & ~self.first))
        diff_nz = cmp.sum | (diff_nz_cy & ~self.first)
        diff_neg = cmp.sum ^ cmp.carry_in ^ cmp.carry_out     # sign of the exact difference
        w_new = Signal()                   # W' as written back
        e_bit0 = Signal()
        zeros_cy = Signal()                # E's bits 1..t-1 all 0 / all 1
        ones_cy = Signal()
        e = chk.sum
        m.d.sync += [
            e_bit0.eq(Mux(self.first, e, e_bit0)),
            zeros_cy.eq(Mux(self.first, 1, zeros_cy & ~e)),
            ones_cy.eq(Mux(self.first, 1, ones_cy & e)),
        ]
        zeros, ones = zeros_cy & ~e, ones_cy & e        # bits 1..19, at bit 19
        dz_nz, dz_neg = self.channel_dz[0], self.channel_dz[1]
        m.d.comb += [
            chk.a.eq(w_new), chk.b.eq(self.w0_bit), chk.sub.eq(1), chk.inc.eq(0),
            chk.first.eq(self.first),
            self.cp.eq((~dz_nz & ~e_bit0 & zeros)                 # E = 0, no increment
                       | (dz_nz & ~dz_neg & e_bit0 & ones)        # E = -1, +1 sent
                       | (dz_nz & dz_neg & e_bit0 & zeros)),      # E = +1, -1 sent
            w_new.eq(Mux(self.load, self.w0_bit, add.sum)),
            mem.shift.eq(self.channel),
            # W' = W + pending: the increment is +-1 in bit 0 (subtract 1 = add ~1 + 1)
            add.a.eq(mem.dout), add.b.eq(self.first & pend_nz), add.sub.eq(pend_nz & pend_neg),
            add.inc.eq(0), add.first.eq(self.first),
            mem.din.eq(w_new),
            # comparator: A - W'
            cmp.a.eq(self.a_bit), cmp.b.eq(add.sum), cmp.sub.eq(1), cmp.inc.eq(0),
            cmp.first.eq(self.first),
            self.channel_dz.eq(Mux(self.load, 0, Cat(diff_nz, diff_nz & diff_neg))),
            self.w_tail.eq(mem.tail), mem.peek_addr.eq(self.peek_addr),
            mem.peek_en.eq(self.peek_en),
            self.w_peek.eq(mem.peek),
        ]
        return m
