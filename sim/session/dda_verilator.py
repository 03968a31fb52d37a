"""The DDA's session on its RTL compiled by Verilator (report Section V.3): the session harness
(``sim/engines/harness/dda_session.cpp``, built by ``native.py``; a variant of the machine with
its sizes, as the DDA's engine builds it) runs to a clock, a number of units, a breakpoint or a
watch in one call (20 ms, 100,000 clocks, is one call), and every register, memory and shift
register of the design is read and written between calls: the MOS shift registers' words by
where the recirculating register holds them at the session's clock (``rtl.dda.shiftmem``'s
``ShiftView``).
"""

from __future__ import annotations

import ctypes

from alpha69.sim.engines.dda.common import load_image
from alpha69.sim.engines.dda.verilator import harness_defines
from alpha69.sim.session.dda import RTLDDA, VARS, parse_watch, record_dict
from alpha69.sim.session.native import Native, array

__all__ = ["VerilatorDDA", "Status"]

_REASONS = ("clock", "step", "break", "watch")
_INPUT = {"y": 1, "r": 2, "inc": 3}           # dda_session.h's upset-input kinds
_UNIT_KIND = {"y": 0, "cross": 1, "ovf": 2}


class Status(ctypes.Structure):            # dda_session.h's ds_status
    _fields_ = [("clock", ctypes.c_uint64), ("units", ctypes.c_uint64),
                ("cycle", ctypes.c_uint32), ("unit", ctypes.c_uint8), ("dz", ctypes.c_uint8),
                ("ch_dz", ctypes.c_uint8), ("flags", ctypes.c_uint8), ("y", ctypes.c_uint32),
                ("r", ctypes.c_uint32), ("w", ctypes.c_uint32), ("watch", ctypes.c_int32)]


def _types(lib) -> None:
    P, I, U8P = ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_uint8)
    I64P = ctypes.POINTER(ctypes.c_int64)
    lib.ds_load.argtypes = [P, U8P, U8P, ctypes.POINTER(ctypes.c_uint64), I]
    lib.ds_feed.argtypes = [P, ctypes.c_uint64, I, ctypes.c_uint32]
    lib.ds_set_reload.argtypes = [P, I]
    lib.ds_upset_input.argtypes = [P, ctypes.c_uint64, I]
    lib.ds_set_breaks.argtypes = [P, U8P, I]
    lib.ds_set_unit_watches.argtypes = [P, ctypes.POINTER(I), ctypes.POINTER(I), I64P, I64P, I]
    lib.ds_run.restype = I
    lib.ds_run.argtypes = [P, ctypes.c_uint64, ctypes.c_int64, ctypes.POINTER(Status)]


class VerilatorDDA(RTLDDA):
    engine = "verilator"

    def __init__(self, program, progress=None):
        super().__init__(program)
        p = self.params
        self.n = Native(self.rtl, "ds", Status, _types, progress, harness_defines(p), p.tag)
        image = load_image(self.program)
        self.n.call("load", array(ctypes.c_uint8, (s for s, _, _ in image)),
                    array(ctypes.c_uint8, (a for _, a, _ in image)),
                    array(ctypes.c_uint64, (d for _, _, d in image)), len(image))
        self._st = self.n.status()
        self._watch_ids: list[str] = []
        self._unit_watch_list: list = []

    @property
    def clock(self) -> int:
        return self._st.clock

    @property
    def steps_done(self) -> int:
        return self._st.units

    def _run(self, stop, steps):
        if self._unit_watch_list:
            self._sync_watches()            # a crossing counts from the Y it has now
        r = self.n.call("run", int(stop), -1 if steps is None else int(steps),
                        ctypes.byref(self._st))
        return _REASONS[r], (self._watch_ids[self._st.watch] if r == 3 else None)

    def _feed(self, clock, ch, value):
        self.n.call("feed", clock, ch, value & ((1 << self.params.word_bits) - 1))

    def _input(self, clock, kind):
        self.n.call("upset_input", clock, _INPUT[kind])

    def set_reload(self, every: int) -> None:
        super().set_reload(every)
        self.n.call("set_reload", int(every))

    def _sync_breaks(self):
        bits = [1 if u in self.breaks else 0 for u in range(self.units)]
        self.n.call("set_breaks", array(ctypes.c_uint8, bits), len(bits))

    def _sync_watches(self):
        cells, units, cell_names, unit_names = [], [], [], []
        y = self._words("y_memory.bits", self.read("y_memory.bits")) if any(
            parse_watch(n, self.units)[0] == "unit" for n in self.watches) else None
        for name in self.watches:
            w = parse_watch(name, self.units)
            if w[0] == "unit":
                units.append((w[1], _UNIT_KIND[w[2]], w[3], y[w[1]]))
                unit_names.append(name)
            else:
                cells.append(VARS[w[1]](w[2]))
                cell_names.append(name)
        self.n.set_watches(cells)
        cols = list(zip(*units)) or [(), (), (), ()]
        self.n.call("set_unit_watches", array(ctypes.c_int, cols[0]),
                    array(ctypes.c_int, cols[1]), array(ctypes.c_int64, cols[2]),
                    array(ctypes.c_int64, cols[3]), len(units))
        self._watch_ids = cell_names + unit_names
        self._unit_watch_list = units

    def _read_many(self, cells):
        return [self.n.read(t, w) for t, w in cells]

    def _poke(self, target, value, word=0):
        self.n.write(target, value, word)

    def _last_record(self):
        st = self._st
        return record_dict(st.flags, st.cycle, st.unit, st.y, st.r, st.dz, st.w, st.ch_dz,
                           self.params) if st.flags & 0x40 else None

    def clone(self) -> "VerilatorDDA":
        new = VerilatorDDA(self.program)
        new.n.copy_from(self.n)
        new._st, new.reload_every = new.n.status(), self.reload_every
        new._copy_common(self)
        return new

    def close(self):
        self.n.close()
