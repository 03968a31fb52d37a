"""The lane-parallel gate engine of the whole-number computer (report Section V.4): many copies
of the netlist in one pass (``cpp/wnc_lanes.cpp``), lane 0 fault-free, every other lane with
its own faults and, if wanted, its own A/D words.

``WNCLaneEngine(lanes=64).run(rom, scratch, clocks=..., frames=..., io=..., readout=...,
trace=..., watch_pc=..., faults=[None, spec, ...])`` returns one ``RunResult`` per lane with
the meaning of the project's engines (``sim/engines/wnc/common.py``): retirement trace, final
state, D/A words per frame end, busy clocks per frame. ``io``: one ``IOSchedule`` for all lanes
or one per lane; per-lane schedules must share their (clock, address) sequence (the machine is
held for the same clocks in every lane), their words may differ.
"""

from __future__ import annotations

import ctypes
import time

import numpy as np

from alpha69.isa.wnc.golden import TraceRecord
from alpha69.isa.wnc.tables import FRAME_CLOCKS, SCRATCH_WORDS
from alpha69.sim.engines.base import RunResult
from alpha69.sim.engines.lanes.runtime import LaneBase
from alpha69.sim.engines.wnc.common import busy_frames, check_image, stop_clock

__all__ = ["WNCLaneEngine"]

class Record(ctypes.Structure):
    _fields_ = [("clock", ctypes.c_uint64), ("clocks", ctypes.c_uint32),
                ("interrupt", ctypes.c_uint8), ("ext_valid", ctypes.c_uint8),
                ("write_valid", ctypes.c_uint8), ("write_addr", ctypes.c_uint8),
                ("pc", ctypes.c_uint16), ("word", ctypes.c_uint16), ("ext", ctypes.c_uint16),
                ("a", ctypes.c_uint16), ("mq", ctypes.c_uint16), ("x", ctypes.c_uint16)]


def _setup(lib):
    P, I, U64 = ctypes.c_void_p, ctypes.c_int, ctypes.c_uint64
    u16p, u8p, ip = ctypes.POINTER(ctypes.c_uint16), ctypes.POINTER(ctypes.c_uint8), ctypes.POINTER(I)
    lib.wl_load.argtypes = [P, u16p, I, u16p, I]
    lib.wl_set_io.argtypes = [P, ctypes.POINTER(U64), u8p, u16p, I]
    lib.wl_set_readout.argtypes = [P, u8p, I]
    lib.wl_set_watch.argtypes = [P, I]
    lib.wl_run.restype = I
    lib.wl_run.argtypes = [P, U64, U64, I, ctypes.POINTER(Record), I, ip, u16p, I, ip]
    lib.wl_clock.restype = U64
    lib.wl_clock.argtypes = [P]
    lib.wl_busy.restype = I
    lib.wl_busy.argtypes = [P, I, ctypes.POINTER(ctypes.c_uint32), I]
    lib.wl_state.argtypes = [P, ctypes.POINTER(U64), u16p, u16p, u16p, u16p]
    lib.wl_bench.restype = ctypes.c_double
    lib.wl_bench.argtypes = [P, U64]


def _arr(ctype, values):
    values = list(values)
    return (ctype * max(1, len(values)))(*values)


def _io_table(io, lanes):
    """(clocks, addrs, values[n][lanes]) from one IOSchedule or one per lane."""
    if io is None:
        return [], [], np.zeros((0, lanes), np.uint16)
    scheds = list(io) if isinstance(io, (list, tuple)) else [io]
    base = scheds[0].events
    keys = [(max(0, c), a) for c, a, _ in base]
    vals = np.zeros((len(base), lanes), np.uint16)
    vals[:, :] = np.array([v for _, _, v in base], np.uint16)[:, None]
    if len(scheds) > 1:
        if len(scheds) > lanes:
            raise ValueError("more I/O schedules than lanes")
        for l, s in enumerate(scheds):
            if [(max(0, c), a) for c, a, _ in s.events] != keys:
                raise ValueError(f"lane {l}'s I/O schedule has other clocks or addresses")
            vals[:, l] = [v for _, _, v in s.events]
    return [k[0] for k in keys], [k[1] for k in keys], vals


