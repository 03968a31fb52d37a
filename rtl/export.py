"""Verilog export of the machines (the whole-number computer, Section V.4, Figure 29; the DDA,
Section V.3, Figure 28) for Verilator and the gate flow.

``verilog_text(machine)`` (``machine``: an :class:`alpha69.rtl.Machine`) is
``amaranth.back.verilog.convert(top, emit_src=False)``: no source locations, so the text (and the
build caches keyed by it) changes only when the RTL does. The top module is ``top``; nested ports
flatten with ``__`` (``retire__valid``).
"""

from __future__ import annotations

import functools
import os

from amaranth.back import verilog

from alpha69.files import write_text_atomic
from alpha69.rtl import Machine

__all__ = ["verilog_text", "write_verilog"]


@functools.lru_cache(maxsize=8)
def verilog_text(machine: Machine, fault: str | None = None) -> str:
    """The Verilog of ``machine``'s top Component; ``fault``: a test-only variant of the RTL."""
    return verilog.convert(machine.top(fault=fault), name="top", emit_src=False)


def write_verilog(directory: str, machine: Machine, fault: str | None = None) -> str:
    """Write ``<machine>.v`` into ``directory`` (created if needed); return its path."""
    os.makedirs(directory, exist_ok=True)
    name = machine.name if fault is None else f"{machine.name}_fault_{fault}"
    path = os.path.join(directory, f"{name}.v")
    write_text_atomic(path, verilog_text(machine, fault))     # all or nothing, any output path
    return path
