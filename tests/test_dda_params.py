"""The DDA's machine parameters (``isa/dda/params.py``; report Section V.3.5: word length, units,
clock): the report's machine is the default everywhere, a variant flows from the one
definition to the golden model, the patch compiler, the RTL and the command line, and the
places that stay the report's machine refuse a variant in one line. The RTL of a variant is
checked against the golden model by ``tests/test_dda_crosscheck.py``."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from alpha69.asm.dda.patch import assemble_patch
from alpha69.errors import UserError
from alpha69.isa.dda import tables
from alpha69.isa.dda.golden import DDA, ADSchedule
from alpha69.isa.dda.params import REPORT, DDAParams, parse_params
from alpha69.isa.dda.tables import DDAProgram, decode_program_word, encode_program_word, is_servo
from alpha69.rtl.dda import MACHINE, machine_for
from alpha69.rtl.dda.top import DDA as DDATop
from alpha69.sim.machines import machine

from cli_helpers import one_line_error
from dda_strategies import programs

W24 = DDAParams(word_bits=24)
I40 = DDAParams(integrators=40, servos=16)


def test_the_report_machine_is_the_default():
    p = REPORT
    assert (p.word_bits, p.integrators, p.servos) == (20, 32, 16) and p.is_report
    assert (p.cycle_clocks, p.inc_addrs, p.dt_addr, p.prog_bits) == (960, 64, 63, 40)
    assert abs(p.cycle_seconds - 192e-6) < 1e-12 and p.tag == ""
    # the module constants are the report's, and so is every default argument
    assert (tables.WORD_BITS, tables.UNITS, tables.PROG_BITS, tables.DT_ADDR) == (20, 48, 40, 63)
    assert DDAProgram().params == REPORT and machine_for() is MACHINE is machine_for(DDAParams())


def test_a_variant_derives_its_timing_and_map():
    """W-1: the clock stays, a word time is a clock per bit; W-2: 7-bit addresses past 48."""
    assert (W24.bit_times, W24.cycle_clocks, W24.word_max) == (24, 1152, (1 << 23) - 1)
    assert abs(W24.cycle_seconds - 230.4e-6) < 1e-12 and W24.inc_addr_bits == 6
    assert (I40.units, I40.inc_addr_bits, I40.channel_base, I40.dt_addr) == (56, 7, 56, 127)
    assert I40.prog_bits == 45 and I40.tag == "i40s16" and W24.tag == "w24"
    word = encode_program_word((I40.dt_addr, True), [(100, False)], True, 70, I40)
    d = decode_program_word(word, I40)
    assert d["dx"] == (127, True) and d["dy1"] == (100, False) and d["check"] == 70
    assert d["trapezoidal"] and word < 1 << I40.prog_bits


@pytest.mark.parametrize("kw, what", [({"word_bits": 40}, "16 to 32"),
                                      ({"integrators": 4, "servos": 4}, "at least 15"),
                                      ({"integrators": 100, "servos": 40}, "at most 112")])
def test_a_machine_that_cannot_be_built_is_refused(kw, what):
    with pytest.raises(ValueError, match=what):
        DDAParams(**kw)


def test_the_command_line_names_a_bad_parameter():
    assert parse_params(24, "40+16") == DDAParams(24, 40, 16)
    with pytest.raises(UserError, match=r"--units '40': give integrators\+servos"):
        parse_params(None, "40")
    with pytest.raises(UserError, match="--word: a DDA word of 12 bits"):
        parse_params(12)


def test_the_rtl_of_a_variant_has_its_widths_and_the_report_s_its_own():
    """The report's ports keep their widths (helper F's proofs read them); a variant's follow."""
    report, wide, many = DDATop(), DDATop(params=W24), DDATop(params=I40)
    assert [len(d.ad_write_data) for d in (report, wide, many)] == [20, 24, 20]
    assert [len(d.load_data) for d in (report, wide, many)] == [40, 40, 45]
    assert [len(d.peek_addr) for d in (report, wide, many)] == [6, 6, 7]
    assert len(wide.check.y) == 24 and machine_for(W24) is machine_for(DDAParams(24))


def _even_trapezoids(program: DDAProgram) -> DDAProgram:
    """Trapezoidal units with an even q: (q x 16) >> 1 is then 16 (q >> 1), exactly (W-3)."""
    for u, w in enumerate(program.program):
        if not is_servo(u) and decode_program_word(w)["trapezoidal"]:
            program.scale[u] &= ~1
    return program


def _lifted(program: DDAProgram, params: DDAParams, k: int) -> DDAProgram:
    return DDAProgram(list(program.program), [q << k for q in program.scale],
                      [y << k for y in program.y0], [r << k for r in program.r0],
                      list(program.w0), list(program.da_map), params=params)


@settings(max_examples=25, deadline=None)
@given(program=programs(max_units=12), cycles=st.integers(1, 8),
       ad=st.lists(st.tuples(st.integers(0, 8), st.integers(0, 14), st.integers(-300, 300)),
                   max_size=6))
def test_a_lifted_program_computes_the_same_on_a_longer_word(program, cycles, ad):
    """W-3: every register x 16, every increment the same, cycle by cycle (A/D words at the
    cycles' starts, so the two machines' different cycle lengths do not matter)."""
    program = _even_trapezoids(program)
    wide = _lifted(program, W24, 4)
    runs = []
    for prog in (program, wide):
        p = prog.params
        events = ADSchedule([(k * p.cycle_clocks, ch, v) for k, ch, v in ad], p)
        runs.append(DDA(prog).run(cycles + 1, ad=events))
    for a, b in zip(*runs):
        assert (b.y, b.r) == (a.y << 4, a.r << 4), (a, b)
        assert (b.dz, b.w, b.ch_dz, b.y_overflow, b.lost, b.cp) == \
            (a.dz, a.w, a.ch_dz, a.y_overflow, a.lost, a.cp)


