"""Coefficient generation for the alpha program: `alpha69 fit` (report Section V.1.3, V.4.2).

The report: "if a functional relationship can be empirically determined, expressing C_z as a
function of powers of alpha and Mach, the function can be computed directly" (V.1.3), and "The
polynomial approximation is better than tables/interpolation in the whole-number computer" (V.4.2).
"It is assumed that thrust is a function of throttle position only. A simple polynomial of second
or third degree should be sufficiently accurate" (V.1.3).

The firmware's model of the Z-force coefficient (docs/firmware.md) is

    C_z(alpha, M, de, df) = c0(M) + cde(M) de + F0 df + (c1(M) + F1 df) s(alpha)
    s(alpha) = alpha + s2 alpha^2 + s3 alpha^3

with c0, c1, cde polynomials of degree ``MACH_DEGREE`` in u = (M - Mc) / Mr, the Mach number
mapped onto [-1, 1] over the fitted range (the firmware forms u with one Divide); separable in alpha and Mach, so
Method III inverts it with one division and a short fixed-point iteration, and its coefficients fit
the 256-word ROM. This module fits that model to an aircraft's own C_z (the reconstructed Appendix
aircraft, or a user's table), converts the coefficients to the firmware's fixed-point scales,
checks they fit in 16-bit words, evaluates the quantized model exactly as the machine does, and
writes an assembler include file. The fit error is reported in degrees of alpha.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.files import write_text_atomic

MACH_DEGREE = 4          # c0, c1, cde: quartic in the Mach variable u (5 coefficients each)
MACH_FS = 4.0            # firmware scale of the MACH input word (docs/firmware.md)
ALPHA_FS = 0.5           # rad: scale of alpha words
CZ_FS = 8.0              # scale of C_z words
ZT_FS = float(2 ** 18)   # lb: scale of the thrust term
W_FS = 32768.0           # lb: scale of the weight (mass) words
ROWS = ("c0", "c1", "cde")


@dataclass
class Fit:
    aircraft: str
    mach_range: tuple[float, float]
    alpha_range: tuple[float, float]          # rad
    c: dict[str, np.ndarray]                  # polynomial coefficients in Mach (low order first)
    s2: float
    s3: float
    f0: float
    f1: float
    zt: tuple[float, float, float]            # Z thrust (lb) = zt0 + zt1 th + zt2 th^2
    weight: float
    wing_area: float
    mach_center: float
    mach_half_range: float
    report: dict = field(default_factory=dict)

    def cz(self, alpha, mach, de=0.0, df=0.0):
        s = alpha + self.s2 * alpha ** 2 + self.s3 * alpha ** 3
        u = (np.asarray(mach) - self.mach_center) / self.mach_half_range
        poly = {k: np.polynomial.polynomial.polyval(u, v) for k, v in self.c.items()}
        return poly["c0"] + poly["cde"] * de + self.f0 * df + (poly["c1"] + self.f1 * df) * s


def _lstsq(cols, y, w=None):
    """Least squares; with weights ``w`` on the rows (weighted residuals)."""
    a = np.stack(cols, 1)
    if w is not None:
        a, y = a * w[:, None], y * w
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    return coef


ENVELOPE_MACH = 0.10     # the envelope: Mach within +-10 % of each flight condition's ...
LOAD_FACTORS = (-5.0, 8.0)   # ... and alpha between the -5 g and +8 g of the report (Section I)


def envelope(aero, alpha_range, n_mach=13, n_alpha=21) -> tuple[np.ndarray, np.ndarray]:
    """(alpha, Mach) sample points where the aircraft can fly: around each flight condition,
    Mach within 10 %, alpha from the -5 g to the +8 g lift at that condition's dynamic pressure
    (within ``alpha_range``): a fit weighted to where the alpha program has to be right."""
    ac = aero.ac
    al, ms = [], []
    for f in ac.flight_conditions.values():
        slope = abs(aero.dcz_dalpha(f.alpha0, f.mach, f.de0, f.df))
        per_g = ac.W / (f.q * ac.S) / max(slope, 1e-6)         # alpha per g of load (rad)
        lo = max(alpha_range[0], f.alpha0 + (LOAD_FACTORS[0] - 1) * per_g)
        hi = min(alpha_range[1], f.alpha0 + (LOAD_FACTORS[1] - 1) * per_g)
        if hi - lo < math.radians(4):                         # at least 4 deg around trim
            lo, hi = f.alpha0 - math.radians(2), f.alpha0 + math.radians(2)
        A, M = np.meshgrid(np.linspace(lo, hi, n_alpha),
                           np.linspace(f.mach * (1 - ENVELOPE_MACH), f.mach * (1 + ENVELOPE_MACH),
                                       n_mach))
        al.append(A.ravel())
        ms.append(M.ravel())
    return np.concatenate(al), np.concatenate(ms)


def fit(aero, alpha_range=(math.radians(-6), math.radians(20))) -> Fit:
    """Least-squares fit of the firmware's C_z model to ``aero`` (a sim.aero.AeroModel) over
    the aircraft's envelope (:func:`envelope`)."""
    ac = aero.ac
    A, M = envelope(aero, alpha_range)
    mach_range = (float(M.min()), float(M.max()))
    mg = np.linspace(*mach_range, 61)
    al = np.linspace(*alpha_range, 53)
    cz = np.array([aero.cz_basic(a, m)[0] for a, m in zip(A, M)])
    slope = np.array([aero.cz_basic(a, m)[1] for a, m in zip(A, M)])
    mc, mr = (mach_range[0] + mach_range[1]) / 2, (mach_range[1] - mach_range[0]) / 2
    a, m, y = A.ravel(), (M.ravel() - mc) / mr, cz.ravel()
    pw = [m ** j for j in range(MACH_DEGREE + 1)]
    s2 = s3 = 0.0
    w = 1.0 / np.maximum(np.abs(slope), 0.1)   # weight C_z errors as errors in alpha
    for _ in range(40):                       # alternate: Mach polynomials, then the alpha shape
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = _lstsq(pw + [s * p for p in pw], y, w)
        c0, c1 = coef[:MACH_DEGREE + 1], coef[MACH_DEGREE + 1:]
        c0v = np.polynomial.polynomial.polyval(m, c0)
        c1v = np.polynomial.polynomial.polyval(m, c1)
        s2, s3 = _lstsq([c1v * a ** 2, c1v * a ** 3], y - c0v - c1v * a, w)
    cde = np.polyfit((mg - mc) / mr, [aero.cz_de(x) for x in mg], MACH_DEGREE)[::-1]
    # flap increment per radian of flap: dCz = df (F0 + F1 s(alpha)), fitted at full flap
    dfr = ac.flap.get("df_ref", math.radians(30))
    sa = al + s2 * al ** 2 + s3 * al ** 3
    dflap = np.array([aero.cz_flap(x, dfr)[0] for x in al]) / dfr
    f0, f1 = _lstsq([np.ones_like(sa), sa], dflap)
    # Z thrust as a function of throttle only, fitted over the flight conditions' (M, rho)
    th = np.linspace(0, 1, 21)
    zts = np.array([[aero.z_thrust(t, f.mach, f.rho) for t in th]
                    for f in ac.flight_conditions.values()])
    # through zero: no thrust, no thrust term
    t1, t2 = _lstsq([np.tile(th, len(zts)), np.tile(th, len(zts)) ** 2], zts.ravel())
    zt = (0.0, float(t1), float(t2))
    f = Fit(ac.name, tuple(mach_range), tuple(alpha_range), {"c0": c0, "c1": c1, "cde": cde},
            float(s2), float(s3), float(f0), float(f1), zt, ac.W, ac.S, mc, mr)
    err = np.degrees((f.cz(A, M) - cz) / slope)
    f.report = {
        "alpha_error_deg_max": float(np.abs(err).max()),
        "alpha_error_deg_rms": float(np.sqrt((err ** 2).mean())),
        "zt_error_lb_max": float(np.abs(np.polynomial.polynomial.polyval(th, zt) - zts).max()),
        "per_fc": {},
    }
    for fc in ac.flight_conditions.values():
        near = np.abs(M - fc.mach) <= ENVELOPE_MACH * fc.mach * 1.0001
        if near.any():
            e = err[near]
            f.report["per_fc"][fc.id] = (float(np.abs(e).max()), float(np.sqrt((e ** 2).mean())))
    return f


