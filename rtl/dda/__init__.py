"""The digital differential analyzer (report Section V.3.6, Figure 28), bit-serial, in Amaranth 0.5.

One component per block of Figure 28, composed by :class:`DDA` in ``top.py`` (wiring only):

- timing and control: ``timing.py`` (bit counter, word counter, their decoders, the load cycle);
- the MOS data memory and the whole-word memory: ``shiftmem.py`` (recirculating shift registers);
- the arithmetic unit: ``arith.py`` (four serial adder/subtractors, the one cell of
  ``rtl/serial_adder.py``, overflow and zero detection);
- ``increment.py``: the increment memory and its read multiplexers;
- ``generator.py``: the increment generator (Figure 26);
- ``memory.py``: program, scale-constant, initial-condition and D/A-map read-only memories;
- ``io.py``: the A/D input and D/A output registers; ``check.py``: the check port and alarm;
- ``units.py``: the units of Figure 28 the gate counts are given by.

The specification is ``isa.dda.golden`` (via ``isa.dda.tables``), checked by
``tests/test_dda_crosscheck.py``. ``machine_for(params)``: the RTL of a variant of the machine
(``isa.dda.params.DDAParams``: word length, units), ``MACHINE`` the report's.
"""

import functools

from alpha69.isa.dda.tables import CHANNELS, DA_CHANNELS, REPORT, DDAParams
from alpha69.rtl import Machine
from alpha69.rtl.dda.memory import ROMS
from alpha69.rtl.dda.shiftmem import ShiftView
from alpha69.rtl.dda.top import DDA
from alpha69.rtl.dda.units import MOS_SHIFT_REGISTERS, REPORT as REPORT_ESTIMATES, UNITS

__all__ = ["DDA", "MACHINE", "machine_for"]

# the read-only memories (mask-programmed: written only through the load port, machine held);
# the D/A map is eight registers in the RTL (memory.py)
READ_ONLY = tuple(f"roms.{name}" for name in ROMS if name != "da_map") + tuple(
    f"roms.da_map_r{j}" for j in range(DA_CHANNELS))


def machine_for(params: DDAParams = REPORT) -> Machine:
    """The RTL of machine ``params`` (one object per variant: builds are cached by it and by
    its Verilog text, so each variant is its own build; the clock is not the RTL's)."""
    return _machine(params.structure)


@functools.lru_cache(maxsize=None)
def _machine(params: DDAParams) -> Machine:
    n = params.units
    # the MOS shift registers as memories of words (upsets name their bits by word,
    # rtl.upset_names)
    shift_memories = (ShiftView("y_memory", "y_memory.bits", n, n, params),
                      ShiftView("r_memory", "r_memory.bits", n, n, params),
                      ShiftView("generator.whole_words", "generator.whole_words.bits", CHANNELS,
                                CHANNELS, params))
    top = DDA if params.is_report else functools.partial(DDA, params=params)
    return Machine("dda", "the DDA", "DDA (Figure 28)", top, UNITS, REPORT_ESTIMATES,
                   MOS_SHIFT_REGISTERS,
                   memories="program and constant ROMs, increment and A/D memories, the data "
                            "and whole-word shift registers",
                   extra={"read_only": READ_ONLY, "shift_memories": shift_memories,
                          "params": params, "variant": params.describe()})


MACHINE = machine_for(REPORT)
SHIFT_MEMORIES = MACHINE.extra["shift_memories"]
