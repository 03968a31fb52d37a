"""The whole-number computer (report Section V.4.3, Figure 29), bit-serial, in Amaranth 0.5.

One component per block of Figure 29, composed by :class:`WNC` in ``top.py`` (wiring only):

- control unit: ``timing.py`` (bit counter), ``sequencer.py``, ``pc.py`` (program counter),
  ``ir.py`` (instruction register), ``index.py`` (index adder), ``rtc.py`` (real-time clock);
- arithmetic unit: ``arith.py`` composing ``accumulator.py``, ``mq.py``, ``divider.py`` and the one
  serial adder/subtractor cell of ``rtl/serial_adder.py`` (shared with the DDA);
- memory: ``memory.py`` (read-only program memory, scratchpad), ``operand.py`` (addressing);
- ``io.py``: the I/O unit (A/D words in, D/A words out);
- ``units.py``: the units of Figure 29 the gate counts are given by.
"""

from alpha69.rtl import Machine
from alpha69.rtl.wnc.top import WNC
from alpha69.rtl.wnc.units import REPORT, UNITS

__all__ = ["WNC", "MACHINE"]

# the program memory is mask-programmed: loaded before start, never written in operation, so
# an upset has no bit of it to flip (rtl/state.py)
MACHINE = Machine("wnc", "the whole-number computer", "whole-number computer (Figure 29)", WNC,
                  UNITS, REPORT, memories="program ROM, scratchpad",
                  extra={"read_only": ("rom.storage",)})
