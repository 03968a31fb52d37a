"""The DDA's RTL whole (``rtl/dda``, report Section V.3.6, Figure 28): 960 clocks a cycle on both
RTL engines and the check port's timing, VCD time labels, the Verilog export, ``alpha69 exec
--machine dda`` on every engine, and the Verilator harness's fast path.
"""

from __future__ import annotations

import argparse
import re

from amaranth.sim import Simulator

from alpha69.isa.dda.tables import (CYCLE_CLOCKS, DT_ADDR, INTEGRATORS, UNITS, DDAProgram,
                                    encode_program_word)
from alpha69.sim.engines.build import fast_path_available
from alpha69.sim.engines.dda.verilator import FAST_SYMBOLS, build
from lockstep import engine_of


def simulate(dut, bench):
    sim = Simulator(dut)
    sim.add_clock(200e-9)
    sim.add_testbench(bench)
    sim.run()


def busy_program() -> DDAProgram:
    """Every unit wired: a chain of integrators on dt and each other, servos summing them."""
    p = DDAProgram()
    for u in range(UNITS):
        src = [(u - 1) % UNITS, (u + 7) % UNITS, 48 + u % 15, DT_ADDR]
        if u < INTEGRATORS:
            p.program[u] = encode_program_word((src[3], u % 3 == 0), [(src[0], False),
                                                                     (src[2], u % 2 == 1)],
                                               u % 2 == 0)
        else:
            p.program[u] = encode_program_word((src[1], False) if u % 2 else None,
                                               [(src[0], True), (src[2], False), (src[3], False)])
        p.scale[u] = (u * 997 + 13) % 4001 - 2000
        p.y0[u] = (u * 7919) % 20001 - 10000
        p.r0[u] = 0 if u >= INTEGRATORS else (u * 104729) % 200001 - 100000
    p.w0 = [c * 11 - 70 for c in range(15)]
    p.da_map = [0, 5, 17, 31, 32, 40, 47, 3]
    return p


def test_cycle_is_960_clocks_and_check_port_timing():
    """In the Amaranth simulator: the check port shows unit u's record on the clock after the
    word's last bit (clock 960k + 20u + 20), for exactly one clock; word 0 starts again at clock
    960; the power-up load cycle ends there."""
    from alpha69.rtl.dda import DDA
    dut = DDA()
    valid_at, load_at, word0_at = [], [], []

    async def bench(ctx):
        ctx.set(dut.run, 1)
        for clock in range(2 * CYCLE_CLOCKS + 1):
            if ctx.get(dut.check.valid):
                valid_at.append((clock, ctx.get(dut.check.unit), ctx.get(dut.check.load)))
            if ctx.get(dut.word_count) == 0 and ctx.get(dut.bit_count) == 0:
                word0_at.append(clock)
            await ctx.tick()

    simulate(dut, bench)
    assert word0_at == [0, CYCLE_CLOCKS, 2 * CYCLE_CLOCKS]
    assert [c for c, _, _ in valid_at] == [20 * (k + 1) for k in range(2 * UNITS)]
    assert [u for _, u, _ in valid_at] == list(range(UNITS)) * 2
    assert [ld for _, _, ld in valid_at] == [1] * UNITS + [0] * UNITS
    del load_at


def test_engines_run_960_clocks_per_cycle(dda_rtl_engine):
    cycles = 1 if dda_rtl_engine.name == "amaranth" else 25
    r = dda_rtl_engine.run(busy_program(), cycles=cycles, ad=[(5, 3, 40)])
    assert r.state["clock"] == (cycles + 1) * CYCLE_CLOCKS == r.state["cycle"] * CYCLE_CLOCKS
    assert len(r.records) == (cycles + 1) * UNITS and len(r.da) == cycles + 1
    assert [(x.cycle, x.unit) for x in r.records] == [(k, u) for k in range(cycles + 1)
                                                     for u in range(UNITS)]
    want = engine_of("dda", "golden").run(busy_program(), cycles=cycles, ad=[(5, 3, 40)])
    assert r.records == want.records and r.state == want.state and r.da == want.da


