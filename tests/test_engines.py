"""The build-and-cache mechanism (sim/engines/build.py): a Verilator release without the internals
the harnesses' fast path uses still gets a working simulator (the public-API fallback), and it
runs both machines exactly as the fast path does."""

from __future__ import annotations

from pathlib import Path

from alpha69.rtl.dda import MACHINE as DDA_RTL
from alpha69.rtl.wnc import MACHINE as WNC_RTL
from alpha69.sim.engines.build import FAST_SYMBOLS, build, fast_path_available
from alpha69.sim.engines.dda.verilator import DDAVerilatorEngine
from alpha69.sim.engines.wnc.verilator import VerilatorEngine

ROOT = Path(__file__).resolve().parents[1]


class _PublicWNC(VerilatorEngine):
    def library(self, trace: bool = False, progress=None):
        return build(WNC_RTL, trace=trace, fast_path=False)


class _PublicDDA(DDAVerilatorEngine):
    def library(self, trace: bool = False, progress=None):
        return build(DDA_RTL, trace=trace, fast_path=False, fast_symbols=self.fast_symbols)


def test_fast_path_check_needs_every_internal_name():
    assert not fast_path_available("")
    assert not fast_path_available("void Vtop___024root___eval(Vtop___024root*);")
    every = " ".join(p.replace("\\b", " ") for p in FAST_SYMBOLS)
    assert fast_path_available(every)
    assert not fast_path_available(every, DDAVerilatorEngine.fast_symbols)    # the DDA's own


def test_public_api_build_is_cached_apart_and_says_so():
    fast, public = build(WNC_RTL), build(WNC_RTL, fast_path=False)
    assert fast != public
    assert (public.parent / "fast_path").read_text().strip() == "0"


def test_wnc_public_api_build_runs_identically():
    from alpha69.asm.wnc.assembler import assemble_file
    image = assemble_file(str(ROOT / "firmware" / "wnc" / "examples" / "poly.s"))
    a = VerilatorEngine().run(image.rom, frames=2)
    b = _PublicWNC().run(image.rom, frames=2)
    assert a.records and a.records == b.records and a.state == b.state


def test_dda_public_api_build_runs_identically():
    from alpha69.asm.dda.patch import assemble_patch_file
    prog = assemble_patch_file(ROOT / "firmware" / "dda" / "divide.dda").program
    ad = [(960, 0, 100), (960, 1, 800), (960 * 50 + 7, 1, 400)]
    a = DDAVerilatorEngine().run(prog, cycles=120, ad=ad)
    b = _PublicDDA().run(prog, cycles=120, ad=ad)
    assert a.records and a.records == b.records and a.state == b.state and a.da == b.da
