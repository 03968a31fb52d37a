"""The whole-number computer's gate netlist (report Section V.4, Figure 29, in 1969 TTL parts)
under Verilator: its Verilator engine with the netlist as the library (``engines/gates.py``)."""

from alpha69.sim.engines.gates import GateLevel
from alpha69.sim.engines.wnc.verilator import VerilatorEngine

__all__ = ["GatesEngine"]


class GatesEngine(GateLevel, VerilatorEngine):
    """The WNC's netlist under Verilator (its flip-flops are cells: no RTL upsets)."""
    upsets = False
