"""Float methods (sim/world/methods.py) on synthetic, self-consistent data: each recovers alpha exactly
when its assumptions hold."""

import numpy as np
import pytest

from alpha69.sim.world import methods as M
from alpha69.sim.world.channels import G

RNG = np.random.default_rng(69)
N = 2000


def _geometry(beta_max=0.2):
    al = RNG.uniform(-0.05, 0.35, N)
    be = RNG.uniform(-beta_max, beta_max, N)
    th = RNG.uniform(-np.radians(75), np.radians(75), N)
    ph = RNG.uniform(-np.radians(75), np.radians(75), N)
    V = RNG.uniform(150, 2500, N)
    return al, be, th, ph, V


def _hdot(al, be, th, ph, V):    # eq. (25)
    return V * (np.cos(be) * np.cos(al) * np.sin(th) - np.sin(be) * np.cos(th) * np.sin(ph)
                - np.cos(be) * np.sin(al) * np.cos(th) * np.cos(ph))


def test_method1_exact_recovers_alpha():
    al, be, th, ph, V = _geometry()
    a = M.method1(th, ph, _hdot(al, be, th, ph, V), V, be)
    # eq. (26) picks the root continuous with level flight: it holds while alpha is the
    # smaller-magnitude solution, i.e. away from steep, banked dives
    ok = np.abs(a - al) < 1e-9
    assert ok.mean() > 0.97
    assert np.all(np.abs(th[~ok]) > np.radians(30))


def test_method1_level_flight_is_theta():
    th = np.radians(np.linspace(-10, 20, 31))
    np.testing.assert_allclose(M.method1(th, 0 * th, 0 * th, 500.0), th, atol=1e-14)
    np.testing.assert_allclose(M.method1_simplified(th, 0 * th, 0, 500.0), np.tan(th))


def test_method1_variants_without_sideslip_agree():
    al, _, th, ph, V = _geometry()
    hd = _hdot(al, 0.0, th, ph, V)
    for variant in ("exact", "small_beta", "no_beta"):
        a = M.method1(th, ph, hd, V, 0.0, variant=variant)
        assert np.median(np.abs(a - al)) < 1e-12


def test_method1_simplified_small_angles():
    al = RNG.uniform(-1e-4, 1e-4, N)
    th, ph = RNG.uniform(-1.2, 1.2, N), RNG.uniform(-1.2, 1.2, N)
    V = 500.0
    hd = V * (np.sin(th) - al * np.cos(th) * np.cos(ph))    # eq. (45) with sin a = a, cos a = 1
    np.testing.assert_allclose(M.method1_simplified(th, ph, hd, V), al, atol=1e-12)


def _accels(al, be, V, th, ph, hd):
    ax = RNG.uniform(-0.5, 0.5, N) * G
    ay = RNG.uniform(-0.5, 0.5, N) * G
    vd = RNG.uniform(-20, 20, N)
    az = (vd + G * hd / V - ax * np.cos(al) * np.cos(be) - ay * np.sin(be)) / (np.sin(al) * np.cos(be))
    return ax, ay, az, vd


def test_method2_exact_recovers_alpha_with_beta():
    al, be, th, ph, V = _geometry()
    hd = _hdot(al, be, th, ph, V)
    ax, ay, az, vd = _accels(al, be, V, th, ph, hd)
    a = M.method2(ax, ay, az, vd, hd, V, be)
    big = np.abs(az) > M.AZ_SMALL          # away from the singular Az = 0 (eq. 54-56)
    assert big.mean() > 0.9
    np.testing.assert_allclose(a[big], al[big], atol=1e-9)


def test_method2_level_flight_is_theta_and_negative_g():
    th = np.radians(np.linspace(-10, 20, 31))
    np.testing.assert_allclose(M.method2(G * np.sin(th), 0, -G * np.cos(th), 0, 0, 300.0), th,
                               atol=1e-14)
    # inverted, pushing: Az > 0 with negative alpha
    al = np.radians(-5.0)
    az = 1.5 * G
    ax = (0 - az * np.sin(al)) / np.cos(al)
    assert M.method2(ax, 0, az, 0, 0, 300.0) == pytest.approx(al, abs=1e-12)


def test_method2_small_angle_series_and_simplified():
    al = RNG.uniform(-0.3, 0.35, N)
    az = RNG.uniform(-8, -0.5, N) * G
    ax = RNG.uniform(-0.5, 0.5, N) * G
    C = ax * (1 - al ** 2 / 2) + az * (al - al ** 3 / 6)     # V.1.3's series
    np.testing.assert_allclose(M.method2_small_angle(ax, az, C, 0.0, 300.0), al, atol=1e-12)
    C62 = ax + az * al                                      # eq. (62)'s assumptions
    np.testing.assert_allclose(M.method2_simplified(ax, az, C62, 0.0, 300.0), al, atol=1e-12)


