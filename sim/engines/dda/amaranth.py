"""The DDA's bit-serial RTL (``rtl.dda.DDA``, report Section V.3) in Amaranth's own simulator: the
reference for the Verilator build; slow (tens of thousands of clocks per second), for short runs,
internals and VCD.

The test bench is the same procedure as the C++ harness (``harness/dda.cpp``): load the
read-only memories through the load port with the machine held; then at every word boundary read
the check port (the record of the word just ended), write the A/D words that are due (machine held
one clock per word), set ``reload`` for the next cycle, run one word time (20 clocks); at every
cycle end read the 8 D/A words. The simulated clock period is 200 ns (5 MHz), so a VCD shows real
time; ``vcd=`` adds the check port and counters to the traces, and renames Amaranth's ``$n``
names (pyvcd and some viewers reject them).

Flips of the RTL's state (``upsets=`` of the form ``(clock, target, word, bit)``,
``engines/dda/common.py``): the design is elaborated once and the bench inverts the named
register's or memory word's bit (``rtl.state.objects``; a shift register's bit by its position)
between two clock edges, right after the edge that ends the flip's clock; a word time with a
flip is run a clock at a time.

A variant of the machine (``program.params``) elaborates its own RTL (``rtl.dda.DDA(params=)``).
"""

from __future__ import annotations

import time

from amaranth.hdl import Fragment
from amaranth.sim import Simulator

from alpha69.isa.dda.tables import CHANNELS, DA_CHANNELS, decode_increment, signed
from alpha69.rtl.dda import DDA, machine_for
from alpha69.rtl.state import objects
from alpha69.sim.engines.base import Engine, RunResult, unreached
from alpha69.sim.engines.dda.common import (CYCLE_LOADS, check_cycles, load_image,
                                            record_from_fields, rename_dollar_vars, schedule,
                                            split_upsets)

__all__ = ["DDAAmaranthEngine"]


class DDAAmaranthEngine(Engine):
    name = "amaranth"
    machine = "dda"
    rtl = vcd = upsets = frame_progress = True

    def __init__(self, fault: str | None = None, params=None):
        self.fault = fault          # ``params``: ignored, a run is its program's machine

    def run(self, program, *, cycles=None, ad=(), reload=(), records=True,
            vcd=None, upsets=(), progress=None) -> RunResult:
        """``progress``: called with the number of cycles done after every cycle."""
        n = check_cycles(cycles) + CYCLE_LOADS
        p = program.params
        BIT_TIMES, UNITS = p.bit_times, p.units
        inputs, pending = split_upsets(upsets, p)
        upset_at: dict[int, set] = {}
        for c, kind in inputs:
            upset_at.setdefault(c, set()).add(kind)
        image = load_image(program)
        events = schedule(ad, p)
        reload = set(reload)
        dut = DDA(fault=self.fault, params=p)
        top = dut
        if pending:                 # elaborated here, so that the bench holds its very signals
            top = Fragment.get(dut, None)
            state = objects(top, machine_for(p))
        out = {"records": [], "da": [], "state": None}

        def flips_at(ctx, c):       # the flips right after the edge ending clock c
            while pending and pending[0][0] == c:
                _, target, word, bit = pending.pop(0)
                t, obj = state[target]
                cell = obj[word] if t.kind == "mem" else obj
                ctx.set(cell, ctx.get(cell) ^ (1 << bit))

        def record(ctx, cycle):
            ck = dut.check
            return record_from_fields(cycle, *(ctx.get(getattr(ck, f)) for f in (
                "unit", "y", "r", "dz", "y_overflow", "lost", "w", "ch_dz", "load", "checked",
                "cp", "ch_cp")), params=p)

        async def bench(ctx):
            ctx.set(dut.run, 0)
            for sel, addr, data in image:
                ctx.set(dut.load_en, 1)
                ctx.set(dut.load_sel, sel)
                ctx.set(dut.load_addr, addr)
                ctx.set(dut.load_data, data)
                await ctx.tick()
            ctx.set(dut.load_en, 0)
            ctx.set(dut.run, 1)
            flips_at(ctx, -1)
            clock, last_io = 0, -1
            for k in range(n):
                ctx.set(dut.reload, (k + 1) in reload)
                for u in range(UNITS):
                    if records and ctx.get(dut.check.valid):
                        out["records"].append(record(ctx, k - (u == 0)))
                    due = events.due(last_io, clock)
                    if due:
                        ctx.set(dut.run, 0)
                        for _, ch, v in due:
                            ctx.set(dut.ad_write_en, 1)
                            ctx.set(dut.ad_write_addr, ch)
                            ctx.set(dut.ad_write_data, v & p.word_mask)
                            await ctx.tick()
                        ctx.set(dut.ad_write_en, 0)
                        ctx.set(dut.run, 1)
                    last_io = clock
                    if any(clock + i in upset_at for i in range(BIT_TIMES)) or (
                            pending and pending[0][0] < clock + BIT_TIMES):
                        for i in range(BIT_TIMES):
                            kinds = upset_at.get(clock + i, ())
                            for kind in ("y", "r", "inc"):
                                ctx.set(getattr(dut, f"upset_{kind}"), kind in kinds)
                            await ctx.tick()
                            flips_at(ctx, clock + i)
                        for kind in ("y", "r", "inc"):
                            ctx.set(getattr(dut, f"upset_{kind}"), 0)
                    else:
                        await ctx.tick().repeat(BIT_TIMES)
                    clock += BIT_TIMES
                out["da"].append(read_da(ctx))
                if progress is not None:
                    progress(k + 1)
            if records and ctx.get(dut.check.valid):
                out["records"].append(record(ctx, n - 1))
            ctx.set(dut.run, 0)             # the shift registers' words show while held
            peek = {"y": [], "r": [], "w": [], "inc": [], "cp": []}
            for a in range(p.inc_addrs):
                ctx.set(dut.peek_addr, a)
                code = ctx.get(dut.peek_inc)
                peek["inc"].append(decode_increment(code & 3))
                peek["cp"].append(bool(code >> 2 & 1))
                for name, n_words in (("y", UNITS), ("r", UNITS), ("w", CHANNELS)):
                    if a < n_words:
                        peek[name].append(signed(ctx.get(getattr(dut, f"peek_{name}")), p))
            out["state"] = {"clock": clock, "cycle": clock // p.cycle_clocks, **peek,
                            "da": out["da"][-1], "alarm": bool(ctx.get(dut.alarm))}

        def read_da(ctx):
            words = []
            for j in range(DA_CHANNELS):
                ctx.set(dut.da_addr, j)
                words.append(signed(ctx.get(dut.da_data), p))
            return words

        sim = Simulator(top)
        sim.add_clock(1 / p.clock_hz)
        sim.add_testbench(bench)
        t0 = time.perf_counter()
        if vcd:
            ck = dut.check
            traces = [dut.word_count, dut.bit_count, dut.run, dut.reload, dut.alarm, ck.valid,
                      ck.unit, ck.y, ck.r, ck.dz, ck.w, ck.ch_dz, ck.load, ck.checked, ck.cp,
                      ck.ch_cp, dut.da_data]
            with sim.write_vcd(vcd, traces=traces):
                sim.run()
            rename_dollar_vars(vcd)
        else:
            sim.run()
        dt = time.perf_counter() - t0
        clocks = n * p.cycle_clocks
        unreached(pending, clocks)
        return RunResult(out["records"], out["state"], out["da"],
                         clocks / dt if dt > 0 else 0.0, self.name)
