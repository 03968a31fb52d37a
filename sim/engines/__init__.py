"""The engines that run the machines of ``rtl/`` (report Section V), one folder per machine:

- ``engines/wnc``: the whole-number computer's ``golden`` (its model in ``isa/wnc``, the
  specification), ``amaranth`` (the bit-serial RTL in Amaranth's simulator), ``verilator`` (the
  same RTL exported to Verilog and compiled) and ``gates`` (its TTL netlist compiled);
- ``engines/dda``: the same four for the DDA;

beside what they share: ``base.py`` (the run result and the capabilities an engine declares),
``build.py`` (the one Verilator build-and-cache mechanism), ``gates.py`` (what a gate-level
engine adds to a Verilator one), ``vcd.py`` (waveforms in real time) and ``harness/`` (the C++
harnesses, their shared lifecycle and VCD code in ``harness/common.h``).

Which engine a machine has is its descriptor's business (``alpha69.sim.machines``); nothing here
knows the closed loop or the world.
"""
