"""Simulation, in two halves:

- ``alpha69.sim.world``: the aircraft, flight, turbulence, sensors, traces, float methods and the
  reproduction of the report's tables;
- ``alpha69.sim.engines``: the engines that run the machines of ``alpha69.rtl`` (golden model,
  Amaranth simulator, Verilator) behind one interface, with the Verilator build cache and the C++
  harnesses.

The closed loop that joins them (``run``, ``accuracy``) and the command-line subcommands live at
this level.
"""
