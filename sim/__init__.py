"""The simulation, in layers that only point down (docs/architecture.md):

- ``alpha69.sim.world``: the aircraft, its flight, turbulence, the sensors with their errors,
  traces, the float Methods I-III and the reproduction of the report's tables (Sections II-IV).
  Nothing here knows about the machines.
- ``alpha69.sim.engines``: the engines that run the machines of ``alpha69.rtl`` (golden model,
  Amaranth simulator, Verilator, gate netlist), one folder per machine, with the one build cache
  and the C++ harnesses.
- ``alpha69.sim.loop``: the closed loop between the two, written once: flights, results, metrics,
  files.
- ``alpha69.sim.machines``: one descriptor per machine, the machine interface every layer above
  is written against, and the one table of machines.
- ``alpha69.sim.studies``: accuracy, faults and upsets, the comparison of the two machines.
"""
