"""JSBSim aircraft fitted and flown as the fleet does (docs/jsbsim.md, interpretations J-6, J-8 to
J-10): the fit over the alpha band flown, the pitch-rate lift measured from the model and taken
by the WNC (and refused by the DDA, which has no unit for it), the steady descent where the
engines cannot hold level flight, the airspeed floor of a slow aircraft, the pilot's zero-g
limit when it levels off. Needs the `jsbsim` extra (`make test` installs it)."""

import math

import numpy as np
import pytest

pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")

from alpha69.cli import main  # noqa: E402
from alpha69.errors import UserError  # noqa: E402
from alpha69.sim.loop.fits import fit_aircraft, flown_alpha_range, has_pitch_term  # noqa: E402
from alpha69.sim.machines import machine  # noqa: E402
from alpha69.sim.world import jsbsim_fly as jf  # noqa: E402
from alpha69.sim.world import jsbsim_trim as jt  # noqa: E402
from alpha69.sim.world.channels import G  # noqa: E402
from alpha69.sim.world.jsbsim_aircraft import extract, format_toml  # noqa: E402

DEG = math.pi / 180


def _file(tmp_path, model, h, mach):
    d = extract(model, mach_range=jf.flown_band(mach), altitudes=[h])
    path = tmp_path / f"{model}.toml"
    path.write_text(format_toml(d))
    return str(path), d


def test_flat_lift_below_zero_is_fitted_from_zero(tmp_path):
    # the Fokker 100's lift table stops at zero alpha and is held flat below it: a fit across
    # that corner missed by 0.7 deg rms; from zero (no lift slope below: Method III cannot see
    # alpha there) the linear lift is fitted to a thousandth of a degree
    path, _ = _file(tmp_path, "fokker100", 25000.0, 0.661)
    (lo, hi), note = flown_alpha_range(path, np.radians([0.3, 0.8]))
    assert lo == 0.0 and math.degrees(hi) == pytest.approx(1.8) and "flat below zero" in note
    assert fit_aircraft(path, alpha_range=(lo, hi)).report["alpha_error_deg_rms"] < 0.01
    across = fit_aircraft(path, alpha_range=(-0.5 * DEG, hi)).report["alpha_error_deg_rms"]
    assert across > 0.3


def test_band_flown_is_widened_holds_zero_and_stays_attached(tmp_path):
    path, _ = _file(tmp_path, "A4", 12000.0, 0.52)
    (lo, hi), note = flown_alpha_range(path, np.radians([2.0, 5.0]))
    assert math.degrees(lo) == pytest.approx(-1.0) and math.degrees(hi) == pytest.approx(6.0)
    assert note == ""
    (lo, hi), _ = flown_alpha_range(path, np.radians([-3.0, 60.0]))     # beyond the stall
    assert math.degrees(lo) == pytest.approx(-4.0) and math.degrees(hi) < 30
    with pytest.raises(UserError, match="no finite alpha"):
        flown_alpha_range(path, [float("nan")])


def test_fit_range_may_start_at_zero_but_must_hold_it(tmp_path):
    path, _ = _file(tmp_path, "A4", 12000.0, 0.52)
    assert fit_aircraft(path, alpha_range=(0.0, 6 * DEG)).report["alpha_error_deg_rms"] < 0.2
    with pytest.raises(UserError, match="must contain 0"):
        fit_aircraft(path, alpha_range=(0.5 * DEG, 6 * DEG))


def test_pitch_rate_lift_is_measured_from_the_model(tmp_path):
    _, f16 = _file(tmp_path, "f16", 12000.0, 0.6)
    _, f80 = _file(tmp_path, "F80C", 12000.0, 0.5)
    assert f16["C_z_q"] < -2 and has_pitch_term(f16["C_z_q"])      # its lift reads q (CLq)
    assert abs(f80["C_z_q"]) < 1e-6 and not has_pitch_term(f80["C_z_q"])
    assert "pitch-rate lift: C_z_q = " in format_toml(f16)