# --- fixed-point constants ------------------------------------------------------------------

def _q15(name: str, value: float) -> int:
    n = round(value * 32768)
    if not -32768 <= n <= 32767:
        raise UserError(f"coefficient {name} = {value:.6g} does not fit a 16-bit fraction at the "
                        "firmware's scale; the aircraft is outside what alpha.s can represent")
    return n


def constants(f: Fit) -> dict[str, float]:
    """The firmware constants (real values at 15 fraction bits), by assembler symbol name."""
    out: dict[str, float] = {}
    for row in ROWS:
        per_rad = {"c0": 1.0, "c1": ALPHA_FS, "cde": 1.0}[row]     # c1 multiplies s(alpha)/0.5
        for j, cj in enumerate(f.c[row]):
            out[f"CZ_{row.upper()}_{j}"] = cj * per_rad / CZ_FS
    out["CZ_S2"] = f.s2 * ALPHA_FS
    out["CZ_S3"] = f.s3 * ALPHA_FS ** 2
    out["CZ_F0"] = f.f0 / CZ_FS
    out["CZ_F1"] = f.f1 * ALPHA_FS / CZ_FS
    for j in (1, 2):
        out[f"ZT_{j}"] = f.zt[j] / ZT_FS
    out["C_QS"] = 128.0 / f.wing_area
    out["K_MC"] = f.mach_center / MACH_FS
    out["K_MR"] = f.mach_half_range / MACH_FS
    for k, v in out.items():
        _q15(k, v)
    return out


