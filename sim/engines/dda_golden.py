"""The DDA's golden model (``isa.dda.golden.DDA``, report Section V.3) behind the engine API of
``dda_common``: the specification the RTL engines are compared with."""

from __future__ import annotations

import time

from alpha69.isa.dda.golden import DDA
from alpha69.isa.dda.tables import CYCLE_CLOCKS

from .dda_common import CYCLE_LOADS, DDARunResult, check_cycles, schedule

__all__ = ["DDAGoldenEngine"]


class DDAGoldenEngine:
    name = "golden"

    def run(self, program, *, cycles=None, ad=(), reload=(), records=True,
            vcd=None, upsets=()) -> DDARunResult:
        if vcd:
            raise ValueError("the golden model writes no VCD; use the amaranth or verilator "
                             "engine")
        n = check_cycles(cycles) + CYCLE_LOADS
        dda = DDA(program)
        da: list[list[int]] = []
        t0 = time.perf_counter()
        recs = dda.run(n, ad=schedule(ad), reload=set(reload), records=records,
                       on_cycle=lambda d: da.append(list(d.da)), upsets=upsets)
        dt = time.perf_counter() - t0
        return DDARunResult(recs, dda.state(), da, n * CYCLE_CLOCKS / dt if dt > 0 else 0.0,
                            self.name)