def test_the_dda_refuses_a_pitch_rate_fit(tmp_path, capsys):
    path, d = _file(tmp_path, "f16", 12000.0, 0.6)
    fit = fit_aircraft(path, pitch_rate=d["C_z_q"], chord=d["c"])
    assert fit.kq is not None
    assert machine("wnc").program(fit, path) is not None
    with pytest.raises(UserError, match="no unit free for the pitch-rate term"):
        machine("dda").program(fit, path)
    trace = str(tmp_path / "f16.csv")
    assert main(["fly", "--jsbsim", "f16", "--altitude", "12000", "--mach", "0.6",
                 "--seconds", "1", "-o", trace]) == 0
    capsys.readouterr()
    assert main(["run", "--machine", "dda", "--input", trace, "--aircraft", path,
                 "--pitch-rate", "-20", "--chord", "11", "-o", str(tmp_path / "r")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no unit free" in err[0]
    assert not (tmp_path / "r").exists()


def test_run_jsbsim_fits_the_band_flown_and_says_how(tmp_path, capsys):
    assert main(["run", "--jsbsim", "T37", "--altitude", "25000", "--mach", "0.398",
                 "--maneuver", "doublet", "--seconds", "3", "--engine", "golden",
                 "-o", str(tmp_path / "w")]) == 0
    out = capsys.readouterr().out
    assert "fit over alpha" in out and "pitch-rate lift C_z_q" in out
    assert main(["run", "--jsbsim", "T37", "--altitude", "25000", "--mach", "0.398",
                 "--maneuver", "doublet", "--seconds", "2", "--engine", "golden",
                 "--machine", "dda", "-o", str(tmp_path / "d")]) == 0
    assert "is left out: no DDA unit is free" in capsys.readouterr().out


def test_trim_in_a_steady_descent_where_the_engines_cannot_hold_level():
    # the B-17's engines at 6,000 ft and Mach 0.23: JSBSim's level trim fails on udot (its
    # residual gives a 6.5 deg descent, at part throttle); with the engines run in flight full
    # throttle holds a shallower one, 2.9 deg, which is taken (J-11)
    fdm, tp = jt.trim("B17", 6000.0, 0.229)
    assert -6.0 < tp.gamma < -1.0
    assert fdm["velocities/h-dot-fps"] == pytest.approx(tp.vt * math.sin(tp.gamma * DEG),
                                                        abs=5.0)
    assert tp.throttle == pytest.approx(1.0)
    _, level = jt.trim("A4", 12000.0, 0.52)
    assert level.gamma == 0.0


def test_descent_only_where_udot_was_short_of_thrust():
    log = ("  Sorry, udot doesn't appear to be trimmable\n"       # JSBSim's own words
           "  Throttle            : 0.5    udot : -3.11e+00 Tolerance: 1e-03  Failed\n")
    assert jt._descent(log) == pytest.approx(-math.degrees(math.asin(3.11 / G)) - 1.0)
    assert jt._descent(log.replace("-3.11", "2.00")) is None        # too much thrust, not short
    assert jt._descent("  pdot doesn't appear to be trimmable\n") is None


def test_airspeed_floor_is_a_slow_aircraft_own_stall_speed():
    row = dict(t=1.0, alpha=5 * DEG, az=-G, vt=90.0, h=1000.0)
    jf._check_envelope(row, "x", vt_min=70.0)                  # above its stall speed: flying
    with pytest.raises(UserError, match="below its 1-g stall speed here, 95 ft/s"):
        jf._check_envelope(row, "x", vt_min=95.0)
    with pytest.raises(UserError, match="study envelope's 100 ft/s"):
        jf._check_envelope(row, "x")


def test_the_pilot_levels_off_from_a_pullup_at_no_less_than_zero_g():
    # the Cessna 172P's pull-up: levelling off at -1 g took its alpha to -8.5 deg, below its lift
    # table's slope (the WNC then missed by 3 deg); the pilot now pushes to zero g at most
    rec = jf.fly_jsbsim("c172p", 3000.0, 0.202, "pullup", seconds=8.0)
    nz = -np.asarray(rec["az"]) / G
    assert nz.max() > 1.8 and nz.min() > -0.4                 # was -0.45 g
    assert np.degrees(np.min(rec["alpha"])) > -6.0            # was -8.5 deg


def test_glide_where_the_throttle_moves_nothing():
    # the C-130's engines as they start here give 40 lb at full throttle: JSBSim's trim gives up
    # at once (its throttle has no authority), in level flight and in a descent; the glide found
    # on JSBSim's own forces is steady
    fdm, tp = jt.trim("C130", 25000.0, 0.329)
    assert -45.0 < tp.gamma < -1.0
    with jt.quiet():
        for _ in range(200):                      # a second of flight from it: still steady
            fdm.run()
    assert abs(fdm["accelerations/udot-ft_sec2"]) < 0.5
    assert abs(-fdm["forces/fbz-total-lbs"] / fdm["inertia/weight-lbs"]
               - math.cos(math.radians(tp.gamma))) < 0.02


def test_no_steady_flight_names_every_attempt():
    # the X-24B: its rocket's 40 % minimum throttle gives 102 % of its weight, and its glide's
    # elevator lies between two positions its self-scheduled pitch law jumps across (J-11)
    with pytest.raises(UserError, match=r"no level-flight trim .*nor in a glide, nor with its "
                                        r"engines run in flight: "):
        jt.trim("x24b", 25000.0, 0.503)


def test_level_only_when_asked():
    with pytest.raises(UserError, match="no level-flight trim") as exc:
        jt.trim("C130", 25000.0, 0.329, descend=False)
    assert "glide" not in str(exc.value)


def test_a_slow_aircraft_is_fitted_down_to_mach_001(tmp_path, capsys):
    # the Wright Flyer at 41-48 kt (Mach 0.064-0.074): the fit's Mach floor was 0.1, a number no
    # physics or word gave; now Mach 0.01, where the Mach word's step is 1.2 % of it
    path, _ = _file(tmp_path, "wrightFlyer1903", 3000.0, 0.074)
    f = fit_aircraft(path, alpha_range=(-2 * DEG, 4 * DEG))
    assert f.report["alpha_error_deg_rms"] < 1.0
    with pytest.raises(UserError, match="Mach range 0.005..0.09 is outside the accepted 0.01..3"):
        fit_aircraft(path, mach_range=(0.005, 0.09))


def test_the_stick_probe_is_outside_the_elevator_dead_band():
    # the Cessna 172X's elevator does not answer a pull of 0.03 (the probe gave +0.11 g per
    # unit, the wrong sign: the doublet then took it to 14 deg of alpha and 5.6 g)
    g = jf.probe_gains("c172x", 6000.0, 0.163).g_per_stick
    assert g < -jf.PROBE_G_MIN
    rec = jf.fly_jsbsim("c172x", 6000.0, 0.163, "doublet", seconds=8.0)
    nz = -np.asarray(rec["az"]) / G
    assert nz.max() < 2.0 and np.degrees(np.max(rec["alpha"])) < 8.0
