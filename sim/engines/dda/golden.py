"""The DDA's golden model (``isa.dda.golden.DDA``, report Section V.3) behind the engine API of
``engines/dda/common.py``: the specification the RTL engines are compared with."""

from __future__ import annotations

import time

from alpha69.isa.dda.golden import DDA
from alpha69.isa.dda.tables import CYCLE_CLOCKS

from alpha69.sim.engines.base import Engine, RunResult
from alpha69.sim.engines.dda.common import CYCLE_LOADS, check_cycles, schedule

__all__ = ["DDAGoldenEngine"]


class DDAGoldenEngine(Engine):
    name = "golden"
    machine = "dda"
    upsets = frame_progress = True

    def run(self, program, *, cycles=None, ad=(), reload=(), records=True,
            upsets=(), progress=None) -> RunResult:
        """``progress``: called with the number of cycles done after every cycle."""
        n = check_cycles(cycles) + CYCLE_LOADS
        dda = DDA(program)
        da: list[list[int]] = []

        def cycle(d):
            da.append(list(d.da))
            if progress is not None:
                progress(len(da))
        t0 = time.perf_counter()
        recs = dda.run(n, ad=schedule(ad), reload=set(reload), records=records, on_cycle=cycle,
                       upsets=upsets)
        dt = time.perf_counter() - t0
        return RunResult(recs, dda.state(), da, n * CYCLE_CLOCKS / dt if dt > 0 else 0.0,
                         self.name)
