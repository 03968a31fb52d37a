"""alpha69: a cycle-accurate simulator of the angle-of-attack computers of AFFDL-TR-69-93 (1969).

Subpackages (each lives in the folder of the same name at the repository root):

- ``alpha69.isa``: the whole-number computer's instruction set, defined once, and its golden model.
- ``alpha69.asm``: the assembler and disassembler for the whole-number computer.
- ``alpha69.rtl``: the machines in Amaranth HDL (bit-serial, Section V of the report).
- ``alpha69.sim``: the world they fly in (aircraft, sensors, turbulence, float methods) and the
  simulation harnesses (Amaranth simulator, Verilator).
- ``alpha69.firmware``: the programs, assembled from ``.s`` sources shipped as package data.
"""

__version__ = "0.1.0"
