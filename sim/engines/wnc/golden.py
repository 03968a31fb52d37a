"""The whole-number computer's golden model (``isa.wnc.golden.Machine``, report Section V.4)
behind the engine API of ``engines/wnc/common.py``: the specification the RTL engines are compared
with.

Upsets (``upsets=[(clock, target, word, bit)]``, ``engines/wnc/common.py``): the golden model has
a state only at word boundaries, and only the architectural part of it, so it takes an upset
only where the RTL's flip lands on that state: at the end of a word time (clock 16 k - 1, the
flip right after the edge that ends the word time; -1: before the first) and in the accumulator,
the M-Q register, the extension flip-flop, the program counter or a scratchpad word (the index
register is scratchpad word 0). Any other upset is refused, naming the engines that take it
(docs/interpretations.md R3).
"""

from __future__ import annotations

import time

from alpha69.errors import UserError
from alpha69.isa.wnc.golden import IOSchedule, Machine
from alpha69.isa.wnc.tables import BIT_TIMES, FRAME_CLOCKS
from alpha69.sim.engines.base import Engine, RunResult
from alpha69.sim.engines.wnc.common import (busy_frames, busy_from_trace, check_upsets,
                                            stop_clock, unreached)

__all__ = ["GoldenEngine", "STATE", "refusal"]

# the RTL's registers and memory the golden model keeps, and its name for each
STATE = {"arith.acc.accumulator": "a", "arith.mq.mq": "mq", "arith.acc.extension": "e",
         "pc.pc_r": "pc", "scratchpad.storage": "mem"}
_RTL_ENGINES = "--engine verilator or amaranth"


def refusal(upset) -> str | None:
    """Why the golden model cannot take ``upset`` (an engine form), or None."""
    clock, target, _, _ = upset
    if target not in STATE:
        return (f"the golden model has no {target} (it keeps the accumulator, M-Q register, "
                f"extension, program counter and scratchpad): the RTL takes it, {_RTL_ENGINES}")
    if (clock + 1) % BIT_TIMES:
        return (f"clock {clock} is inside a word time, where the golden model has no state (it "
                f"takes the ends of word times, clocks 16 k - 1): the RTL takes it, "
                f"{_RTL_ENGINES}")
    return None


class GoldenEngine(Engine):
    name = "golden"
    machine = "wnc"
    upsets = frame_progress = True

    def run(self, rom, scratch=None, *, clocks=None, instructions=None, frames=None,
            io: IOSchedule | None = None, readout: list[int] | None = None, trace=True,
            watch_pc: int | None = None, upsets=(), progress=None) -> RunResult:
        """``progress``: called with the number of frames done at every frame boundary."""
        stop_clock(clocks, frames, instructions)
        pending = check_upsets(upsets)
        for u in pending:
            why = refusal(u)
            if why:
                raise UserError(f"upset of {u[1]} at clock {u[0]}: {why}")
        machine = Machine(rom, scratch)
        got: list[list[int]] = []
        seen: dict[int, int] = {}

        def hook(k, mach):
            if k >= 1 and readout:
                got.append([mach.read(a) for a in readout])
            if progress is not None:
                progress(k)

        def watch(r):
            if r.kind == "retire" and r.pc == watch_pc:
                seen.setdefault(r.clock // FRAME_CLOCKS, r.clock % FRAME_CLOCKS)

        def flip(mach):
            # the flips after the edge ending clock mach.clock - 1 (the word time just done)
            while pending and pending[0][0] < mach.clock:
                _, target, word, bit = pending.pop(0)
                if STATE[target] == "mem":
                    mach.mem[word] ^= 1 << bit
                else:
                    setattr(mach, STATE[target], getattr(mach, STATE[target]) ^ (1 << bit))

        if watch_pc is not None and not trace:
            trace = watch
        t0 = time.perf_counter()
        tr = machine.run(clocks=clocks, instructions=instructions, frames=frames, io=io,
                         frame_hook=hook, trace=trace, word_hook=flip if pending else None)
        dt = time.perf_counter() - t0
        unreached(pending, machine.clock)
        if watch_pc is not None and trace is not watch:
            seen = busy_from_trace(tr, watch_pc)
        n = -(-machine.clock // FRAME_CLOCKS)
        return RunResult(tr if isinstance(tr, list) else [], machine.state(), got,
                         machine.clock / dt if dt > 0 else 0.0, self.name,
                         busy_frames([seen.get(k) for k in range(n)], watch_pc, machine.clock))
