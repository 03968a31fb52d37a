"""Verilog export of the whole-number computer (report Section V.4, Figure 29) for Verilator.

``verilog_text()`` is ``amaranth.back.verilog.convert(WNC(), emit_src=False)``: no source
locations, so the text (and the Verilator build cache keyed by it) changes only when the RTL does.
The top module is ``top``; nested ports flatten with ``__`` (``retire__valid``).
"""

from __future__ import annotations

import functools
import os

from amaranth.back import verilog

__all__ = ["verilog_text", "write_verilog"]


@functools.lru_cache(maxsize=4)
def verilog_text(fault: str | None = None) -> str:
    from alpha69.rtl.wnc import WNC
    return verilog.convert(WNC(fault=fault), name="top", emit_src=False)


def write_verilog(directory: str, fault: str | None = None) -> str:
    """Write ``wnc.v`` into ``directory`` (created if needed); return its path."""
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, "wnc.v" if fault is None else f"wnc_fault_{fault}.v")
    with open(path, "w") as f:
        f.write(verilog_text(fault))
    return path
