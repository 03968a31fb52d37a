"""The DDA's gate netlist (report Section V.3, Figure 28, in 1969 TTL parts with its MOS
shift-register memories) under Verilator: its Verilator engine with the netlist as the library
(``engines/gates.py``)."""

from alpha69.sim.engines.dda.verilator import DDAVerilatorEngine
from alpha69.sim.engines.gates import GateLevel

__all__ = ["DDAGatesEngine"]


class DDAGatesEngine(GateLevel, DDAVerilatorEngine):
    """The DDA's netlist under Verilator."""
