"""The whole-number computer's RTL (``rtl.wnc.WNC``, report Section V.4) compiled by Verilator and
driven from Python through ctypes: the fast engine (tens of millions of clocks per second).

The exported Verilog and the C++ harness (``sim/engines/harness/wnc.cpp``) are built into a shared
library by the project's one build-and-cache mechanism (``sim/engines/build.py``). The ``trace``
variant (VCD of a clock window) is a separate build, made only when asked; its raw VCD is
rewritten to real time (500 ns a clock) and readable names by ``engines/vcd.py``.

Upsets (``upsets=``, ``engines/wnc/common.py``) run on a third build, made on the first run that
has any (or by ``prepare`` with ``upset_build=True``): the design's registers and scratchpad
writable (``rtl.state.verilator_config``, a ``.vlt`` file) and the harness's flip schedule
(``WNC_UPSETS``). Verilator re-evaluates the logic that reads a writable variable in the
input-combinational phase of every evaluation, so that build's harness runs the clock edges
inside a word time without that phase (as ``dda.cpp`` does): no slower than the plain build
(docs/interpretations.md R3). A run without upsets keeps the plain build, which the gate
engine's harness shares.
"""

from __future__ import annotations

import ctypes
import functools
import gc
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from alpha69.files import check_writable
from alpha69.isa.wnc.golden import IOSchedule, TraceRecord
from alpha69.isa.wnc.tables import FRAME_CLOCKS, SCRATCH_WORDS, Phase
from alpha69.rtl.export import verilog_text
from alpha69.rtl.state import verilator_config, verilator_names
from alpha69.rtl.wnc import MACHINE as RTL
from alpha69.sim.engines.base import Engine, RunResult
from alpha69.sim.engines.build import build as _build
from alpha69.sim.engines.vcd import rewrite_vcd
from alpha69.sim.engines.wnc.common import (busy_frames, check_image, check_upsets, stop_clock,
                                            unreached)

__all__ = ["VerilatorEngine", "build", "UPSET_FAST_SYMBOLS"]

# the generated internals the upset build's clock_edge uses besides build.FAST_SYMBOLS (those of
# dda.cpp's): the active and NBA phases alone
UPSET_FAST_SYMBOLS = (r"\bVtop___024root___eval_phase__act\b",
                      r"\bVtop___024root___eval_phase__nba\b")


def build(*, trace: bool = False, fault: str | None = None, verbose: bool = False,
          progress=None) -> Path:
    """The WNC's shared library, through the one build-and-cache mechanism (``build.py``)."""
    return _build(RTL, trace=trace, fault=fault, verbose=verbose, progress=progress)


def phase_names() -> dict[int, str]:
    """The sequencer's phase values and the names the waveform shows for them."""
    return {p.value: p.name for p in Phase}


class Record(ctypes.Structure):
    _fields_ = [("clock", ctypes.c_uint64), ("clocks", ctypes.c_uint32),
                ("interrupt", ctypes.c_uint8), ("ext_valid", ctypes.c_uint8),
                ("write_valid", ctypes.c_uint8), ("write_addr", ctypes.c_uint8),
                ("pc", ctypes.c_uint16), ("word", ctypes.c_uint16), ("ext", ctypes.c_uint16),
                ("a", ctypes.c_uint16), ("mq", ctypes.c_uint16), ("x", ctypes.c_uint16)]


@functools.lru_cache(maxsize=None)
def _load(path: str):
    lib = ctypes.CDLL(path)
    P, U64, I64, I = ctypes.c_void_p, ctypes.c_uint64, ctypes.c_int64, ctypes.c_int
    u16p, u8p = ctypes.POINTER(ctypes.c_uint16), ctypes.POINTER(ctypes.c_uint8)
    lib.wnc_create.restype = P
    lib.wnc_create.argtypes = [ctypes.c_char_p, U64, U64]
    lib.wnc_destroy.argtypes = [P]
    lib.wnc_load.argtypes = [P, u16p, I, u16p, I]
    lib.wnc_set_io.argtypes = [P, ctypes.POINTER(U64), u8p, u16p, I]
    lib.wnc_set_readout.argtypes = [P, u8p, I]
    lib.wnc_run.restype = I
    lib.wnc_clock.restype = U64
    lib.wnc_clock.argtypes = [P]
    lib.wnc_run.argtypes = [P, U64, U64, I64, I, ctypes.POINTER(Record), I, ctypes.POINTER(I),
                            u16p, I, ctypes.POINTER(I)]
    lib.wnc_state.argtypes = [P, ctypes.POINTER(U64), u16p, u16p, u16p, u16p]
    lib.wnc_set_watch.argtypes = [P, I]
    lib.wnc_busy.restype = I
    lib.wnc_busy.argtypes = [P, ctypes.POINTER(ctypes.c_uint32), I]
    if hasattr(lib, "wnc_set_upsets"):             # the upset build
        ip = ctypes.POINTER(I)
        lib.wnc_upset_target.restype = I
        lib.wnc_upset_target.argtypes = [P, ctypes.c_char_p, ctypes.c_char_p, ip, ip]
        lib.wnc_set_upsets.restype = I
        lib.wnc_set_upsets.argtypes = [P, ctypes.POINTER(I64), ip, ip, ip, I]
        lib.wnc_upsets_pending.restype = I
        lib.wnc_upsets_pending.argtypes = [P]
    return lib