class WNCLaneEngine(LaneBase):
    name = "lanes"
    machine = "wnc"
    prefix = "wl"
    setup_library = staticmethod(_setup)
    REC_CAP = 1 << 14          # records per lane per call
    SLICE = 1 << 18            # clocks per call at most: Ctrl-C acts within about a second

    def run(self, rom, scratch=None, *, clocks=None, instructions=None, frames=None, io=None,
            readout=None, trace=True, watch_pc=None, faults=None, fault_start="load"):
        if instructions is not None:
            raise NotImplementedError("the lane engine stops at a clock, not at an instruction")
        stop = stop_clock(clocks, frames, instructions)
        rom, scratch = check_image(rom, scratch)
        p = self.plan(faults)
        lib = self.library(p.points)
        _setup(lib)
        L = self.lanes

        def load(h):
            lib.wl_load(h, _arr(ctypes.c_uint16, rom), len(rom), _arr(ctypes.c_uint16, scratch),
                        len(scratch))
        h = self.start(lib, p, fault_start, load)
        try:
            ioc, ioa, iov = _io_table(io, L)
            vals = np.ascontiguousarray(iov, dtype=np.uint16)
            lib.wl_set_io(h, _arr(ctypes.c_uint64, ioc), _arr(ctypes.c_uint8, ioa),
                          vals.ctypes.data_as(ctypes.POINTER(ctypes.c_uint16)) if len(ioc)
                          else _arr(ctypes.c_uint16, [0]), len(ioc))
            readout = list(readout or [])
            lib.wl_set_readout(h, _arr(ctypes.c_uint8, readout), len(readout))
            lib.wl_set_watch(h, -1 if watch_pc is None else int(watch_pc))
            cap = self.REC_CAP if trace else 1
            recs = (Record * (L * cap))()
            nread = max(1, len(readout))
            fcap = nread * 512
            fbuf = np.zeros(L * fcap, np.uint16)
            nr, nf = (ctypes.c_int * L)(), (ctypes.c_int * L)()
            traces = [[] for _ in range(L)]
            got = [[] for _ in range(L)]
            stop_c = 2**63 if stop == float("inf") else int(stop)
            t0 = time.perf_counter()
            while True:
                slice_end = lib.wl_clock(h) + self.SLICE
                status = lib.wl_run(h, stop_c, slice_end, int(bool(trace)), recs, cap, nr,
                                    fbuf.ctypes.data_as(ctypes.POINTER(ctypes.c_uint16)), fcap, nf)
                if trace:
                    arr = np.frombuffer(recs, dtype=_dtype()).reshape(L, cap)
                    for l in range(L):
                        traces[l].extend(_records(arr[l, :nr[l]], TraceRecord))
                if readout:
                    fb = fbuf.reshape(L, fcap)
                    for l in range(L):
                        row = fb[l, :nf[l]].tolist()
                        got[l].extend(row[i:i + len(readout)] for i in range(0, len(row), len(readout)))
                if status == 0:
                    break
            dt = time.perf_counter() - t0
            clock = ctypes.c_uint64()
            pc, a, mq = (ctypes.c_uint16 * L)(), (ctypes.c_uint16 * L)(), (ctypes.c_uint16 * L)()
            mem = (ctypes.c_uint16 * (L * SCRATCH_WORDS))()
            lib.wl_state(h, ctypes.byref(clock), pc, a, mq, mem)
            nbusy = clock.value // FRAME_CLOCKS + 1
            bbuf = (ctypes.c_uint32 * nbusy)()
            busy = []
            for l in range(L):
                nb = lib.wl_busy(h, l, bbuf, nbusy)
                busy.append([None if v == 0xFFFFFFFF else v for v in bbuf[:nb]])
        finally:
            lib.wl_destroy(h)
        cps = clock.value / dt if dt > 0 else 0.0
        out = []
        for l in range(len(faults) if faults else L):
            state = {"clock": clock.value, "pc": pc[l], "a": a[l], "mq": mq[l],
                     "mem": list(mem[l * SCRATCH_WORDS:(l + 1) * SCRATCH_WORDS])}
            out.append(RunResult(traces[l], state, got[l], cps, self.name,
                                 busy_frames(busy[l], watch_pc, clock.value)))
        self.lane_clocks_per_second = cps * L
        return out


def _dtype():
    d = np.dtype([(n, np.dtype(t)) for n, t in Record._fields_], align=True)
    assert d.itemsize == ctypes.sizeof(Record)
    return d


def _records(arr, TraceRecord) -> list:
    cols = [arr[n].tolist() for n, _ in Record._fields_]
    return [TraceRecord("interrupt" if i else "retire", c, n, pc, w, e if ev else None, a, mq, x,
                        (wa, a) if wv else None)
            for c, n, i, ev, wv, wa, pc, w, e, a, mq, x in zip(*cols)]
