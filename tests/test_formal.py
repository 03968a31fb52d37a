"""The formal proofs (issue 21, docs/formal.md): the word-parallel specifications equal the golden
models (hypothesis, Amaranth's simulator), and SymbiYosys proves the RTL equal to them.

The chain: RTL = spec (the proofs), spec = golden (the hypothesis tests here). ``make test`` runs
the quick proofs (ten, about a minute of solver time on a lightly loaded machine): the add order
and a multiply step proved, the carry faults of both machines and the divider's correction
fault refuted with a counterexample VCD, a needed assumption shown needed; the DDA's shift
memories aligned with its counters and its increment generator's step proved. ``make check-long``
(HYPOTHESIS_PROFILE=long) proves every property and runs its Cover; each has a time limit,
after which its verdict is TIMEOUT, a failure.
"""

from __future__ import annotations

import os
import random

import pytest
from amaranth.sim import Simulator
from hypothesis import given, settings
from hypothesis import strategies as st

from alpha69.cli import main
from alpha69.isa.dda import tables as dda_tables
from alpha69.isa.wnc import golden
from alpha69.isa.wnc.tables import (ORDERS, ROM_WORDS, SCRATCH_WORDS, clocks, encode,
                                    EXTENDED, Order)
from alpha69.rtl.formal import PROPERTIES
from alpha69.rtl.formal.dda_spec import DdaUnitSpec
from alpha69.rtl.formal import runner
from alpha69.rtl.formal.runner import run
from alpha69.rtl.formal.wnc_spec import FORMS, WncSpec

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
WORD = st.integers(0, 0xFFFF)


# --- spec = golden --------------------------------------------------------------------------

def _instruction():
    codes = st.sampled_from([o.value for o in ORDERS] + [0, 11, 15])
    return st.builds(lambda code, addr, ext, idx: (code << 5) | (EXTENDED if ext else addr)
                     | (idx << 9), codes, st.integers(0, 31), st.booleans(), st.integers(0, 1))


_CASE = st.fixed_dictionaries({
    "word": _instruction(), "a": WORD, "mq": WORD, "e": st.integers(0, 1),
    "pc": st.integers(0, ROM_WORDS - 1), "seed": st.integers(0, 2**32 - 1),
    "x": st.one_of(WORD, st.integers(0, 40), st.integers(0xFFF0, 0xFFFF)),
    "operand": st.one_of(WORD, st.sampled_from([0, 1, 0x7FFF, 0x8000, 0xFFFF, 0x4000])),
})


def _golden(case):
    rng = random.Random(case["seed"])
    rom = [rng.randrange(1 << 10) for _ in range(ROM_WORDS)]
    scratch = [rng.randrange(1 << 16) for _ in range(SCRATCH_WORDS)]
    scratch[0] = case["x"]
    rom[case["pc"]] = case["word"]
    m = golden.Machine(rom, scratch)
    m.a, m.mq, m.e, m.pc = case["a"], case["mq"], case["e"], case["pc"]
    return m


def _spec_cases(cases):
    """Each case through WncSpec and the golden model; returns the mismatches."""
    spec, bad = WncSpec(), []

    async def bench(ctx):
        for case in cases:
            m = _golden(case)
            rom, mem = list(m.rom), list(m.mem)
            ext = rom[(case["pc"] + 1) % ROM_WORDS]
            for name in ("word", "a", "mq", "e", "pc", "x"):
                ctx.set(getattr(spec, name), case[name])
            ctx.set(spec.ext, ext)
            ea = ctx.get(spec.ea)
            ctx.set(spec.mem_ea, mem[ea] if ea < SCRATCH_WORDS else 0)
            ctx.set(spec.rom_const, golden.rom_constant(rom, ea))
            got = {k: ctx.get(getattr(spec, k + "_out")) for k in ("a", "mq", "e", "pc")}
            got["clocks"] = ctx.get(spec.clocks)
            store = ctx.get(spec.store)
            (rec,) = m.run(instructions=1)
            want = {"a": m.a, "mq": m.mq, "e": m.e, "pc": m.pc, "clocks": rec.clocks}
            got_mem = list(mem)
            if store:
                got_mem[ea] = case["a"]
            if got != want or got_mem != m.mem or rec.clocks != clocks(case["word"]):
                bad.append((case, got, want))

    sim = Simulator(spec)
    sim.add_testbench(bench)
    sim.run()
    return bad


@settings(max_examples=40 if LONG else 8)
@given(st.lists(_CASE, min_size=1, max_size=60))
def test_wnc_spec_equals_golden(cases):
    assert _spec_cases(cases) == []


def test_wnc_spec_every_form_against_golden():
    """Every order form of the table, including multiply and divide at their corners."""
    rng = random.Random(69)
    cases = []
    for (order, ext), _ in FORMS.items():
        for a, op in [(0x8000, 0x8000), (0x8000, 0x7FFF), (0x4000, 0xC000), (0, 0), (1, 0xFFFF),
                      (0x7FFF, 0x7FFF), (0xFFFE, 2), (rng.randrange(1 << 16), 0)]:
            word = encode(order, EXTENDED if ext else 3) if order else 0o1700
            cases.append({"word": word, "a": a, "mq": rng.randrange(1 << 16), "e": 1, "pc": 7,
                          "x": op, "operand": op, "seed": rng.randrange(1 << 30)})
    assert _spec_cases(cases) == []


