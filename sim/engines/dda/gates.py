"""The DDA's gate netlist (report Section V.3, Figure 28, in 1969 TTL parts with its MOS
shift-register memories) under Verilator: its Verilator engine with the netlist as the library
(``engines/gates.py``). It takes the RTL's upset inputs (ports of the netlist too), not flips of
the RTL's named state: its flip-flops are cells (the gate lanes flip those,
``sim/engines/lanes/targets.py``). It is the report's machine's netlist only: a variant
(``isa.dda.params``) runs on the RTL engines, and its gate counts are ``alpha69 gates
--word``'s."""

from alpha69.errors import UserError
from alpha69.sim.engines.dda.verilator import DDAVerilatorEngine
from alpha69.sim.engines.gates import GateLevel

__all__ = ["DDAGatesEngine"]


_VARIANT = ("the gates engine runs the report's machine (20-bit words, 32 + 16 units): a "
            "variant (--word, --units) runs on --engine verilator, amaranth or golden")


class DDAGatesEngine(GateLevel, DDAVerilatorEngine):
    """The DDA's netlist under Verilator."""

    def __init__(self, *args, params=None, **kw):
        if params is not None and not params.structure.is_report:
            raise UserError(_VARIANT)
        super().__init__(*args, **kw)

    def library(self, trace: bool = False, progress=None, params=None):
        if params is not None and not params.structure.is_report:
            raise UserError(_VARIANT)
        return super().library(trace=trace, progress=progress)

    def upset_library(self, trace: bool = False, progress=None):
        raise UserError("the gates engine takes the upset inputs (inc:, y:, r:), not flips of "
                        "the RTL's registers and memories (ff:, mem:): --engine verilator or "
                        "amaranth")
