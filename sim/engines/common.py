"""The whole-number computer's engines behind one API (report Section V.4), and ``get_engine`` for
both machines (the DDA's engines are ``dda_*.py`` beside this file):

- ``golden``: the word-time golden model ``isa.golden.Machine`` (the specification);
- ``amaranth``: the bit-serial RTL (``rtl.wnc.WNC``) in Amaranth's own simulator (slow, small
  cases, internals and VCD);
- ``verilator``: the same RTL exported to Verilog and compiled with Verilator (fast).

``get_engine(name).run(rom, scratch, clocks=..., instructions=..., frames=..., io=..., readout=...)``
returns a :class:`RunResult` with identical meaning for all three: the retirement trace
(``isa.golden.TraceRecord``), the final state (as ``Machine.state()``), the D/A words read at each
frame end (clock 40,000 k, k >= 1, before that boundary's I/O writes) and the simulation speed.
Every run starts from reset (clock 0, PC 0, registers and unloaded scratchpad words zero).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Sequence

from alpha69.isa.golden import IOSchedule, Machine, TraceRecord
from alpha69.isa.tables import FRAME_CLOCKS, ROM_WORDS, SCRATCH_WORDS

__all__ = ["RunResult", "get_engine", "ENGINES", "GoldenEngine", "stop_clock", "check_image",
           "format_program", "first_difference", "busy_frames", "busy_from_trace"]

ENGINES = ("golden", "amaranth", "verilator", "gates")


@dataclass
class RunResult:
    trace: list[TraceRecord]
    state: dict
    frames: list[list[int]] = field(default_factory=list)
    clocks_per_second: float = 0.0
    engine: str = ""
    busy: list = field(default_factory=list)   # per frame: clock (from its start) at which
    #                                            the watched PC first retired, or None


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


class GoldenEngine:
    name = "golden"

    def run(self, rom, scratch=None, *, clocks=None, instructions=None, frames=None,
            io: IOSchedule | None = None, readout: list[int] | None = None, trace=True,
            vcd: str | None = None, vcd_window=None, watch_pc: int | None = None) -> RunResult:
        stop_clock(clocks, frames, instructions)
        machine = Machine(rom, scratch)
        got: list[list[int]] = []
        seen: dict[int, int] = {}

        def hook(k, mach):
            if k >= 1 and readout:
                got.append([mach.read(a) for a in readout])

        def watch(r):
            if r.kind == "retire" and r.pc == watch_pc:
                seen.setdefault(r.clock // FRAME_CLOCKS, r.clock % FRAME_CLOCKS)

        if watch_pc is not None and not trace:
            trace = watch
        t0 = time.perf_counter()
        tr = machine.run(clocks=clocks, instructions=instructions, frames=frames, io=io,
                         frame_hook=hook, trace=trace)
        dt = time.perf_counter() - t0
        if watch_pc is not None and trace is not watch:
            seen = busy_from_trace(tr, watch_pc)
        n = -(-machine.clock // FRAME_CLOCKS)
        return RunResult(tr, machine.state(), got, machine.clock / dt if dt > 0 else 0.0,
                         self.name, busy_frames([seen.get(k) for k in range(n)], watch_pc,
                                                machine.clock))


# (machine, engine) -> (module in this package, class)
_ENGINE_CLASSES = {
    ("wnc", "golden"): ("common", "GoldenEngine"),
    ("wnc", "amaranth"): ("wnc_amaranth", "AmaranthEngine"),
    ("wnc", "verilator"): ("wnc_verilator", "VerilatorEngine"),
    ("wnc", "gates"): ("gates", "GatesEngine"),
    ("dda", "golden"): ("dda_golden", "DDAGoldenEngine"),
    ("dda", "amaranth"): ("dda_amaranth", "DDAAmaranthEngine"),
    ("dda", "verilator"): ("dda_verilator", "DDAVerilatorEngine"),
    ("dda", "gates"): ("gates", "DDAGatesEngine"),
}


def get_engine(name: str, machine: str = "wnc", **options):
    """The engine ``name`` (``golden``, ``amaranth``, ``verilator`` or ``gates``: the gate
    netlist) of ``machine`` (``wnc`` or ``dda``). Options for the RTL engines: ``fault=`` (tests
    only); ``trace_build=True`` for a Verilator build that can write VCD."""
    if name not in ENGINES:
        raise ValueError(f"unknown engine {name!r}; choose one of {', '.join(ENGINES)}")
    if machine not in ("wnc", "dda"):
        raise ValueError(f"unknown machine {machine!r}; choose wnc or dda")
    import importlib
    module, cls = _ENGINE_CLASSES[machine, name]
    engine = getattr(importlib.import_module(f"{__package__}.{module}"), cls)
    return engine() if name == "golden" else engine(**options)


def format_program(rom: Sequence[int], length: int | None = None) -> str:
    """A listing of ``rom`` read as straight-line code from address 0 (the address word of an
    extended form on its own line), then the other nonzero words: for failure reports."""
    from alpha69.isa.tables import decode, is_extended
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
    for i, (e, g) in enumerate(zip(expected.trace, got.trace)):
        if e != g:
            return f"trace record {i} differs:\n  {expected.engine}: {e}\n  {got.engine}: {g}"
    if len(expected.trace) != len(got.trace):
        i = min(len(expected.trace), len(got.trace))
        extra = (expected.trace + got.trace)[i] if i < len(expected.trace) else got.trace[i]
        return (f"trace lengths differ ({len(expected.trace)} vs {len(got.trace)}); "
                f"first extra record: {extra}")
    if expected.state != got.state:
        return f"final state differs:\n  {expected.engine}: {expected.state}\n  {got.engine}: " \
               f"{got.state}"
    if expected.frames != got.frames:
        return f"frame readouts differ:\n  {expected.frames}\n  {got.frames}"
    return None
