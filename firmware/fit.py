"""Coefficient generation for the alpha program: `alpha69 fit` (report Section V.1.3, V.4.2).

The report: "if a functional relationship can be empirically determined, expressing C_z as a
function of powers of alpha and Mach, the function can be computed directly" (V.1.3), and "The
polynomial approximation is better than tables/interpolation in the whole-number computer" (V.4.2).
"It is assumed that thrust is a function of throttle position only. A simple polynomial of second
or third degree should be sufficiently accurate" (V.1.3).

The firmware's model of the Z-force coefficient (docs/firmware.md) is

    C_z(alpha, M, de, df) = c0(M) + cde(M) de + F0 df + (c1(M) + F1 df) s(alpha)
    s(alpha) = alpha + s2 alpha^2 + s3 alpha^3

with c0, c1, cde, for the WNC program, quadratics (``SEG_DEGREE``) in u = (M - Ms) / Mr, one
for u < 0 and one for u >= 0 (the lift curve's transonic knee falls between them: one
polynomial cannot follow it), Ms a split Mach chosen by :func:`_choose_split` and Mr the larger
half of the fitted range (the firmware forms u with one Divide, saturated, and picks the table
by u's sign); for the DDA patch one quartic (``MACH_DEGREE``) over the whole range. Separable
in alpha and Mach, so Method III inverts it with one division and a short fixed-point
iteration, and its coefficients fit the 256-word ROM. This module fits that model to an
aircraft's own C_z (the reconstructed Appendix aircraft, or a user's table) over the attached-flow
range, chooses the scales the program's words are held at for that aircraft (:func:`scales`:
weight, C_z, flap, numerator shift, from the wing loading W/S, the dynamic pressures of the
envelope and the lift), checks that no sum the program forms can wrap and that the words' steps
keep alpha within the report's target, and writes an assembler include file. No window of
weight or wing area: a quantity the machine cannot represent is a one-line UserError naming
the aircraft file, the quantity, its measured value and the limit. The fit error is reported in
degrees of alpha.

Beyond the report (an option, docs/firmware.md): a pitch-rate term C_z_q q c/(2V) in the C_z
model, ``pitch_rate=C_z_q`` with the chord, measured with a rate gyro on one more A/D word.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from alpha69.errors import UserError
from alpha69.firmware.polyfit import lstsq, seg_poly
from alpha69.firmware.shape import MACH_DEGREE, NORMS, fit_shape
from alpha69.firmware.wnc.segments import side_polyfit
from alpha69.firmware.wnc.words import KT_FPS, Scales, resolution, scales
from alpha69.sim.world.aero import ATTACHED, attached_run

__all__ = ["Fit", "fit", "parse_range", "attached_range", "default_mach_range", "envelope",
           "uniform", "ACCEPT", "MACH_DEGREE", "envelope_points"]

FLAP_MARGIN = 1.25       # the flap word's full scale over the flap travel
# the Mach word holds 0..4 (alpha.s, MA_FS): its step, 4/32768 = 1.2e-4, is 1.2 % of Mach 0.01,
# the lowest a fit takes (the Wright Flyer flies at 0.06); the report's envelope reaches Mach 3
# (IV.4); weight and wing area have no window: the scales follow them (firmware/wnc/words.py)
ACCEPT = {"Mach": (0.01, 3.0)}
RHO_SL = 0.0023769       # slug/ft^3: sea level, for the airspeed of a q (equivalent airspeed)
TARGET_FROM_KT = 90.0    # the report's accuracy targets start at 90 kt (IV.4)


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
    path: str | None = None                   # the aircraft file, for messages
    df_fs: float = 1.0                        # rad: the flap word's full scale (flap travel)
    scales: Scales | None = None
    # the WNC program's Mach polynomials: per row, one quadratic in u per side of the split
    # (u = (M - split) / seg_range; row "c0": array [segment, power], low order first)
    cw: dict = field(default_factory=dict)
    split: float = 1.0
    seg_range: float = 1.0
    # beyond the report: the pitch-rate term C_z_q q c/(2V) = kq q/V (kq = C_z_q c/2, ft)
    czq: float | None = None                  # per rad of q c/(2V)
    chord: float | None = None                # ft
    v_min: float = 100.0                      # ft/s: the lowest airspeed of the envelope

    @property
    def kq(self) -> float | None:
        return None if self.czq is None else self.czq * self.chord / 2

    def cz(self, alpha, mach, de=0.0, df=0.0):
        """The WNC program's model (the segmented Mach polynomials)."""
        s = alpha + self.s2 * alpha ** 2 + self.s3 * alpha ** 3
        poly = seg_poly(self.cw, self.split, self.seg_range, mach)
        return poly["c0"] + poly["cde"] * de + self.f0 * df + (poly["c1"] + self.f1 * df) * s


