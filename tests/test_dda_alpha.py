"""The alpha patch on the DDA (firmware/dda/alpha.py, report V.3.5 and Figure 23): it fits the
machine, rests at its reset point, follows a step at the slew rate the clock predicts, keeps an
injected error until the reset-and-slew removes it; and docs/dda-vs-wnc.md is current."""

import csv
import json
import math
from pathlib import Path

import pytest

from alpha69.asm.dda.patch import assemble_patch
from alpha69.cli import main
from alpha69.firmware.dda import alpha as alpha_dda
from alpha69.firmware.dda.method2 import solve_alpha_i
from alpha69.isa.dda.golden import DDA, ADSchedule
from alpha69.isa.dda.tables import CYCLE_CLOCKS, INTEGRATORS, SERVOS
from alpha69.sim.loop.fits import appendix_fit
from alpha69.sim.machines import machine
from alpha69.sim.machines.dda.fly import RESET_FIELDS, fault_clock
from alpha69.sim.machines.dda.timing import predicted_slew_dps, slew_test, units_used
from alpha69.sim.machines.dda.twin import float_alpha
from alpha69.sim.studies.compare import HEADINGS
from lockstep import engine_of

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def fit():
    return appendix_fit()


@pytest.fixture(scope="module")
def fc3(fit):
    reset = alpha_dda.ResetPoint(-1.0, 1200.0, 0.9, -0.066)
    patch = alpha_dda.build_patch(fit, reset)
    return patch, assemble_patch(patch.text, "alpha.dda")


def _words(patch, **override):
    """A/D words at clock 0: the reset point's, or ``name=value`` instead."""
    out = []
    for name, (ch, scale) in patch.channels.items():
        v = override.get(name, getattr(patch.reset, RESET_FIELDS[name]))
        out.append((0, ch, patch.scales.word(scale, v)))
    return out


def _alpha_deg(y):
    return math.degrees(y * alpha_dda.ALPHA_FS / (1 << 19))


def test_patch_fits_the_machine(fit, fc3):
    patch, cp = fc3
    kinds = [u.kind for u in cp.units]
    assert kinds.count("integrator") <= INTEGRATORS and kinds.count("servo") <= SERVOS
    assert cp.program.da_map[0] == {u.name: u.slot for u in cp.units}["alpha"]
    # the model's trim alpha at FC-3 is the whole-number program's (the fit's segment
    # quadratic of the reset Mach's side, B-1), not the single quartic's (0.16 deg away)
    czw = fit.weight * -1.0 / (1200.0 * fit.wing_area)
    want = alpha_dda.solve_alpha(lambda a: fit.cz(a, 0.9, -0.066) - czw)
    assert abs(math.degrees(patch.alpha0 - want)) < 0.005
    assert abs(math.degrees(patch.alpha0) - 2.17) < 0.05


def test_rests_at_its_reset_point(fc3):
    patch, cp = fc3
    d = DDA(cp.program)
    ad = ADSchedule(_words(patch))
    d.run(1, ad=ad, records=False)
    y0 = list(d.y)
    d.run(300, ad=ad, records=False)
    assert d.y == y0 and not d.alarm


def test_follows_an_az_step_to_the_float_solution(fit, fc3):
    patch, cp = fc3
    events = _words(patch) + [(CYCLE_CLOCKS * 10, patch.channels["az"][0],
                               patch.scales.word("az_g", -5.0))]
    d = DDA(cp.program)
    d.run(1500, ad=ADSchedule(events), records=False)
    rec = {"mach": [0.9], "az": [-5.0 * 32.174], "qbar": [1200.0], "de": [-0.066]}
    want = math.degrees(float_alpha(fit, _Rec(rec))[0])
    assert abs(_alpha_deg(d.da[0]) - want) < 0.2
    assert want - math.degrees(patch.alpha0) > 2.0            # a real step


class _Rec(dict):
    def __len__(self):
        return len(self["az"])


def test_slew_rate_is_what_the_clock_predicts():
    st = slew_test(machine("dda").program(), engine_of("dda", "golden"))
    assert abs(st["measured_dps"] / predicted_slew_dps() - 1) <= 0.05
    # the patch's increment is a quarter of the report's 0.025 deg (B-3): 130.2 / 4 deg/s
    assert abs(predicted_slew_dps() - 130.2 * alpha_dda.ALPHA_Q / 512) < 0.1
    assert abs(predicted_slew_dps(alpha_dda.REPORT_INC_DEG) - 130.2) < 0.1


