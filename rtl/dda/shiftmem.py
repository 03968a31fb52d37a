"""The DDA's recirculating shift-register memories (report 3.6, Figure 28): "The MOS data memory is
a pair of long shift registers containing all the Y and R registers of the integrators and servos.
The increment generator, whole-word memory is a long shift register storing the whole-word
digital inputs from the A/D converter."

A shift register of ``length`` bits: every clock (every enabled clock, for the whole-word memory,
which shifts only in the word times of the 15 channels) one bit leaves at the head (``dout``) and
one enters at the tail (``din``), least significant bit of each word first. A word that leaves
during its word time re-enters (updated) during the same word time, so after ``length`` shifts
every word is back at the head: unit ``u``'s word passes at clocks ``20u .. 20u + 19`` of every
cycle. The Y and R memories are 48 x 20 = 960 bits, the whole-word memory 15 x 20 = 300.

It is a shift register, not an addressable memory: one ``length``-bit Signal shifted one place
per clock. (A chain of 60-bit registers, each taking the next one's first bit, was tried as
well: under Verilator the whole DDA ran 20-30 % slower that way, 12-13 against 13-17 M clocks
per CPU second measured alternately on a shared machine: every register of the chain costs its
own next-state copy.)
Parallel taps exist only where the checking ports need them: ``tail`` (the word that entered
last) and ``peek`` (word ``peek_addr`` of the register, read by the engines at a cycle boundary
for the final state: word ``k`` is then unit ``k``'s, or channel ``k``'s).

``ShiftView``: the same register seen as the memory of words it holds, for upsets
(``rtl.upset_names``): after ``s`` shifts, bit ``b`` of word ``w`` is at position
``(20 w + b - s) mod length`` of ``bits`` (position 0 the head), since at reset word ``w``'s
bit ``b`` is at ``20 w + b``.

Members
-------
din : In(1); dout : Out(1)   bit entering at the tail / bit leaving at the head
shift : In(1)                shift this clock (tied high for the Y and R memories)
tail : Out(20)               the last 20 bits that entered (the word just written back)
peek_en : In(1); peek_addr : In(6); peek : Out(20)
                             word ``peek_addr`` while ``peek_en`` (check port only), else 0

A variant (``params``): words of ``word_bits`` (20 above), its cycle and its address width.
"""

from dataclasses import dataclass

from amaranth import Array, Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from alpha69.isa.dda.tables import REPORT, DDAParams

__all__ = ["ShiftMemory", "ShiftView"]


@dataclass(frozen=True)
class ShiftView:
    """A shift register (module ``name``, its register ``register``) as ``words`` words: it
    shifts in the first ``shift_words`` word times of every cycle (all 48 for the Y and R
    memories, the 15 channel word times for the whole-word memory), only while running."""
    name: str
    register: str
    words: int
    shift_words: int
    params: DDAParams = REPORT

    @property
    def length(self) -> int:
        return self.words * self.params.word_bits

    def shifts(self, clock: int) -> int:
        """Shifts made by the end of run clock ``clock`` (clocks from reset, 0 the first; -1:
        none yet)."""
        full, rest = divmod(clock + 1, self.params.cycle_clocks)
        per_cycle = self.shift_words * self.params.word_bits
        return full * per_cycle + min(rest, per_cycle)

    def position(self, word: int, bit: int, clock: int) -> int:
        """Where bit ``bit`` of word ``word`` is right after the edge that ends ``clock``."""
        return (self.params.word_bits * word + bit - self.shifts(clock)) % self.length

    def word_bit(self, position: int, clock: int) -> tuple[int, int]:
        """The (word, bit) at ``position`` right after the edge that ends ``clock``."""
        return divmod((position + self.shifts(clock)) % self.length, self.params.word_bits)


class ShiftMemory(wiring.Component):
    def __init__(self, length: int, params: DDAParams = REPORT):
        WORD_BITS = params.word_bits
        if length % WORD_BITS:
            raise ValueError(f"a shift memory holds whole {WORD_BITS}-bit words")
        self.length = length
        self.words = length // WORD_BITS
        self.word_bits = WORD_BITS
        super().__init__({"din": In(1), "dout": Out(1), "shift": In(1, init=1),
                          "tail": Out(WORD_BITS), "peek_en": In(1),
                          "peek_addr": In(range(params.inc_addrs)), "peek": Out(WORD_BITS)})

    def elaborate(self, platform):
        m = Module()
        WORD_BITS = self.word_bits
        bits = Signal(self.length)
        with m.If(self.shift):
            m.d.sync += bits.eq(Cat(bits[1:], self.din))
        words = Array(bits[WORD_BITS * u:][:WORD_BITS] for u in range(self.words))
        m.d.comb += [
            self.dout.eq(bits[0]),
            self.tail.eq(bits[-WORD_BITS:]),
        ]
        with m.If(self.peek_en):
            m.d.comb += self.peek.eq(words[self.peek_addr])
        return m
