"""What the whole-number computer's engines share (report Section V.4): the run's limits, the
images it starts from, the busy figures, and the comparison of two runs.

``engine.run(rom, scratch, clocks=..., instructions=..., frames=..., io=..., readout=...)``
returns an :class:`alpha69.sim.engines.base.RunResult` with identical meaning on every engine:
the retirement trace (``records``: ``isa.wnc.golden.TraceRecord``), the final state (as
``Machine.state()``), the D/A words read at each frame end (``da``: clock 40,000 k, k >= 1,
before that boundary's I/O writes) and the simulation speed. Every run starts from reset
(clock 0, PC 0, registers and unloaded scratchpad words zero).

Upsets (``upsets=``, the engines that declare ``upsets``): ``(clock, target, word, bit)``, bit
``bit`` of word ``word`` of ``target`` inverted right after the clock edge that ends clock
``clock``; ``target`` is a register or memory of the RTL by its design name
(``rtl.state.targets``: ``arith.acc.accumulator``, ``scratchpad.storage``; word 0 of a
register); clocks count the run clocks from reset (0 is the first; -1: before the first, on the
loaded images), as the records do. Everything that reads the machine after that edge sees the
flip: the retirement record and the D/A words read at that boundary; the A/D words written there
replace it.
"""

from __future__ import annotations

import math
from typing import Sequence

from alpha69.isa.wnc.tables import FRAME_CLOCKS, ROM_WORDS, SCRATCH_WORDS, decode, is_extended
from alpha69.rtl.state import Target, targets
from alpha69.rtl.wnc import MACHINE as RTL
from alpha69.sim.engines.base import RunResult, check_flips, unreached

__all__ = ["stop_clock", "check_image", "format_program", "first_difference", "busy_frames",
           "busy_from_trace", "check_upsets", "upset_targets", "unreached"]


def upset_targets() -> dict[str, Target]:
    """The registers and memories of the WNC's RTL an upset can flip, by name."""
    return {t.name: t for t in targets(RTL)}


def check_upsets(upsets) -> list[tuple[int, str, int, int]]:
    """The upsets (see the module docstring) checked and sorted by clock (stable)."""
    return check_flips(upset_targets(), upsets)


def busy_frames(values, watch_pc, end_clock: int) -> list:
    """Per-frame ``watch_pc`` results padded to every frame the run entered (none if no PC was
    watched): the same list from every engine."""
    if watch_pc is None:
        return []
    n = -(-int(end_clock) // FRAME_CLOCKS)
    values = list(values)[:n]
    return values + [None] * (n - len(values))


def busy_from_trace(trace, watch_pc) -> dict[int, int]:
    out: dict[int, int] = {}
    for r in trace:
        if r.kind == "retire" and r.pc == watch_pc:
            out.setdefault(r.clock // FRAME_CLOCKS, r.clock % FRAME_CLOCKS)
    return out


def stop_clock(clocks: int | None, frames: int | None, instructions: int | None) -> float:
    """The clock at which a run from reset stops at the latest (the golden ``run()`` rule)."""
    if clocks is None and instructions is None and frames is None:
        raise ValueError("give clocks, instructions or frames")
    stop = math.inf
    if clocks is not None:
        stop = clocks
    if frames is not None:
        stop = min(stop, frames * FRAME_CLOCKS)
    return stop


def check_image(rom: Sequence[int], scratch: Sequence[int] | None) -> tuple[list[int], list[int]]:
    if len(rom) > ROM_WORDS:
        raise ValueError(f"ROM image has {len(rom)} words, the machine has {ROM_WORDS}")
    scratch = list(scratch or [])
    if len(scratch) > SCRATCH_WORDS:
        raise ValueError(f"scratchpad image has {len(scratch)} words, the machine has 31")
    return ([w & 0x3FF for w in rom] + [0] * (ROM_WORDS - len(rom)),
            [w & 0xFFFF for w in scratch] + [0] * (SCRATCH_WORDS - len(scratch)))


def format_program(rom: Sequence[int], length: int | None = None) -> str:
    """A listing of ``rom`` read as straight-line code from address 0 (the address word of an
    extended form on its own line), then the other nonzero words: for failure reports."""
    lines, a, n = [], 0, len(rom) if length is None else length
    while a < n:
        d = decode(rom[a] & 0x3FF)
        if d.order is None:
            lines.append(f"{a:3d}: {rom[a]:03x}    .word 0x{rom[a]:03x}   ; no-op")
            a += 1
            continue
        idx = ",X" if d.index else ""
        if is_extended(rom[a]) and a + 1 < len(rom):
            lines.append(f"{a:3d}: {rom[a]:03x}    {d.info.mnemonic:5s} @{rom[a + 1]}{idx}"
                         f"   ; address word {rom[a + 1]:03x}")
            a += 2
        else:
            lines.append(f"{a:3d}: {rom[a]:03x}    {d.info.mnemonic:5s} {d.address}{idx}")
            a += 1
    rest = [f"{i}:{w:03x}" for i, w in enumerate(rom) if i >= a and w]
    if rest:
        lines.append("data: " + " ".join(rest))
    return "\n".join(lines)


def first_difference(expected: RunResult, got: RunResult) -> str | None:
    """None when the traces, final states and frame readouts agree; else the first difference."""
    for i, (e, g) in enumerate(zip(expected.records, got.records)):
        if e != g:
            return f"trace record {i} differs:\n  {expected.engine}: {e}\n  {got.engine}: {g}"
    if len(expected.records) != len(got.records):
        i = min(len(expected.records), len(got.records))
        extra = (expected.records[i] if i < len(expected.records) else got.records[i])
        return (f"trace lengths differ ({len(expected.records)} vs {len(got.records)}); "
                f"first extra record: {extra}")
    if expected.state != got.state:
        return f"final state differs:\n  {expected.engine}: {expected.state}\n  {got.engine}: " \
               f"{got.state}"
    if expected.da != got.da:
        return f"frame readouts differ:\n  {expected.da}\n  {got.da}"
    return None