def _array(ctype, values):
    values = list(values)
    return (ctype * max(1, len(values)))(*values)


def _set_upsets(lib, h, upsets, names: dict[str, tuple[str, str]]) -> None:
    """The upsets' targets found in the build by their Verilator names, and the schedule."""
    ids = {}
    for target in dict.fromkeys(u[1] for u in upsets):
        scope, var = names[target]
        bits, words = ctypes.c_int(), ctypes.c_int()
        ids[target] = lib.wnc_upset_target(h, scope.encode(), var.encode(), ctypes.byref(bits),
                                           ctypes.byref(words))
        if ids[target] < 0:
            raise RuntimeError(f"the upset build has no writable {target} ({scope}.{var})")
    cols = list(zip(*upsets)) if upsets else [(), (), (), ()]
    if lib.wnc_set_upsets(h, _array(ctypes.c_int64, cols[0]),
                          _array(ctypes.c_int, (ids[t] for t in cols[1])),
                          _array(ctypes.c_int, cols[2]), _array(ctypes.c_int, cols[3]),
                          len(upsets)) != 0:
        raise RuntimeError("the harness refused the upset schedule")


class VerilatorEngine(Engine):
    name = "verilator"
    machine = "wnc"
    rtl = vcd = vcd_window = upsets = True
    RTL = RTL
    fast_symbols: tuple[str, ...] = ()        # none beyond build.FAST_SYMBOLS
    CHUNK = 1 << 16          # records per call into the harness
    # clocks per call at most: Python gets control back (Ctrl-C) about every 0.05 s, every
    # 0.1 s while a waveform is written (about 75 bytes of VCD a clock)
    SLICE = 1 << 20
    VCD_SLICE = 1 << 17

    def __init__(self, fault: str | None = None, trace_build: bool = False,
                 upset_build: bool = False):
        """``upset_build``: ``prepare`` builds the upset variant too (else the first run with
        upsets builds it)."""
        self.fault = fault
        self.trace_build = trace_build
        self.upset_build = upset_build

    def library(self, trace: bool = False, progress=None) -> Path:
        """The shared library this engine runs (the gate-level engine builds another)."""
        return _build(self.RTL, trace=trace, fault=self.fault, progress=progress,
                      fast_symbols=self.fast_symbols)

    def upset_library(self, trace: bool = False, progress=None) -> Path:
        """The upset build: the RTL's registers and scratchpad writable, the flip schedule."""
        config = verilator_config(self.RTL, verilog_text(self.RTL, self.fault))
        return _build(self.RTL, trace=trace, fault=self.fault, progress=progress,
                      fast_symbols=self.fast_symbols + UPSET_FAST_SYMBOLS,
                      defines=("WNC_UPSETS",), config=config)

    def prepare(self, progress=None, trace: bool = False) -> None:
        self.library(trace=trace or self.trace_build, progress=progress)
        if self.upset_build:
            self.upset_library(trace=trace or self.trace_build, progress=progress)

    def loaded(self, lib, handle) -> None:
        """Called after the images are loaded, before the run (the fault campaign's hook)."""

    def run(self, rom, scratch=None, *, clocks=None, instructions=None, frames=None,
            io: IOSchedule | None = None, readout=None, trace=True, vcd=None,
            vcd_window=None, watch_pc: int | None = None, upsets=()) -> RunResult:
        stop = stop_clock(clocks, frames, instructions)
        rom, scratch = check_image(rom, scratch)
        upsets = check_upsets(upsets)
        if upsets and not self.upsets:
            raise ValueError(f"the {self.name} engine takes no upsets")
        tracing = bool(vcd) or self.trace_build
        lib = _load(str(self.upset_library(trace=tracing) if upsets else
                        self.library(trace=tracing)))
        window = vcd_window or (0, 2**63)
        raw = None
        if vcd:
            check_writable(vcd)                 # before the run, not after it
            rawdir = tempfile.mkdtemp(prefix="alpha69-vcd.")
            raw = os.path.join(rawdir, "raw.vcd")
        h = lib.wnc_create(raw.encode() if raw else None, window[0], window[1])
        try:
            lib.wnc_load(h, _array(ctypes.c_uint16, rom), len(rom),
                         _array(ctypes.c_uint16, scratch), len(scratch))
            events = io.events if io is not None else []
            lib.wnc_set_io(h, _array(ctypes.c_uint64, (max(0, e[0]) for e in events)),
                           _array(ctypes.c_uint8, (e[1] for e in events)),
                           _array(ctypes.c_uint16, (e[2] for e in events)), len(events))
            readout = list(readout or [])
            lib.wnc_set_readout(h, _array(ctypes.c_uint8, readout), len(readout))
            lib.wnc_set_watch(h, -1 if watch_pc is None else int(watch_pc))
            if upsets:
                _set_upsets(lib, h, upsets,
                            verilator_names(self.RTL, verilog_text(self.RTL, self.fault)))
            self.loaded(lib, h)
            recs = (Record * self.CHUNK)()
            fbuf_len = max(1, len(readout)) * 1024
            fbuf = (ctypes.c_uint16 * fbuf_len)()
            nr, nf = ctypes.c_int(), ctypes.c_int()
            out, got = [], []
            limit = -1 if instructions is None else instructions
            stop_c = 2**63 if stop == float("inf") else int(stop)
            t0 = time.perf_counter()
            gc_was = gc.isenabled()
            gc.disable()              # many small records: the collector would rescan the heap
            try:
                while True:
                    slice_end = lib.wnc_clock(h) + (self.VCD_SLICE if raw else self.SLICE)
                    status = lib.wnc_run(h, stop_c, slice_end, limit, int(bool(trace)), recs,
                                         self.CHUNK, ctypes.byref(nr), fbuf, fbuf_len,
                                         ctypes.byref(nf))
                    if trace:
                        out.extend(_records(recs, nr.value))
                    n = len(readout)
                    if n:
                        got.extend(list(fbuf[i:i + n]) for i in range(0, nf.value, n))
                    if status == 0:
                        break
            finally:
                if gc_was:
                    gc.enable()
            dt = time.perf_counter() - t0
            clock, pc, a, mq = ctypes.c_uint64(), ctypes.c_uint16(), ctypes.c_uint16(), \
                ctypes.c_uint16()
            mem = (ctypes.c_uint16 * SCRATCH_WORDS)()
            lib.wnc_state(h, ctypes.byref(clock), ctypes.byref(pc), ctypes.byref(a),
                          ctypes.byref(mq), mem)
            nbusy = clock.value // FRAME_CLOCKS + 1
            bbuf = (ctypes.c_uint32 * nbusy)()
            nb = lib.wnc_busy(h, bbuf, nbusy)
            busy = [None if v == 0xFFFFFFFF else v for v in bbuf[:nb]]
            if upsets:
                unreached(upsets[len(upsets) - lib.wnc_upsets_pending(h):], clock.value)
        except BaseException:
            if raw:
                shutil.rmtree(os.path.dirname(raw), ignore_errors=True)
            raise
        finally:
            lib.wnc_destroy(h)              # closes the raw VCD
        if raw:
            try:            # the harness writes real time, 1 ns a unit (harness/common.h)
                rewrite_vcd(raw, vcd, phase_names=phase_names())
            finally:
                shutil.rmtree(os.path.dirname(raw), ignore_errors=True)
        state = {"clock": clock.value, "pc": pc.value, "a": a.value, "mq": mq.value,
                 "mem": list(mem)}
        return RunResult(out, state, got, clock.value / dt if dt > 0 else 0.0, self.name,
                         busy_frames(busy, watch_pc, clock.value))


def _records(recs, n: int) -> list[TraceRecord]:
    """The first ``n`` harness records as TraceRecords (column-wise through numpy: faster)."""
    dtype = np.dtype([(name, np.dtype(ctype)) for name, ctype in Record._fields_], align=True)
    assert dtype.itemsize == ctypes.sizeof(Record)
    arr = np.frombuffer(recs, dtype=dtype, count=n)
    cols = [arr[name].tolist() for name, _ in Record._fields_]
    out = []
    for (clock, clocks, interrupt, ext_valid, write_valid, write_addr, pc, word, ext, a, mq,
         x) in zip(*cols):
        out.append(TraceRecord("interrupt" if interrupt else "retire", clock, clocks, pc, word,
                               ext if ext_valid else None, a, mq, x,
                               (write_addr, a) if write_valid else None))
    return out
