"""Trim (level, unaccelerated, wings-level flight) and the reconstruction of C_z from the report.

``trim(fc)`` finds alpha, delta_e and throttle that make eq. (21)-(23) and the pitching moment
(eq. 8) zero at Table IV's airspeed and altitude with flight-path angle zero (theta = alpha).

``reconstruct(aircraft)`` is how the ``[cz]``, ``[flap]`` and ``C_m_0`` numbers of the packaged
aircraft file were produced (Figure 30, C_z(alpha), is illegible): the local slope dC_z/dalpha at
each trim point from Table I's Method III delta_e column (a 5 % elevator error moves alpha by
0.05 C_z_de de0 / (dC_z/dalpha)), then the offset C_z0 that makes Table IV's (alpha0, de0) a
level-flight trim with our thrust and drag, then C_m_0 for zero pitching moment.
docs/aircraft.md tabulates the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.aero import AeroModel, MachCurve
from alpha69.sim.world.aircraft import Aircraft, default_aircraft
from alpha69.sim.world.atmosphere import density_and_sound
from alpha69.sim.world.channels import G

_DEG = math.pi / 180.0

# Table I, Method III columns (degrees of alpha error for a 5 % sensor or parameter error), as
# we read the OCR'd table: T'_z, de, q, m, C_z_de, Az, C_z(alpha). The Az column is ambiguous in
# the OCR (Method II and III rows merged); it is kept for the record only.
TABLE_I_METHOD_III = {
    1: dict(alpha=11.2, tz=0.046, de=0.054, q=0.506, m=0.482, czde=0.054, az=0.460, cz=0.533),
    3: dict(alpha=2.1, tz=0.058, de=0.018, q=0.086, m=0.082, czde=0.018, az=0.028, cz=0.100),
    7: dict(alpha=2.9, tz=0.099, de=0.016, q=0.128, m=0.123, czde=0.016, az=0.028, cz=0.139),
    8: dict(alpha=7.5, tz=0.046, de=0.038, q=0.337, m=0.322, czde=0.038, az=0.290, cz=0.358),
    10: dict(alpha=7.5, tz=0.206, de=0.019, q=0.355, m=0.339, czde=0.019, az=0.560, cz=0.358),
    11: dict(alpha=0.8, tz=0.023, de=0.009, q=0.031, m=0.030, czde=0.009, az=0.053, cz=0.038),
}


@dataclass(frozen=True)
class TrimPoint:
    fc: int
    va: float        # ft/s
    h: float         # ft
    alpha: float     # rad (= theta)
    de: float        # rad
    throttle: float
    df: float        # rad
    thrust: float    # lb
    mach: float
    rho: float
    residual: float  # max |derivative| of (u, w, q) at the solution, SI-ish units

    @property
    def u(self) -> float:
        return self.va * math.cos(self.alpha)

    @property
    def w(self) -> float:
        return self.va * math.sin(self.alpha)


def _balance(am: AeroModel, va: float, h: float, df: float, x) -> np.ndarray:
    """(udot, wdot, qdot) for level flight at alpha, de, throttle = x (theta = alpha)."""
    alpha, de, thr = x
    ac = am.ac
    rho, a = density_and_sound(h)
    mach = va / a
    X, _, Z, _, M, _, _ = am.forces_and_moments(alpha, 0.0, va, mach, rho, 0.0, 0.0, 0.0,
                                                de, 0.0, 0.0, df, thr)
    return np.array([X / ac.mass - G * math.sin(alpha), Z / ac.mass + G * math.cos(alpha),
                     M / ac.Iy])


def _newton(fun, x, steps: int = 40) -> np.ndarray:
    """Newton's method with a central-difference Jacobian (3 unknowns, smooth balance)."""
    for _ in range(steps):
        f0 = fun(x)
        if np.max(np.abs(f0)) < 1e-13:
            break
        jac = np.empty((3, 3))
        for j in range(3):
            dx = np.zeros(3)
            dx[j] = 1e-7
            jac[:, j] = (fun(x + dx) - fun(x - dx)) / 2e-7
        try:
            x = x - np.linalg.solve(jac, f0)
        except np.linalg.LinAlgError:
            # a singular Jacobian: the balance does not depend on some unknown (an aircraft
            # so heavy, or so small, that no control moves it); the caller reports no trim
            return np.full(3, np.nan)
    return x


def trim(fc: int, aircraft: Aircraft | None = None, va: float | None = None,
         h: float | None = None, df: float | None = None) -> TrimPoint:
    """Level-flight trim at flight condition ``fc`` (Table IV speed/altitude unless given)."""
    ac = aircraft if aircraft is not None else default_aircraft()
    f = ac.fc(fc)
    va = f.va if va is None else va
    h = f.h if h is None else h
    df = f.df if df is None else df
    am = AeroModel(ac, f)
    with np.errstate(all="ignore"):             # overflow in a hopeless case: no trim, below
        x = _newton(lambda x: _balance(am, va, h, df, x), np.array([f.alpha0, f.de0, 0.3]))
        res = float(np.max(np.abs(_balance(am, va, h, df, x)))) if np.all(np.isfinite(x)) \
            else float("inf")
    if not np.all(np.isfinite(x)) or not res <= 1e-6:
        raise UserError(f"flight condition {fc}: no level-flight trim at {va:.1f} ft/s, "
                        f"{h:.0f} ft", file=ac.path)
    alpha, de, thr = (float(v) for v in x)
    rho, a = density_and_sound(h)
    lo, hi = ac.limits["throttle"]
    if not lo - 1e-9 <= thr <= hi + 1e-9:
        raise UserError(f"flight condition {fc}: trim needs throttle {thr:.3f}, outside "
                        f"[{lo}, {hi}]", file=ac.path)
    return TrimPoint(fc, va, h, alpha, de, thr, df, am.thrust(thr, va / a, rho), va / a, rho, res)


