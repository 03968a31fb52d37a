"""The sequencer of the control unit (report 4.3.2: "it decodes the instruction and generates the
proper sequence of timing signals to execute the instruction").

The sequencer steps through the phases (word times) that ``isa.tables.phases()`` lists for each
instruction form. Its next-phase logic is a small read-only table generated at elaboration time
from that function, indexed by (order code, address field = 31, step): so the RTL and the golden
model cannot disagree about the word-time sequence of any instruction. During FETCH the order
comes straight from the program memory output; afterwards from the instruction register.

At a frame boundary (``irq``, from the real-time clock) the phase and step read as FETCH / 0 for
the word time that starts then, whatever the instruction in progress was (W10).

Members
-------
first, last : In(1)   bit-time strobes
irq : In(1)           the word time now starting begins a frame
word : In(10)         the instruction word (program memory output during FETCH, IR after)
phase : Out(Phase)    the phase of the current word time (names shown in waveforms)
step : Out(6)         index of the current phase in the instruction's sequence
final : Out(1)        the current word time is the instruction's last
ended : Out(1)        an instruction retired at the word boundary just passed (bit time 0 only)
abandoned : Out(1)    the interrupt abandons an instruction in progress (bit time 0 only)
"""

from amaranth import Cat, Module, Mux, Signal
from amaranth.lib import data, wiring
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from alpha69.isa.wnc.tables import (BIT_TIMES, EXTENDED, FIELDS, INSTR_BITS, ORDER_FIELD_BITS,
                                    ORDERS, OperandKind, Phase, encode, phases)

from alpha69.rtl.wnc.fields import field, names_rom

__all__ = ["Sequencer", "sequence_table", "STEP_BITS"]

_ALL = [phases(FIELDS["order"].put(code) | FIELDS["address"].put(EXTENDED if ext else 0))
        for code in range(1 << ORDER_FIELD_BITS) for ext in (0, 1)]
STEP_BITS = (max(len(seq) for seq in _ALL) - 1).bit_length()

Entry = data.StructLayout({"next": Phase, "last": 1})


def sequence_table() -> list[dict]:
    """Entry (code, ext, step) -> the phase after ``step`` and whether ``step`` is the last.

    Index = Cat(step, ext, code), so the table has 16 x 2 x 2**STEP_BITS entries.
    """
    table = []
    for seq in _ALL:
        for step in range(1 << STEP_BITS):
            last = step >= len(seq) - 1
            table.append({"next": Phase.FETCH if last else seq[step + 1], "last": int(last)})
    return table


class Sequencer(wiring.Component):
    first: In(1)
    last: In(1)
    irq: In(1)
    word: In(INSTR_BITS)
    phase: Out(Phase)
    step: Out(STEP_BITS)
    final: Out(1)
    ended: Out(1)
    abandoned: Out(1)

    def elaborate(self, platform):
        m = Module()
        m.submodules.table = table = Memory(shape=Entry, depth=len(sequence_table()),
                                            init=sequence_table())
        entry = table.read_port(domain="comb")

        phase_r = Signal(Phase)
        step_r = Signal(STEP_BITS)
        ended_r = Signal()
        # the interrupt turns the word time now starting into a FETCH at step 0
        m.d.comb += [
            self.phase.eq(Mux(self.irq, Phase.FETCH, phase_r)),
            self.step.eq(Mux(self.irq, 0, step_r)),
            entry.addr.eq(Cat(self.step, names_rom(self.word), field(self.word, "order"))),
            self.final.eq(entry.data.last),
            self.ended.eq(ended_r),
            self.abandoned.eq(self.irq & (step_r != 0)),
        ]
        with m.If(self.last):
            m.d.sync += [
                phase_r.eq(entry.data.next),
                step_r.eq(Mux(entry.data.last, 0, self.step + 1)),
                ended_r.eq(entry.data.last),
            ]
        with m.Elif(self.first):
            m.d.sync += ended_r.eq(0)
            with m.If(self.irq):
                m.d.sync += [phase_r.eq(Phase.FETCH), step_r.eq(0)]
        return m


def phase_chart() -> str:
    """Markdown table: every instruction form, its word times and clocks (for docs/wnc-rtl.md)."""

    def run_length(seq):
        out, i = [], 0
        while i < len(seq):
            j = i
            while j < len(seq) and seq[j] == seq[i]:
                j += 1
            # a repeated pair (DIV_SHIFT, DIV_STEP) is shown as one group
            if j - i == 1 and i + 3 < len(seq) and seq[i + 2] == seq[i] and seq[i + 1] == seq[i + 3]:
                k = i
                while k + 1 < len(seq) and seq[k] == seq[i] and seq[k + 1] == seq[i + 1]:
                    k += 2
                out.append(f"{(k - i) // 2} x ({seq[i].name}, {seq[i + 1].name})")
                i = k
                continue
            out.append(seq[i].name if j - i == 1 else f"{j - i} x {seq[i].name}")
            i = j
        return ", ".join(out)

    rows = ["| order | form | word times | clocks | phases |", "|---|---|---|---|---|"]
    for info in ORDERS.values():
        forms = [("short", encode(info.order, 1))]
        if info.operand != OperandKind.COUNT:
            forms.append(("extended", encode(info.order, EXTENDED)))
        for form, word in forms:
            seq = phases(word)
            rows.append(f"| {info.mnemonic} | {form} | {len(seq)} | {len(seq) * BIT_TIMES} | "
                        f"{run_length(seq)} |")
    seq = phases(0)
    rows.append(f"| (codes 0, 11-15) | any | {len(seq)} | {len(seq) * BIT_TIMES} | "
                f"{run_length(seq)} |")
    return "\n".join(rows)
