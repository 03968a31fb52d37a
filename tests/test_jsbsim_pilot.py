"""The pilot that flies the fleet's JSBSim pull-ups (sim/world/jsbsim_fly.py, ``pilot``;
docs/jsbsim.md "How a maneuver is flown", interpretations J-6, J-12): the lift band it keeps alpha
in (sim/world/jsbsim_envelope.py, ``lift_band``), its alpha limiter, the stick probed again past
a dead band, and three pull-ups that left the envelope or the fitted band before. Needs the
`jsbsim` extra (`make test` installs it)."""

import math

import numpy as np
import pytest

pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")

from alpha69.firmware import fit as firmware_fit  # noqa: E402
from alpha69.sim.world import jsbsim_envelope as je  # noqa: E402
from alpha69.sim.world import jsbsim_fly as jf  # noqa: E402
from alpha69.sim.world.channels import G  # noqa: E402
from alpha69.sim.world.jsbsim_trim import JTrim  # noqa: E402

DEG = math.pi / 180


def test_the_pilot_takes_the_fits_attached_flow():
    # the world may not import the firmware: the same number twice, held equal here
    assert je.ATTACHED == firmware_fit.ATTACHED


def test_lift_band_over_the_mach_band_flown():
    # the Concorde's lift is sloped below zero at Mach 0.75 but flat there at Mach 0.6 (0.026
    # per deg against 0.064 above): over the band flown, 0.6..0.9, the attached band starts at 0
    b = je.lift_band("Concorde", 12000.0, 0.75, je.flown_band(0.75))
    assert b.lo == 0.0 and math.degrees(b.hi) == pytest.approx(13.0)
    assert math.degrees(b.alpha_stall) == pytest.approx(13.0) and b.cz_alpha < -3
    at_075 = je.lift_band("Concorde", 12000.0, 0.75, [0.75])
    assert at_075.lo < -7 * DEG
    # the DHC-6's lift slope halves at 4 deg (its fit's band ends at 3.9)
    assert math.degrees(je.lift_band("DHC6", 8000.0, 0.22, je.flown_band(0.22)).hi) == 4.0


def _fdm(alpha, alpha_dot=0.0, theta=0.0):
    return {"aero/alpha-rad": alpha, "aero/alphadot-rad_sec": alpha_dot,
            "attitude/theta-rad": theta, "velocities/q-rad_sec": 0.0,
            "attitude/phi-rad": 0.0, "velocities/p-rad_sec": 0.0}


def _x15_like():
    tp = JTrim("X15", 12000.0, 0.622, alpha=3.85 * DEG, theta=-16.3 * DEG, de=-0.054,
               throttle=1.0, elevator_cmd=-0.08, aileron_cmd=0.0, rudder_cmd=0.0,
               throttle_cmd=1.0, pitch_trim=0.0, vt=665.0)
    gains = jf.Gains(-4.06, 0.41, 0.53)
    # its lift: 12.8 g per rad of alpha (0.22 per deg) at q 570 lb/ft^2
    return tp, gains, dict(alpha_max=23 * DEG, n_max=3.74, alpha_min=-6.5 * DEG, n_alpha=12.8)


def test_the_alpha_limiter_is_proportional_not_a_bang():
    # 1 deg beyond the X-15's limit (trim + 14 deg) the old limiter asked for 7.2 g (20 V/g per
    # rad): full forward stick at once; this one asks for twice the lift's 0.22 g per deg
    tp, gains, lim = _x15_like()
    ctl = jf.pilot("pullup", tp, gains, np.random.default_rng(1), **lim)
    a_hi = tp.alpha + 14 * DEG
    t = 2.5                                   # holding the pull
    held = ctl(t, _fdm(a_hi - 2 * DEG))[0]
    over = ctl(t, _fdm(a_hi + 1 * DEG))[0]
    push = (over - held) * gains.g_per_stick   # g (negative: a push)
    assert push == pytest.approx(-jf.LIMIT_GAIN * 12.8 * DEG, rel=1e-6)
    assert abs(over - held) < 0.15           # the old: 1.8, beyond full stick
    # and it acts on alpha 0.15 s ahead: rising at 10 deg/s, 0.5 deg short, it pushes already
    assert ctl(t, _fdm(a_hi - 0.5 * DEG, 10 * DEG))[0] > held


