"""Stepping sessions of the whole-number computer (report Section V.4): what the WNC's sessions
share (its architectural names, the state dict, the ``--inject`` upsets read through the
machine's descriptor) and the golden model's session (``isa.wnc.golden.Machine``, stepped one
word time at a time by the same boundary procedure as the RTL harnesses).

The state (``Session.state()``), the same keys on every engine: ``clock`` (clocks since reset),
``frame`` and ``frame_clock`` (the 20 ms frame and the clock within it), ``retired``
(instructions), ``pc``, ``a``, ``mq``, ``e`` (the extension flip-flop), ``x`` (the index
register, scratchpad word 0), ``mem`` (the 31 scratchpad words), ``phase`` (the sequencer's
phase, ``isa.wnc.tables.Phase`` name), ``fetch_pc`` (the address the next word time fetches
from; None inside an instruction), ``instr_pc`` (the address of the instruction that runs now:
``fetch_pc`` at a fetch, else the one in progress), ``last`` (the last retired or abandoned instruction: ``pc``,
``word``, ``ext``, ``clock``, ``clocks``, ``interrupt``; None before the first). The RTL engines
add ``rtl``: every register of the design by its ``rtl.state`` name.

The boundary procedure at a word boundary, as ``harness/wnc.cpp`` runs it: the retirement
(counted once), breakpoints (before the fetch at an address) and watches (a word changed), the
stop, then the interrupt at a frame boundary and the A/D words due, then the word time.
"""

from __future__ import annotations

import copy
import types

from alpha69.asm.wnc.image import Image
from alpha69.errors import UserError, clip
from alpha69.isa.wnc.golden import Machine
from alpha69.isa.wnc.tables import (BIT_TIMES, CLOCK_HZ, FRAME_CLOCKS, INDEX_ADDR, SCRATCH_WORDS,
                                    Phase)
from alpha69.sim.engines.wnc.common import check_image
from alpha69.sim.engines.wnc.golden import STATE as GOLDEN_STATE, refusal
from alpha69.sim.machines.wnc.upsets import parse_upset
from alpha69.sim.session.base import Session, enqueue

__all__ = ["WNCSession", "GoldenWNC", "RTLWNC", "ARCH", "SCRATCHPAD", "watch_cell"]

# the architectural registers by their session names and RTL targets
ARCH = {"pc": "pc.pc_r", "a": "arith.acc.accumulator", "mq": "arith.mq.mq",
        "e": "arith.acc.extension"}
SCRATCHPAD = "scratchpad.storage"
_GOLDEN = GOLDEN_STATE          # RTL target -> the golden model's attribute


def watch_cell(name: str) -> tuple[str, int]:
    """The (RTL target, word) of a watch name: ``a``, ``mq``, ``e``, ``pc``, ``x`` or
    ``mem:N``."""
    if name in ARCH:
        return ARCH[name], 0
    if name == "x":
        return SCRATCHPAD, INDEX_ADDR
    if name.startswith("mem:"):
        try:
            n = int(name[4:])
        except ValueError:
            n = -1
        if 0 <= n < SCRATCH_WORDS:
            return SCRATCHPAD, n
    raise UserError(f"cannot watch {clip(name)!r}: a, mq, e, pc, x or mem:N (N 0..30)")