def test_method2_beta_approximations_exact_when_beta_zero():
    al, _, th, ph, V = _geometry()
    hd = _hdot(al, 0.0, th, ph, V)
    ax, ay, az, vd = _accels(al, 0.0 * al, V, th, ph, hd)
    big = np.abs(az) > M.AZ_SMALL
    for variant in ("small_beta", "no_beta"):
        a = M.method2(ax, ay, az, vd, hd, V, 0.0, variant=variant)
        np.testing.assert_allclose(a[big], al[big], atol=1e-9)


def test_hold_when_small():
    v = np.arange(6.0)
    az = np.array([-1.0, -0.01, -0.01, -1.0, 0.0, -1.0]) * G
    np.testing.assert_array_equal(M.hold_when_small(v, az), [0, 0, 0, 3, 3, 5])
    np.testing.assert_array_equal(M.hold_when_small(v, np.zeros(6), initial=-0.02), -0.02)


def test_method2_implicit_converges_and_holds_at_zero_g():
    t = np.arange(0, 6, 0.02)
    alpha = np.radians(5 + 3 * np.sin(0.5 * t))
    nz = np.where(t < 3, -1.0, np.where(t < 4, 0.0, -4.0)) * G    # 1 g, zero g, 4 g
    vd = np.zeros_like(t)
    ax = (0 - nz * np.sin(alpha)) / np.cos(alpha)
    ax = np.where(t < 3, ax, np.where(t < 4, 0.0, ax))             # zero g: Ax = 0 too
    a = M.method2_implicit(t, ax, nz, vd, 0.0, 300.0, alpha0=0.0)
    ok = (t > 0.5) & (t < 3)
    np.testing.assert_allclose(a[ok], alpha[ok], atol=np.radians(0.05))
    zero_g = (t >= 3.05) & (t < 4)
    assert np.all(np.isfinite(a))
    assert np.ptp(a[zero_g]) < 1e-12                               # holds through zero g
    late = t > 4.5                                                 # re-acquires at 4 g
    np.testing.assert_allclose(a[late], alpha[late], atol=np.radians(0.05))


def _linear_cz(alpha, mach, de, df):
    return -0.02 - 3.5 * alpha - 0.5 * de - 0.2 * df + 0 * mach


def test_method3_recovers_alpha():
    al = RNG.uniform(-0.1, 0.4, N)
    de, df = RNG.uniform(-0.2, 0.1, N), RNG.uniform(0, 0.3, N)
    q, m, S, zt = RNG.uniform(30, 2000, N), RNG.uniform(500, 800, N), 375.0, -300.0
    az = (q * S * _linear_cz(al, 0.5, de, df) + zt) / m
    a = M.method3(az, q, 0.5, de, df, m, _linear_cz, S, zt)
    np.testing.assert_allclose(a, al, atol=1e-11)


def test_pseudo_rate_and_complementary():
    t = np.arange(0, 20, 0.02)
    v = 500 + 3.0 * t
    np.testing.assert_allclose(M.pseudo_rate(v, t, 0.1)[t > 2.5], 3.0, rtol=1e-9)
    a1 = 0.1 + 0.02 * np.sin(5 * t) + 0.01 * t / 20        # drifting (gyro precession)
    a2 = 0.1 + 0.02 * np.sin(5 * t)                          # steady-state correct
    c = M.complementary(t, a1, a2, tau=1.0)
    # constant signal through: exact; the drift is removed in the long term
    np.testing.assert_allclose(M.complementary(t, 0 * t + 0.2, 0 * t + 0.2), 0.2)
    assert abs(c[-1] - a2[-1]) < 0.1 * abs(a1[-1] - a2[-1])


def test_air_data_lag_compensation_eq59():
    from alpha69.sim.world.sensors import first_order_lag
    t = np.arange(0, 10, 0.005)
    va = 600 + 20 * np.sin(0.8 * t)
    vdot = 16 * np.cos(0.8 * t)
    vm = first_order_lag(va, t, 0.3)
    comp = M.compensate_air_data_lag(vm, vdot, 0 * t, t, 0.3, t1=0.05)
    late = t > 2
    assert np.max(np.abs(comp - va)[late]) < 0.1 * np.max(np.abs(vm - va)[late])


def test_figure23_with_consistent_data():
    t = np.arange(0, 10, 0.02)
    al = np.radians(6 + 2 * np.sin(0.7 * t))
    de, df, mach, S, m = -0.1 + 0 * t, 0 * t, 0.6 + 0 * t, 375.0, 680.0
    vt = 700.0 + 0 * t
    q = 0.5 * 0.0015 * vt ** 2
    az = q * S * _linear_cz(al, mach, de, df) / m
    ax = -az * np.sin(al) / np.cos(al)          # eq. (46) with hdot = Vdot = 0
    rec = {"t": t, "ax": ax, "az": az, "vt": vt, "hdot": 0 * t, "qbar": q, "mach": mach,
           "de": de, "df": df, "throttle": 0 * t}
    for trig, tol in (("exact", 1e-9), ("series", 0.01)):
        res = M.figure23(rec, _linear_cz, S, mass0=700.0, tau_mass=2.0, trig=trig)
        late = t > 8
        assert np.max(np.abs(np.degrees(res.alpha - al))[late]) < max(tol, 0.05)
        assert np.abs(res.mass[-1] - m) < 5.0
