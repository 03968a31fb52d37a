"""The DDA's session on its RTL in Amaranth's simulator (report Section V.3): slow, clock-exact,
the reference the Verilator session is checked against. The boundary procedure is the one of
``harness/dda_session.cpp`` (see ``dda.py``), run in the session's test bench
(``bench.Bench``).
"""

from __future__ import annotations

from alpha69.isa.dda.tables import CLOCK_HZ, signed
from alpha69.rtl.dda import DDA
from alpha69.sim.engines.dda.common import load_image
from alpha69.sim.session.base import enqueue
from alpha69.sim.session.bench import Bench
from alpha69.sim.session.dda import VARS, RTLDDA, parse_watch, record_dict

__all__ = ["AmaranthDDA"]

_FIELDS = ("y_overflow", "lost", "load", "checked", "cp", "ch_cp")


class AmaranthDDA(RTLDDA):
    engine = "amaranth"

    def __init__(self, program):
        super().__init__(program)
        self.dut = DDA(params=self.params)
        self.b = Bench(self.dut, self.rtl, CLOCK_HZ)
        self._clock = self._units = 0
        self._checked, self._io_done = True, False
        self._queue: list[tuple[int, int, int]] = []
        self._inputs: list[tuple[int, str]] = []
        self._last = None
        self.b.call(self._load)

    async def _load(self, ctx):
        d = self.dut
        ctx.set(d.run, 0)
        for sel, addr, data in load_image(self.program):
            ctx.set(d.load_en, 1)
            ctx.set(d.load_sel, sel)
            ctx.set(d.load_addr, addr)
            ctx.set(d.load_data, data)
            await ctx.tick()
        ctx.set(d.load_en, 0)

    @property
    def clock(self) -> int:
        return self._clock

    @property
    def steps_done(self) -> int:
        return self._units

    def _feed(self, clock, ch, value):
        enqueue(self._queue, clock, ch, value & ((1 << self.params.word_bits) - 1))

    def _input(self, clock, kind):
        self._inputs = sorted(self._inputs + [(clock, kind)])

    def _record(self, ctx) -> dict:
        ck = self.dut.check
        flags = sum(int(ctx.get(getattr(ck, f))) << i for i, f in enumerate(_FIELDS))
        return record_dict(flags, (self._clock - 1) // self.cycle_clocks, ctx.get(ck.unit),
                           ctx.get(ck.y), ctx.get(ck.r), ctx.get(ck.dz), ctx.get(ck.w),
                           ctx.get(ck.ch_dz), self.params)

    def _run(self, stop, steps):
        watches = [(n, parse_watch(n, self.units)) for n in self.watches]
        b, c = self.word_clocks, self.cycle_clocks

        async def job(ctx):
            d, done = self.dut, 0
            cells = [(n, VARS[w[1]](w[2])) for n, w in watches if w[0] == "var"]
            seen = [ctx.get(self.b.cell(*cell)) for _, cell in cells]
            y0 = self._words("y_memory.bits", ctx.get(self.b.cell("y_memory.bits")))
            units = [[n, w[1], w[2], w[3], y0[w[1]]] for n, w in watches if w[0] == "unit"]
            ctx.set(d.run, 1)
            while True:
                boundary = self._clock % b == 0
                if boundary and not self._checked:
                    self._checked = True
                    fired = None
                    if self._clock > 0:
                        self._last = rec = self._record(ctx)
                        self._units += 1
                        done += 1
                        for u in units:
                            name, unit, kind, value, was = u
                            if unit == rec["unit"]:
                                u[4] = y = rec["y"]
                                if fired is None and ((kind == "y" and y != was) or (
                                        kind == "ovf" and rec["y_overflow"]) or (
                                        kind == "cross" and (was < value <= y or
                                                             was > value >= y))):
                                    fired = name
                    if self._clock > 0 and steps is not None and done >= steps:
                        return "step", None
                    if (self._clock % c) // b in self.breaks:
                        return "break", None
                    if fired is None:
                        fired = next((n for (n, cell), v in zip(cells, seen)
                                      if ctx.get(self.b.cell(*cell)) != v), None)
                    if fired is not None:
                        return "watch", fired
                if self._clock >= stop:
                    return "clock", None
                if boundary and not self._io_done:
                    self._io_done = True
                    if self._clock % c == 0:
                        nxt = self._clock // c + 1
                        ctx.set(d.reload, bool(self.reload_every and
                                               nxt % self.reload_every == 0))
                    if self._queue and self._queue[0][0] <= self._clock:
                        ctx.set(d.run, 0)
                        while self._queue and self._queue[0][0] <= self._clock:
                            _, ch, v = self._queue.pop(0)
                            ctx.set(d.ad_write_en, 1)
                            ctx.set(d.ad_write_addr, ch)
                            ctx.set(d.ad_write_data, v)
                            await ctx.tick()
                        ctx.set(d.ad_write_en, 0)
                        ctx.set(d.run, 1)
                self._inputs = [i for i in self._inputs if i[0] >= self._clock]
                busy = any(i[0] < self._clock + b for i in self._inputs)
                if boundary and self._clock + b <= stop and not busy:
                    await ctx.tick().repeat(b)
                    self._clock += b
                else:
                    kinds = {k for t, k in self._inputs if t == self._clock}
                    for kind in ("y", "r", "inc"):
                        ctx.set(getattr(d, f"upset_{kind}"), kind in kinds)
                    await ctx.tick()
                    for kind in ("y", "r", "inc"):
                        ctx.set(getattr(d, f"upset_{kind}"), 0)
                    self._clock += 1
                if self._clock % b == 0:
                    self._checked = self._io_done = False
        return self.b.call(job)

    def clone(self) -> "AmaranthDDA":
        new = AmaranthDDA(self.program)
        new.b.copy_from(self.b)
        for name in ("_clock", "_units", "_checked", "_io_done", "_last", "reload_every"):
            setattr(new, name, getattr(self, name))
        new._queue, new._inputs = list(self._queue), list(self._inputs)
        new._copy_common(self)
        return new

    def _read_many(self, cells):
        return self.b.read_many(cells)

    def _poke(self, target, value, word=0):
        self.b.poke(target, value, word)

    def _last_record(self):
        return self._last

    def read_da(self, j: int) -> int:
        return signed(self.read(f"io.da{j}"), self.params)