def vcd_clock(path):
    """(timescale in seconds, the times of clk's rising edges, variable names) of a VCD, read
    with pyvcd's tokenizer (which also proves the file parses)."""
    from vcd.reader import TokenKind, tokenize
    scale, clk_id, rises, now, names = None, None, [], 0, []
    units = {"s": 1, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "ps": 1e-12, "fs": 1e-15}
    with open(path, "rb") as f:
        for tok in tokenize(f):
            if tok.kind is TokenKind.TIMESCALE:
                scale = tok.timescale.magnitude.value * units[tok.timescale.unit.value]
            elif tok.kind is TokenKind.VAR:
                names.append(tok.var.reference)
                if tok.var.reference == "clk" and clk_id is None:
                    clk_id = tok.var.id_code
            elif tok.kind is TokenKind.CHANGE_TIME:
                now = tok.time_change
            elif tok.kind is TokenKind.CHANGE_SCALAR and tok.scalar_change.id_code == clk_id:
                if tok.scalar_change.value == "1":
                    rises.append(now)
    return scale, rises, names


def test_verilator_vcd_is_labelled_200ns_per_clock(dda_verilator, tmp_path):
    path = tmp_path / "dda.vcd"
    engine_of("dda", "verilator", trace_build=True).run(
        busy_program(), cycles=0, vcd=str(path), vcd_window=(0, 100))
    scale, rises, names = vcd_clock(path)
    assert scale == 1e-9 and len(rises) > 50
    assert {b - a for a, b in zip(rises, rises[1:])} == {200}
    assert "word_count" in names and not any(n.startswith("$") for n in names)


def test_amaranth_vcd_parses_and_has_200ns_clock(tmp_path):
    path = tmp_path / "dda.vcd"
    engine_of("dda", "amaranth").run(busy_program(), cycles=0, vcd=str(path))
    scale, rises, names = vcd_clock(path)
    periods = {round((b - a) * scale * 1e9, 6) for a, b in zip(rises, rises[1:])}
    assert periods == {200.0} and len(rises) >= CYCLE_CLOCKS
    assert "word_count" in names and not any(n.startswith("$") for n in names)


def test_verilog_export_and_cli(tmp_path, capsys):
    from alpha69.cli import rtl as rtl_commands
    parser = argparse.ArgumentParser()
    rtl_commands.register(parser.add_subparsers())
    args = parser.parse_args(["verilog", "--machine", "dda", "-o", str(tmp_path)])
    assert args.func(args) == 0
    text = (tmp_path / "dda.v").read_text()
    assert re.search(r"^module top\(", text, re.M)
    for port in ("check__valid", "check__y", "da_data", "run", "reload", "load_data"):
        assert port in text


def test_cli_exec_dda_image_same_on_every_engine(tmp_path, dda_verilator, capsys):
    from alpha69.asm.dda.image import write_image
    from alpha69.cli import main
    image = tmp_path / "busy.img"
    write_image(busy_program(), image)
    outputs = {}
    for engine in ("golden", "verilator"):
        assert main(["exec", "--machine", "dda", str(image), "--cycles", "3",
                     "--engine", engine]) == 0
        outputs[engine] = capsys.readouterr().out
    assert outputs["golden"] == outputs["verilator"]
    want = engine_of("dda", "golden").run(busy_program(), cycles=3)
    assert f"clock {4 * CYCLE_CLOCKS} " in outputs["golden"]
    assert f"da0 = {want.state['da'][0]:8d}" in outputs["golden"]
    assert main(["exec", "--machine", "dda", str(image), "--clocks", "9"]) == 1
    assert "--cycles" in capsys.readouterr().err


def test_fast_path_needs_the_dda_phases(dda_verilator):
    """The harness's inner-word evaluation uses two more Verilator internals than the WNC's; the
    build compiles it only where they exist (else the public eval(): slower, never broken)."""
    import ctypes
    wnc_only = "__Vtrigprevexpr___TOP__clk__0 Vtop___024root___eval"
    both = wnc_only + " Vtop___024root___eval_phase__act Vtop___024root___eval_phase__nba"
    assert fast_path_available(wnc_only) and not fast_path_available(wnc_only, FAST_SYMBOLS)
    assert fast_path_available(both, FAST_SYMBOLS)
    lib_path = build()
    lib = ctypes.CDLL(str(lib_path))
    assert lib.dda_fast_path() == int((lib_path.parent / "fast_path").read_text())
