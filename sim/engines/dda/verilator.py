"""The DDA's RTL (``rtl.dda.DDA``, report Section V.3) compiled by Verilator and driven from Python
through ctypes: the fast engine.

The exported Verilog and the C++ harness (``harness/dda.cpp``) are built into a shared library by
the project's one build-and-cache mechanism (``build.py``). The C++ loop runs whole cycles and
fills record and D/A buffers; Python calls it once per chunk of cycles. The ``trace`` variant
(VCD, 200 ns per clock) is a separate build, made only when asked.

Flips of the RTL's state (``upsets=`` of the form ``(clock, target, word, bit)``,
``engines/dda/common.py``) run on a third build, made on the first run that has any (or by
``prepare`` with ``upset_build=True``): the design's registers, memories and shift registers
writable (``rtl.state.verilator_config``, a ``.vlt`` file) and the harness's flip schedule
(``DDA_UPSETS``), a word time with a flip run a clock at a time (docs/interpretations.md R3).
A run without flips keeps the plain build (the upset inputs are ports of every build).

A variant of the machine (``DDAProgram.params``, ``isa.dda.params``) runs on its own build: the
variant's RTL (``rtl.dda.machine_for``) and the harness compiled with its sizes
(``harness_defines``: ``DDA_WORD_BITS``, ``DDA_INTEGRATORS``, ``DDA_SERVOS``,
``DDA_INC_ADDRS``), cached by a hash of both like every build. The report's machine is built
without them (its cached builds stay valid).
"""

from __future__ import annotations

import ctypes
import functools
import gc
import time
from pathlib import Path

import numpy as np

from alpha69.isa.dda.golden import UnitRecord
from alpha69.isa.dda.tables import (CHANNELS, DA_CHANNELS, REPORT, DDAParams, decode_increment,
                                    signed)
from alpha69.rtl.dda import MACHINE as RTL, machine_for
from alpha69.rtl.export import verilog_text
from alpha69.rtl.state import verilator_config, verilator_names
from alpha69.sim.engines.base import Engine, RunResult, unreached
from alpha69.sim.engines.build import build as _build
from alpha69.sim.engines.dda.common import (CYCLE_LOADS, check_cycles, load_image,
                                            rename_dollar_vars, schedule, split_upsets)

__all__ = ["DDAVerilatorEngine", "build", "FAST_SYMBOLS", "harness_defines"]

# the generated internals dda.cpp's fast path uses besides build.FAST_SYMBOLS: the active and
# NBA phases alone
FAST_SYMBOLS = (r"\bVtop___024root___eval_phase__act\b", r"\bVtop___024root___eval_phase__nba\b")


def harness_defines(params: DDAParams = REPORT) -> tuple[str, ...]:
    """The harness's sizes for machine ``params`` (none for the report's: dda.cpp's defaults;
    the clock is not the harness's: it counts clocks)."""
    params = params.structure
    if params.is_report:
        return ()
    return (f"DDA_WORD_BITS={params.word_bits}", f"DDA_INTEGRATORS={params.integrators}",
            f"DDA_SERVOS={params.servos}", f"DDA_INC_ADDRS={params.inc_addrs}")


def build(*, trace: bool = False, fault: str | None = None, verbose: bool = False,
          progress=None, params: DDAParams = REPORT, defines: tuple[str, ...] = (),
          config: str = "") -> Path:
    """The DDA's shared library (of machine ``params``), through the one build-and-cache
    mechanism (``build.py``)."""
    return _build(machine_for(params), trace=trace, fault=fault, verbose=verbose,
                  progress=progress, fast_symbols=FAST_SYMBOLS, tag=params.structure.tag,
                  defines=harness_defines(params) + tuple(defines), config=config)


class Record(ctypes.Structure):
    _fields_ = [("cycle", ctypes.c_uint32), ("unit", ctypes.c_uint8), ("dz", ctypes.c_uint8),
                ("ch_dz", ctypes.c_uint8), ("flags", ctypes.c_uint8), ("y", ctypes.c_uint32),
                ("r", ctypes.c_uint32), ("w", ctypes.c_uint32)]


@functools.lru_cache(maxsize=None)
def _load(path: str):
    lib = ctypes.CDLL(path)
    P, U64, I = ctypes.c_void_p, ctypes.c_uint64, ctypes.c_int
    u8p, u32p = ctypes.POINTER(ctypes.c_uint8), ctypes.POINTER(ctypes.c_uint32)
    lib.dda_create.restype = P
    lib.dda_create.argtypes = [ctypes.c_char_p, U64, U64]
    lib.dda_destroy.argtypes = [P]
    lib.dda_load.argtypes = [P, u8p, u8p, ctypes.POINTER(U64), I]
    lib.dda_set_ad.argtypes = [P, ctypes.POINTER(ctypes.c_int64), u8p, u32p, I]
    lib.dda_set_reload.argtypes = [P, u8p, I]
    lib.dda_set_upsets.argtypes = [P, ctypes.POINTER(U64), u8p, I]
    lib.dda_run.argtypes = [P, I, I, ctypes.POINTER(Record), ctypes.POINTER(ctypes.c_int32)]
    lib.dda_state.argtypes = [P, ctypes.POINTER(U64), u32p, u32p, u32p, u8p, u32p,
                              ctypes.POINTER(I)]
    if hasattr(lib, "dda_set_flips"):              # the upset build
        ip = ctypes.POINTER(I)
        lib.dda_upset_target.restype = I
        lib.dda_upset_target.argtypes = [P, ctypes.c_char_p, ctypes.c_char_p, ip, ip]
        lib.dda_set_flips.restype = I
        lib.dda_set_flips.argtypes = [P, ctypes.POINTER(ctypes.c_int64), ip, ip, ip, I]
        lib.dda_flips_pending.restype = I
        lib.dda_flips_pending.argtypes = [P]
    return lib


