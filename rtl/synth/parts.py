"""The 1969 parts behind the cells of ``cells.lib`` and the memories, for the package counts and
power estimate of ``alpha69 gates`` (report Table II: "MOS Memories TTL Logic", 4.5 lb, 20 W,
about $3000 for the whole-number computer; Section V.3: 6 lb, 25 W, about $4000 for the DDA,
"large-scale MOS memories, and ... TTL including MSI").

TTL power: typical supply current times 5 V from the Series 54/74 data sheets (the classic
standard-TTL gate is 10 mW); these are typical, not worst-case, figures. The MOS memory parts are
assumptions of sizes and powers of the period (1969-70 p-channel MOS: 256-bit static RAMs,
1024-bit ROMs, 512-bit dynamic shift registers), not parts named by the report; docs/gates.md
says so beside the numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Part", "TTL_PARTS", "MOS_PARTS", "Memory", "packages", "memory_packages"]


@dataclass(frozen=True)
class Part:
    number: str           # SN74xx
    function: str
    per_package: int      # cells (gates, flip-flops) per DIP package
    mw: float             # typical power per package, mW


TTL_PARTS = {
    "INV": Part("SN7404", "hex inverter", 6, 60.0),
    "NAND2": Part("SN7400", "quad 2-input NAND", 4, 40.0),
    "NOR2": Part("SN7402", "quad 2-input NOR", 4, 55.0),
    "AND2": Part("SN7408", "quad 2-input AND", 4, 78.0),
    "NAND3": Part("SN7410", "triple 3-input NAND", 3, 30.0),
    "NAND4": Part("SN7420", "dual 4-input NAND", 2, 20.0),
    "AOI22": Part("SN7451", "dual 2-wide 2-input AND-OR-INVERT", 2, 28.0),
    "XOR2": Part("SN7486", "quad 2-input exclusive-OR", 4, 150.0),
    "MUX2": Part("SN74157", "quad 2-to-1 data selector (MSI)", 4, 150.0),
    "DFF": Part("SN7474", "dual D flip-flop", 2, 85.0),
    "JKFF": Part("SN74107", "dual J-K flip-flop", 2, 100.0),
}


@dataclass(frozen=True)
class MemoryPart:
    kind: str             # "ROM", "RAM", "shift register"
    description: str
    bits: int             # bits per package
    width: int            # bits per word of the package's organisation (ROM, RAM)
    mw: float             # assumed power per package, mW


MOS_PARTS = {
    "ROM": MemoryPart("ROM", "MOS read-only memory, 1024 bits (256 x 4), assumed", 1024, 4, 300.0),
    "RAM": MemoryPart("RAM", "MOS static RAM, 256 bits (256 x 1), assumed", 256, 1, 300.0),
    "shift register": MemoryPart("shift register",
                                 "MOS dynamic shift register, 512 bits, assumed", 512, 1, 150.0),
}


@dataclass(frozen=True)
class Memory:
    unit: str
    name: str
    kind: str             # a key of MOS_PARTS
    width: int            # bits per word (shift register: 1)
    depth: int            # words (shift register: bits)

    @property
    def bits(self) -> int:
        return self.width * self.depth


def packages(kind: str, count: int) -> int:
    """DIP packages for ``count`` cells of ``kind`` (a unit's cells are not shared across units)."""
    return math.ceil(count / TTL_PARTS[kind].per_package) if count else 0


def memory_packages(mem: Memory) -> int:
    part = MOS_PARTS[mem.kind]
    if mem.kind == "shift register":
        return math.ceil(mem.bits / part.bits)
    words_per_package = part.bits // part.width
    return math.ceil(mem.depth / words_per_package) * math.ceil(mem.width / part.width)