class WNCSession(Session):
    """The WNC's sessions: ``rom`` (up to 256 words), ``scratch`` (the scratchpad at power-up),
    ``image`` (an ``asm.wnc.image.Image``: its symbols name the words of ``word:`` and ``mem:``
    upsets)."""
    machine = "wnc"
    word_clocks = BIT_TIMES
    step_name = "instruction"
    cycle_name = "frame"
    cycle_clocks = FRAME_CLOCKS
    frame_clocks = FRAME_CLOCKS
    clock_hz = CLOCK_HZ

    def __init__(self, rom, scratch=None, image: Image | None = None):
        super().__init__()
        self.rom, self.scratch = check_image(rom, scratch)
        self.image = image if image is not None else Image(rom=list(self.rom))
        self._program = types.SimpleNamespace(
            image=self.image, inputs={n: (a, 0.0) for n, a in self.image.inputs.items()})

    def _parse_upset(self, text: str):
        return parse_upset(text, self._program)

    def feed(self, words: dict[int, int], clock: int | None = None) -> None:
        """A/D words (scratchpad address -> 16-bit word), written at the first word boundary
        at or after ``clock`` (default: the next frame boundary, where the program reads its
        frame's inputs)."""
        if clock is None:
            clock = (self.clock // FRAME_CLOCKS + 1) * FRAME_CLOCKS
        for addr, value in words.items():
            if not 0 <= int(addr) < SCRATCH_WORDS:
                raise UserError(f"A/D address {addr}: a scratchpad word 0..30")
            self._feed(int(clock), int(addr), int(value) & 0xFFFF)

    def _feed(self, clock: int, addr: int, value: int) -> None:
        raise NotImplementedError

    def _common(self, pc, a, mq, e, mem, phase, fetch_pc, last, pc0) -> dict:
        c = self.clock
        fetch_pc = None if c % BIT_TIMES else fetch_pc
        return {"machine": "wnc", "engine": self.engine, "clock": c,
                "frame": c // FRAME_CLOCKS, "frame_clock": c % FRAME_CLOCKS,
                "retired": self.steps_done, "pc": pc, "a": a, "mq": mq, "e": e,
                "x": mem[INDEX_ADDR], "mem": list(mem), "phase": Phase(phase).name,
                "fetch_pc": fetch_pc, "instr_pc": pc0 if fetch_pc is None else fetch_pc,
                "last": last}

    def read_word(self, addr: int) -> int:
        """Scratchpad word ``addr`` (one read: cheaper than ``state()``)."""
        raise NotImplementedError


class GoldenWNC(WNCSession):
    """The golden model's session: it has a state at word boundaries only (``clock_granular``
    False: a run to a clock inside a word time is refused, naming the engines that can)."""
    engine = "golden"
    clock_granular = False

    def __init__(self, rom, scratch=None, image=None):
        super().__init__(rom, scratch, image)
        self.m = Machine(self.rom, self.scratch)
        self._checked, self._io_done = True, False
        self._rec = None                 # the record of the word time just run
        self._retired = 0
        self._queue: list[tuple[int, int, int]] = []
        self._last = None
        self._fetch = 0
        self._cells: list[tuple[str, tuple[str, int]]] = []

    @property
    def clock(self) -> int:
        return self.m.clock

    @property
    def steps_done(self) -> int:
        return self._retired

    def _feed(self, clock, addr, value):
        enqueue(self._queue, clock, addr, value)

    def _value(self, cell) -> int:
        target, word = cell
        return self.m.mem[word] if target == SCRATCHPAD else getattr(self.m, _GOLDEN[target])

    def _sync_watches(self):
        self._cells = [(n, watch_cell(n)) for n in self.watches]

    def _run(self, stop, steps):
        m, done = self.m, 0
        seen = [self._value(c) for _, c in self._cells]
        while True:
            if not self._checked:
                self._checked = True
                rec, self._rec = self._rec, None
                self._fetch = None
                if rec is not None:
                    self._last, self._fetch = rec, m.pc
                    self._retired += 1
                    done += 1
                if m.clock % FRAME_CLOCKS == 0:
                    self._fetch = 0
                if rec is not None and steps is not None and done >= steps:
                    return "step", None
                if self._fetch is not None and self._fetch in self.breaks:
                    return "break", None
                for i, (name, cell) in enumerate(self._cells):
                    v = self._value(cell)
                    if v != seen[i]:
                        return "watch", name
            if m.clock >= stop:
                return "clock", None
            if not self._io_done:
                self._io_done = True
                if m.clock % FRAME_CLOCKS == 0 and m.clock > 0:
                    self._last = m.interrupt() or self._last
                while self._queue and self._queue[0][0] <= m.clock:
                    _, addr, value = self._queue.pop(0)
                    m.io_write(addr, value)
            self._rec = m.step_word()
            self._checked = self._io_done = False

    def read_word(self, addr: int) -> int:
        return self.m.mem[addr]

    def clone(self) -> "GoldenWNC":
        return copy.deepcopy(self, {id(self.image): self.image})

    def _refuse_flip(self, form):
        return refusal(form)

    def _flip(self, target, word, bit):
        if target == SCRATCHPAD:
            self.m.mem[word] ^= 1 << bit
        else:
            name = _GOLDEN[target]
            setattr(self.m, name, getattr(self.m, name) ^ (1 << bit))

    def write(self, name: str, value: int) -> None:
        """Set ``pc``, ``a``, ``mq``, ``e``, ``x`` or ``mem:N``."""
        target, word = watch_cell(name)
        width = 1 if name == "e" else 8 if name == "pc" else 16
        value &= (1 << width) - 1
        if target == SCRATCHPAD:
            self.m.mem[word] = value
        else:
            setattr(self.m, _GOLDEN[target], value)

    def state(self) -> dict:
        m = self.m
        # the phase the next word time runs and the instruction's address: the model's own
        # bookkeeping of the instruction in progress (it has no public view of them)
        phase = m._phases[m._step]
        last = None if self._last is None else {
            "pc": self._last.pc, "word": self._last.word, "ext": self._last.ext,
            "clock": self._last.clock, "clocks": self._last.clocks,
            "interrupt": self._last.kind == "interrupt"}
        return self._common(m.pc, m.a, m.mq, m.e, m.mem, phase.value, self._fetch, last,
                            m._pc0)


class RTLWNC(WNCSession):
    """What the RTL engines' sessions share: the state read from the design's registers by
    their ``rtl.state`` names (``_read_many``: the engine's reads of (target, word) cells),
    writes and flips of any of them (``_poke``)."""
    clock_granular = True
    registers: tuple[str, ...] = ()

    def _read_many(self, cells) -> list[int]:
        raise NotImplementedError

    def _poke(self, target: str, value: int, word: int = 0) -> None:
        raise NotImplementedError

    def _last_and_fetch(self):
        """(the last retired or abandoned instruction as a dict or None, the next fetch's
        address or None)."""
        raise NotImplementedError

    def read(self, target: str, word: int = 0) -> int:
        """Any register or memory word of the design by its ``rtl.state`` name."""
        return self._read_many([(target, word)])[0]

    def read_word(self, addr: int) -> int:
        return self.read(SCRATCHPAD, addr)

    def _flip(self, target, word, bit):
        self._poke(target, self.read(target, word) ^ (1 << bit), word)

    def write(self, name: str, value: int, word: int = 0) -> None:
        """Set ``pc``, ``a``, ``mq``, ``e``, ``x``, ``mem:N`` or any ``rtl.state`` target."""
        if name in self.registers or name == SCRATCHPAD:
            self._poke(name, value, word)
            return
        target, word = watch_cell(name)
        self._poke(target, value, word)

    def state(self) -> dict:
        cells = ([(SCRATCHPAD, i) for i in range(SCRATCH_WORDS)]
                 + [(ARCH[k], 0) for k in ("pc", "a", "mq", "e")]
                 + [("sequencer.phase_r", 0), ("pc.pc0", 0)] + [(r, 0) for r in self.registers])
        v = self._read_many(cells)
        n = SCRATCH_WORDS
        mem, (pc, a, mq, e, phase, pc0), regs = v[:n], v[n:n + 6], v[n + 6:]
        last, fetch = self._last_and_fetch()
        out = self._common(pc, a, mq, e, mem, phase, fetch, last, pc0)
        out["rtl"] = dict(zip(self.registers, regs))
        return out
