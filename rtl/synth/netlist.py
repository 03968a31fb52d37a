"""Reading the flat netlist that ``synth.ys`` writes (``write_verilog -noattr -noexpr``): its cell
instances and its memory arrays, each with the unit of the report's block diagram (Figure 29 for
the whole-number computer, Figure 28 for the DDA) that its hierarchical name starts with.

A cell instance reads ``  NAND2 \\arith.acc.g12 (`` followed by one ``.PIN(net)`` line per pin;
flattening keeps the path of the Amaranth submodule (``arith.acc``) in the name. A memory is
``reg [9:0] \\rom.storage [255:0];``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

__all__ = ["Cell", "Memory", "cells", "memories", "unit_path", "CELL_TYPES", "OUTPUT_PINS"]

CELL_TYPES = ("INV", "NAND2", "NOR2", "AND2", "NAND3", "NAND4", "AOI22", "XOR2", "MUX2", "DFF",
              "JKFF")
OUTPUT_PINS = {"DFF": "Q", "JKFF": "Q"}        # the gates' output is Y

_CELL = re.compile(r"^  (" + "|".join(CELL_TYPES) + r") (\\?\S+)\s+\((.*?)\n  \);", re.M | re.S)
_PIN = re.compile(r"\.(\w+)\((.*)\)$")
_MEM = re.compile(r"^\s*reg \[(\d+):0\] (\\?\S+)\s+\[(\d+):0\];", re.M)


@dataclass(frozen=True)
class Cell:
    kind: str
    name: str             # hierarchical, without the leading backslash: arith.acc.g12
    pins: dict            # pin -> net expression
    span: tuple           # (start, end) of the instance in the text

    @property
    def output(self) -> str:
        return OUTPUT_PINS.get(self.kind, "Y")


@dataclass(frozen=True)
class Memory:
    name: str
    width: int
    depth: int

    @property
    def bits(self) -> int:
        return self.width * self.depth


def unit_path(name: str) -> str:
    """``arith.acc.g12`` -> ``arith.acc`` (Amaranth's ``$53`` suffixes dropped); else ``top``."""
    parts = name.lstrip("\\").split(".")[:-1]
    return ".".join(p.split("$")[0] for p in parts) or "top"


def cells(text: str) -> list[Cell]:
    out = []
    for m in _CELL.finditer(text):
        pins = {}
        for line in m.group(3).splitlines():
            p = _PIN.search(line.strip().rstrip(","))
            if p:
                pins[p.group(1)] = p.group(2)
        out.append(Cell(m.group(1), m.group(2).lstrip("\\"), pins, m.span()))
    return out


def memories(text: str) -> list[Memory]:
    return [Memory(m.group(2).lstrip("\\"), int(m.group(1)) + 1, int(m.group(3)) + 1)
            for m in _MEM.finditer(text)]
