"""The lane-parallel gate engine of the DDA (report Section V.3): many copies of the netlist in
one pass (``cpp/dda_lanes.cpp``), lane 0 fault-free, the others with their own faults and, if
wanted, their own A/D words.

``DDALaneEngine(lanes=64).run(program, cycles=N, ad=[...], reload=..., records=True,
faults=[None, spec, ...])`` returns one ``DDALaneResult`` (a ``RunResult``) per lane with the meaning of the
project's DDA engines (``sim/engines/dda/common.py``). ``ad``: one event list
``[(clock, channel, value)]`` for all lanes, or a list of per-lane lists sharing their clocks
and channels (values may differ).
"""

from __future__ import annotations

import ctypes
import time
from dataclasses import dataclass

import numpy as np

from alpha69.errors import UserError
from alpha69.isa.dda.golden import UnitRecord, check_upsets
from alpha69.isa.dda.tables import decode_increment, signed
from alpha69.sim.engines.base import RunResult
from alpha69.sim.engines.dda.common import CYCLE_LOADS, check_cycles, load_image, schedule
from alpha69.sim.engines.lanes.runtime import LaneBase

__all__ = ["DDALaneEngine", "DDALaneResult"]

UNITS, CHANNELS, DA_CHANNELS, INC_ADDRS, CYCLE_CLOCKS = 48, 15, 8, 64, 960


@dataclass
class DDALaneResult(RunResult):
    """A DDA lane's run; ``error``: the "no record at a word boundary" that the project's DDA
    engines raise, which a faulted lane reports instead (records=True only), or None."""
    error: str | None = None


class Record(ctypes.Structure):
    _fields_ = [("cycle", ctypes.c_uint32), ("unit", ctypes.c_uint8), ("dz", ctypes.c_uint8),
                ("ch_dz", ctypes.c_uint8), ("flags", ctypes.c_uint8), ("y", ctypes.c_uint32),
                ("r", ctypes.c_uint32), ("w", ctypes.c_uint32)]


def _setup(lib):
    P, I, U64 = ctypes.c_void_p, ctypes.c_int, ctypes.c_uint64
    u8p, u32p = ctypes.POINTER(ctypes.c_uint8), ctypes.POINTER(ctypes.c_uint32)
    lib.dl_load.argtypes = [P, u8p, u8p, ctypes.POINTER(U64), I]
    lib.dl_set_ad.argtypes = [P, ctypes.POINTER(ctypes.c_int64), u8p, u32p, I]
    lib.dl_set_reload.argtypes = [P, u8p, I]
    lib.dl_set_upsets.argtypes = [P, ctypes.POINTER(U64), u8p, I]
    lib.dl_run.argtypes = [P, I, I, ctypes.POINTER(Record), ctypes.POINTER(ctypes.c_int32)]
    lib.dl_state.argtypes = [P, ctypes.POINTER(U64), u32p, u32p, u32p, u8p, u32p, ctypes.POINTER(I)]
    lib.dl_bench.restype = ctypes.c_double
    lib.dl_bench.argtypes = [P, U64]


def _arr(ctype, values):
    values = list(values)
    return (ctype * max(1, len(values)))(*values)


def _ad_table(ad, lanes):
    per_lane = isinstance(ad, (list, tuple)) and ad and isinstance(ad[0], (list, tuple)) \
        and ad[0] and isinstance(ad[0][0], (list, tuple))
    scheds = [schedule(a).events for a in ad] if per_lane else [schedule(ad).events]
    base = scheds[0]
    keys = [(c, ch) for c, ch, _ in base]
    vals = np.zeros((len(base), lanes), np.uint32)
    vals[:, :] = np.array([v & 0xFFFFF for _, _, v in base], np.uint32)[:, None]
    for l, ev in enumerate(scheds[1:], start=1):
        if [(c, ch) for c, ch, _ in ev] != keys:
            raise ValueError(f"lane {l}'s A/D schedule has other clocks or channels")
        vals[:, l] = [v & 0xFFFFF for _, _, v in ev]
    if per_lane:
        vals[:, 0] = [v & 0xFFFFF for _, _, v in base]
    return keys, vals


