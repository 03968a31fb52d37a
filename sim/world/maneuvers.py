"""Scripted control inputs for the simulated flights (report Section IV.3.1, worst-case study).

"Large bank angles and side-slip angles were produced using FC-1, whereas FC-3 provided large
normal and lateral accelerations ... the maneuvers were limited to produce realistic parameter
values" within the study's envelope (Section I: +-75 deg pitch and roll, +-10 deg side-slip,
+8 g / -5 g). Each maneuver is a factory ``(trim, aero, rng) -> controls(t, obs)`` returning
(de, da, dr, df, throttle) in radians; ``rng`` (numpy Generator, from the flight's seed) varies
amplitudes and timing a little so that seeds give different but reproducible flights.

The scripts are a simple "pilot": elevator and rudder open-loop (smooth ramps and doublets),
ailerons closing a bank-angle loop, elevator an attitude/alpha loop where a maneuver would
otherwise leave the envelope. The pilot sees only the state (sim.sixdof.Obs), never an
accelerometer, so there is no algebraic loop.
"""

from __future__ import annotations

import math
from typing import Callable

from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.channels import G
from alpha69.sim.world.trim import TrimPoint

_DEG = math.pi / 180.0

Controls = Callable[[float, object], tuple[float, float, float, float, float]]


def ramp(t: float, t0: float, t1: float) -> float:
    """Smooth 0 -> 1 between t0 and t1 (raised cosine)."""
    if t <= t0:
        return 0.0
    if t >= t1:
        return 1.0
    return 0.5 - 0.5 * math.cos(math.pi * (t - t0) / (t1 - t0))


def pulse(t: float, t0: float, rise: float, hold: float) -> float:
    """Smooth trapezoid: up over ``rise`` from t0, held ``hold``, down over ``rise``."""
    return ramp(t, t0, t0 + rise) - ramp(t, t0 + rise + hold, t0 + 2 * rise + hold)


def _dims(tp: TrimPoint, aero: AeroModel) -> dict[str, float]:
    """Dimensional derivatives at trim that the pilot gains are scaled by."""
    ac, d = aero.ac, aero.fc.d
    qs = 0.5 * tp.rho * tp.va ** 2 * ac.S
    return dict(
        m_de=qs * ac.c * d["C_m_de"] / ac.Iy,
        m_al=qs * ac.c * d["C_m_alpha"] / ac.Iy,
        m_q=qs * ac.c ** 2 * d["C_m_q"] / (2 * tp.va * ac.Iy),
        l_da=qs * ac.b * d["C_l_da"] / ac.Ix,
        l_p=qs * ac.b ** 2 * d["C_l_p"] / (2 * tp.va * ac.Ix),
        qs=qs)


def de_per_g(tp: TrimPoint, aero: AeroModel) -> float:
    """Elevator change (rad) for +1 g of steady pull-up at trim (pitch-rate damping included)."""
    ac, d = aero.ac, aero.fc.d
    qs = 0.5 * tp.rho * tp.va ** 2 * ac.S
    cza = aero.dcz_dalpha(tp.alpha, tp.mach, tp.de, tp.df)
    czde = aero.cz_de(tp.mach)
    w = ac.mass * G
    # dn = -qs (cza da + czde dde) / W ;  Cma da + Cmde dde + Cmq (dn g / V) c / 2V = 0
    q_per_g = G / tp.va
    cmq = d["C_m_q"] * q_per_g * ac.c / (2 * tp.va)
    # unknowns (da, dde) for dn = 1
    a11, a12, b1 = -qs * cza / w, -qs * czde / w, 1.0
    a21, a22, b2 = d["C_m_alpha"], d["C_m_de"], -cmq
    det = a11 * a22 - a12 * a21
    return (a11 * b2 - a21 * b1) / det


def _trim_controls(tp: TrimPoint):
    return tp.de, 0.0, 0.0, tp.df, tp.throttle


def steady(tp: TrimPoint, aero: AeroModel, rng) -> Controls:
    """Trimmed controls held: level, unaccelerated flight."""
    c = _trim_controls(tp)
    return lambda t, obs: c