def test_the_recovery_stops_at_the_low_alpha_limit():
    # the low limit is the higher of the attached band's and the alpha of 0 g on the lift's
    # slope (trim - 1 / n_alpha: -0.63 deg here): below it the pilot pulls, whatever the stick
    tp, gains, lim = _x15_like()
    ctl = jf.pilot("pullup", tp, gains, np.random.default_rng(1), **lim)
    a_0g = tp.alpha - 1 / 12.8
    t = 7.0                                   # the recovery
    level = ctl(t, _fdm(a_0g + 1 * DEG, theta=tp.theta))[0]
    below = ctl(t, _fdm(a_0g - 1 * DEG, theta=tp.theta))[0]
    assert (below - level) * gains.g_per_stick == pytest.approx(2 * 12.8 * DEG, rel=1e-6)
    # nose high: the attitude loop's push stops at 0 g (J-6)
    high = ctl(t, _fdm(a_0g + 1 * DEG, theta=tp.theta + 30 * DEG))[0]
    assert (high - tp.elevator_cmd) * gains.g_per_stick == pytest.approx(-1.0)


def test_the_stick_past_a_dead_band_is_probed_at_the_pulls_size():
    # the Cessna 172X's elevator has a dead band: -2.8 g per unit at 0.1, over -5 at the pull's
    # own stick; flown with -2.8 its pull-up asked for 3.9 g and went to 6.8
    small = jf.probe_gains("c172x", 3000.0, 0.189).g_per_stick
    pull = jf.probe_gains("c172x", 3000.0, 0.189, pull_g=2.9).g_per_stick
    assert -3.5 < small < -2.0 and pull < -5.0
    # a linear stick is probed once: the pull's g changes nothing
    assert jf.probe_gains("c172p", 3000.0, 0.202, pull_g=2.2) == jf.probe_gains(
        "c172p", 3000.0, 0.202)


def _nz(rec):
    return -rec["az"] / G


def test_x15_pullup_stays_inside_the_envelope():
    # it left at 10 g (t = 1.79 s in moderate turbulence): the old limiter's bang
    rec = jf.fly_jsbsim("X15", 12000.0, 0.622, "pullup", seconds=4.0, seed=1)
    assert _nz(rec).max() < 7.0
    assert np.degrees(rec["alpha"]).max() < 21.0


def test_c172x_pullup_keeps_its_speed():
    # it left below its 1-g stall speed (68 ft/s) at t = 6.45 s after a 6.8 g pull
    rec = jf.fly_jsbsim("c172x", 3000.0, 0.189, "pullup", seconds=8.0, seed=1)
    assert _nz(rec).max() < 4.6 and rec["vt"].min() > 75.0


def test_concorde_pullup_stays_where_its_fit_is():
    # its fit starts at 0 (the lift is flat below it at Mach 0.6); the recovery pushed to
    # -5.1 deg, now it stops at the trim's 0.5 deg
    rec = jf.fly_jsbsim("Concorde", 12000.0, 0.75, "pullup", seconds=8.0, seed=1)
    a = np.degrees(rec["alpha"])
    assert a.min() > 0.0 and a.max() < 10.0


def test_dhc6_pullup_stays_below_its_lift_slopes_knee():
    # its lift's slope halves at 4 deg: the pull-up went to 9.6 deg (error 2.9 deg), now it keeps
    # alpha EDGE_MARGIN below the knee, and pulls the g the slope gives there
    rec = jf.fly_jsbsim("DHC6", 8000.0, 0.22, "pullup", seconds=5.0, seed=1)
    assert np.degrees(rec["alpha"]).max() < 3.5 and rec.meta["alpha_max"] == pytest.approx(2.5 * DEG)