def include_text(f: Fit, source: str) -> str:
    c = constants(f)
    lines = [
        f"; Generated by `alpha69 fit {source}`: do not edit (rebuild with alpha69 fit).",
        f"; Aircraft: {f.aircraft}",
        f"; C_z model fitted near the flight conditions (Mach +-10 %) within Mach "
        f"{f.mach_range[0]:.3f}..{f.mach_range[1]:.3f}, alpha "
        f"{math.degrees(f.alpha_range[0]):.1f}..{math.degrees(f.alpha_range[1]):.1f} deg",
        f"; fit error in alpha: max {f.report['alpha_error_deg_max']:.3f} deg, "
        f"rms {f.report['alpha_error_deg_rms']:.3f} deg",
        "; Scales: Mach/4, u = (M - Mc)/Mr, alpha/0.5 rad, C_z/8, Z thrust/2^18 lb, "
        "weight/32768 lb (docs/firmware.md)",
        "",
        f"        .equ    MACH_DEGREE, {MACH_DEGREE}",
        "",
        "; C_z coefficient table, column by Mach power (highest first), rows c0, c1, cde two",
        "; ROM words apart, so that `ADD CZ_Mj,X` with X = 0, 2, 4 reads row X/2 (alpha.s)",
    ]
    for j in range(MACH_DEGREE, -1, -1):
        for i, row in enumerate(ROWS):
            label = f"CZ_M{j}:" if i == 0 else ""
            name = f"CZ_{row.upper()}_{j}"
            lines.append(f"{label:<8}.fix    {c[name]: .9f}, 15    ; {name}")
    for name in ("CZ_S2", "CZ_S3", "CZ_F0", "CZ_F1", "ZT_1", "ZT_2", "C_QS", "K_MC", "K_MR"):
        lines.append(f"{name + ':':<8}.fix    {c[name]: .9f}, 15")
    lines.append(f"        .equ    W_INIT_LB, {f.weight:.1f}   ; initial weight (IV.4.8: an "
                 "initial condition input at power-up)")
    return "\n".join(lines) + "\n"


def write_include(f: Fit, path: Path, source: str) -> None:
    write_text_atomic(path, include_text(f, source))