ALPHA_DDA = Path(__file__).parents[1] / "firmware" / "dda" / "alpha.dda"


def _alpha(params: DDAParams, lift: int = 0):
    """The alpha patch (the generated firmware/dda/alpha.dda) compiled for ``params``."""
    return assemble_patch(ALPHA_DDA.read_text(), "alpha.dda", params, lift)


def test_the_patch_compiler_takes_the_variant_s_limits_and_lifts_unit_words():
    report, text = _alpha(REPORT), ALPHA_DDA.read_text()
    wide = _alpha(W24, 4).program
    assert wide.params == W24 and wide.w0 == report.program.w0      # A/D counts stay
    assert wide.scale == [q << 4 for q in report.program.scale]
    assert wide.y0 == [y << 4 for y in report.program.y0]
    many = _alpha(I40)
    servo_slots = [u.slot for u in many.units if u.kind == "servo"]
    assert servo_slots and min(servo_slots) >= 40 and many.program.params == I40
    with pytest.raises(ValueError, match="lift_bits 5"):
        assemble_patch(text, "alpha.dda", W24, 5)
    # a raw word that fits 24 bits but not 20 is the variant's, not the report's
    text = "integrator a dx=dt dy=dt q=#1 y=#4000000\n"
    assert assemble_patch(text, "t", W24).program.y0[0] == 4000000
    with pytest.raises(Exception, match="outside the 20-bit word's range"):
        assemble_patch(text, "t")


def test_the_alpha_patch_on_more_units_is_the_same_machine_remapped():
    """W-2: the same patch on 40 + 16 units (servos from slot 40, channels from address 56, dt
    at 127) gives the report's D/A words cycle for cycle."""
    report, many = _alpha(REPORT), _alpha(I40)
    assert many.program.params == I40
    da = []
    for cp in (report, many):
        p = cp.program.params
        ad = [(0, c, w) for c, w in enumerate(cp.program.w0)] + \
             [(60 * p.cycle_clocks, 0, cp.program.w0[0] - 40)]
        d = DDA(cp.program)
        d.run(1, ad=ADSchedule(ad, p))
        words = []
        d.run(150, ad=ADSchedule(ad, p), records=False, on_cycle=lambda m: words.append(m.da[0]))
        da.append(words)
    assert da[0] == da[1] and len(set(da[0])) > 5


def test_the_places_that_stay_the_report_s_machine_refuse_a_variant():
    from alpha69.sim.engines.lanes.dda import DDALaneEngine
    program = DDAProgram(params=W24)
    with pytest.raises(UserError, match="the gate lanes run the report's DDA, not 24-bit"):
        object.__new__(DDALaneEngine).run(program, cycles=1)
    with pytest.raises(UserError, match="the gates engine runs the report's machine"):
        machine("dda").engine("gates", params=W24)
    from alpha69.asm.dda.format import format_patch
    from alpha69.asm.dda.image import format_image
    for fmt in (format_patch, format_image):
        with pytest.raises(ValueError, match="the report's"):
            fmt(program)


@pytest.mark.parametrize("argv, message", [
    (["run", "--machine", "wnc", "--word", "24", "--fc", "3"],
     "--word: for --machine dda, not wnc"),
    (["run", "--machine", "dda", "--word", "40", "--fc", "3"],
     "--word: a DDA word of 40 bits: give 16 to 32"),
    (["run", "--machine", "dda", "--units", "8+2", "--fc", "3"], "--units: 10 units"),
    (["gates", "--machine", "wnc", "--word", "24"], "--word, --units: for --machine dda"),
    (["run", "--machine", "dda", "--word", "24", "--fc", "3", "--inject", "inc:alpha:5"],
     "--inject: on the report's machine only"),
])
def test_the_command_line_refuses_in_one_line(argv, message, tmp_path, capsys):
    assert message in one_line_error(capsys, argv + ["-o", tmp_path / "out"])


def test_the_clock_changes_the_cycle_s_time_not_the_machine():
    """W-4: a 20 MHz DDA is the report's logic (its RTL and its build) on a quarter of the
    cycle time: a flight samples its A/D channels 4 x as often and the slew is 4 x."""
    from alpha69.sim.engines.dda.verilator import harness_defines
    from alpha69.sim.machines.dda.fly import cycles_of, fault_clock, frame_cycles
    from alpha69.sim.machines.dda.timing import predicted_slew_dps
    c20 = DDAParams(clock_hz=20_000_000)
    assert c20.structure == REPORT and not c20.is_report and c20.tag == "c20"
    assert machine_for(c20) is MACHINE and harness_defines(c20) == ()
    assert c20.cycle_clocks == 960 and abs(c20.cycle_seconds - 48e-6) < 1e-12
    assert abs(frame_cycles(c20) / frame_cycles(REPORT) - 4) < 1e-9
    assert cycles_of(50, c20) > 3.9 * cycles_of(50)
    assert fault_clock("y", 3, 10, 5, c20) == fault_clock("y", 3, 10, 5)    # clocks, not time
    assert abs(predicted_slew_dps(0.025, c20) / predicted_slew_dps(0.025) - 4) < 1e-9
    assert parse_params(clock_mhz=20) == c20
    with pytest.raises(UserError, match="--clock: a DDA clock of 80 MHz"):
        parse_params(clock_mhz=80)