ENVELOPE_MACH = 0.10     # the envelope: Mach within +-10 % of each flight condition's ...
LOAD_FACTORS = (-5.0, 8.0)   # ... and alpha between the -5 g and +8 g of the report (Section I)
WEIGHTINGS = ("envelope", "uniform")


def attached_range(aero, mach_range) -> tuple[float, float]:
    """The attached-flow alpha range of the aircraft's C_z over ``mach_range``: from zero alpha
    out to where the lift slope has fallen to half its value at zero (toward the stall), at the
    worst Mach; for a table, never beyond its alpha breakpoints."""
    spec = aero.ac.cz
    if spec.model == "table":
        lo_lim, hi_lim = spec.alpha[0], spec.alpha[-1]
    else:
        lo_lim, hi_lim = math.radians(-30), math.radians(40)
    grid = np.linspace(lo_lim, hi_lim, 281)
    lo, hi = lo_lim, hi_lim
    sloped = False
    for m in np.linspace(*mach_range, 9):
        slope = np.array([aero.cz_basic(a, m)[1] for a in grid])
        ref = slope[np.argmin(np.abs(grid))]
        inside = spec.mach[0] <= m <= spec.mach[-1]
        if ref > 0 and not inside:
            continue               # the aircraft's own extrapolation beyond its C_z data
        if ref > 0:
            raise UserError(f"C_z rises with alpha at Mach {m:.2f} near zero alpha: lift is "
                            "negative C_z, so C_z must fall as alpha grows (docs/aircraft.md, "
                            "sign conventions)", file=aero.ac.path)
        if ref == 0:
            continue
        sloped = True
        i, j = attached_run(slope / ref > ATTACHED, int(np.argmin(np.abs(grid))))
        lo, hi = max(lo, grid[i]), min(hi, grid[j])
    if not sloped:
        raise UserError("C_z has no slope in alpha near zero alpha at any Mach: Method III "
                        "needs one", file=aero.ac.path)
    if hi - lo < math.radians(2):
        raise UserError("the C_z table has no attached-flow alpha range of at least 2 deg "
                        f"(found {math.degrees(lo):.1f}..{math.degrees(hi):.1f} deg)",
                        file=aero.ac.path)
    return float(lo), float(hi)


def default_mach_range(aero) -> tuple[float, float]:
    ac = aero.ac
    if ac.flight_conditions:
        ms = [f.mach for f in ac.flight_conditions.values()]
        lo, hi = min(ms) * (1 - ENVELOPE_MACH), max(ms) * (1 + ENVELOPE_MACH)
    elif len(ac.cz.mach) > 1:
        lo, hi = ac.cz.mach[0], ac.cz.mach[-1]
    else:                          # one Mach: C_z is the same at every Mach
        lo, hi = ACCEPT["Mach"]
    return max(lo, ACCEPT["Mach"][0]), min(hi, ACCEPT["Mach"][1])


def envelope(aero, alpha_range, mach_range=None, n_mach=13, n_alpha=21):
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
        m_lo, m_hi = f.mach * (1 - ENVELOPE_MACH), f.mach * (1 + ENVELOPE_MACH)
        if mach_range is not None:
            m_lo, m_hi = max(m_lo, mach_range[0]), min(m_hi, mach_range[1])
            if m_hi <= m_lo:
                continue
        A, M = np.meshgrid(np.linspace(lo, hi, n_alpha), np.linspace(m_lo, m_hi, n_mach))
        al.append(A.ravel())
        ms.append(M.ravel())
    if not al:
        return uniform(alpha_range, mach_range)
    return np.concatenate(al), np.concatenate(ms)


def uniform(alpha_range, mach_range, n_mach=31, n_alpha=27):
    A, M = np.meshgrid(np.linspace(*alpha_range, n_alpha), np.linspace(*mach_range, n_mach))
    return A.ravel(), M.ravel()


def parse_range(text: str, option: str) -> tuple[float, float]:
    """``"LO:HI"`` (or ``"LO,HI"``) as two finite numbers with LO < HI."""
    parts = text.replace(",", ":").split(":")
    try:
        lo, hi = (float(x) for x in parts)
    except ValueError:
        raise UserError(f"{option} {text!r}: expected LO:HI, e.g. -6:18") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise UserError(f"{option} {text!r}: need finite LO < HI")
    return lo, hi


def flap_scale(ac) -> float:
    """The flap word's full scale: the aircraft's flap travel and a quarter (the A/D saturates
    beyond), so that the flap's lift terms are bounded by the flap the aircraft has."""
    lim = getattr(ac, "limits", {}).get("df")
    if not lim:
        return 1.0
    # a quarter more than the travel: a flap sensor reading high at full flap still reads
    return FLAP_MARGIN * max(abs(lim[0]), abs(lim[1]), math.radians(1.0))


