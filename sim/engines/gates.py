"""The gate-level engine ``gates`` of both machines (the whole-number computer, report Section V.4;
the DDA, Section V.3): the netlist that ``alpha69 gates`` writes (``rtl.synth.synthesise``, 1969
TTL cells, memories as arrays) compiled by Verilator with the machine's own harness, through the
one build-and-cache mechanism (``build.py``). The netlist keeps the RTL's top module and ports,
so a machine's gate engine is its Verilator engine with another library: same API, same records
(``engines/wnc/gates.py``, ``engines/dda/gates.py`` combine :class:`GateLevel` with each).

``netlist_text=`` runs another netlist (tests: one gate changed must be caught); ``faults=True``
builds the fault-campaign variant (``rtl.synth.faults``: every gate output through a fault site
chosen at run time) and ``fault_site=(site, value)`` selects a stuck-at fault for the runs.
"""

from __future__ import annotations

import ctypes
import hashlib
from pathlib import Path

from alpha69.rtl import Machine
from alpha69.rtl.synth import simulation_source, synthesise
from alpha69.rtl.synth.faults import fault_netlist
from alpha69.sim.engines.build import build

__all__ = ["GateLevel", "gates_library", "netlist_of"]


def netlist_of(machine: Machine, faults: bool = False, progress=None) -> str:
    """The netlist text ``alpha69 gates`` writes (cached synthesis), or its fault-site version."""
    text = synthesise(machine, progress=progress).netlist_text
    return fault_netlist(text).text if faults else text


def gates_library(machine: Machine, *, trace: bool = False, netlist_text: str | None = None,
                  faults: bool = False, progress=None, fast_symbols: tuple[str, ...] = ()
                  ) -> Path:
    """The Verilator library of ``machine``'s netlist (cached by build.py like the RTL's)."""
    text = netlist_text if netlist_text is not None else netlist_of(machine, faults, progress)
    mos = synthesise(machine).mos_modules_text          # the DDA's shift-register parts' RTL
    tag = "gates-faults" if faults else "gates"
    if netlist_text is not None:      # a test's netlist: its own cache entries
        tag += "-" + hashlib.sha256(netlist_text.encode()).hexdigest()[:6]
    defines = (f"{machine.name.upper()}_FAULTS",) if faults else ()
    return build(machine, trace=trace, source=simulation_source(text, mos), tag=tag,
                 defines=defines, progress=progress, fast_symbols=fast_symbols)


class GateLevel:
    """What a gate-level engine adds to its machine's Verilator engine (the class it is combined
    with, which supplies ``RTL``, the machine): the netlist as the library, and the fault site
    chosen at run time (``<machine>_set_fault`` in the harness)."""
    name = "gates"
    fault_sites = True

    def __init__(self, netlist_text: str | None = None, faults: bool = False,
                 fault_site: tuple[int, int] | None = None, trace_build: bool = False):
        super().__init__(trace_build=trace_build)
        self.netlist_text = netlist_text
        self.faults = faults or fault_site is not None
        self.fault_site = fault_site

    def library(self, trace: bool = False, progress=None) -> Path:
        return gates_library(self.RTL, trace=trace, netlist_text=self.netlist_text,
                             faults=self.faults, progress=progress,
                             fast_symbols=self.fast_symbols)

    def loaded(self, lib, handle) -> None:
        if self.faults:
            set_fault = getattr(lib, f"{self.machine}_set_fault")
            set_fault.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
            site, value = self.fault_site or (0, 0)          # site 0: no fault
            set_fault(handle, int(site), int(value))
