"""What both machines' lane engines (the WNC, report Section V.4; the DDA, V.3) share at run time:
the parsed netlist (cached), the library for a set of injection points (specialised per run, or
the generic build; ``sim/engines/build.py``'s ``build_lanes``), ctypes loading, the fault masks
and flip schedule handed to the harness, and :class:`Bound`, a lane engine shaped as a
one-copy engine.

Netlists: ``netlist_text=None`` takes the project's cached synthesis
(``alpha69.rtl.synth.synthesise(machine)``, the netlist ``alpha69 gates`` writes) and its MOS
modules text.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import time
from pathlib import Path

from alpha69.rtl.dda import MACHINE as DDA_RTL
from alpha69.rtl.synth import synthesise
from alpha69.rtl.wnc import MACHINE as WNC_RTL
from alpha69.sim.engines.base import Engine
from alpha69.sim.engines.build import build_lanes
from alpha69.sim.engines.lanes import codegen, faults as faultmod
from alpha69.sim.engines.lanes.netlist import parse
from alpha69.sim.engines.lanes.sites import all_points

__all__ = ["LaneBase", "Bound", "netlist_texts", "design_of", "RTL"]


CPP = Path(__file__).parent / "cpp"
RTL = {"wnc": WNC_RTL, "dda": DDA_RTL}


def netlist_texts(machine: str):
    """The netlist ``alpha69 gates`` writes for ``machine`` and its MOS modules' RTL."""
    s = synthesise(RTL[machine])
    return s.netlist_text, s.mos_modules_text


@functools.lru_cache(maxsize=8)
def _design(key: str, text: str, mos: str):
    return parse(text, mos)


def design_of(text: str, mos: str):
    return _design(hashlib.sha256((text + "\0" + mos).encode()).hexdigest(), text, mos)


@functools.lru_cache(maxsize=64)
def _cdll(path: str):
    return ctypes.CDLL(path)


def _u64(values):
    values = [int(v) for v in values]
    return (ctypes.c_uint64 * max(1, len(values)))(*values)


def _lane_words(mask: int, nw: int) -> list:
    return [(mask >> (64 * i)) & 0xFFFFFFFFFFFFFFFF for i in range(nw)]