def envelope_points(aero, A, M, cz, slope, alpha_hi) -> list[tuple[float, float, float, float]]:
    """Where the words' resolution is judged (words.resolution): (q lb/ft^2, |C_z| at 1 g,
    |dC_z/dalpha|, airspeed ft/s) at each flight condition's trim that the aircraft can fly
    (its 1-g C_z within the lift of the fitted alpha range, ``alpha_hi``); for a firmware aircraft
    (or one that flies none of its conditions) at the slowest 1-g flight the report's targets
    cover: 90 kt (IV.4), or the stall speed of the fitted C_z's largest lift if faster
    (sea-level airspeeds)."""
    ac = aero.ac
    out = []
    for f in ac.flight_conditions.values():
        cz1 = ac.W / (f.q * ac.S)
        reach = -(aero.cz_basic(alpha_hi, f.mach)[0] + aero.cz_flap(alpha_hi, f.df)[0])
        if cz1 > 1.05 * reach:
            continue                  # not a flight of this aircraft: no target to keep there
        sl = abs(aero.dcz_dalpha(f.alpha0, f.mach, f.de0, f.df))
        out.append((f.q, cz1, sl, f.va))
    if not out:                       # a firmware aircraft, or none of its conditions flies
        k = int(np.argmin(cz))                   # the most lift (C_z most negative)
        czmax = max(-float(cz[k]), 1e-6)
        q = max(ac.W / (ac.S * czmax), 0.5 * RHO_SL * (TARGET_FROM_KT * KT_FPS) ** 2)
        cz1 = ac.W / (ac.S * q)
        j = int(np.argmin(np.abs(cz + cz1)))     # the fitted point nearest that lift
        out.append((q, cz1, abs(float(slope[j])), math.sqrt(2 * q / RHO_SL)))
    return out


def _pitch(ac, pitch_rate, chord):
    """(C_z_q, chord) of the pitch-rate option, checked; (None, None) without it."""
    if pitch_rate is None:
        return None, None
    c = ac.c if chord is None else float(chord)
    if not (math.isfinite(c) and c > 0):
        raise UserError("the pitch-rate term C_z_q q c/(2V) needs the mean chord: the file has "
                        "no c_ft (a firmware aircraft); give --chord FT", file=ac.path)
    if not (math.isfinite(pitch_rate) and pitch_rate != 0):
        raise UserError(f"pitch-rate C_z_q {pitch_rate!r}: need a finite, nonzero number (per "
                        "rad of q c/2V; lift grows with pitch rate: negative)", file=ac.path)
    return float(pitch_rate), c