def doublet(tp: TrimPoint, aero: AeroModel, rng) -> Controls:
    """Gentle default: elevator, aileron and rudder doublets of about 1-2 degrees."""
    ke, ka, kr = (1.0 + 0.2 * rng.uniform(-1, 1) for _ in range(3))
    t0 = 1.0 + 0.2 * rng.uniform(0, 1)
    # amplitudes: 1 deg elevator but at most 0.3 g; 2 deg aileron/rudder scaled down above
    # 300 lb/ft^2 (the supersonic conditions respond several g to a degree)
    de_amp = min(1.0 * _DEG, 0.3 * abs(de_per_g(tp, aero)))
    lat_amp = 2.0 * _DEG * min(1.0, 300.0 / (0.5 * tp.rho * tp.va ** 2))

    def f(t, obs):
        de = tp.de + ke * de_amp * (pulse(t, t0, 0.1, 0.3) - pulse(t, t0 + 0.5, 0.1, 0.3))
        da = ka * lat_amp * (pulse(t, t0 + 3, 0.1, 0.4) - pulse(t, t0 + 3.6, 0.1, 0.4))
        dr = kr * lat_amp * (pulse(t, t0 + 6, 0.1, 0.4) - pulse(t, t0 + 6.6, 0.1, 0.4))
        return de, da, dr, tp.df, tp.throttle
    return f


def gentle(tp: TrimPoint, aero: AeroModel, rng) -> Controls:
    """Small random-phase sums of sines on all three surfaces (a pilot's 'wandering')."""
    freqs = [0.15, 0.4, 0.9]
    ph = rng.uniform(0, 2 * math.pi, size=(3, 3))

    def s(i, t):
        return sum(math.sin(2 * math.pi * f * t + ph[i, j]) for j, f in enumerate(freqs)) / 3

    de_amp = min(0.3 * _DEG, 0.1 * abs(de_per_g(tp, aero)))
    lat_amp = 1.0 * _DEG * min(1.0, 300.0 / (0.5 * tp.rho * tp.va ** 2))

    def f(t, obs):
        env = ramp(t, 0.0, 1.0)
        return (tp.de + env * de_amp * s(0, t), env * lat_amp * s(1, t),
                env * lat_amp * s(2, t), tp.df, tp.throttle)
    return f


def pullup(tp: TrimPoint, aero: AeroModel, rng) -> Controls:
    """Pull-up to a large normal acceleration (target 5.5-6.5 g, peaks about 1 g higher, at
    FC-3; less where the wing would stall first), a push back toward level flight, then a
    rudder doublet for large lateral acceleration. Designed for FC-3 (Mach 0.9, sea level)."""
    ac = aero.ac
    qs = 0.5 * tp.rho * tp.va ** 2 * ac.S
    w = ac.mass * G
    n_avail = 0.8 * qs * 1.3 / w            # stay below about 80 % of a C_z of -1.3
    n_target = min(rng.uniform(5.5, 6.5), max(1.5, n_avail))   # overshoot adds about 1 g
    dde = de_per_g(tp, aero) * (n_target - 1.0)
    dd = _dims(tp, aero)
    # rudder for ~3 deg of side-slip: beta / dr = -C_n_dr / C_n_beta
    d = aero.fc.d
    dr_amp = min(8.0 * _DEG, 3.0 * _DEG * abs(d["C_n_beta"] / d["C_n_dr"])) * rng.uniform(0.9, 1.1)
    hold = rng.uniform(1.5, 2.0)

    def f(t, obs):
        de = (tp.de + dde * pulse(t, 1.0, 0.8, hold)
              - 0.5 * dde * pulse(t, 2.6 + 0.8 + hold, 0.6, 0.6))
        dr = dr_amp * (pulse(t, 5.5, 0.3, 0.7) - pulse(t, 6.8, 0.3, 0.7))
        # wings-level keeper: ailerons against bank and roll rate
        da = -(0.6 * (obs.phi) + 0.2 * obs.p) if dd["l_da"] > 0 else 0.0
        return de, da, dr, tp.df, tp.throttle
    return f


