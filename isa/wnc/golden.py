"""Golden model of the whole-number computer (report Section V.4.3), exact to the word time.

The model steps the machine one word time (16 clocks) at a time through the phases that
``isa.tables.phases()`` lists for each instruction, so that everything the RTL does at a word
boundary is visible here too: the accumulator and M-Q register after every word time (a multiply
cut short by the real-time interrupt leaves the same partial product in both), I/O words written
between word times, and the interrupt at exactly every 40,000 clocks.

Within a word time the model works on whole words; the RTL works bit by bit. The phase semantics
below are the contract between the two (docs/isa.md, docs/wnc-rtl.md):

- FETCH: IR <- ROM[PC], PC+1. An indexed short-form instruction reads the index register (scratchpad
  word 0) now: effective address (or shift count) = (field + X) mod 32.
- ADDRESS (extended form): W <- ROM[PC], PC+1; ROM address = (W + X if indexed) mod 256. A JMP, or
  a JN with the accumulator negative, sets PC to it.
- operand: scratchpad word, or a ROM constant (ROM[a] bits 15..6, ROM[a+1] bits 5..0), or zero
  for the nonexistent scratchpad address 31 reached by indexing.
- MUL_TRANSFER, MUL_STEP: see W7 in docs/interpretations.md. The partial product T lives in the
  accumulator one place early: T = {E, A[15:1]} with E the extension flip-flop.
- DIV_*: see W8. Nonrestoring: R <- 2R - D when the signs of R and D agree (digit 1), else 2R + D.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import Callable, Sequence

from alpha69.isa.wnc import fixed
from alpha69.isa.wnc.tables import (BIT_TIMES, EXTENDED, FIELDS, FRAME_CLOCKS, INDEX_ADDR,
                                    INSTR_BITS, RESTART_PC, ROM_WORDS, SCRATCH_WORDS, WORD_BITS,
                                    Order, Phase, format_instruction, phases)

MASK = fixed.MASK
SIGN = fixed.SIGN
_ADDR = FIELDS["address"]
_ORDER = FIELDS["order"]
_INDEX = FIELDS["index"]
_CONST_LO_BITS = WORD_BITS - INSTR_BITS          # 6: the second word of a ROM constant


def rom_constant(rom: Sequence[int], address: int) -> int:
    """The 16-bit operand a ROM address names: two words, high 10 bits first (W5)."""
    hi = rom[address % ROM_WORDS] & ((1 << INSTR_BITS) - 1)
    lo = rom[(address + 1) % ROM_WORDS] & ((1 << _CONST_LO_BITS) - 1)
    return (hi << _CONST_LO_BITS) | lo


@dataclass(frozen=True)
class TraceRecord:
    """One retired (or interrupted) instruction: what the RTL's retirement port must also show."""
    kind: str                 # "retire", or "interrupt" for an instruction the interrupt abandoned
    clock: int                # clock at which the instruction's fetch began
    clocks: int               # clocks it took (or had taken when abandoned)
    pc: int                   # its address
    word: int                 # its instruction word
    ext: int | None           # its address word (extended form), if read
    a: int                    # accumulator afterwards
    mq: int                   # M-Q register afterwards
    x: int                    # index register (scratchpad word 0) afterwards
    write: tuple[int, int] | None   # scratchpad write (address, word) it made, if any

    def line(self) -> str:
        """One human-readable trace line (what `alpha69 exec --trace` prints)."""
        w = "" if self.write is None else f" M[{self.write[0]}]<-{self.write[1]:04x}"
        tag = "" if self.kind == "retire" else "  <interrupted>"
        return (f"{self.clock:>9} +{self.clocks:<3} {self.pc:03o}  {self.word:04o}  "
                f"{format_instruction(self.word, self.ext):<16} A={self.a:04x} MQ={self.mq:04x} "
                f"X={self.x:04x}{w}{tag}")

    def key(self) -> tuple:
        return (self.kind, self.clock, self.clocks, self.pc, self.word, self.ext, self.a, self.mq,
                self.x, self.write)


