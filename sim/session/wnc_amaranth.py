"""The whole-number computer's session on its RTL in Amaranth's simulator (report Section V.4):
slow (tens of thousands of clocks a second), clock-exact, the reference the Verilator session
is checked against. The boundary procedure is the one of ``harness/wnc_session.cpp`` (see
``wnc.py``), run in the session's test bench (``bench.Bench``).
"""

from __future__ import annotations

import copy

from alpha69.isa.wnc.tables import BIT_TIMES, CLOCK_HZ, FRAME_CLOCKS
from alpha69.rtl.state import targets
from alpha69.rtl.wnc import MACHINE as RTL, WNC
from alpha69.sim.session.base import enqueue
from alpha69.sim.session.bench import Bench
from alpha69.sim.session.wnc import RTLWNC, watch_cell

__all__ = ["AmaranthWNC"]


class AmaranthWNC(RTLWNC):
    engine = "amaranth"
    registers = tuple(t.name for t in targets(RTL) if t.kind == "ff")

    def __init__(self, rom, scratch=None, image=None):
        super().__init__(rom, scratch, image)
        self.dut = WNC()
        self.b = Bench(self.dut, RTL, CLOCK_HZ)
        self._clock = self._retired = self._last_end = 0
        self._checked, self._io_done = True, False
        self._queue: list[tuple[int, int, int]] = []
        self._last = None
        self._fetch = 0
        self.b.call(self._load)

    async def _load(self, ctx):
        d = self.dut
        ctx.set(d.run, 0)
        for addr, w in enumerate(self.rom):
            ctx.set(d.rom_load_en, 1)
            ctx.set(d.rom_load_addr, addr)
            ctx.set(d.rom_load_data, w)
            await ctx.tick()
        ctx.set(d.rom_load_en, 0)
        for addr, w in enumerate(self.scratch):
            await self._write_word(ctx, addr, w)

    async def _write_word(self, ctx, addr, value):
        d = self.dut
        ctx.set(d.io_write_en, 1)
        ctx.set(d.io_write_addr, addr)
        ctx.set(d.io_write_data, value)
        await ctx.tick()
        ctx.set(d.io_write_en, 0)

    @property
    def clock(self) -> int:
        return self._clock

    @property
    def steps_done(self) -> int:
        return self._retired

    def _feed(self, clock, addr, value):
        enqueue(self._queue, clock, addr, value)

    def _record(self, ctx, interrupt: bool) -> None:
        r = self.dut.retire
        self._last = {"pc": ctx.get(r.pc), "word": ctx.get(r.word),
                      "ext": ctx.get(r.ext) if ctx.get(r.ext_valid) else None,
                      "clock": self._last_end, "clocks": self._clock - self._last_end,
                      "interrupt": interrupt}

    def _run(self, stop, steps):
        cells = [watch_cell(n) for n in self.watches]

        async def job(ctx):
            d, done = self.dut, 0
            seen = [ctx.get(self.b.cell(*c)) for c in cells]
            ctx.set(d.run, 1)
            while True:
                boundary = self._clock % BIT_TIMES == 0
                if boundary and not self._checked:
                    self._checked = True
                    valid = ctx.get(d.retire.valid)
                    retired = valid and not ctx.get(d.retire.interrupt)
                    self._fetch = None
                    if retired:
                        self._record(ctx, False)
                        self._last_end = self._clock
                        self._retired += 1
                        done += 1
                        self._fetch = ctx.get(d.program_counter)
                    if self._clock % FRAME_CLOCKS == 0:
                        self._last_end, self._fetch = self._clock, 0
                    if retired and steps is not None and done >= steps:
                        return "step", None
                    if self._fetch is not None and self._fetch in self.breaks:
                        return "break", None
                    for name, c, v in zip(self.watches, cells, seen):
                        if ctx.get(self.b.cell(*c)) != v:
                            return "watch", name
                if self._clock >= stop:
                    return "clock", None
                if boundary and not self._io_done:
                    self._io_done = True
                    if ctx.get(d.retire.valid) and ctx.get(d.retire.interrupt):
                        self._record(ctx, True)
                        self._last_end = self._clock
                    if self._queue and self._queue[0][0] <= self._clock:
                        ctx.set(d.run, 0)
                        while self._queue and self._queue[0][0] <= self._clock:
                            _, addr, value = self._queue.pop(0)
                            await self._write_word(ctx, addr, value)
                        ctx.set(d.run, 1)
                if boundary and self._clock + BIT_TIMES <= stop:
                    await ctx.tick().repeat(BIT_TIMES)
                    self._clock += BIT_TIMES
                else:
                    await ctx.tick()
                    self._clock += 1
                if self._clock % BIT_TIMES == 0:
                    self._checked = self._io_done = False
        return self.b.call(job)

    def clone(self) -> "AmaranthWNC":
        new = AmaranthWNC(self.rom, self.scratch, self.image)
        new.b.copy_from(self.b)
        for name in ("_clock", "_retired", "_last_end", "_checked", "_io_done", "_fetch"):
            setattr(new, name, getattr(self, name))
        new._queue, new._last = list(self._queue), copy.copy(self._last)
        new._copy_common(self)
        return new

    def _read_many(self, cells):
        return self.b.read_many(cells)

    def _poke(self, target, value, word=0):
        self.b.poke(target, value, word)

    def _last_and_fetch(self):
        return self._last, self._fetch
