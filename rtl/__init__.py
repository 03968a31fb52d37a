"""The machines of AFFDL-TR-69-93 Section V in Amaranth HDL, bit-serial as the report builds them.

- ``alpha69.rtl.wnc``: the whole-number computer (Section V.4, Figure 29), component ``WNC``;
- ``alpha69.rtl.dda``: the digital differential analyzer (Section V.3, Figure 28), ``DDA``;
- ``alpha69.rtl.serial_adder``: the one serial adder/subtractor cell both are built from;
- ``alpha69.rtl.export``: Verilog export for Verilator; ``alpha69.rtl.synth``: the gate flow.

Each machine's package exports ``MACHINE``, a :class:`Machine`: what this layer knows of it (its
top component, and for the gate flow the MOS parts kept whole and the units of its block
diagram). The layers above take it as an object; nothing here branches on a machine's name.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

__all__ = ["Machine"]


@dataclass(frozen=True, eq=False)
class Machine:
    """The RTL of one machine (hashed by identity: one object per machine).

    ``top(fault=None)`` makes the top Component (``fault``: a test-only variant of the RTL).
    ``figure``: the report's block diagram it follows, for the gate-count tables.
    ``mos_shift_registers``: the Amaranth modules that are MOS shift-register parts, kept whole
    by the gate flow (``rtl.synth``). ``units``: module path -> (label, how it is counted:
    "logic" TTL, "shift register" MOS, "check" not counted), the units of the block diagram the
    gate counts are given by. ``report``: the report's own estimates of the whole machine.
    """
    name: str
    title: str
    figure: str
    top: Callable
    units: Mapping[str, tuple[str, str]]
    report: Mapping[str, object]
    mos_shift_registers: tuple[str, ...] = ()
    memories: str = ""          # the MOS parts, in words (fault tables: they have no sites)
    extra: Mapping[str, object] = field(default_factory=dict)

    def unit_of(self, path: str) -> str:
        """The unit of the block diagram that a cell's module path belongs to."""
        while path not in self.units and "." in path:
            path = path.rsplit(".", 1)[0]
        return path

    def label(self, unit: str) -> str:
        return self.units.get(unit, (unit,))[0]
