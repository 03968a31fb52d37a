"""The 6-DOF model and flight runner against the report's eq. (1)-(33) and sign conventions."""

import math
from functools import lru_cache

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.sim.world import aero
from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import default_aircraft
from alpha69.sim.world.channels import CHANNELS, G
from alpha69.sim.world.flight import fly
from alpha69.sim.world.maneuvers import MANEUVERS
from alpha69.sim.world.sixdof import SixDOF
from alpha69.sim.world.trim import trim

D = 180 / math.pi
FCS = (1, 3, 7, 8, 10, 11)


@lru_cache(maxsize=None)
def flight(fc, man, seed=0, seconds=10.0):
    return fly(fc, man, seconds, seed=seed)


def _trim_state(fc):
    tp = trim(fc)
    return tp, [tp.u, 0.0, tp.w, 0.0, 0.0, 0.0, 0.0, tp.alpha, 0.0, tp.h]


@pytest.mark.parametrize("fc", FCS)
def test_trim_is_a_steady_state_and_level_flight_readings(fc):
    tp, x = _trim_state(fc)
    m = SixDOF(AeroModel(default_aircraft(), fc))
    ctrl = (tp.de, 0.0, 0.0, tp.df, tp.throttle)
    xdot, out = m.derivatives(x, ctrl, (0, 0, 0), (0, 0, 0), full=True)
    assert max(abs(v) for v in xdot[:8]) < 1e-9 and abs(xdot[9]) < 1e-9
    # eq. (1), (3), (5) in level flight: Ax = g sin(theta), Ay = 0, Az = -g cos(theta)
    assert out["ax"] == pytest.approx(G * math.sin(tp.alpha), abs=1e-9)
    assert out["ay"] == 0.0
    assert out["az"] == pytest.approx(-G * math.cos(tp.alpha), abs=1e-9)
    # eq. (48): Ax cos(alpha) + Az sin(alpha) = 0 (either sign convention)
    eq48 = out["ax"] * math.cos(tp.alpha) + out["az"] * math.sin(tp.alpha)
    assert eq48 == pytest.approx(0, abs=1e-9)


def test_steady_flight_stays_steady():
    r = flight(3, "steady")
    assert np.ptp(r["alpha"]) * D < 1e-6 and np.ptp(r["h"]) < 1e-6
    assert set(CHANNELS) - set(r.data) == {"beta_vane"}
    assert len(r) == 4001 and r["t"][-1] == pytest.approx(10.0)
    assert r.meta["fc"] == 3 and r.meta["aircraft"] == default_aircraft().name


def test_translational_equations_hold_at_random_states():
    """Ax = Udot + QW - RV + g sin(theta) etc. (eq. 1, 3, 5) and the rotational equations."""
    rng = np.random.default_rng(1)
    ac = default_aircraft()
    m = SixDOF(AeroModel(ac, 3))
    for _ in range(20):
        n = rng.standard_normal
        x = [1000 + 50 * n(), 40 * n(), 60 * n(), *(0.5 * n(3)), *(0.8 * rng.uniform(-1, 1, 3)),
             5000.0]
        ctrl = (0.05 * n(), 0.05 * n(), 0.05 * n(), 0.0, 0.5)
        g = tuple(5 * rng.standard_normal(3))
        (ud, vd, wd, pd, qd, rd, *_), o = m.derivatives(x, ctrl, g, (0, 0, 0), full=True)
        U, V, W, P, Q, R, phi, th = x[:8]
        assert o["ax"] == pytest.approx(ud + Q * W - R * V + G * math.sin(th), abs=1e-9)
        ct = math.cos(th)
        assert o["ay"] == pytest.approx(vd + R * U - P * W - G * ct * math.sin(phi), abs=1e-9)
        assert o["az"] == pytest.approx(wd + P * V - Q * U - G * ct * math.cos(phi), abs=1e-9)
        # eq. (7)-(9) with the applied moments
        X, Y, Z, L, M, N, _ = m.aero.forces_and_moments(
            o["alpha"], o["beta"], o["vt"], o["mach"], o["rho"], P, Q, R, *ctrl)
        Ix, Iy, Iz, Ixz = ac.Ix, ac.Iy, ac.Iz, ac.Ixz
        eq7 = pd - Ixz / Ix * rd + (Iz - Iy) / Ix * Q * R - Ixz / Ix * P * Q
        eq8 = qd + (Ix - Iz) / Iy * P * R + Ixz / Iy * (P * P - R * R)
        eq9 = rd - Ixz / Iz * pd + (Iy - Ix) / Iz * P * Q + Ixz / Iz * Q * R
        assert (eq7, eq8, eq9) == pytest.approx((L / Ix, M / Iy, N / Iz))
        # eq. (10)-(15): air-relative alpha, beta
        assert o["alpha"] == pytest.approx(math.atan2(W - g[2], U - g[0]))
        assert o["vt"] == pytest.approx(math.dist((U, V, W), g))


@pytest.mark.parametrize("fc,man", [(1, "bank-sideslip"), (3, "pullup"), (3, "pushover"),
                                    (10, "doublet")])