def _alpha_after(cp, patch, faults, reload=(), ad=None, engine="golden"):
    upsets = [(fault_clock(kind, slot, cycle, bit), kind) for kind, slot, cycle, bit in faults]
    res = engine_of("dda", engine).run(cp.program, cycles=900, ad=ad or _words(patch),
                                                reload=reload, upsets=upsets, records=False)
    return _alpha_deg(res.da[-1][0])


def test_a_wrong_increment_stays_until_the_reset_and_slew(fc3):
    patch, cp = fc3
    slot = {u.name: u.slot for u in cp.units}["cz0_1"]
    clean = _alpha_after(cp, patch, [])
    faulty = _alpha_after(cp, patch, [("inc", slot, 100, 0)])
    assert abs(faulty - clean) > 0.02                         # it went in and remained in
    reloaded = _alpha_after(cp, patch, [("inc", slot, 100, 0)], reload={400})
    assert abs(reloaded - clean) < 1e-9                       # the reload cycle removed it


@pytest.fixture(scope="module")
def fc3_checked(fit):
    reset = alpha_dda.ResetPoint(-1.0, 1200.0, 0.9, -0.066)
    patch = alpha_dda.build_patch(fit, reset, check_points=True)
    return patch, assemble_patch(patch.text, "alpha.dda")


def _pull_and_release(patch):
    """Az to -2.5 g at cycle 20, to -0.5 g at cycle 300 and back to the reset point's -1 g at
    cycle 500: alpha leaves its reset value and passes it on the way down."""
    ch = patch.channels["az"][0]
    return _words(patch) + [(CYCLE_CLOCKS * 20, ch, patch.scales.word("az_g", -2.5)),
                            (CYCLE_CLOCKS * 300, ch, patch.scales.word("az_g", -0.5)),
                            (CYCLE_CLOCKS * 500, ch, patch.scales.word("az_g", -1.0))]


def _final_state(cp, faults, ad):
    upsets = [(fault_clock(kind, slot, cycle, bit), kind) for kind, slot, cycle, bit in faults]
    return engine_of("dda", "golden").run(cp.program, cycles=900, ad=ad, upsets=upsets,
                                                   records=False).state


@pytest.mark.parametrize("kind,unit,bit", [("inc", "sd2", 0), ("y", "sd1a", 14),
                                           ("y", "sd2", 16), ("y", "pb", 16), ("inc", "cz1_2", 0)])
def test_check_points_remove_an_error_when_its_input_passes_its_reset_value(fc3_checked, fc3,
                                                                            kind, unit, bit):
    """Errors held in the Y of a unit that is a function of alpha (or of Mach) are gone once
    alpha (Mach) passes its reset value: every Y register and D/A word is the fault-free run's
    again, but for where the alpha servo comes to rest: a remainder may keep a difference below
    one output increment, and the servo rests anywhere in the dead zone of the loop's C_z
    increment (B-3: a few alpha increments), so alpha and the units that follow it may rest a
    few increments away."""
    ad = _pull_and_release(fc3[0])
    follow_alpha = {"alpha", "sd2", "sd1a", "sd1b", "pb", "wl"}
    for (patch, cp), corrected in ((fc3, False), (fc3_checked, True)):
        name = {u.slot: u.name for u in cp.units}
        slot = {u.name: u.slot for u in cp.units}[unit]
        clean = _final_state(cp, [], ad)
        faulty = _final_state(cp, [(kind, slot, 150, bit)], ad)
        differ = {name[i] for i, (a, b) in enumerate(zip(clean["y"], faulty["y"]))
                  if a != b and i in name}
        rest = abs(_alpha_deg(faulty["da"][0] - clean["da"][0]))
        if corrected:       # the faulty unit exact again; the rest follows alpha's rest point
            assert differ == set() or rest > 0, (unit, differ)     # alpha rests elsewhere
            assert differ <= follow_alpha and rest <= 5 * alpha_dda.ALPHA_INC_DEG, (unit, differ)
        else:               # the error stays in the registers
            assert differ, unit


