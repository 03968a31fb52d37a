"""The DDA's golden model (``isa.dda.golden.DDA``, report Section V.3) behind the engine API of
``engines/dda/common.py``: the specification the RTL engines are compared with.

Flips of the RTL's state (``upsets=[(clock, target, word, bit)]``, ``engines/dda/common.py``):
the golden model has a state at word boundaries only, and only the words of the machine (no
counters, carries or check-port registers), so it takes a flip only where the RTL's lands on
that state: at the end of a word time (clock 20 n - 1, the flip right after the edge that ends
the word time; -1: before the first) and in the Y, R or whole-word shift registers, the
increment memory, the A/D words, the D/A registers or the alarm. Any other flip is refused,
naming the engines that take it (docs/interpretations.md R3). The upset inputs (``(clock,
kind)``) it takes at any clock. It runs the machine its program is for (``program.params``).
"""

from __future__ import annotations

import time

from alpha69.errors import UserError
from alpha69.isa.dda.golden import DDA
from alpha69.isa.dda.tables import DA_CHANNELS, REPORT, DDAParams
from alpha69.rtl.dda import machine_for
from alpha69.rtl.upset_names import shift_of
from alpha69.sim.engines.base import Engine, RunResult, unreached
from alpha69.sim.engines.dda.common import CYCLE_LOADS, check_cycles, schedule, split_upsets

__all__ = ["DDAGoldenEngine", "STATE", "refusal"]

# the RTL's registers and memories the golden model keeps: target -> (its part, its index)
STATE = {"y_memory.bits": ("y", None), "r_memory.bits": ("r", None),
         "generator.whole_words.bits": ("w", None), "increments.storage": ("inc", None),
         "io.ad": ("ad", None), "check_port.alarm": ("alarm", 0),
         **{f"io.da{j}": ("da", j) for j in range(DA_CHANNELS)}}
_RTL_ENGINES = "--engine verilator or amaranth"


def refusal(upset, params: DDAParams = REPORT) -> str | None:
    """Why the golden model cannot take the flip ``upset`` (an engine form), or None."""
    clock, target, _, _ = upset
    bits = params.bit_times
    if target not in STATE:
        return (f"the golden model has no {target} (it keeps the Y, R and whole-word memories, "
                f"the increments, the A/D and D/A words and the alarm): the RTL takes it, "
                f"{_RTL_ENGINES}")
    if (clock + 1) % bits:
        return (f"clock {clock} is inside a word time, where the golden model has no state (it "
                f"takes the ends of word times, clocks {bits} k - 1): the RTL takes it, "
                f"{_RTL_ENGINES}")
    return None


def golden_flip(upset, params: DDAParams = REPORT) -> tuple[int, str, int, int]:
    """A flip of the RTL's state as the golden model's ``(clock, part, index, bit)``."""
    clock, target, word, bit = upset
    part, index = STATE[target]
    view = shift_of(machine_for(params), target)
    if view is not None:                    # a shift register's position: its word and bit
        word, bit = view.word_bit(bit, clock)
    return clock, part, word if index is None else index, bit


class DDAGoldenEngine(Engine):
    name = "golden"
    machine = "dda"
    upsets = frame_progress = True

    def __init__(self, params=None):
        """``params``: ignored, a run is its program's machine (``program.params``)."""

    def run(self, program, *, cycles=None, ad=(), reload=(), records=True,
            upsets=(), progress=None) -> RunResult:
        """``progress``: called with the number of cycles done after every cycle."""
        n = check_cycles(cycles) + CYCLE_LOADS
        p = program.params
        inputs, flips = split_upsets(upsets, p)
        for u in flips:
            why = refusal(u, p)
            if why:
                raise UserError(f"upset of {u[1]} at clock {u[0]}: {why}")
        dda = DDA(program)
        da: list[list[int]] = []

        def cycle(d):
            da.append(list(d.da))
            if progress is not None:
                progress(len(da))
        t0 = time.perf_counter()
        recs = dda.run(n, ad=schedule(ad, p), reload=set(reload), records=records,
                       on_cycle=cycle, upsets=inputs, flips=[golden_flip(u, p) for u in flips])
        dt = time.perf_counter() - t0
        clocks = n * p.cycle_clocks
        unreached(dda.pending_flips, clocks)
        return RunResult(recs, dda.state(), da, clocks / dt if dt > 0 else 0.0, self.name)