def table_i_slope(fc: int, aircraft: Aircraft | None = None) -> dict[str, float]:
    """dC_z/dalpha (per rad) at trim implied by Table I's Method III columns.

    de column: d_alpha = 0.05 C_z_de de0 / C_z'; q column: d_alpha = 0.05 (alpha0 + C_z_de de0 /
    C_z') and m column: (1 - 1/1.05) (alpha0 + C_z_de de0 / C_z'), both solved for C_z'.
    """
    ac = aircraft if aircraft is not None else default_aircraft()
    f = ac.fc(fc)
    t = TABLE_I_METHOD_III[fc]
    czde_de = f.d["C_z_de"] * f.de0
    out = {"de": -0.05 * czde_de / (t["de"] * _DEG)}
    for key, factor in (("q", 0.05), ("m", 1 - 1 / 1.05)):
        c = t[key] / factor - t["alpha"]                 # = C_z_de de0 / C_z' in degrees
        out[key] = czde_de / (c * _DEG) if c != 0 else float("nan")
    return out


def _trim_forces(am: AeroModel, f, mach, rho, df):
    """(C_z total, thrust) that balance Z and X at Table IV's alpha0 in level flight."""
    ac = am.ac
    qs = 0.5 * rho * f.va ** 2 * ac.S
    eps = ac.thrust["line_angle"]
    t = 0.0
    for _ in range(50):
        cz = (-ac.mass * G * math.cos(f.alpha0) + t * math.sin(eps)) / qs
        cx = am.cx_from_cz(f.alpha0, 0.0, mach, cz, df)
        t_new = (ac.mass * G * math.sin(f.alpha0) - qs * cx) / math.cos(eps)
        if abs(t_new - t) < 1e-9:
            break
        t = t_new
    return cz, t_new


def reconstruct(aircraft: Aircraft | None = None) -> dict:
    """The reconstructed C_z and C_m_0 numbers for ``aircraft`` (see module docstring).

    Clean (df = 0) conditions give the ``[cz]`` breakpoints at their Mach V_a / a(h); the one
    flapped condition (the Appendix's FC-10) gives the ``[flap]`` increment and slope.
    """
    ac = aircraft if aircraft is not None else default_aircraft()
    am = AeroModel(ac)
    clean = sorted((f for f in ac.flight_conditions.values() if f.df == 0.0), key=lambda f: f.mach)
    flapped = [f for f in ac.flight_conditions.values() if f.df != 0.0]
    rows = {}
    mach, cz0, cza = [], [], []
    for f in clean:
        rho, a = density_and_sound(f.h)
        m = f.va / a
        cz_t, t = _trim_forces(am, f, m, rho, 0.0)
        slope = table_i_slope(f.id, ac)["de"]
        s, ds = am._shape(f.alpha0)
        c0 = cz_t - am.cz_de(m) * f.de0 - slope / ds * s     # local slope = cz_alpha s'(alpha0)
        mach.append(m), cz0.append(c0), cza.append(slope / ds)
        rows[f.id] = dict(mach=m, rho=rho, cz_trim=cz_t, thrust=t)
    out = {"mach": mach, "cz0": cz0, "cz_alpha": cza}
    for f in flapped:       # one flapped condition expected
        rho, a = density_and_sound(f.h)
        m = f.va / a
        cz_t, t = _trim_forces(am, f, m, rho, f.df)
        slope = table_i_slope(f.id, ac)["de"]
        s, ds = am._shape(f.alpha0)
        # the clean C_z at this Mach from the same splines the model flies with
        c0m, cam = MachCurve(mach, cz0)(m), MachCurve(mach, cza)(m)
        basic0 = c0m + cam * s
        frac = f.df / ac.flap["df_ref"]
        dcza = (slope / ds - cam) / frac
        dcz0 = (cz_t - am.cz_de(m) * f.de0 - basic0) / frac - dcza * s
        out["flap_dcz0"], out["flap_dcz_alpha"] = dcz0, dcza
        rows[f.id] = dict(mach=m, rho=rho, cz_trim=cz_t, thrust=t)
    cm0 = {}
    for f in ac.flight_conditions.values():
        r = rows[f.id]
        qsc = 0.5 * r["rho"] * f.va ** 2 * ac.S * ac.c
        cm0[f.id] = -(f.d["C_m_alpha"] * f.alpha0 + f.d["C_m_de"] * f.de0) \
            - r["thrust"] * ac.thrust["offset_z"] / qsc
    out["cm0"] = cm0
    out["rows"] = rows
    return out
