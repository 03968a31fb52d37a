"""The stepping sessions' Verilator builds (report Section V: the WNC of V.4, the DDA of V.3):
the machine's exported Verilog with its session harness (``sim/engines/harness/wnc_session.cpp``,
``dda_session.cpp``), every register and memory of the design writable (``rtl.state``'s
``public_flat_rw`` configuration), built and cached by the project's one mechanism
(``sim/engines/build.py``, ``alpha69.buildcache``) as a variant of its own: the build is asked
for a copy of the machine's ``rtl.Machine`` named ``<machine>_session``, so it compiles the
harness files of that name beside ``common.h`` (and the cache key covers them).

``Native`` is one loaded session: the harness's handle, the design's variables by their
``rtl.state`` names (read and written as whole numbers, any width), and the calls the engines'
session classes share.
"""

from __future__ import annotations

import ctypes
import dataclasses
import functools
from pathlib import Path

from alpha69.rtl.export import verilog_text
from alpha69.rtl.state import targets, verilator_config, verilator_names
from alpha69.sim.engines.build import build

__all__ = ["session_library", "load_library", "Native", "array"]

# the generated internals the harnesses' word-time fast path uses besides build.FAST_SYMBOLS
FAST_SYMBOLS = (r"\bVtop___024root___eval_phase__act\b", r"\bVtop___024root___eval_phase__nba\b")


@functools.lru_cache(maxsize=None)
def _session_machine(rtl):
    """The machine's RTL under the session variant's name (the harness files it builds with)."""
    return dataclasses.replace(rtl, name=f"{rtl.name}_session")


def session_library(rtl, progress=None, defines: tuple[str, ...] = (), tag: str = "") -> Path:
    """The session build of ``rtl`` (an ``alpha69.rtl.Machine``), built or found in the cache
    (``defines``, ``tag``: a variant's harness sizes and cache name, as its engine builds)."""
    text = verilog_text(rtl)
    return build(_session_machine(rtl), progress=progress, fast_symbols=FAST_SYMBOLS,
                 config=verilator_config(rtl, text), defines=defines, tag=tag)


def array(ctype, values):
    values = list(values)
    return (ctype * max(1, len(values)))(*values)


@functools.lru_cache(maxsize=None)
def load_library(path: str, prefix: str, status, extra):
    """The shared library at ``path`` with the common calls of the ``prefix`` harness typed
    (``status``: its status structure; ``extra(lib)`` types the machine's own)."""
    lib = ctypes.CDLL(path)
    P, I, U8P, IP = ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_uint8), \
        ctypes.POINTER(ctypes.c_int)
    f = functools.partial(getattr, lib)
    f(f"{prefix}_create").restype = P
    f(f"{prefix}_create").argtypes = []
    f(f"{prefix}_destroy").argtypes = [P]
    f(f"{prefix}_var").restype = I
    f(f"{prefix}_var").argtypes = [P, ctypes.c_char_p, ctypes.c_char_p, IP, IP]
    f(f"{prefix}_read").restype = I
    f(f"{prefix}_read").argtypes = [P, I, I, U8P, I]
    f(f"{prefix}_write").restype = I
    f(f"{prefix}_write").argtypes = [P, I, I, U8P, I]
    f(f"{prefix}_set_watches").argtypes = [P, IP, IP, I]
    f(f"{prefix}_status_of").argtypes = [P, ctypes.POINTER(status)]
    f(f"{prefix}_pending").restype = I
    f(f"{prefix}_pending").argtypes = [P]
    f(f"{prefix}_fast_path").restype = I
    f(f"{prefix}_copy").argtypes = [P, P]
    extra(lib)
    return lib


class Native:
    """One harness instance of the session build: ``read``/``write`` any ``rtl.state`` target
    (word ``word`` of a memory) as a whole number; ``call(name, ...)`` the harness's
    ``<prefix>_<name>``."""

    def __init__(self, rtl, prefix: str, status, extra, progress=None, defines=(), tag=""):
        self.rtl, self.prefix = rtl, prefix
        self.lib = load_library(str(session_library(rtl, progress, tuple(defines), tag)), prefix,
                                status, extra)
        self.handle = getattr(self.lib, f"{prefix}_create")()
        self.status_type = status
        self.targets = {t.name: t for t in targets(rtl)}
        self._names = verilator_names(rtl, verilog_text(rtl))
        self._ids: dict[str, tuple[int, int]] = {}
        self._buf = (ctypes.c_uint8 * 256)()

    def call(self, name: str, *args):
        return getattr(self.lib, f"{self.prefix}_{name}")(self.handle, *args)

    def var(self, target: str) -> tuple[int, int]:
        """(harness id, bytes a word) of ``target``."""
        got = self._ids.get(target)
        if got is None:
            scope, var = self._names[target]
            bits, words = ctypes.c_int(), ctypes.c_int()
            i = self.call("var", scope.encode(), var.encode(), ctypes.byref(bits),
                          ctypes.byref(words))
            if i < 0:
                raise RuntimeError(f"the session build has no writable {target} ({scope}.{var})")
            got = self._ids[target] = (i, (bits.value + 7) // 8)
        return got

    def read(self, target: str, word: int = 0) -> int:
        i, n = self.var(target)
        if self.call("read", i, word, self._buf, n) != 0:
            raise IndexError(f"{target} has no word {word}")
        return int.from_bytes(bytes(self._buf[:n]), "little")

    def write(self, target: str, value: int, word: int = 0) -> None:
        i, n = self.var(target)
        t = self.targets[target]
        data = (value & ((1 << t.width) - 1)).to_bytes(n, "little")
        buf = (ctypes.c_uint8 * n).from_buffer_copy(data)
        if self.call("write", i, word, buf, n) != 0:
            raise IndexError(f"{target} has no word {word}")

    def set_watches(self, cells: list[tuple[str, int]]) -> None:
        ids = [self.var(t)[0] for t, _ in cells]
        self.call("set_watches", array(ctypes.c_int, ids),
                  array(ctypes.c_int, (w for _, w in cells)), len(cells))

    def copy_from(self, other: "Native") -> None:
        """Every register and memory of ``other``'s design, then its harness's counters."""
        for t in self.targets.values():
            for w in range(t.words):
                self.write(t.name, other.read(t.name, w), w)
        getattr(self.lib, f"{self.prefix}_copy")(self.handle, other.handle)

    def status(self):
        st = self.status_type()
        self.call("status_of", ctypes.byref(st))
        return st

    def close(self) -> None:
        if self.handle:
            getattr(self.lib, f"{self.prefix}_destroy")(self.handle)
            self.handle = None

    def __del__(self):
        try:
            self.close()
        except Exception:           # at interpreter exit the library may be gone already
            pass
