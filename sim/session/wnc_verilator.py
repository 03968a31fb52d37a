"""The whole-number computer's session on its RTL compiled by Verilator (report Section V.4):
the session harness (``sim/engines/harness/wnc_session.cpp``, built by ``native.py``) runs to a
clock, a number of instructions, a breakpoint or a watch in one call (a 20 ms frame is one call:
the front panel keeps up with real time), and every register and scratchpad word of the design
is read and written between two calls.
"""

from __future__ import annotations

import ctypes

from alpha69.isa.wnc.tables import ROM_WORDS
from alpha69.rtl.state import targets
from alpha69.rtl.wnc import MACHINE as RTL
from alpha69.sim.session.native import Native, array
from alpha69.sim.session.wnc import RTLWNC, watch_cell

__all__ = ["VerilatorWNC", "Status"]

_REASONS = ("clock", "step", "break", "watch")


class Status(ctypes.Structure):            # wnc_session.h's ws_status
    _fields_ = [("clock", ctypes.c_uint64), ("retired", ctypes.c_uint64),
                ("last_clock", ctypes.c_uint64), ("last_clocks", ctypes.c_uint32),
                ("last_pc", ctypes.c_uint16), ("last_word", ctypes.c_uint16),
                ("last_ext", ctypes.c_uint16), ("last_ext_valid", ctypes.c_uint8),
                ("last_interrupt", ctypes.c_uint8), ("watch", ctypes.c_int32),
                ("fetch_pc", ctypes.c_int32)]


def _types(lib) -> None:
    P, I, U16P = ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_uint16)
    lib.ws_load.argtypes = [P, U16P, I, U16P, I]
    lib.ws_feed.argtypes = [P, ctypes.c_uint64, I, ctypes.c_uint16]
    lib.ws_set_breaks.argtypes = [P, ctypes.POINTER(ctypes.c_uint8)]
    lib.ws_run.restype = I
    lib.ws_run.argtypes = [P, ctypes.c_uint64, ctypes.c_int64, ctypes.POINTER(Status)]


class VerilatorWNC(RTLWNC):
    engine = "verilator"
    registers = tuple(t.name for t in targets(RTL) if t.kind == "ff")

    def __init__(self, rom, scratch=None, image=None, progress=None):
        super().__init__(rom, scratch, image)
        self.n = Native(RTL, "ws", Status, _types, progress)
        self.n.call("load", array(ctypes.c_uint16, self.rom), len(self.rom),
                    array(ctypes.c_uint16, self.scratch), len(self.scratch))
        self._st = self.n.status()
        self._has_last = False

    @property
    def clock(self) -> int:
        return self._st.clock

    @property
    def steps_done(self) -> int:
        return self._st.retired

    def _run(self, stop, steps):
        r = self.n.call("run", int(stop), -1 if steps is None else int(steps),
                        ctypes.byref(self._st))
        self._has_last = self._has_last or self._st.last_clocks > 0
        return _REASONS[r], (self.watches[self._st.watch] if r == 3 else None)

    def _feed(self, clock, addr, value):
        self.n.call("feed", clock, addr, value)

    def _sync_breaks(self):
        bits = [1 if a in self.breaks else 0 for a in range(ROM_WORDS)]
        self.n.call("set_breaks", array(ctypes.c_uint8, bits))

    def _sync_watches(self):
        self.n.set_watches([watch_cell(n) for n in self.watches])

    def _read_many(self, cells):
        return [self.n.read(t, w) for t, w in cells]

    def _poke(self, target, value, word=0):
        self.n.write(target, value, word)

    def _last_and_fetch(self):
        st = self._st
        last = None if not self._has_last else {
            "pc": st.last_pc, "word": st.last_word,
            "ext": st.last_ext if st.last_ext_valid else None, "clock": st.last_clock,
            "clocks": st.last_clocks, "interrupt": bool(st.last_interrupt)}
        return last, (None if st.fetch_pc < 0 else st.fetch_pc)

    def clone(self) -> "VerilatorWNC":
        new = VerilatorWNC(self.rom, self.scratch, self.image)
        new.n.copy_from(self.n)
        new._st, new._has_last = new.n.status(), self._has_last
        new._copy_common(self)
        return new

    def close(self):
        self.n.close()