def pushover(tp: TrimPoint, aero: AeroModel, rng) -> Controls:
    """Push-over through zero g to about -0.5..-1 g, then recovery with a gentle pull."""
    n_low = rng.uniform(-1.0, -0.5)
    k = de_per_g(tp, aero)
    dd = _dims(tp, aero)

    k_th, k_q = -3.0 / dd["m_de"], -1.5 / dd["m_de"]
    hold = rng.uniform(1.0, 1.4)
    t_rec = 1.0 + 0.5 + hold

    def f(t, obs):
        push = k * (n_low - 1.0) * pulse(t, 1.0, 0.5, hold)
        # recovery: back to the trim attitude with a rate-damped attitude loop
        loop = k_th * (obs.theta - tp.alpha) + k_q * obs.q
        lim = 2.0 * abs(k)
        de = tp.de + push + ramp(t, t_rec, t_rec + 0.5) * max(-lim, min(lim, loop))
        da = -(0.6 * obs.phi + 0.2 * obs.p) if dd["l_da"] > 0 else 0.0
        return de, da, 0.0, tp.df, tp.throttle
    return f


def bank_sideslip(tp: TrimPoint, aero: AeroModel, rng) -> Controls:
    """Roll to a large bank angle (60-70 deg commanded), side-slip of about 8-10 deg with rudder
    while banked, roll out. Designed for FC-1 (Mach 0.25, sea level). Ailerons close a bank-angle
    loop; the elevator holds the trim pitch attitude with an alpha limiter (the aircraft cannot
    hold altitude at 70 deg of bank at 279 ft/s, so it descends)."""
    dd = _dims(tp, aero)
    d = aero.fc.d
    phi_c = rng.uniform(60.0, 70.0) * _DEG * (1 if rng.uniform() < 0.5 else -1)
    beta_c = rng.uniform(7.0, 8.5) * _DEG      # peaks about 1.5 deg higher (dynamics)
    dr_amp = beta_c * abs(d["C_n_beta"] / d["C_n_dr"])
    # steady slip needs ailerons against dihedral effect and rudder roll; keep that within 60 %
    # of aileron travel (at FC-11 the rudder rolls the aircraft more than the ailerons can)
    da_req = abs((d["C_l_beta"] * beta_c + d["C_l_dr"] * dr_amp) / d["C_l_da"])
    da_max = aero.ac.limits["da"][1]
    scale = min(1.0, 0.6 * da_max / da_req) if da_req > 0 else 1.0
    # and the rudder's own roll (felt before the side-slip builds) within 30 % of it
    da_rud = abs(d["C_l_dr"] * dr_amp / d["C_l_da"])
    scale = min(scale, 0.3 * da_max / da_rud) if da_rud > 0 else scale
    beta_c, dr_amp = beta_c * scale, dr_amp * scale
    # roll loop: omega 3 rad/s, zeta 0.9 on  phi'' = l_p phi' + l_da da
    w0 = 3.0
    k_phi = w0 * w0 / dd["l_da"]
    k_p = (2 * 0.9 * w0 + dd["l_p"]) / dd["l_da"]
    # pitch loop on theta (plus rate), gains from M_de
    k_th = -3.0 / dd["m_de"]        # m_de < 0: positive gain -> theta low gives de < 0
    k_q = -1.5 / dd["m_de"]
    alpha_lim = min(16.0 * _DEG, tp.alpha + 6.0 * _DEG)

    def f(t, obs):
        phic = phi_c * (ramp(t, 1.0, 2.5) - ramp(t, 7.0, 9.0))
        da = k_phi * (phic - obs.phi) - k_p * obs.p
        # slip toward the low wing (cross-controlled): rudder away from the turn, ailerons hold
        sgn = math.copysign(1, phi_c)
        dr = dr_amp * (ramp(t, 3.0, 4.0) - ramp(t, 5.8, 6.8)) * sgn
        # envelope protection: ease the rudder beyond 9 deg of side-slip or 68 deg of bank,
        # and add aileron beyond 70 deg of bank
        excess = max(0.0, sgn * obs.beta - 9.0 * _DEG) + max(0.0, sgn * obs.phi - 68.0 * _DEG)
        dr *= 1.0 - min(1.0, excess / (2.0 * _DEG))
        da -= sgn * 2.0 * k_phi * max(0.0, sgn * obs.phi - 70.0 * _DEG)
        de = tp.de + k_th * (obs.theta - tp.alpha) + k_q * obs.q \
            + 4.0 * k_th * max(0.0, obs.alpha - alpha_lim)
        return de, da, dr, tp.df, tp.throttle
    return f


MANEUVERS: dict[str, Callable[[TrimPoint, AeroModel, object], Controls]] = {
    "steady": steady,
    "doublet": doublet,
    "gentle": gentle,
    "pullup": pullup,
    "pushover": pushover,
    "bank-sideslip": bank_sideslip,
}
