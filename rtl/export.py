"""Verilog export of the machines (the whole-number computer, Section V.4, Figure 29; the DDA,
Section V.3, Figure 28) for Verilator.

``verilog_text(machine)`` is ``amaranth.back.verilog.convert(top, emit_src=False)``: no source
locations, so the text (and the Verilator build cache keyed by it) changes only when the RTL does.
The top module is ``top``; nested ports flatten with ``__`` (``retire__valid``).
"""

from __future__ import annotations

import functools
import os

from amaranth.back import verilog

__all__ = ["verilog_text", "write_verilog"]


def top_of(machine: str, fault: str | None = None):
    """The top Component of ``machine`` (``wnc`` or ``dda``); ``fault``: a test-only variant."""
    if machine == "wnc":
        from alpha69.rtl.wnc import WNC
        return WNC(fault=fault)
    if machine == "dda":
        from alpha69.rtl.dda import DDA
        return DDA(fault=fault)
    raise ValueError(f"unknown machine {machine!r}; choose wnc or dda")


@functools.lru_cache(maxsize=8)
def verilog_text(machine: str = "wnc", fault: str | None = None) -> str:
    return verilog.convert(top_of(machine, fault), name="top", emit_src=False)


def write_verilog(directory: str, fault: str | None = None, machine: str = "wnc") -> str:
    """Write ``<machine>.v`` into ``directory`` (created if needed); return its path."""
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, f"{machine}.v" if fault is None
                        else f"{machine}_fault_{fault}.v")
    from alpha69.files import write_text_atomic
    write_text_atomic(path, verilog_text(machine, fault))     # all or nothing, any output path
    return path
