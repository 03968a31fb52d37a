"""Gate level (docs/gates.md): the netlists of both machines over the 1969 TTL cells run in
lockstep with the RTL (report Section V.4 whole-number computer, V.3 DDA), a netlist with one gate
changed is caught, the hardware counts add up, and the fault-site model injects what it is told.

Lockstep: hypothesis programs (``test_crosscheck.cases`` for the WNC: every order and form;
``dda_strategies.programs`` for the DDA) on the Verilator RTL and on the gates engine; every
retirement record (unit record for the DDA), the final state and the D/A words compared. Fewer
examples than the RTL cross-checks: the RTL is already checked against the golden model, and
here only synthesis can be wrong. Synthesis and builds are cached (build/synth, build/verilator).
"""

from __future__ import annotations

import pytest
from hypothesis import Phase, given, settings, strategies as st

from alpha69.cli import main
from alpha69.isa.wnc.tables import FRAME_CLOCKS
from alpha69.sim.engines.wnc.gates import GatesEngine
from alpha69.sim.engines.gates import netlist_of
from alpha69.sim.machines import machine
from alpha69.rtl.synth import synthesise
from alpha69.rtl.synth.netlist import cells
from alpha69.rtl.synth.report import analyse, markdown
from alpha69.rtl.synth.faults import fault_netlist
from lockstep import agree as lockstep_agree, engine_of, run_case

from dda_strategies import ad_schedules, programs
from test_crosscheck import PINNED, agree, cases


@pytest.fixture(scope="module")
def wnc_gates():
    return engine_of("wnc", "gates")


def lockstep(rtl, gates, case, **extra):
    agree(gates, case, rtl, **extra)


@pytest.mark.parametrize("k", range(len(PINNED)))
def test_wnc_pinned_corners(verilator_engine, wnc_gates, k):
    lockstep(verilator_engine, wnc_gates, PINNED[k])


@settings(max_examples=60)
@given(case=cases())
def test_wnc_gates_match_rtl(verilator_engine, wnc_gates, case):
    lockstep(verilator_engine, wnc_gates, case)


@settings(max_examples=6)
@given(case=cases(max_clocks=2 * FRAME_CLOCKS + 4000, max_words=40))
def test_wnc_gates_match_rtl_over_frames(verilator_engine, wnc_gates, case):
    case = {**case, "clocks": 2 * FRAME_CLOCKS + case["clocks"] % 4000}
    lockstep(verilator_engine, wnc_gates, case, readout=[1, 2, 30])


def _one_gate_changed(text: str) -> str:
    """The netlist with the first exclusive-OR of the serial adder made an AND."""
    at = text.index("  XOR2 \\arith.adder.")
    return text[:at] + "  AND2" + text[at + len("  XOR2"):]


def test_changed_gate_is_caught(verilator_engine):
    faulty = GatesEngine(netlist_text=_one_gate_changed(netlist_of(machine("wnc").rtl)))

    @settings(max_examples=50, derandomize=True, phases=[Phase.generate], database=None)
    @given(case=cases(max_clocks=800, max_words=12))
    def prop(case):
        lockstep(verilator_engine, faulty, case)

    with pytest.raises(AssertionError, match="differs"):
        prop()


# --- the DDA -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def dda_pair():
    return engine_of("dda", "verilator"), engine_of("dda", "gates")


def _dda_cases():
    @st.composite
    def case(draw):
        cycles = draw(st.integers(1, 4))
        return {"program": draw(programs()), "cycles": cycles, "ad": draw(ad_schedules(cycles))}
    return case()


@settings(max_examples=8)
@given(case=_dda_cases())
def test_dda_gates_match_rtl(dda_pair, case):
    rtl, gates = dda_pair
    assert lockstep_agree(gates, case, rtl).records


# --- counts and the fault-site model -----------------------------------------------------------

@pytest.mark.parametrize("name", ["wnc", "dda"])
def test_report_adds_up(name):
    rtl = machine(name).rtl
    syn = synthesise(rtl)
    text = syn.netlist_text
    a = analyse(rtl, text, syn.mos_modules_text)
    assert sum(u["gates"] + u["flip_flops"] for u in a["units"]) == len(cells(text))
    t = a["totals"]
    assert t["ttl_packages"] == sum(p["packages"] for p in a["parts"])
    assert t["gates"] > 500 and t["flip_flops"] > 50          # a machine, not an empty module
    assert {m["kind"] for m in a["memories"]} >= {"ROM", "RAM"}
    if rtl.mos_shift_registers:     # the DDA's data and whole-word memories: MOS shift registers
        bits = {m["name"]: m["bits"] for m in a["memories"] if m["kind"] == "shift register"}
        assert bits == {"y_memory": 960, "r_memory": 960, "generator.whole_words": 300}
    md = markdown(a, rtl)
    assert f"{a['report']['power_w']:.0f} W" in md and str(t["packages"]) in md


def test_fault_sites_inject_what_they_are_told(wnc_gates):
    sites = fault_netlist(synthesise(machine("wnc").rtl).netlist_text)
    case = PINNED[0]
    first_difference = machine("wnc").first_difference
    plain = run_case(wnc_gates, case)
    none = run_case(GatesEngine(fault_site=(0, 0)), case)
    assert first_difference(plain, none) is None          # site 0: the fault-free machine
    acc = next(k for k, c in enumerate(sites.sites, 1)
               if c.kind == "DFF" and c.name.startswith("arith.acc."))
    stuck = run_case(GatesEngine(fault_site=(acc, 1)), case)
    assert first_difference(plain, stuck) is not None      # an accumulator bit held at 1


# --- the commands ------------------------------------------------------------------------------

def test_gates_command_writes_netlist_and_report(tmp_path, capsys):
    assert main(["gates", "--machine", "wnc", "-o", str(tmp_path)]) == 0
    assert "module top(" in (tmp_path / "wnc_netlist.v").read_text()
    md = (tmp_path / "wnc_gates.md").read_text()
    assert "SN7474" in md and "Accumulator" in md and "20 W" in md
    assert "flip-flops" in capsys.readouterr().out