class DDALaneEngine(LaneBase):
    name = "lanes"
    machine = "dda"
    opt = "-O1"               # as fast as -O3 here, a quarter of the compile (docs/gates.md)
    upsets = True             # the RTL's upset inputs (the same in every lane)
    prefix = "dl"
    setup_library = staticmethod(_setup)
    CHUNK = 128                # cycles per call (Python gets control back: Ctrl-C)

    def run(self, program, *, cycles=None, ad=(), reload=(), records=True, upsets=(),
            faults=None, fault_start="load", da_array=False):
        """``da_array``: each lane's ``da`` as a numpy array (cycle ends x 8, int32) instead of
        lists (a 2-s flight of 512 lanes is 43 M words: about 2 GB as Python lists)."""
        n = check_cycles(cycles) + CYCLE_LOADS
        if not program.params.structure.is_report:     # the report's machine's netlist
            raise UserError(f"the gate lanes run the report's DDA, not {program.params.describe()}")
        upsets = check_upsets(upsets)
        image = load_image(program)
        p = self.plan(faults)
        lib = self.library(p.points)
        _setup(lib)
        L = self.lanes

        def load(h):
            lib.dl_load(h, _arr(ctypes.c_uint8, (s for s, _, _ in image)),
                        _arr(ctypes.c_uint8, (a for _, a, _ in image)),
                        _arr(ctypes.c_uint64, (d for _, _, d in image)), len(image))
        h = self.start(lib, p, fault_start, load)
        codes = [decode_increment(c) for c in range(4)]
        try:
            keys, vals = _ad_table(ad, L)
            vals = np.ascontiguousarray(vals)
            lib.dl_set_ad(h, _arr(ctypes.c_int64, (k[0] for k in keys)),
                          _arr(ctypes.c_uint8, (k[1] for k in keys)),
                          vals.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32)) if keys
                          else _arr(ctypes.c_uint32, [0]), len(keys))
            flags = [0] * (n + 1)
            for k in reload:
                if 0 <= k <= n:
                    flags[k] = 1
            lib.dl_set_reload(h, _arr(ctypes.c_uint8, flags), len(flags))
            kinds = {"y": 1, "r": 2, "inc": 3}
            lib.dl_set_upsets(h, _arr(ctypes.c_uint64, (c for c, _ in upsets)),
                              _arr(ctypes.c_uint8, (kinds[k] for _, k in upsets)), len(upsets))
            chunk = min(self.CHUNK, n) or 1
            recs = (Record * (L * chunk * UNITS if records else 1))()
            da_buf = np.zeros(L * chunk * DA_CHANNELS, np.int32)
            da_all = np.zeros((L, n, DA_CHANNELS), np.int32)
            out = [[] for _ in range(L)]
            errors = [None] * L
            dtype = np.dtype([(nm, np.dtype(t)) for nm, t in Record._fields_], align=True)
            t0 = time.perf_counter()
            done = 0
            while done < n:
                k = min(chunk, n - done)
                lib.dl_run(h, k, int(bool(records)), recs,
                           da_buf.ctypes.data_as(ctypes.POINTER(ctypes.c_int32)))
                # the harness lays out this call's k cycles lane after lane
                if records:
                    arr = np.frombuffer(recs, dtype=dtype)[:L * k * UNITS].reshape(L, k * UNITS)
                    for l in range(L):
                        if errors[l] is None:
                            try:
                                out[l].extend(_records(arr[l], UnitRecord, codes))
                            except RuntimeError as e:        # as the project's engines raise
                                errors[l] = str(e)
                da_all[:, done:done + k] = da_buf[:L * k * DA_CHANNELS].reshape(L, k, DA_CHANNELS)
                done += k
            dt = time.perf_counter() - t0
            da_all -= (da_all & 0x80000) << 1                # 20-bit words, signed
            clock = ctypes.c_uint64()
            y, r = (ctypes.c_uint32 * (L * UNITS))(), (ctypes.c_uint32 * (L * UNITS))()
            w, inc = (ctypes.c_uint32 * (L * CHANNELS))(), (ctypes.c_uint8 * (L * INC_ADDRS))()
            da_now, alarm = (ctypes.c_uint32 * (L * DA_CHANNELS))(), (ctypes.c_int * L)()
            lib.dl_state(h, ctypes.byref(clock), y, r, w, inc, da_now, alarm)
        finally:
            lib.dl_destroy(h)
        cps = n * CYCLE_CLOCKS / dt if dt > 0 else 0.0
        self.lane_clocks_per_second = cps * L
        res = []
        for l in range(len(faults) if faults else L):
            sl = lambda a, m: [signed(v) for v in a[l * m:(l + 1) * m]]
            ic = inc[l * INC_ADDRS:(l + 1) * INC_ADDRS]
            state = {"clock": clock.value, "cycle": clock.value // CYCLE_CLOCKS,
                     "y": sl(y, UNITS), "r": sl(r, UNITS), "w": sl(w, CHANNELS),
                     "inc": [decode_increment(c & 3) for c in ic],
                     "cp": [bool(c >> 2 & 1) for c in ic], "da": sl(da_now, DA_CHANNELS),
                     "alarm": bool(alarm[l])}
            da = da_all[l] if da_array else da_all[l].tolist()
            res.append(DDALaneResult(out[l], state, da, cps, self.name, error=errors[l]))
        return res


def _records(arr, UnitRecord, codes) -> list:
    if len(arr) and (arr["flags"] & 0x80).any():
        raise RuntimeError("the DDA's check port showed no record at a word boundary")
    sign = lambda col: np.where(col & 0x80000, col.astype(np.int64) - (1 << 20), col).tolist()
    f = arr["flags"]
    cols = (arr["cycle"].tolist(), arr["unit"].tolist(), sign(arr["y"]), sign(arr["r"]),
            [codes[c] for c in arr["dz"].tolist()], (f & 1).astype(bool).tolist(),
            (f & 2).astype(bool).tolist(), sign(arr["w"]),
            [codes[c] for c in arr["ch_dz"].tolist()], (f & 4).astype(bool).tolist(),
            (f & 8).astype(bool).tolist(), (f & 16).astype(bool).tolist(),
            (f & 32).astype(bool).tolist())
    return list(map(UnitRecord._make, zip(*cols)))
