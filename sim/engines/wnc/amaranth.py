"""The bit-serial RTL of the whole-number computer (``rtl.wnc.WNC``, report Section V.4) run in
Amaranth's own simulator: the reference for the Verilator build, slow (tens of thousands of clocks
per second), for small cases, internals and VCD.

The test bench is the same procedure as the C++ harness (``sim/engines/harness/wnc.cpp``): load
the program and scratchpad through the load ports with the machine held; then at every word
boundary read the retirement port, the D/A words at a frame end, and apply the A/D words that are
due (machine held one clock per word); then run one word time (16 clocks).

``vcd=`` writes the whole run (``vcd_window`` is not supported here: runs are short) with the phase
and instruction names decoded; any internal signal of the design can be added to ``traces``.
The bench clock is the machine's (500 ns); ``vcd.py`` makes the names readable.

Upsets (``upsets=``, ``engines/wnc/common.py``): the design is elaborated once and the bench
inverts the named register's or memory word's bit (``rtl.state.objects``) between two clock
edges, right after the edge that ends the upset's clock; a word time with an upset is run a clock
at a time.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time

from amaranth.hdl import Fragment
from amaranth.sim import Simulator

from alpha69.files import check_writable
from alpha69.isa.wnc.golden import IOSchedule, TraceRecord
from alpha69.isa.wnc.tables import BIT_TIMES, CLOCK_HZ, FRAME_CLOCKS, SCRATCH_WORDS
from alpha69.rtl.state import objects
from alpha69.rtl.wnc import MACHINE as RTL, WNC
from alpha69.sim.engines.base import Engine, RunResult
from alpha69.sim.engines.vcd import rewrite_vcd
from alpha69.sim.engines.wnc.common import (busy_frames, busy_from_trace, check_image,
                                            check_upsets, stop_clock, unreached)

__all__ = ["AmaranthEngine", "record_of"]


def record_of(get, dut, start: int, clock: int) -> TraceRecord:
    """The trace record on the retirement port (``get`` reads a signal)."""
    r = dut.retire
    a = get(dut.accumulator)
    return TraceRecord(
        "interrupt" if get(r.interrupt) else "retire", start, clock - start, get(r.pc),
        get(r.word), get(r.ext) if get(r.ext_valid) else None, a, get(dut.mq), get(r.x),
        (get(r.write_addr), a) if get(r.write_valid) else None)


class AmaranthEngine(Engine):
    name = "amaranth"
    machine = "wnc"
    rtl = vcd = frame_progress = upsets = True

    def __init__(self, fault: str | None = None):
        self.fault = fault

    def run(self, rom, scratch=None, *, clocks=None, instructions=None, frames=None,
            io: IOSchedule | None = None, readout=None, trace=True, vcd=None,
            vcd_window=None, watch_pc: int | None = None, progress=None,
            upsets=()) -> RunResult:
        """``progress``: called with the number of frames done at every frame boundary (this
        engine takes seconds a frame, so a caller can show it)."""
        keep = trace
        trace = trace or watch_pc is not None       # the busy figures come from the trace
        stop = stop_clock(clocks, frames, instructions)
        rom, scratch = check_image(rom, scratch)
        pending = check_upsets(upsets)
        dut = WNC(fault=self.fault)
        top = dut
        if pending:                 # elaborated here, so that the bench holds its very signals
            top = Fragment.get(dut, None)
            state = objects(top, RTL)
        out = {"trace": [], "frames": [], "state": None, "clock": 0}

        def flips_at(ctx, c):       # the flips right after the edge ending clock c
            while pending and pending[0][0] == c:
                _, target, word, bit = pending.pop(0)
                t, obj = state[target]
                cell = obj[word] if t.kind == "mem" else obj
                ctx.set(cell, ctx.get(cell) ^ (1 << bit))

        async def bench(ctx):
            ctx.set(dut.run, 0)
            for addr, w in enumerate(rom):
                if w:
                    ctx.set(dut.rom_load_en, 1)
                    ctx.set(dut.rom_load_addr, addr)
                    ctx.set(dut.rom_load_data, w)
                    await ctx.tick()
            ctx.set(dut.rom_load_en, 0)
            for addr, w in enumerate(scratch):
                if w:
                    await write_word(ctx, addr, w)
            ctx.set(dut.run, 1)
            flips_at(ctx, -1)
            clock, last_end, last_io, retired = 0, 0, -1, 0
            while True:
                valid = ctx.get(dut.retire.valid)
                abandoned = valid and ctx.get(dut.retire.interrupt)
                if valid and not abandoned:
                    if trace:
                        out["trace"].append(record_of(ctx.get, dut, last_end, clock))
                    last_end = clock
                    retired += 1
                    if instructions is not None and retired >= instructions:
                        break
                if clock >= stop:
                    break
                if abandoned:                  # an interrupt abandoned an instruction
                    if trace:
                        out["trace"].append(record_of(ctx.get, dut, last_end, clock))
                    last_end = clock
                if clock % FRAME_CLOCKS == 0:
                    last_end = clock
                    if progress is not None:
                        progress(clock // FRAME_CLOCKS)
                    if clock > 0 and readout:
                        out["frames"].append([read_word(ctx, a) for a in readout])
                if io is not None:
                    due = io.due(last_io, clock)
                    if due:
                        ctx.set(dut.run, 0)
                        for _, addr, value in due:
                            await write_word(ctx, addr, value)
                        ctx.set(dut.run, 1)
                last_io = clock
                if pending and pending[0][0] < clock + BIT_TIMES:
                    for i in range(BIT_TIMES):
                        await ctx.tick()
                        flips_at(ctx, clock + i)
                else:
                    await ctx.tick().repeat(BIT_TIMES)
                clock += BIT_TIMES
            out["clock"] = clock
            out["state"] = {"clock": clock, "pc": ctx.get(dut.program_counter),
                            "a": ctx.get(dut.accumulator), "mq": ctx.get(dut.mq),
                            "mem": [read_word(ctx, a) for a in range(SCRATCH_WORDS)]}

        def read_word(ctx, addr):
            ctx.set(dut.da_addr, addr)
            return ctx.get(dut.da_data)

        async def write_word(ctx, addr, value):
            ctx.set(dut.io_write_en, 1)
            ctx.set(dut.io_write_addr, addr)
            ctx.set(dut.io_write_data, value)
            await ctx.tick()
            ctx.set(dut.io_write_en, 0)

        sim = Simulator(top)
        sim.add_clock(1 / CLOCK_HZ)                 # the machine's 2 MHz: 500 ns a clock
        sim.add_testbench(bench)
        t0 = time.perf_counter()
        if vcd:
            check_writable(vcd)                     # before the run, not after it
            rawdir = tempfile.mkdtemp(prefix="alpha69-vcd.")
            raw = os.path.join(rawdir, "raw.vcd")
            try:
                with sim.write_vcd(raw, traces=[dut.phase, dut.bit_count, dut.accumulator,
                                                dut.mq, dut.program_counter, dut.retire.valid]):
                    sim.run()
                rewrite_vcd(raw, vcd)
            finally:
                shutil.rmtree(rawdir, ignore_errors=True)
        else:
            sim.run()
        dt = time.perf_counter() - t0
        unreached(pending, out["clock"])
        busy = []
        if watch_pc is not None:
            seen = busy_from_trace(out["trace"], watch_pc)
            n = -(-out["clock"] // FRAME_CLOCKS)
            busy = busy_frames([seen.get(k) for k in range(n)], watch_pc, out["clock"])
        return RunResult(out["trace"] if keep else [], out["state"], out["frames"],
                         out["clock"] / dt if dt > 0 else 0.0, self.name, busy)
