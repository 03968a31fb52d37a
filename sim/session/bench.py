"""A machine's RTL in Amaranth's simulator, driven a job at a time (report Section V: either
machine's bit-serial design, as ``rtl.wnc``/``rtl.dda`` build it): the stepping sessions'
Amaranth engine. Amaranth's simulator runs test-bench coroutines and has no call to read a
signal from outside one, so one test bench runs for the session's life and executes the
session's *jobs* (``call(job)``: ``await job(ctx)`` with the bench's context), the simulator
advanced until the job is done; between jobs the machine is held (``run`` low: every register
keeps its value, ``EnableInserter``), so the clock edge the bench waits on while idle changes
nothing.
"""

from __future__ import annotations

from amaranth.hdl import Fragment
from amaranth.sim import Simulator

from alpha69.rtl.state import objects

__all__ = ["Bench"]


class Bench:
    """``dut``: the machine's top component; ``rtl``: its ``alpha69.rtl.Machine``;
    ``clock_hz``: the bench clock. ``state[name]``: the (Target, Amaranth object) of every
    register and memory (``rtl.state.objects``)."""

    def __init__(self, dut, rtl, clock_hz: float):
        self.dut = dut
        top = Fragment.get(dut, None)        # elaborated here: the bench holds its very signals
        self.state = objects(top, rtl)
        self._job = self._result = self._error = None
        self.sim = Simulator(top)
        self.sim.add_clock(1 / clock_hz)
        self.sim.add_testbench(self._bench)

    async def _bench(self, ctx):
        while True:
            job = self._job
            if job is None:
                ctx.set(self.dut.run, 0)            # held between jobs
                await ctx.tick()
                continue
            try:
                self._result = await job(ctx)
            except Exception as exc:               # handed to the caller of call()
                self._error = exc
            self._job = None

    def call(self, job):
        """The result of ``await job(ctx)`` run in the bench."""
        self._job, self._result, self._error = job, None, None
        while self._job is not None:
            self.sim.advance()
        if self._error is not None:
            raise self._error
        return self._result

    def cell(self, target: str, word: int = 0):
        """The Amaranth object of a register, or of a memory's word."""
        t, obj = self.state[target]
        return obj[word] if t.kind == "mem" else obj

    def read_many(self, cells) -> list[int]:
        async def job(ctx):
            return [ctx.get(self.cell(t, w)) for t, w in cells]
        return self.call(job)

    def copy_from(self, other: "Bench") -> None:
        """Every register and memory of ``other``'s design into this one's (one job each)."""
        cells = [(t.name, w) for t, _ in self.state.values() for w in range(t.words)]
        values = other.read_many(cells)

        async def job(ctx):
            for (t, w), v in zip(cells, values):
                ctx.set(self.cell(t, w), v)
        self.call(job)

    def poke(self, target: str, value: int, word: int = 0) -> None:
        t = self.state[target][0]

        async def job(ctx):
            ctx.set(self.cell(target, word), value & ((1 << t.width) - 1))
        self.call(job)
