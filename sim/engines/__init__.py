"""The engines that run the machines in ``rtl/`` (one half of ``alpha69.sim``; the other half,
``alpha69.sim.world``, is the simulated aircraft and its sensors).

Each machine has three engines with one meaning: ``golden`` (its model in ``isa/``, the
specification), ``amaranth`` (the bit-serial RTL in Amaranth's simulator) and ``verilator`` (the
same RTL exported to Verilog and compiled, through the one build-and-cache mechanism of
``build.py``). ``get_engine(name, machine=...)`` chooses one.
"""

from .common import *          # noqa: F401,F403
from .common import __all__    # noqa: F401