def fit(aero, alpha_range=None, mach_range=None, weighting: str = "envelope",
        split=None, pitch_rate: float | None = None, chord: float | None = None,
        norm: str = "l2") -> Fit:
    """Fit of the firmware's C_z model to ``aero`` (a sim.aero.AeroModel), least squares of the
    alpha error (``norm="l2"``) or least largest alpha error (``"peak"``, firmware.shape), over
    ``alpha_range`` (rad; default: the attached-flow range, :func:`attached_range`) and
    ``mach_range`` (default: the flight conditions' +-10 %, or the table's), sampled where the
    aircraft flies (:func:`envelope`) or on a uniform grid; then the scales (:func:`scales`).
    ``pitch_rate``: C_z_q (per rad of q c/2V) for the program's optional q term, with
    ``chord`` (ft; default the file's c_ft)."""
    ac = aero.ac
    czq, chord = _pitch(ac, pitch_rate, chord)
    mr_given = mach_range is not None
    mach_range = tuple(mach_range) if mr_given else default_mach_range(aero)
    lo, hi = ACCEPT["Mach"]
    if not (lo <= mach_range[0] < mach_range[1] <= hi):
        raise UserError(f"Mach range {mach_range[0]:g}..{mach_range[1]:g} is outside the "
                        f"accepted {lo:g}..{hi:g} (or empty)", file=ac.path)
    given_alpha = alpha_range is not None
    if alpha_range is None:
        alpha_range = attached_range(aero, mach_range)
    alpha_range = tuple(float(x) for x in alpha_range)
    if not (alpha_range[0] <= 0 < alpha_range[1] and -math.radians(28) <= alpha_range[0]
            and alpha_range[1] <= math.radians(28)):
        how = ("given" if given_alpha else "detected as the attached flow (set it with "
               "--alpha-range=LO:HI)")
        raise UserError(f"alpha range {math.degrees(alpha_range[0]):g}.."
                        f"{math.degrees(alpha_range[1]):g} deg, {how}: it must contain 0 and "
                        "stay within -28..28 deg (the alpha word's full scale is 0.5 rad)",
                        file=ac.path)
    if weighting not in WEIGHTINGS:
        raise UserError(f"weighting {weighting!r}: expected one of {', '.join(WEIGHTINGS)}")
    if norm not in NORMS:
        raise UserError(f"fit norm {norm!r}: expected one of {', '.join(NORMS)}")
    if weighting == "envelope" and ac.flight_conditions:
        A, M = envelope(aero, alpha_range, mach_range if mr_given else None)
    else:
        A, M = uniform(alpha_range, mach_range)
    fit_mach = (float(M.min()), float(M.max()))
    mg = np.linspace(*fit_mach, 61)
    al = np.linspace(*alpha_range, 53)
    cz = np.array([aero.cz_basic(a, m)[0] for a, m in zip(A, M)])
    slope = np.array([aero.cz_basic(a, m)[1] for a, m in zip(A, M)])
    mc, mr = (fit_mach[0] + fit_mach[1]) / 2, (fit_mach[1] - fit_mach[0]) / 2
    mr = max(mr, 1e-3)
    a, m, y = A.ravel(), (M.ravel() - mc) / mr, cz.ravel()
    # weight C_z errors as errors in alpha; a flat (stalled or clamped) point counts as a
    # slope of 0.1 per rad, never a division by zero
    floor = max(0.1, 0.05 * float(np.median(np.abs(slope))))
    slope_safe = np.where(np.abs(slope) < floor, -floor, slope)
    w = 1.0 / np.abs(slope_safe)
    sh = fit_shape(aero, a, m, M, y, w, fit_mach, split, norm)
    s2, s3, c0, c1, cw = sh.s2, sh.s3, sh.c0, sh.c1, sh.cw
    msplit, mrs, shape_scale = sh.split, sh.seg_range, sh.shape_scale
    cde = np.polyfit((mg - mc) / mr, [aero.cz_de(x) for x in mg], MACH_DEGREE)[::-1]
    ug = np.clip((mg - msplit) / mrs, -1, 1)
    cde_de = np.array([aero.cz_de(x) for x in mg])
    cw["cde"] = np.array([side_polyfit(ug, cde_de, side) for side in (0, 1)])
    # flap increment per radian of flap: dCz = df (F0 + F1 s(alpha)), fitted at full flap
    dfr = ac.flap.get("df_ref", math.radians(30))
    sa = al + s2 * al ** 2 + s3 * al ** 3
    dflap = np.array([aero.cz_flap(x, dfr)[0] for x in al]) / dfr
    f0, f1 = lstsq([np.ones_like(sa), sa], dflap)
    # Z thrust as a function of throttle only, fitted over the flight conditions' (M, rho)
    th = np.linspace(0, 1, 21)
    conds = ([(f.mach, f.rho) for f in ac.flight_conditions.values()]
             or [(mc, 0.0023769)])
    zts = np.array([[aero.z_thrust(t, mm, rho) for t in th] for mm, rho in conds])
    # through zero: no thrust, no thrust term
    t1, t2 = lstsq([np.tile(th, len(zts)), np.tile(th, len(zts)) ** 2], zts.ravel())
    zt = (0.0, float(t1), float(t2))
    f = Fit(ac.name, fit_mach, alpha_range, {"c0": c0, "c1": c1, "cde": cde},
            float(s2), float(s3), float(f0), float(f1), zt, ac.W, ac.S, mc, mr, path=ac.path,
            df_fs=flap_scale(ac), cw=cw, split=msplit, seg_range=mrs, czq=czq, chord=chord)
    err = np.degrees((f.cz(A, M) - cz) / slope_safe)
    f.report = {
        "alpha_error_deg_max": float(np.abs(err).max()),
        "alpha_error_deg_rms": float(np.sqrt((err ** 2).mean())),
        "zt_error_lb_max": float(np.abs(np.polynomial.polynomial.polyval(th, zt) - zts).max()),
        "per_fc": {}, "weighting": weighting, "norm": norm, "alpha_shape_scale": shape_scale,
    }
    for fc in ac.flight_conditions.values():
        near = np.abs(M - fc.mach) <= ENVELOPE_MACH * fc.mach * 1.0001
        if near.any():
            e = err[near]
            f.report["per_fc"][fc.id] = (float(np.abs(e).max()), float(np.sqrt((e ** 2).mean())))
    f.report["points"] = envelope_points(aero, A, M, cz, slope, alpha_range[1])
    f.v_min = min((p[3] for p in f.report["points"]), default=TARGET_FROM_KT * KT_FPS) * (
        1 - ENVELOPE_MACH)
    f.scales = scales(f)
    f.report["scales"] = {"WT_FS": f.scales.wt_fs, "CZ_FS": f.scales.cz_fs, "DF_FS": f.df_fs,
                          "Q_SHIFT": f.scales.q_shift}
    if f.kq is not None:
        f.report["scales"].update(QR_FS=f.scales.qr_fs, QR_SHIFT=f.scales.qr_shift)
    f.report["alpha_steps"] = resolution(f, f.scales)
    return f
