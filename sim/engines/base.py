"""What every engine of every machine shares: the result of a run and the capabilities an engine
declares (report Section V: each machine is run by its golden model, its bit-serial RTL in
Amaranth's simulator, the same RTL compiled by Verilator, and its gate netlist).

An engine is a class with ``run(...)`` (its machine's arguments: ``engines/wnc``, ``engines/dda``)
returning a :class:`RunResult`, and class attributes saying what it can do. Callers ask the
attribute, never the engine's name: ``if not engine.vcd: refuse``.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field

__all__ = ["Engine", "RunResult", "CAPABILITIES", "check_flips", "unreached"]

# capability -> what a user is told it means (the command line's refusals quote it)
CAPABILITIES = {
    "rtl": "runs the RTL (its Amaranth simulation, its Verilator build or its gate netlist)",
    "vcd": "writes a waveform (VCD)",
    "vcd_window": "writes the waveform of a window of clocks (not only of the whole run)",
    "upsets": "takes clock-accurate upsets (a flipped bit, a wrong increment)",
    "fault_sites": "has stuck-at fault sites (the gate netlist)",
    "frame_progress": "reports its progress per frame (it takes seconds a frame)",
}


class Engine:
    """The capabilities of an engine, as class attributes (see ``CAPABILITIES``); ``lanes`` is
    how many copies of the machine one run simulates."""
    name = ""
    machine = ""
    rtl = False
    vcd = False
    vcd_window = False
    upsets = False
    fault_sites = False
    frame_progress = False
    lanes = 1

    def prepare(self, progress=None, trace: bool = False) -> None:
        """Build (or find in the cache) what the engine runs, before the work that is timed or
        shown as progress; ``progress``: a callable given one line per build step; ``trace``:
        the variant that writes waveforms. The golden model and the Amaranth simulator have
        nothing to build."""

    @classmethod
    def can(cls, capability: str) -> bool:
        if capability not in CAPABILITIES:
            raise ValueError(f"unknown engine capability {capability!r}")
        return bool(getattr(cls, capability))


@dataclass
class RunResult:
    """One run of a machine from power-up, the same meaning on every engine of that machine.

    ``records``: the WNC's retirement trace (``isa.wnc.golden.TraceRecord``, one per retired or
    abandoned instruction) or the DDA's unit records (``isa.dda.golden.UnitRecord``, one per
    word time); ``state``: the architectural state at the end (the golden model's ``state()``);
    ``da``: the D/A words read at every frame end (WNC) or cycle end (DDA); ``busy``: per WNC
    frame, the clock (from its start) at which the watched PC first retired, or None.
    """
    records: list
    state: dict
    da: list = field(default_factory=list)
    clocks_per_second: float = 0.0
    engine: str = ""
    busy: list = field(default_factory=list)


def check_flips(table, upsets) -> list[tuple[int, str, int, int]]:
    """Flips of a machine's RTL state ``(clock, target, word, bit)`` (``rtl.upset_names``'
    engine form: bit ``bit`` of word ``word`` of ``target`` inverted right after the clock edge
    that ends clock ``clock``, -1 before the first) checked against ``table`` (target name ->
    ``rtl.state.Target``) and sorted by clock (stable)."""
    out = []
    for u in upsets:
        if len(u) != 4:
            raise ValueError(f"upset {u!r}: give (clock, target, word, bit)")
        clock, target, word, bit = u
        t = table.get(target)
        if t is None:
            raise ValueError(f"upset target {target!r}: not a register or memory of the RTL")
        try:                                  # whole numbers (numpy's too), not floats
            clock, word, bit = operator.index(clock), operator.index(word), operator.index(bit)
        except TypeError:
            raise ValueError(f"upset {u!r}: clock, word and bit are whole numbers") from None
        if clock < -1:
            raise ValueError(f"upset clock {clock!r}: give a clock >= -1")
        if not (0 <= word < t.words and 0 <= bit < t.width):
            raise ValueError(f"upset {u!r}: {target} has {t.words} word(s) of {t.width} bits")
        out.append((clock, target, word, bit))
    return sorted(out, key=lambda u: u[0])


def unreached(pending, clock: int) -> None:
    """Refuse the upsets a run ended before (``clock``: the clocks it ran)."""
    if pending:
        raise ValueError(f"upset at clock {pending[0][0]} is after the run's end "
                         f"({clock} clocks)")