def test_check_points_do_not_reach_an_error_summed_into_the_alpha_loop(fc3_checked):
    """A wrong increment out of the c0(M) chain is summed by the followers into the alpha
    servo's register: no unit's Y holds it, so no check point removes it (it stays, 3.3)."""
    patch, cp = fc3_checked
    ad = _pull_and_release(patch)
    slot = {u.name: u.slot for u in cp.units}["cz0_1"]
    # one C_z increment of the loop, 6 alpha increments here (B-3): it stays
    assert abs(_alpha_after(cp, patch, [("inc", slot, 150, 0)], ad=ad)
               - _alpha_after(cp, patch, [], ad=ad)) > 3 * alpha_dda.ALPHA_INC_DEG


def test_check_points_change_nothing_in_a_fault_free_run(fc3_checked, fc3):
    ad = _pull_and_release(fc3[0])
    eng = engine_of("dda", "golden")
    runs = []
    for _, cp in (fc3, fc3_checked):       # the check sources may move units to other slots
        name = {u.slot: u.name for u in cp.units}
        res = eng.run(cp.program, cycles=900, ad=ad)
        runs.append({(r.cycle, name[r.unit]): (r.y, r.r, r.dz) for r in res.records
                     if r.unit in name})
        checked = sum(r.checked for r in res.records)
    assert checked > 0
    assert runs[0] == runs[1]


def test_the_implicit_loop_corrects_its_own_servo(fc3):
    patch, cp = fc3
    slot = {u.name: u.slot for u in cp.units}["aerr"]
    assert abs(_alpha_after(cp, patch, [("inc", slot, 100, 0)])
               - _alpha_after(cp, patch, [])) < 0.03


def test_comparison_doc_is_current_in_structure():
    text = (ROOT / "docs" / "dda-vs-wnc.md").read_text()
    assert "Generated by `alpha69 compare`" in text
    pos = [text.find(h + "\n") for h in HEADINGS]
    assert all(p >= 0 for p in pos) and pos == sorted(pos)