def test_method_ii_identity_and_method_iii_relation_in_still_air(fc, man):
    r = flight(fc, man)
    a, b = r["alpha_i"], r["beta_i"]
    lhs = r["ax"] * np.cos(a) * np.cos(b) + r["ay"] * np.sin(b) + r["az"] * np.sin(a) * np.cos(b)
    rhs = r["vt_dot"] + G * r["hdot"] / r["vt"]            # eq. (33)
    assert np.max(np.abs(lhs - rhs)) < 1e-9
    assert np.max(np.abs(r["alpha"] - r["alpha_i"])) < 1e-12     # still air: alpha = alpha_i
    # Method III (eq. 36): Az = (qbar S C_z + Z_T) / m with the very same C_z
    for i in range(0, len(r), 97):
        az = aero.az_model(r["alpha"][i], r["mach"][i], r["qbar"][i], r["rho"][i], r["de"][i],
                           r["df"][i], r["throttle"][i])
        assert az == r["az"][i]


def test_altitude_rate_and_energy_consistency():
    r = flight(1, "bank-sideslip")
    t, dt = r["t"], r.meta["dt"]
    # hdot (eq. 24) integrates to h; vt_dot to vt (trapezoid, RK4 states: tight)
    def integral(y):
        return np.concatenate([[0], np.cumsum(0.5 * (y[1:] + y[:-1]) * dt)])

    h_int = r["h"][0] + integral(r["hdot"])
    assert np.max(np.abs(h_int - r["h"])) < 1e-3
    v_int = r["vt"][0] + integral(r["vt_dot"])
    assert np.max(np.abs(v_int - r["vt"])) < 1e-4
    # energy: d/dt (V^2/2 + g h) = (specific force) . (velocity)  (still air)
    e = 0.5 * r["vt"] ** 2 + G * r["h"]
    x = r.meta["extra"]
    power = r["ax"] * x["u"] + r["ay"] * x["v"] + r["az"] * x["w"]
    de_dt = np.gradient(e, t)
    assert np.max(np.abs(de_dt[2:-2] - power[2:-2])) < 1e-2 * np.max(np.abs(power)) + 1e-3


def test_rk4_converged_at_default_step():
    a = fly(3, "pullup", 4.0, dt=1 / 400)
    b = fly(3, "pullup", 4.0, dt=1 / 800)
    assert np.max(np.abs(a["alpha"] - b["alpha"][::2])) * D < 1e-6


def _response(fc, ctrl_delta, seconds=0.5):
    """State after a step of one surface from trim (open loop)."""
    tp, x = _trim_state(fc)
    m = SixDOF(AeroModel(default_aircraft(), fc))
    base = np.array([tp.de, 0.0, 0.0, tp.df, tp.throttle])
    c = tuple(base + np.array(ctrl_delta))
    for k in range(int(seconds * 400)):
        x = m.rk4_step(k / 400, x, 1 / 400, lambda t, o: c, (0, 0, 0), (0, 0, 0))
    return m.derivatives(x, c, (0, 0, 0), (0, 0, 0), full=True)[1]


def test_sign_conventions():
    up = _response(3, [-1 / D, 0, 0, 0, 0])               # trailing edge up = nose-up elevator
    assert up["q"] > 0 and up["theta"] > trim(3).alpha and up["az"] < -G   # pulls more than 1 g
    roll = _response(1, [0, 2 / D, 0, 0, 0])              # positive aileron: right wing down
    assert roll["p"] > 0 and roll["phi"] > 0
    yaw = _response(1, [0, 0, 2 / D, 0, 0])               # positive rudder (TE left): nose left
    assert yaw["r"] < 0 and yaw["beta"] > 0
    thr = _response(1, [0, 0, 0, 0, 0.2])
    assert thr["vt_dot"] > 0 or thr["vt"] > trim(1).va
    flap = _response(10, [0, 0, 0, -10 / D, 0], 0.2)     # flaps up: lift lost, Az less negative
    assert flap["az"] > -G * math.cos(trim(10).alpha)


def test_maneuvers_exercise_the_envelope():
    bs = flight(1, "bank-sideslip")
    assert 55 < np.max(np.abs(bs["phi"])) * D <= 75
    assert 7 < np.max(np.abs(bs["beta"])) * D <= 10.5
    pu = flight(3, "pullup")
    assert -8.0 < np.min(pu["az"]) / G < -5.5 and np.max(np.abs(pu["ay"])) / G > 0.5
    po = flight(3, "pushover")
    assert np.min(po["az"]) < 0 < np.max(po["az"])        # through zero g
    for r in (bs, pu, po):
        assert np.max(np.abs(r["theta"])) * D < 75 and np.max(np.abs(r["phi"])) * D < 75
        assert np.max(r["az"]) / G < 5 and np.min(r["az"]) / G > -8


def test_registry_and_reproducibility():
    assert {"steady", "pullup", "bank-sideslip", "pushover", "doublet"} <= set(MANEUVERS)
    a = flight(1, "bank-sideslip", seed=0)
    b = fly(1, "bank-sideslip", 10.0, seed=0)
    c = flight(1, "bank-sideslip", seed=1)
    assert np.array_equal(a["phi"], b["phi"])
    assert not np.array_equal(a["phi"], c["phi"])
    with pytest.raises(UserError, match="unknown maneuver"):
        fly(1, "loop")
    with pytest.raises(UserError, match="no flight condition"):
        fly(4)