def _array(ctype, values):
    values = list(values)
    return (ctype * max(1, len(values)))(*values)


def _set_flips(lib, h, flips, names: dict[str, tuple[str, str]]) -> None:
    """The flips' targets found in the build by their Verilator names, and the schedule."""
    ids = {}
    for target in dict.fromkeys(u[1] for u in flips):
        scope, var = names[target]
        bits, words = ctypes.c_int(), ctypes.c_int()
        ids[target] = lib.dda_upset_target(h, scope.encode(), var.encode(), ctypes.byref(bits),
                                           ctypes.byref(words))
        if ids[target] < 0:
            raise RuntimeError(f"the upset build has no writable {target} ({scope}.{var})")
    cols = list(zip(*flips)) if flips else [(), (), (), ()]
    if lib.dda_set_flips(h, _array(ctypes.c_int64, cols[0]),
                         _array(ctypes.c_int, (ids[t] for t in cols[1])),
                         _array(ctypes.c_int, cols[2]), _array(ctypes.c_int, cols[3]),
                         len(flips)) != 0:
        raise RuntimeError("the harness refused the flip schedule")


_CODES = [decode_increment(c) for c in range(4)]
_UPSET_CODE = {"y": 1, "r": 2, "inc": 3}          # dda.h


def _records(recs, n: int, params: DDAParams = REPORT) -> list[UnitRecord]:
    """The first ``n`` harness records as UnitRecords (column-wise through numpy: faster)."""
    dtype = np.dtype([(name, np.dtype(ctype)) for name, ctype in Record._fields_], align=True)
    assert dtype.itemsize == ctypes.sizeof(Record)
    arr = np.frombuffer(recs, dtype=dtype, count=n)
    if n and (arr["flags"] & 0x80).any():
        raise RuntimeError("the DDA's check port showed no record at a word boundary")
    top, size = 1 << params.word_bits - 1, 1 << params.word_bits
    sign = lambda col: np.where(col & top, col.astype(np.int64) - size, col).tolist()
    flags = arr["flags"]
    cols = (arr["cycle"].tolist(), arr["unit"].tolist(), sign(arr["y"]), sign(arr["r"]),
            [_CODES[c] for c in arr["dz"].tolist()], (flags & 1).astype(bool).tolist(),
            (flags & 2).astype(bool).tolist(), sign(arr["w"]),
            [_CODES[c] for c in arr["ch_dz"].tolist()], (flags & 4).astype(bool).tolist(),
            (flags & 8).astype(bool).tolist(), (flags & 16).astype(bool).tolist(),
            (flags & 32).astype(bool).tolist())
    return list(map(UnitRecord._make, zip(*cols)))