class LaneBase(Engine):
    """``LaneEngine``'s machine-independent part. ``inject``: ``"batch"`` (default: a library
    compiled for exactly the run's stuck-at points; the fast path, a compile per new set of
    points), ``"all"`` (one generic library with every point, several times slower to run)."""
    name = "lanes"
    rtl = True
    fault_sites = True
    machine = ""
    prefix = ""
    opt = "-O3"               # g++ optimisation of the batch libraries (docs/gates.md)
    defines: tuple = ()       # extra macros of the C++ (tests: a ring's group limit)

    def __init__(self, netlist_text: str | None = None, mos_text: str | None = None,
                 lanes: int = 64, inject: str = "batch", progress=None):
        if lanes % 64 or lanes not in (64, 128, 256, 512):
            raise ValueError("lanes: 64, 128, 256 or 512")
        if netlist_text is None:
            netlist_text, default_mos = netlist_texts(self.machine)
            mos_text = default_mos if mos_text is None else mos_text
        self.text, self.mos = netlist_text, mos_text or ""
        self.lanes = lanes
        self.inject = inject
        self.progress = progress
        self.design = design_of(self.text, self.mos)
        self.last_build = None

    def bound(self, faults, **run_keywords) -> "Bound":
        """This engine with ``faults`` (and ``run_keywords``, e.g. ``fault_start``) fixed, as a
        one-result engine (:class:`Bound`)."""
        return Bound(self, faults, **run_keywords)

    def prepare(self, progress=None, trace: bool = False) -> None:
        """Build (or find) the fault-free library."""
        saved, self.progress = self.progress, progress or self.progress
        try:
            self.library([])
        finally:
            self.progress = saved

    def library(self, points: list):
        text = codegen.generate(self.design, points)
        path = build_lanes(self.machine, text, CPP / f"{self.machine}_lanes.cpp", [CPP],
                           lanes=self.lanes, opt=self.opt, defines=self.defines,
                           progress=self.progress)
        self.last_build = path
        lib = _cdll(str(path))
        P, I = ctypes.c_void_p, ctypes.c_int
        f = lambda name: getattr(lib, f"{self.prefix}_{name}")
        f("create").restype = P
        for name in ("destroy", "reset", "held_tick"):
            f(name).argtypes = [P]
        f("set_masks").argtypes = [P, ctypes.POINTER(ctypes.c_uint64), ctypes.POINTER(ctypes.c_uint64)]
        f("set_flips").argtypes = [P, I, ctypes.POINTER(ctypes.c_uint64), ctypes.POINTER(I),
                                   ctypes.POINTER(I), ctypes.POINTER(I),
                                   ctypes.POINTER(ctypes.c_uint64)]
        return lib

    def plan(self, faults):
        faults = list(faults or [])
        if len(faults) > self.lanes:
            raise ValueError(f"{len(faults)} fault entries for {self.lanes} lanes")
        if faults and faultmod.normalise(faults[0]):
            raise ValueError("lane 0 is the fault-free lane: its entry must be None")
        generic = all_points(self.design) if self.inject == "all" else None
        p = faultmod.plan(self.design, faults, self.lanes, generic)
        return p

    def start(self, lib, p, fault_start: str, load):
        """create, reset and load the machine; the stuck-at masks from power-on or after the
        load plus one held clock (``GatesEngine(faults=True)``'s ``<machine>_set_fault``)."""
        f = lambda name: getattr(lib, f"{self.prefix}_{name}")
        nw = self.lanes // 64
        h = f("create")()
        fa = [w for m in p.fa for w in _lane_words(m, nw)]
        fo = [w for m in p.fo for w in _lane_words(m, nw)]
        npt = f("npoint")()
        fa += [0xFFFFFFFFFFFFFFFF] * (npt * nw - len(fa))
        fo += [0] * (npt * nw - len(fo))
        if fault_start not in ("load", "power_on"):
            raise ValueError("fault_start: 'load' or 'power_on'")
        if fault_start == "power_on":
            f("set_masks")(h, _u64(fa), _u64(fo))
        f("reset")(h)
        load(h)
        if fault_start == "load" and p.points:
            f("held_tick")(h)
            f("set_masks")(h, _u64(fa), _u64(fo))
        fl = p.flips
        I = ctypes.c_int
        arr = lambda vals: (I * max(1, len(vals)))(*vals)
        f("set_flips")(h, len(fl), _u64(x[0] for x in fl), arr([x[1] for x in fl]),
                       arr([x[2] for x in fl]), arr([x[3] for x in fl]),
                       _u64(w for x in fl for w in _lane_words(x[4], nw)))
        return h


    def setup_library(self, lib) -> None:
        """Declare the ctypes signatures of a library of this machine (its module's)."""
        raise NotImplementedError

    def bench(self, clocks: int, faults=None) -> float:
        """Raw clocks per second of one pass (all lanes) with run high and nothing else."""
        p = self.plan(faults)
        lib = self.library(p.points)
        self.setup_library(lib)
        h = self.start(lib, p, "power_on", lambda h: None)
        f = lambda name: getattr(lib, f"{self.prefix}_{name}")
        try:
            t0 = time.perf_counter()
            f("bench")(h, clocks)
            return clocks / (time.perf_counter() - t0)
        finally:
            f("destroy")(h)


class Bound(Engine):
    """A lane engine with its lanes' faults (and ``run`` keywords) fixed, shaped as a one-copy
    engine: ``run(...)`` returns lane 0's result, so code written for one engine (a machine
    descriptor's ``fly``) drives every lane at once; ``results`` then holds every lane's."""

    def __init__(self, lanes_engine: LaneBase, faults, **run_keywords):
        self.inner = lanes_engine
        self.faults = faults
        self.keywords = run_keywords
        self.results: list = []
        self.name, self.machine = lanes_engine.name, lanes_engine.machine
        self.rtl, self.fault_sites, self.upsets = True, True, lanes_engine.upsets

    def prepare(self, progress=None, trace: bool = False) -> None:
        self.inner.prepare(progress)

    def run(self, *args, **kwargs):
        self.results = self.inner.run(*args, faults=self.faults, **self.keywords, **kwargs)
        return self.results[0]