@dataclass
class IOSchedule:
    """A/D words to write into the scratchpad: (clock, address, word), applied at the first word
    boundary at or after ``clock`` (between word times, W11)."""
    events: list[tuple[int, int, int]] = field(default_factory=list)

    def __post_init__(self):
        for clock, addr, value in self.events:
            if not (0 <= addr < SCRATCH_WORDS):
                raise ValueError(f"I/O address {addr} is not a scratchpad word (0..30)")
            if not 0 <= value <= MASK:
                raise ValueError(f"I/O word {value} is not a 16-bit word")
        self.events = sorted(self.events, key=lambda e: e[0])
        self._clocks = [e[0] for e in self.events]

    def due(self, start: int, stop: int) -> list[tuple[int, int, int]]:
        """Events with start < clock <= stop, in order."""
        i = bisect.bisect_right(self._clocks, start)
        j = bisect.bisect_right(self._clocks, stop)
        return self.events[i:j]


class Machine:
    """The whole-number computer, stepped one word time at a time.

    ``rom``: up to 256 ten-bit words; ``scratch``: initial scratchpad (31 words, default zeros).
    """

    def __init__(self, rom: Sequence[int], scratch: Sequence[int] | None = None):
        if len(rom) > ROM_WORDS:
            raise ValueError(f"ROM image has {len(rom)} words, the machine has {ROM_WORDS}")
        self.rom = [w & ((1 << INSTR_BITS) - 1) for w in rom] + [0] * (ROM_WORDS - len(rom))
        self.mem = [0] * SCRATCH_WORDS
        if scratch is not None:
            if len(scratch) > SCRATCH_WORDS:
                raise ValueError(f"scratchpad image has {len(scratch)} words, the machine has 31")
            for i, w in enumerate(scratch):
                self.mem[i] = w & MASK
        self.a = 0
        self.mq = 0
        self.pc = RESTART_PC
        self.clock = 0
        # internal flip-flops (not architectural, but part of the exact state)
        self.e = 0            # accumulator extension (17th bit) in multiply and divide
        self._word_hook: Callable[["Machine"], None] | None = None     # run()'s
        self._reset_instruction()

    # --- instruction context --------------------------------------------------------------------

    def _reset_instruction(self):
        self._phases: tuple[Phase, ...] = (Phase.FETCH,)
        self._step = 0            # index of the next phase in self._phases
        self._start = self.clock
        self._pc0 = self.pc
        self._word = 0
        self._ext: int | None = None
        self._ea = 0              # scratchpad address, ROM address or shift count
        self._write: tuple[int, int] | None = None
        self._mul_step = 0
        self._div: dict = {}

    @property
    def x(self) -> int:
        return self.mem[INDEX_ADDR]

    def read(self, addr: int) -> int:
        """A scratchpad word as the outside world (D/A) sees it."""
        return self.mem[addr]

    def io_write(self, addr: int, value: int) -> None:
        """An A/D word written by the I/O unit (call only at a word boundary)."""
        if not 0 <= addr < SCRATCH_WORDS:
            raise ValueError(f"I/O address {addr} is not a scratchpad word (0..30)")
        self.mem[addr] = value & MASK

    def _operand(self) -> int:
        if self._ext is not None:
            return rom_constant(self.rom, self._ea)
        return 0 if self._ea == EXTENDED else self.mem[self._ea]

    # --- one word time --------------------------------------------------------------------------

    def step_word(self) -> TraceRecord | None:
        """Execute one word time; return a trace record if an instruction retired at its end."""
        phase = self._phases[self._step]
        getattr(self, "_p_" + phase.name.lower())()
        self._step += 1
        self.clock += BIT_TIMES
        if self._word_hook is not None:      # the state at the boundary, before anything reads it
            self._word_hook(self)
        if self._step < len(self._phases):
            return None
        # the word written as the retirement port shows it: the accumulator (the same word, but
        # after an upset of the accumulator at this boundary, the flipped one)
        write = None if self._write is None else (self._write[0], self.a)
        rec = TraceRecord("retire", self._start, self.clock - self._start, self._pc0, self._word,
                          self._ext, self.a, self.mq, self.x, write)
        self._reset_instruction()
        return rec

    def interrupt(self) -> TraceRecord | None:
        """The real-time clock: abandon the instruction in progress, restart at PC 0 (W10)."""
        rec = None
        if self._step > 0:
            rec = TraceRecord("interrupt", self._start, self.clock - self._start, self._pc0,
                              self._word, self._ext, self.a, self.mq, self.x, self._write)
        self.pc = RESTART_PC
        self._reset_instruction()
        return rec

    # --- phases ---------------------------------------------------------------------------------

    def _p_fetch(self):
        self._start, self._pc0 = self.clock, self.pc
        word = self.rom[self.pc]
        self._word = word
        self.pc = (self.pc + 1) % ROM_WORDS
        self._phases = phases(word)
        field_ = _ADDR.get(word)
        indexed = bool(_INDEX.get(word))
        if len(self._phases) > 1 and self._phases[1] != Phase.ADDRESS:
            self._ea = (field_ + (self.x if indexed else 0)) % (1 << _ADDR.width)

    def _p_address(self):
        w = self.rom[self.pc]
        self._ext = w
        self.pc = (self.pc + 1) % ROM_WORDS
        indexed = bool(_INDEX.get(self._word))
        self._ea = (w + (self.x if indexed else 0)) % ROM_WORDS
        order = Order(_ORDER.get(self._word))
        if order == Order.JMP or (order == Order.JN and self.a & SIGN):
            self.pc = self._ea

    def _p_load(self):
        self.a = self._operand()

    def _p_store(self):
        if self._ext is None and self._ea != EXTENDED:
            self.mem[self._ea] = self.a
            self._write = (self._ea, self.a)

    def _p_add(self):
        self.a = (self.a + self._operand()) & MASK

    def _p_sub(self):
        self.a = (self.a - self._operand()) & MASK

    def _p_jump(self):
        target = (0 if self._ea == EXTENDED else self.mem[self._ea]) % ROM_WORDS
        order = Order(_ORDER.get(self._word))
        if order == Order.JMP or self.a & SIGN:
            self.pc = target

    def _p_shift_r(self):
        n = min(self._ea, WORD_BITS)
        self.a = (fixed.signed(self.a) >> n) & MASK

    def _p_shift_l(self):
        n = self._ea % WORD_BITS
        self.a = ((self.a << n) | (self.a >> (WORD_BITS - n))) & MASK

    def _p_mul_transfer(self):
        self.mq = self.a
        self.a = 0
        self.e = 0
        self._mul_step = 0

    def _p_mul_step(self):
        # T = {E, A[15:1]}: the partial product, kept one place early (W7)
        t = ((self.a >> 1) | (self.e << (WORD_BITS - 1)))
        t = t - (1 << WORD_BITS) if self.e else t
        m = fixed.signed(self._operand())
        if self.mq & 1:
            # the multiplier's sign bit has weight -2^15: subtract on the last step
            t = t - m if self._mul_step == WORD_BITS - 1 else t + m
        s = t & ((1 << (WORD_BITS + 1)) - 1)       # 17-bit sum
        self.a = s & MASK
        self.e = s >> WORD_BITS
        self.mq = ((s & 1) << (WORD_BITS - 1)) | (self.mq >> 1)
        self._mul_step += 1

    def _p_div_clear(self):
        d = self._operand()
        self.mq = 0
        self._div = {"sd": d >> (WORD_BITS - 1), "sa": self.a >> (WORD_BITS - 1)}

    def _p_div_trial(self):
        dv = self._div
        a, d = fixed.signed(self.a), fixed.signed(self._operand())
        # the serial adder's 16-bit sum (W8): it cannot overflow while the divisor keeps the sign
        # latched in DIV_CLEAR, but an A/D word written into it mid-divide can change that
        t = fixed.signed((a - d if dv["sa"] == dv["sd"] else a + d) & MASK)
        if t == 0:
            dv["ovf"] = dv["sa"] == dv["sd"]
        else:
            dv["ovf"] = int(t < 0) == dv["sa"]

    def _p_div_shift(self):
        dv = self._div
        if dv["ovf"]:
            digit = int(dv["sa"] == dv["sd"])
        else:
            digit = int((self.a >> (WORD_BITS - 1)) == dv["sd"])
            self.e = self.a >> (WORD_BITS - 1)
            self.a = (self.a << 1) & MASK
        self.mq = ((self.mq << 1) | digit) & MASK

    def _p_div_step(self):
        if self._div["ovf"]:
            return
        r2 = self.a - (1 << WORD_BITS) if self.e else self.a      # 2R, 17 bits with E
        d = fixed.signed(self._operand())
        r = r2 - d if self.mq & 1 else r2 + d
        self.a = r & MASK

    def _p_div_check(self):
        dv = self._div
        if dv["ovf"]:
            dv["adj"] = 0 if dv["sa"] == dv["sd"] else -1
            dv["correct"] = False
            return
        r = fixed.signed(self.a)
        sr = self.a >> (WORD_BITS - 1)
        s = 1 if sr == dv["sd"] else -1
        t = (r - s * fixed.signed(self._operand())) & MASK      # the 16-bit serial sum, as above
        dv["correct"] = (r != 0 and sr != dv["sa"]) or t == 0
        dv["adj"] = s if dv["correct"] else 0
        dv["s"] = s

    def _p_div_correct(self):
        dv = self._div
        if dv["correct"]:
            r = fixed.signed(self.a) - dv["s"] * fixed.signed(self._operand())
            self.a = r & MASK

    def _p_div_exchange(self):
        q = (((self.mq << 1) | 1) ^ SIGN) & MASK      # nonrestoring digits -> two's complement
        q = (q + self._div["adj"]) & MASK
        self.a, self.mq = q, self.a

    # --- running ----------------------------------------------------------------------------------

    def run(self, *, clocks: int | None = None, instructions: int | None = None,
            frames: int | None = None, io: IOSchedule | None = None,
            frame_hook: Callable[[int, "Machine"], None] | None = None,
            trace: bool | Callable[[TraceRecord], None] = True,
            word_hook: Callable[["Machine"], None] | None = None) -> list[TraceRecord]:
        """Run until ``clocks`` more clocks, ``instructions`` more retirements or ``frames`` more
        20 ms frames have passed (whichever comes first; at least one must be given).

        ``io`` writes A/D words at word boundaries; ``frame_hook(k, machine)`` is called at the
        start of every frame k (clock 40,000 k, before its first fetch), after the interrupt;
        ``word_hook(machine)`` at every word boundary (the run's first too) as soon as the word
        time ending there has changed the state: before the boundary's trace record, the
        interrupt, the frame hook and the A/D writes (upsets: the RTL's flip after the clock
        edge that ends the word time).
        Returns the trace records (retirements and interrupts) unless ``trace`` is a callback.
        """
        if clocks is None and instructions is None and frames is None:
            raise ValueError("give clocks, instructions or frames")
        stop = float("inf")
        if clocks is not None:
            stop = self.clock + clocks
        if frames is not None:
            stop = min(stop, (self.clock // FRAME_CLOCKS + frames) * FRAME_CLOCKS)
        out: list[TraceRecord] = []
        emit = trace if callable(trace) else (out.append if trace else None)
        self._word_hook = word_hook
        if word_hook is not None:
            word_hook(self)
        try:
            self._run(stop, instructions, io, frame_hook, emit)
        finally:
            self._word_hook = None
        return out

    def _run(self, stop, instructions, io, frame_hook, emit) -> None:
        retired = 0
        last_io = self.clock - 1
        while self.clock < stop:
            if self.clock % FRAME_CLOCKS == 0:
                if self.clock > 0:
                    rec = self.interrupt()
                    if rec is not None and emit:
                        emit(rec)
                if frame_hook is not None:
                    frame_hook(self.clock // FRAME_CLOCKS, self)
            if io is not None:
                for _, addr, value in io.due(last_io, self.clock):
                    self.io_write(addr, value)
                last_io = self.clock
            rec = self.step_word()
            if rec is not None:
                retired += 1
                if emit:
                    emit(rec)
                if instructions is not None and retired >= instructions:
                    break

    def state(self) -> dict:
        """Architectural state, as the RTL's final-state readout gives it."""
        return {"clock": self.clock, "pc": self.pc, "a": self.a, "mq": self.mq,
                "mem": list(self.mem)}


def execute(rom: Sequence[int], scratch: Sequence[int] | None = None, **run_args):
    """Convenience: build a machine, run it, return (machine, trace)."""
    m = Machine(rom, scratch)
    tr = m.run(**run_args)
    return m, tr
