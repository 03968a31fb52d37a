"""Unit-level checks of the whole-number computer's RTL (report Section V.4): the serial adder
cell, the sequencer table against ``isa.tables.phases()``, the absence of any multi-bit adder in
the arithmetic unit, the Verilog export and the CLI subcommands.
"""

from __future__ import annotations

import argparse
import re

import pytest
from amaranth.back import rtlil
from amaranth.sim import Simulator
from hypothesis import example, given, settings, strategies as st

from alpha69.isa.wnc.tables import EXTENDED, FIELDS, ORDER_FIELD_BITS, Phase, phases
from alpha69.rtl.wnc.arith import ArithmeticUnit
from alpha69.rtl.wnc.sequencer import STEP_BITS, phase_chart, sequence_table
from alpha69.rtl.serial_adder import SerialAdder


def serial_sum(a: int, b: int, sub: bool, inc: bool = False, fault=None) -> tuple[int, int]:
    """Stream two 16-bit words through the cell, LSB first; return (sum, sign of 17-bit sum)."""
    dut = SerialAdder(fault=fault)
    out = {}

    async def bench(ctx):
        total, top = 0, 0
        for t in range(16):
            ctx.set(dut.a, (a >> t) & 1)
            ctx.set(dut.b, (b >> t) & 1)
            ctx.set(dut.sub, sub)
            ctx.set(dut.inc, inc)
            ctx.set(dut.first, t == 0)
            s = ctx.get(dut.sum)
            total |= s << t
            if t == 15:
                top = s ^ ctx.get(dut.carry_in) ^ ctx.get(dut.carry_out)
            await ctx.tick()
        out["r"] = (total, top)

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
    return out["r"]


def signed(w):
    return w - 0x10000 if w & 0x8000 else w


@settings(max_examples=60)
@example(0x8000, 0x8000, True)
@example(0x8000, 0x0001, True)
@example(0x7FFF, 0x7FFF, False)
@given(st.integers(0, 0xFFFF), st.integers(0, 0xFFFF), st.booleans())
def test_serial_adder_cell(a, b, sub):
    total, top = serial_sum(a, b, sub)
    exact = signed(a) - signed(b) if sub else signed(a) + signed(b)
    assert total == exact & 0xFFFF
    assert top == (exact < 0)          # the 17th bit the multiply keeps in E


def test_serial_adder_increment_and_fault():
    assert serial_sum(41, 0, False, inc=True)[0] == 42
    assert serial_sum(100, 58, True, fault="carry")[0] == 41        # A - B - 1


def test_sequencer_table_is_phases():
    table = sequence_table()
    for code in range(1 << ORDER_FIELD_BITS):
        for ext in (0, 1):
            word = FIELDS["order"].put(code) | FIELDS["address"].put(EXTENDED if ext else 0)
            seq = phases(word)
            base = (code * 2 + ext) << STEP_BITS
            walked, step = [Phase.FETCH], 0
            while not table[base + step]["last"]:
                walked.append(table[base + step]["next"])
                step += 1
            assert tuple(walked) == seq


def test_phase_chart_mentions_every_phase():
    chart = phase_chart()
    assert all(p.name in chart for p in Phase)


def test_arithmetic_unit_has_no_multibit_adder():
    """Only one-bit logic, multiplexers and flip-flops: no $add/$sub/$lt... cells (the phase
    decode's $eq cells compare the 5-bit phase with constants)."""
    text = rtlil.convert(ArithmeticUnit())
    cells = set(re.findall(r"cell \\?\$(\w+)", text))
    assert cells <= {"and", "or", "xor", "not", "mux", "eq", "ne", "dff", "pmux", "reduce_or",
                     "reduce_and", "logic_not", "logic_and", "logic_or"}, cells
    assert not cells & {"add", "sub", "mul", "lt", "le", "gt", "ge", "shl", "shr", "sshr"}


def test_verilog_export(tmp_path):
    from alpha69.rtl.export import write_verilog
    from alpha69.rtl.wnc import MACHINE as WNC_RTL
    path = write_verilog(str(tmp_path), WNC_RTL)
    text = open(path).read()
    assert re.search(r"^module top\(", text, re.M)
    for port in ("retire__valid", "accumulator", "program_counter", "da_data", "run"):
        assert port in text


def test_cli_registers_verilog(tmp_path, capsys):
    from alpha69.cli import rtl as rtl_commands
    parser = argparse.ArgumentParser()
    rtl_commands.register(parser.add_subparsers())
    args = parser.parse_args(["verilog", "-o", str(tmp_path)])
    assert args.func(args) == 0
    assert (tmp_path / "wnc.v").exists()


@pytest.mark.parametrize("name", ["golden", "amaranth", "verilator"])
def test_engine_api(name, request):
    from alpha69.sim.machines import get_engine
    if name == "verilator":
        request.getfixturevalue("verilator_engine")
    from alpha69.isa.wnc.tables import Order, encode
    rom = [encode(Order.LOAD, 1), encode(Order.STORE, 2)]
    r = get_engine(name).run(rom, [0, 7], instructions=2, readout=[2])
    assert [t.kind for t in r.records] == ["retire", "retire"]
    assert r.state["mem"][2] == 7 and r.state["clock"] == 64 and r.da == []
    with pytest.raises(ValueError):
        get_engine(name).run(rom)


def test_docs_phase_chart_is_current():
    from pathlib import Path
    doc = (Path(__file__).resolve().parent.parent / "docs" / "wnc-rtl.md").read_text()
    assert phase_chart() in doc, "regenerate the table in docs/wnc-rtl.md from phase_chart()"
