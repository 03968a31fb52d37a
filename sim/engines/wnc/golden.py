"""The whole-number computer's golden model (``isa.wnc.golden.Machine``, report Section V.4)
behind the engine API of ``engines/wnc/common.py``: the specification the RTL engines are compared
with.

Upsets (``upsets=[(clock, target, bit)]``): bit ``bit`` of ``target`` inverted at the first word
boundary at or after ``clock``, after the interrupt and before that boundary's A/D writes (the
golden model has a state only at word boundaries; D21 in docs/interpretations.md). ``target`` is a
scratchpad address (0..30), ``"a"`` (the accumulator) or ``"mq"`` (the M-Q register).
"""

from __future__ import annotations

import time

from alpha69.isa.wnc.golden import IOSchedule, Machine
from alpha69.isa.wnc.tables import FRAME_CLOCKS, SCRATCH_WORDS, WORD_BITS
from alpha69.sim.engines.base import Engine, RunResult
from alpha69.sim.engines.wnc.common import busy_frames, busy_from_trace, stop_clock

__all__ = ["GoldenEngine", "check_upsets", "REGISTERS"]

REGISTERS = ("a", "mq")          # the registers an upset can reach (X is scratchpad word 31's)


def check_upsets(upsets) -> list[tuple[int, object, int]]:
    """The upsets sorted by clock, each checked: a clock >= 0, a register or scratchpad word, a
    bit of a 16-bit word."""
    out = []
    for clock, target, bit in upsets:
        if not (isinstance(clock, int) and clock >= 0):
            raise ValueError(f"upset clock {clock!r}: give a clock >= 0")
        if target not in REGISTERS and not (isinstance(target, int)
                                            and 0 <= target < SCRATCH_WORDS):
            raise ValueError(f"upset target {target!r}: a scratchpad word 0..30, 'a' or 'mq'")
        if not 0 <= bit < WORD_BITS:
            raise ValueError(f"upset bit {bit!r}: 0..{WORD_BITS - 1}")
        out.append((clock, target, bit))
    return sorted(out, key=lambda u: u[0])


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
            while pending and pending[0][0] <= mach.clock:
                _, target, bit = pending.pop(0)
                if isinstance(target, int):
                    mach.mem[target] ^= 1 << bit
                else:
                    setattr(mach, target, getattr(mach, target) ^ (1 << bit))

        if watch_pc is not None and not trace:
            trace = watch
        t0 = time.perf_counter()
        tr = machine.run(clocks=clocks, instructions=instructions, frames=frames, io=io,
                         frame_hook=hook, trace=trace, word_hook=flip if pending else None)
        dt = time.perf_counter() - t0
        if pending:
            raise ValueError(f"upset at clock {pending[0][0]} is after the run's end "
                             f"({machine.clock} clocks)")
        if watch_pc is not None and trace is not watch:
            seen = busy_from_trace(tr, watch_pc)
        n = -(-machine.clock // FRAME_CLOCKS)
        return RunResult(tr if isinstance(tr, list) else [], machine.state(), got,
                         machine.clock / dt if dt > 0 else 0.0, self.name,
                         busy_frames([seen.get(k) for k in range(n)], watch_pc, machine.clock))