def test_run_machine_dda_cli(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--machine", "dda", "--engine", "golden", "--fc", "8", "--maneuver",
                 "doublet", "--seconds", "1.5", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "alpha on the DDA" in text and "FC-8 doublet" in text
    rows = list(csv.DictReader(open(out / "frames.csv")))
    assert len(rows) == 76
    err = [abs(float(r["alpha_deg"]) - float(r["alpha_true_deg"])) for r in rows[25:]]
    assert max(err) < 0.5
    assert (out / "alpha.png").stat().st_size > 10000


def test_dda_only_options_refused_on_the_wnc():
    assert main(["run", "--reload-every", "1", "--fc", "3"]) == 1


def test_golden_and_verilator_agree_on_the_alpha_patch(fc3):
    patch, cp = fc3
    events = _words(patch) + [(CYCLE_CLOCKS * 5 + 20 * patch.channels["az"][0],
                               patch.channels["az"][0], patch.scales.word("az_g", -4.0))]
    runs = [engine_of("dda", name).run(cp.program, cycles=300, ad=events, records=False,
                                       reload={200})
            for name in ("golden", "verilator")]
    assert runs[0].da == runs[1].da and runs[0].state == runs[1].state
    assert runs[0].da[150][0] != runs[0].da[0][0]            # alpha moved


def test_run_machine_dda_input_trace(tmp_path, capsys):
    """A trace written by `alpha69 fly` flies on the DDA like the built-in flight of the same
    maneuver: FC-8 doublet, whose built-in flight meets the IV.4 target (+-0.2 deg; 0.144 deg
    peak on the golden model); without its alpha column there is no verdict, as on the WNC."""
    trace = tmp_path / "fc8.csv"
    assert main(["fly", "--fc", "8", "--maneuver", "doublet", "--seconds", "1.5", "--seed", "1",
                 "-o", str(trace)]) == 0
    out, js = tmp_path / "run", tmp_path / "run.json"
    assert main(["run", "--machine", "dda", "--engine", "golden", "--input", str(trace), "-o",
                 str(out), "--json", str(js)]) == 0
    assert "alpha on the DDA" in capsys.readouterr().out
    rows = list(csv.DictReader(open(out / "frames.csv")))
    assert len(rows) == 76 and rows[0]["segment"] == "fc8.csv"
    err = [abs(float(r["alpha_deg"]) - float(r["alpha_true_deg"])) for r in rows[25:]]
    assert max(err) < 0.2
    flight = json.loads(js.read_text())["flights"][0]
    assert flight["verdict"] == "met" and flight["peak_deg"] < 0.2
    assert (out / "alpha.png").stat().st_size > 10000
    # the same trace without true alpha
    lines = trace.read_text().splitlines()
    body = [ln for ln in lines if not ln.startswith("#")]
    drop = body[0].split(",").index("alpha_deg")
    cut = lambda ln: ",".join(v for k, v in enumerate(ln.split(",")) if k != drop)
    bare = tmp_path / "bare.csv"
    bare.write_text("\n".join([ln for ln in lines if ln.startswith("#")]
                              + [cut(ln) for ln in body]) + "\n")
    assert main(["run", "--machine", "dda", "--engine", "verilator", "--input", str(bare),
                 "-o", str(tmp_path / "bare"), "--json", str(js)]) == 0
    flight = json.loads(js.read_text())["flights"][0]
    assert flight["verdict"] is None and flight["twin_peak_deg"] < 0.2
    rows = list(csv.DictReader(open(tmp_path / "bare" / "frames.csv")))
    assert rows[30]["alpha_true_deg"] == "" and abs(float(rows[30]["alpha_deg"]) - 7.45) < 1


def test_run_machine_dda_input_bad_input_one_line(tmp_path, capsys):
    assert main(["run", "--machine", "dda", "--input", str(tmp_path / "none.csv"),
                 "-o", str(tmp_path / "o")]) == 1
    assert main(["run", "--machine", "dda", "--input", str(tmp_path / "none.csv"), "--fc",
                 "3"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "none.csv" in err[0] and "--fc would be ignored" in err[1]


def test_run_jsbsim_machine_dda(tmp_path, capsys):
    """`run --jsbsim MODEL --machine dda`: the JSBSim flight's trace with the extracted
    aircraft's fit (run --input --aircraft) on the DDA; A-4 doublet at FC-3 (0.135 deg peak)."""
    pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")
    js = tmp_path / "run.json"
    assert main(["run", "--jsbsim", "A4", "--machine", "dda", "--fc", "3", "--maneuver",
                 "doublet", "--seconds", "3", "-o", str(tmp_path / "r"), "--json",
                 str(js)]) == 0
    assert "alpha on the DDA" in capsys.readouterr().out
    (flight,) = json.loads(js.read_text())["flights"]
    assert flight["frames"] == 151 and flight["verdict"] == "met"
    assert flight["peak_deg"] < 0.2 and flight["twin_peak_deg"] < 0.2


def test_golden_and_verilator_agree_with_check_points_and_upsets(fc3_checked):
    """The check points and the upset inputs are RTL: the same run on both engines."""
    patch, cp = fc3_checked
    slots = {u.name: u.slot for u in cp.units}
    upsets = [(fault_clock("y", slots["sd1a"], 150, 14), "y"),
              (fault_clock("inc", slots["cz0_1"], 160, 0), "inc"),
              (fault_clock("r", slots["pa1"], 170, 19), "r")]
    runs = [engine_of("dda", name).run(cp.program, cycles=700, ad=_pull_and_release(patch),
                                       upsets=upsets)
            for name in ("golden", "verilator")]
    assert runs[0].records == runs[1].records and runs[0].state == runs[1].state
    assert sum(r.checked for r in runs[1].records) > 0


# --- Method II, the Az hold and the weight loop (firmware/dda/method2.py, D19) ----------------

def _m2_run(patch, cp, events, cycles, engine="verilator"):
    res = engine_of("dda", engine).run(cp.program, cycles=cycles, ad=events, records=False)
    m2 = patch.method2
    return [(d[0] * alpha_dda.ALPHA_FS / (1 << 19), d[1] * m2.alpha_i_lsb, d[2] * m2.weight_lsb)
            for d in res.da], res.state


@pytest.fixture(scope="module")
def m2_patch(fit):
    reset = alpha_dda.ResetPoint(-1.0, 1200.0, 0.9, -0.066, ax_g=0.04, vt=1000.0, hdot=0.0)
    patch = alpha_dda.build_patch(fit, reset)
    return patch, assemble_patch(patch.text, "alpha.dda")


def test_method2_patch_uses_the_whole_machine(m2_patch):
    patch, cp = m2_patch
    assert units_used(cp) == (32, 16)
    assert patch.method2 is not None and {"azf", "ax", "vt", "hd"} <= set(patch.channels)


def test_alpha_i_solves_method_ii_after_a_climb_and_an_acceleration(m2_patch):
    """hdot to 100 ft/s and Ax to 0.2 g at cycle 10 (a climb, thrust): alpha_i settles on the
    root of eq. (46) with Vdot = 0 (V constant), within the patch's resolution."""
    patch, cp = m2_patch
    ev = _words(patch) + [(CYCLE_CLOCKS * 10 + 20 * patch.channels[n][0],
                              patch.channels[n][0], patch.scales.word(s, v))
                             for n, s, v in (("hd", "hdot", 100.0), ("ax", "ax_g", 0.2))]
    out, state = _m2_run(patch, cp, ev, 6000)
    want = solve_alpha_i(0.2, -1.0, 100.0 / 1000.0)
    got = [a_i for _, a_i, _ in out[-600:]]
    assert abs(math.degrees(sum(got) / len(got) - want)) < 0.1
    assert abs(math.degrees(want - solve_alpha_i(0.04, -1.0, 0.0))) > 3     # it moved
    assert not state["alarm"]


def test_alpha_i_is_held_while_az_is_small(m2_patch):
    """V.1.2: inside +-0.5 g the two polarity detectors' outputs cancel: alpha_i stays put
    while hdot changes; outside, the same change moves it."""
    patch, cp = m2_patch
    held = []
    for az in (-0.3, -1.0):
        ev = _words(patch, azf=az, az=az)
        out0, _ = _m2_run(patch, cp, ev, 3000)
        ev += [(CYCLE_CLOCKS * 3000, patch.channels["hd"][0],
                patch.scales.word("hdot", 100.0))]
        out, _ = _m2_run(patch, cp, ev, 5000)
        held.append(abs(math.degrees(out[-1][1] - out0[-1][1])))
    assert held[0] < 0.01 and held[1] > 3


def test_the_weight_moves_alpha_towards_alpha_i(fit):
    """The weight loop (V.1.3): where Method III's alpha is above alpha_i the weight falls."""
    for ax in (0.2, -0.1):          # alpha_i about 11 deg above alpha / 4 deg below it
        reset = alpha_dda.ResetPoint(-1.0, 1200.0, 0.9, -0.066, ax_g=ax, vt=1000.0)
        patch = alpha_dda.build_patch(fit, reset)
        cp = assemble_patch(patch.text, "alpha.dda")
        out, _ = _m2_run(patch, cp, _words(patch), 20000)
        a0, ai0, w0 = out[1]
        a, ai, w = out[-1]
        assert (a0 - ai0) * (w - w0) < 0, (ax, a0, ai0, w0, w)


def test_cli_injects_on_both_machines(tmp_path):
    """`run --inject`: a DDA upset on the Verilator RTL changes alpha; a WNC accumulator flip at
    a clock runs on the golden model; bad specifications exit 1 without outputs."""
    base = ["run", "--fc", "3", "--maneuver", "doublet", "--seconds", "1.5"]

    def alpha(folder):
        return [float(r["alpha_deg"]) for r in csv.DictReader(open(folder / "frames.csv"))]

    assert main(base + ["--machine", "dda", "-o", str(tmp_path / "clean")]) == 0
    assert main(base + ["--machine", "dda", "--inject", "y:alpha:3000:15",
                        "-o", str(tmp_path / "hit")]) == 0
    assert max(abs(a - b) for a, b in zip(alpha(tmp_path / "clean"),
                                          alpha(tmp_path / "hit"))) > 1.0
    assert main(base + ["--engine", "golden", "--inject", "reg:A:1008000:14",
                        "-o", str(tmp_path / "wnc")]) == 0
    for bad in (["--engine", "golden", "--inject", "reg:Q:1:1"],
                ["--engine", "golden", "--inject", "word:WT:0:3"],
                ["--machine", "dda", "--inject", "y:alpha:10:20"],
                ["--machine", "dda", "--inject", "y:nosuch:10:3"],
                ["--machine", "dda", "--inject", ""],                  # empty: not "none"
                ["--machine", "dda", "--inject", "inc:aerr:99999999"],  # after the flight
                ["--engine", "golden", "--inject", "reg:A:999999999:3"],
                ["--engine", "golden", "--inject", "word:WT:500:3"]):
        out = tmp_path / "bad"
        assert main(base + bad + ["-o", str(out)]) == 1, bad
        assert not (out / "frames.csv").exists()