class DDAVerilatorEngine(Engine):
    name = "verilator"
    machine = "dda"
    rtl = vcd = vcd_window = upsets = True
    RTL = RTL
    fast_symbols = FAST_SYMBOLS
    # cycles per call into the harness: Python gets control back (Ctrl-C) about every 0.3 s,
    # or every few cycles while a waveform is written (about 4 MB of VCD a cycle)
    CHUNK = 2048
    VCD_CHUNK = 8

    def __init__(self, fault: str | None = None, trace_build: bool = False,
                 upset_build: bool = False, params: DDAParams = REPORT):
        """``upset_build``: ``prepare`` builds the upset variant too (else the first run with
        flips builds it). ``params``: the machine ``prepare`` builds (a run builds its
        program's, ``DDAProgram.params``)."""
        self.fault = fault
        self.trace_build = trace_build
        self.upset_build = upset_build
        self.params = params

    def library(self, trace: bool = False, progress=None, params: DDAParams | None = None):
        """The shared library this engine runs (the gate-level engine builds another)."""
        p = self.params if params is None else params
        return build(trace=trace, fault=self.fault, progress=progress, params=p)

    def upset_library(self, trace: bool = False, progress=None,
                      params: DDAParams | None = None) -> Path:
        """The upset build: the RTL's registers and memories writable, the flip schedule."""
        rtl = machine_for(self.params if params is None else params)
        config = verilator_config(rtl, verilog_text(rtl, self.fault))
        return build(trace=trace, fault=self.fault, progress=progress,
                     params=self.params if params is None else params, defines=("DDA_UPSETS",),
                     config=config)

    def _library_for(self, params: DDAParams, trace: bool, upsets: bool):
        """The library of machine ``params`` (the report's through the subclasses' own
        ``library``, which a gate-level engine replaces)."""
        params = params.structure
        if upsets:
            return self.upset_library(trace=trace) if params.is_report else \
                self.upset_library(trace=trace, params=params)
        return self.library(trace=trace) if params.is_report else \
            self.library(trace=trace, params=params)

    def prepare(self, progress=None, trace: bool = False) -> None:
        self._prepare(self.params, progress, trace)

    def _prepare(self, params, progress, trace) -> None:
        params = params.structure
        kw = {} if params.is_report else {"params": params}
        self.library(trace=trace or self.trace_build, progress=progress, **kw)
        if self.upset_build:
            self.upset_library(trace=trace or self.trace_build, progress=progress, **kw)

    def loaded(self, lib, handle) -> None:
        """Called after the images are loaded, before the run (the fault campaign's hook)."""

    def run(self, program, *, cycles=None, ad=(), reload=(), records=True, vcd=None,
            vcd_window=None, upsets=()) -> RunResult:
        n = check_cycles(cycles) + CYCLE_LOADS
        p = program.params
        upsets, flips = split_upsets(upsets, p)
        image = load_image(program)
        events = schedule(ad, p).events
        tracing = bool(vcd) or self.trace_build
        lib = _load(str(self._library_for(p, tracing, bool(flips))))
        window = vcd_window or (0, 2**63)
        h = lib.dda_create(vcd.encode() if vcd else None, window[0], window[1])
        try:
            lib.dda_load(h, _array(ctypes.c_uint8, (s for s, _, _ in image)),
                         _array(ctypes.c_uint8, (a for _, a, _ in image)),
                         _array(ctypes.c_uint64, (d for _, _, d in image)), len(image))
            self.loaded(lib, h)
            lib.dda_set_ad(h, _array(ctypes.c_int64, (e[0] for e in events)),
                           _array(ctypes.c_uint8, (e[1] for e in events)),
                           _array(ctypes.c_uint32, (e[2] & p.word_mask for e in events)),
                           len(events))
            flags = [0] * (n + 1)
            for k in reload:
                if 0 <= k <= n:
                    flags[k] = 1
            lib.dda_set_reload(h, _array(ctypes.c_uint8, flags), len(flags))
            lib.dda_set_upsets(h, _array(ctypes.c_uint64, (c for c, _ in upsets)),
                               _array(ctypes.c_uint8, (_UPSET_CODE[k] for _, k in upsets)),
                               len(upsets))
            if flips:
                rtl = machine_for(p)
                _set_flips(lib, h, flips, verilator_names(rtl, verilog_text(rtl, self.fault)))
            chunk = min(self.VCD_CHUNK if vcd else self.CHUNK, n) or 1
            recs = (Record * (chunk * p.units))()
            da_buf = (ctypes.c_int32 * (chunk * DA_CHANNELS))()
            out, da = [], []
            t0 = time.perf_counter()
            done = 0
            gc_was = gc.isenabled()
            gc.disable()              # many small records: the collector would rescan the heap
            try:
                while done < n:
                    k = min(chunk, n - done)
                    lib.dda_run(h, k, int(bool(records)), recs, da_buf)
                    if records:
                        out.extend(_records(recs, k * p.units, p))
                    flat = [signed(v, p) for v in da_buf[:k * DA_CHANNELS]]
                    da.extend(flat[i:i + DA_CHANNELS] for i in range(0, len(flat), DA_CHANNELS))
                    done += k
            finally:
                if gc_was:
                    gc.enable()
            dt = time.perf_counter() - t0
            clock = ctypes.c_uint64()
            y, r = (ctypes.c_uint32 * p.units)(), (ctypes.c_uint32 * p.units)()
            w, inc = (ctypes.c_uint32 * CHANNELS)(), (ctypes.c_uint8 * p.inc_addrs)()
            da_now, alarm = (ctypes.c_uint32 * DA_CHANNELS)(), ctypes.c_int()
            lib.dda_state(h, ctypes.byref(clock), y, r, w, inc, da_now, ctypes.byref(alarm))
            if flips:
                unreached(flips[len(flips) - lib.dda_flips_pending(h):], clock.value)
        finally:
            lib.dda_destroy(h)
        if vcd:
            rename_dollar_vars(vcd)
        state = {"clock": clock.value, "cycle": clock.value // p.cycle_clocks,
                 "y": [signed(v, p) for v in y], "r": [signed(v, p) for v in r],
                 "w": [signed(v, p) for v in w], "inc": [decode_increment(c & 3) for c in inc],
                 "cp": [bool(c >> 2 & 1) for c in inc],
                 "da": [signed(v, p) for v in da_now], "alarm": bool(alarm.value)}
        return RunResult(out, state, da, n * p.cycle_clocks / dt if dt > 0 else 0.0,
                         self.name)
