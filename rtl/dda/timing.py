"""Timing and control of the DDA (report 3.6, Figure 28): "two counters (a bit counter and a word
counter) and two decoders. The bit counter and decoder define bit times within a word, while the
word counter and decoder define word times within a computer cycle."

Bit time ``bit`` (0-19) of word time ``word`` (0-47): unit ``word`` is processed, bit ``bit`` of
its serial words passing, least significant first. The decoders publish named strobes; no other
block compares counter values itself.

The load-cycle flag: cycle 0 after reset is the power-up load cycle (3.3, D10); the ``reload``
input is sampled at the cycle boundary (the clock edge ending word 47) and makes the next cycle a
load cycle as well (3.3's periodic reset of every register).

Members
-------
reload : In(1)        make the next cycle a load cycle (sampled at the cycle's last clock)
bit : Out(range(20))  bit time
word : Out(range(48)) word time = the unit being processed
first, last : Out(1)  bit time 0; bit time 19 (the clock edge at its end is the word boundary)
servo : Out(1)        word time of a servo (units 32-47)
channel : Out(1)      word time 0-14: the increment generator serves A/D channel ``word``
cycle_last : Out(1)   the last clock of the cycle (bit 19 of word 47)
load : Out(1)         this cycle is a load cycle

``params`` (``isa.dda.params.DDAParams``): a variant's word time (``word_bits`` bit times) and
units; the report's machine by default.
"""

from amaranth import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import CHANNELS, REPORT, DDAParams

__all__ = ["Timing"]


class Timing(wiring.Component):
    def __init__(self, params: DDAParams = REPORT):
        self.params = params
        super().__init__({
            "reload": In(1), "bit": Out(range(params.bit_times)), "word": Out(range(params.units)),
            "first": Out(1), "last": Out(1), "servo": Out(1), "channel": Out(1),
            "cycle_last": Out(1), "load": Out(1)})

    def elaborate(self, platform):
        m = Module()
        p = self.params
        bits, units = p.bit_times, p.units
        bit = Signal(range(bits))
        word = Signal(range(units))
        load = Signal(init=1)              # reset releases into the power-up load cycle
        last = bit == bits - 1
        cycle_last = last & (word == units - 1)
        m.d.sync += bit.eq(bit + 1)
        with m.If(last):
            m.d.sync += [bit.eq(0), word.eq(word + 1)]
            with m.If(cycle_last):
                m.d.sync += [word.eq(0), load.eq(self.reload)]
        m.d.comb += [
            self.bit.eq(bit), self.word.eq(word), self.first.eq(bit == 0), self.last.eq(last),
            self.servo.eq(word >= p.integrators), self.channel.eq(word < CHANNELS),
            self.cycle_last.eq(cycle_last), self.load.eq(load),
        ]
        return m