_DDA_CASE = st.fixed_dictionaries({
    **{n: st.integers(dda_tables.WORD_MIN, dda_tables.WORD_MAX) for n in ("y", "r", "q")},
    **{n: st.sampled_from([-1, 0, 1]) for n in ("dx", "dy1", "dy2", "dy3")},
    "servo": st.booleans(), "trapezoidal": st.booleans(), "dx_en": st.booleans(),
})


@settings(max_examples=40 if LONG else 8)
@given(st.lists(_DDA_CASE, min_size=1, max_size=60))
def test_dda_spec_equals_tables(cases):
    spec, bad = DdaUnitSpec(), []

    async def bench(ctx):
        for c in cases:
            for n in ("y", "r", "q"):
                ctx.set(getattr(spec, n), dda_tables.unsigned(c[n]))
            for n in ("dx", "dy1", "dy2", "dy3"):
                ctx.set(getattr(spec, n), dda_tables.encode_increment(c[n]))
            for n in ("servo", "trapezoidal", "dx_en"):
                ctx.set(getattr(spec, n), c[n])
            if c["servo"]:
                dx = c["dx"] if c["dx_en"] else None
                want = dda_tables.servo_step(c["y"], c["r"], c["q"], dx, c["dy1"], c["dy2"],
                                             c["dy3"])
            else:
                want = dda_tables.integrator_step(c["y"], c["r"], c["q"], c["dx"], c["dy1"],
                                                  c["dy2"], c["trapezoidal"])
            got = dda_tables.UnitResult(
                dda_tables.signed(ctx.get(spec.y_out)), dda_tables.signed(ctx.get(spec.r_out)),
                dda_tables.decode_increment(ctx.get(spec.dz)), bool(ctx.get(spec.y_overflow)),
                bool(ctx.get(spec.lost)))
            if got != want:
                bad.append((c, got, want))

    sim = Simulator(spec)
    sim.add_testbench(bench)
    sim.run()
    assert bad == []


def test_every_order_has_a_property():
    """All of Table III is claimed: each order form is a property (MUL/DIV at reduced width)."""
    names = set(PROPERTIES["wnc"])
    for order, info in ORDERS.items():
        forms = [False, True] if info.extendable and order not in (Order.MUL, Order.DIV) \
            else [False]
        for ext in forms:
            prefix = order.name.lower() + ("_ext" if ext else "")
            assert any(n == prefix or n.startswith(prefix + "_") for n in names), prefix


# --- the proofs ----------------------------------------------------------------------------

# (machine, property, mode, fault, drop, expected verdict)
# the quick set (make test): an order from a boundary, and the cheapest property of each kind
QUICK = [
    ("wnc", "add", "bmc", None, None, "PASS"),
    ("wnc", "mul_step0", "bmc", None, None, "PASS"),
    ("wnc", "mul_step15", "bmc", "carry", None, "FAIL"),
    ("wnc", "div_tail_000", "bmc", "correction", None, "FAIL"),
    ("wnc", "mul_step0", "bmc", None, "no_interrupt", "FAIL"),
    ("dda", "align", "bmc", None, None, "PASS"),
    ("dda", "align", "bmc", None, "in_range", "FAIL"),
    ("dda", "generator", "bmc", None, None, "PASS"),
    ("dda", "generator", "bmc", "carry", None, "FAIL"),
]                               # (and the DDA's carry fault: test_prove_cli_reports_...)
LONG_RUNS = [(m, n, mode, None, None, "PASS") for m, props in PROPERTIES.items()
             for n in props for mode in ("bmc", "cover")] + [
    (m, n, "bmc", f, None, "FAIL") for m, props in PROPERTIES.items()
    for n, p in props.items() for f in p.faults]


@pytest.mark.parametrize("machine,name,mode,fault,drop,expect", LONG_RUNS if LONG else QUICK)
def test_proof(tmp_path, machine, name, mode, fault, drop, expect):
    v = run(PROPERTIES[machine][name], tmp_path / "w", mode=mode, fault=fault, drop=drop)
    assert v.status == expect, (v.line(), v.message)
    if expect == "FAIL" and mode == "bmc":
        # the counterexample is a VCD with the RTL's names
        text = v.vcd.read_text()
        assert "$var" in text and ("accumulator" in text or "y_in" in text)
        assert v.details, "the failed assertion is named"


def test_prove_lists_without_solver(capsys):
    assert main(["prove", "--list"]) == 0
    out = capsys.readouterr().out
    assert "add " in out and "[refutes: carry]" in out


def test_prove_bad_property(capsys):
    assert main(["prove", "--property", "nonesuch"]) == 1
    err = capsys.readouterr().err.strip()
    assert "nonesuch" in err and len(err.splitlines()) == 1


def test_prove_without_solver_says_how_to_install(capsys, monkeypatch):
    monkeypatch.setattr(runner, "solver_missing", lambda: "yices-smt2")
    assert main(["prove", "--property", "nop"]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "pip install 'alpha69[formal]'" in err


def test_prove_cli_reports_counterexample(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("ALPHA69_BUILD", str(tmp_path))
    assert main(["prove", "--machine", "dda", "--property", "unit", "--fault", "carry"]) == 2
    line = capsys.readouterr().out.strip()
    assert "FAIL" in line and "counterexample:" in line and line.endswith(".vcd")
