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
weight, C_z, flap, numerator shift), checks that no sum the program forms can wrap, and writes an
assembler include file. A quantity the machine cannot represent is a one-line UserError naming
the aircraft file, the quantity, its value and the limit. The fit error is reported in degrees
of alpha.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.files import write_text_atomic

MACH_DEGREE = 4          # the DDA patch's c0, c1, cde: quartic in u over the whole range
SEG_DEGREE = 2           # the WNC program's: quadratic in u on each side of the split Mach
SEGMENTS = ("sub", "sup")    # u < 0 and u >= 0 (alpha.s picks the row set by u's sign)
SEG_WORDS = 32           # ROM words from the sub table to the sup table (X differs by 32)
X_TABLE = (2, 26, 58)    # ROM words whose overlapping constants are the two X start values
X_SUB = (X_TABLE[0] << 6) | (X_TABLE[1] & 63)      # 154: u < 0
X_SUP = (X_TABLE[1] << 6) | (X_TABLE[2] & 63)      # 1722 = 186 mod 256: u >= 0
MACH_FS = 4.0            # firmware scale of the MACH input word (docs/firmware.md)
ALPHA_FS = 0.5           # rad: scale of alpha words (s per 0.5 rad in the s polynomial)
S_UNIT = 0.5             # rad: B1 multiplies s per 0.5 rad
CZ_SAT = 2.0             # the measured |C_z| the quotient of alpha.s must carry unsaturated
W_HEADROOM = 2.5         # the weight scale is at least 2.5 x the initial weight (growth room)
FLAP_MARGIN = 1.25       # the flap word's full scale over the flap travel
CZ_FS_MAX = 256.0        # beyond this the C_z words' step (CZ_FS / 2^15) is too coarse
ATTACHED = 0.5           # attached flow: the lift slope at least half its value at zero alpha
ACCEPT = {"weight": (5000.0, 100000.0), "wing area": (100.0, 2000.0), "Mach": (0.1, 3.0)}
ROWS = ("c0", "c1", "cde")


@dataclass
class Scales:
    """The scales `alpha69 fit` chooses for one aircraft (recorded in the include)."""
    wt_fs: float          # lb: full scale of the weight word (a power of two)
    df_fs: float          # rad: full scale of the flap word (the aircraft's flap travel)
    cz_fs: float          # full scale of every C_z word (a power of two)
    q_shift: int          # extra right shift of q S C_z before the division by q
    wing_area: float      # ft^2

    @property
    def c_qs(self) -> float:
        # (W Az - Z_T)/(8 WT_FS) >> (4 + Q_SHIFT), over q/4096, times C_QS = C_z/CZ_FS
        return self.wt_fs * 2 ** self.q_shift / (32.0 * self.wing_area * self.cz_fs)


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

    def cz(self, alpha, mach, de=0.0, df=0.0):
        """The WNC program's model (the segmented Mach polynomials)."""
        s = alpha + self.s2 * alpha ** 2 + self.s3 * alpha ** 3
        poly = seg_poly(self.cw, self.split, self.seg_range, mach)
        return poly["c0"] + poly["cde"] * de + self.f0 * df + (poly["c1"] + self.f1 * df) * s


def seg_poly(cw: dict, split: float, seg_range: float, mach) -> dict:
    """Each row's segmented Mach polynomial at ``mach``: the sub side below the split."""
    u = np.clip((np.asarray(mach, dtype=float) - split) / seg_range, -1, 1)
    up = u >= 0
    pv = np.polynomial.polynomial.polyval
    return {k: np.where(up, pv(u, v[1]), pv(u, v[0])) for k, v in cw.items()}


def seg_mach(lo: float, hi: float, split: float) -> tuple[float, float]:
    """The split Mach and the half range as the ROM reads them: K_MR is one ROM word whose low
    six bits are the next word's (X_TABLE[0], W5), rounded up so that u covers [lo, hi]; K_MC
    one word whose low bits are K_MR's word's. Both in Mach/8 at 15 fraction bits."""
    mr = max(split - lo, hi - split, 1e-3)
    hi_r = math.ceil((mr / (2 * MACH_FS) * 32768 - X_TABLE[0]) / 64)
    k_mr = (hi_r << 6) | X_TABLE[0]
    lo_c = hi_r & 63
    hi_c = round((split / (2 * MACH_FS) * 32768 - lo_c) / 64)
    k_mc = (hi_c << 6) | lo_c
    return k_mc / 32768 * 2 * MACH_FS, k_mr / 32768 * 2 * MACH_FS


def _lstsq(cols, y, w=None):
    """Least squares; with weights ``w`` on the rows (weighted residuals)."""
    a = np.stack(cols, 1)
    if w is not None:
        a, y = a * w[:, None], y * w
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    return coef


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
        ok = slope / ref > ATTACHED
        i0 = int(np.argmin(np.abs(grid)))
        j = i0
        while j + 1 < len(grid) and ok[j + 1]:
            j += 1
        i = i0
        while i - 1 >= 0 and ok[i - 1]:
            i -= 1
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


def _check_aircraft(ac) -> None:
    for what, v in (("weight", ac.W), ("wing area", ac.S)):
        lo, hi = ACCEPT[what]
        unit = "lb" if what == "weight" else "ft^2"
        if not lo <= v <= hi:
            raise UserError(f"{what} {v:g} {unit} is outside the accepted {lo:g}..{hi:g} {unit}",
                            file=ac.path)


def fit(aero, alpha_range=None, mach_range=None, weighting: str = "envelope",
        split=None) -> Fit:
    """Least-squares fit of the firmware's C_z model to ``aero`` (a sim.aero.AeroModel), over
    ``alpha_range`` (rad; default: the attached-flow range, :func:`attached_range`) and
    ``mach_range`` (default: the flight conditions' +-10 %, or the table's), sampled where the
    aircraft flies (:func:`envelope`) or on a uniform grid; then the scales (:func:`scales`)."""
    ac = aero.ac
    _check_aircraft(ac)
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
    if not (alpha_range[0] < 0 < alpha_range[1] and -math.radians(28) <= alpha_range[0]
            and alpha_range[1] <= math.radians(28)):
        how = ("given" if given_alpha else "detected as the attached flow (set it with "
               "--alpha-range=LO:HI)")
        raise UserError(f"alpha range {math.degrees(alpha_range[0]):g}.."
                        f"{math.degrees(alpha_range[1]):g} deg, {how}: it must contain 0 and "
                        "stay within -28..28 deg (the alpha word's full scale is 0.5 rad)",
                        file=ac.path)
    if weighting not in WEIGHTINGS:
        raise UserError(f"weighting {weighting!r}: expected one of {', '.join(WEIGHTINGS)}")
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
    pw = [m ** j for j in range(MACH_DEGREE + 1)]
    s2 = s3 = 0.0
    # weight C_z errors as errors in alpha; a flat (stalled or clamped) point counts as a
    # slope of 0.1 per rad, never a division by zero
    floor = max(0.1, 0.05 * float(np.median(np.abs(slope))))
    slope_safe = np.where(np.abs(slope) < floor, -floor, slope)
    w = 1.0 / np.abs(slope_safe)
    for _ in range(40):                       # alternate: Mach polynomials, then the alpha shape
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = _lstsq(pw + [s * p for p in pw], y, w)
        c0, c1 = coef[:MACH_DEGREE + 1], coef[MACH_DEGREE + 1:]
        c0v = np.polynomial.polynomial.polyval(m, c0)
        c1v = np.polynomial.polynomial.polyval(m, c1)
        s2, s3 = _lstsq([c1v * a ** 2, c1v * a ** 3], y - c0v - c1v * a, w)
    shape_scale = 1.0
    while shape_scale > 0 and not _s_fits(s2 * shape_scale, s3 * shape_scale):
        shape_scale = round(shape_scale - 0.1, 1)    # a flatter shape, down to a straight line
    if shape_scale < 1.0:
        s2, s3 = s2 * shape_scale, s3 * shape_scale
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = _lstsq(pw + [s * p for p in pw], y, w)
        c0, c1 = coef[:MACH_DEGREE + 1], coef[MACH_DEGREE + 1:]
    # the WNC program's two quadratic segments, split where the lift slope bends (the DDA
    # keeps the single quartic, refitted with the segments' alpha shape)
    split = _choose_split(aero, a, M, y, w, fit_mach, s2, s3) if split is None else float(split)
    msplit, mrs = seg_mach(fit_mach[0], fit_mach[1], split)
    cw, s2, s3 = _fit_segments(a, M, y, w, msplit, mrs, s2, s3, 40)
    scale2 = 1.0
    while scale2 > 0 and not _s_fits(s2 * scale2, s3 * scale2):
        scale2 = round(scale2 - 0.1, 1)
    if scale2 < 1.0:
        s2, s3 = s2 * scale2, s3 * scale2
        cw, s2, s3 = _fit_segments(a, M, y, w, msplit, mrs, s2, s3, 0)
        shape_scale = min(shape_scale, scale2)
    s = a + s2 * a ** 2 + s3 * a ** 3
    coef = _lstsq(pw + [s * p for p in pw], y, w)
    c0, c1 = coef[:MACH_DEGREE + 1], coef[MACH_DEGREE + 1:]
    cde = np.polyfit((mg - mc) / mr, [aero.cz_de(x) for x in mg], MACH_DEGREE)[::-1]
    ug = np.clip((mg - msplit) / mrs, -1, 1)
    cde_de = np.array([aero.cz_de(x) for x in mg])
    cw["cde"] = np.array([_seg_polyfit(ug, cde_de, side) for side in (0, 1)])
    # flap increment per radian of flap: dCz = df (F0 + F1 s(alpha)), fitted at full flap
    dfr = ac.flap.get("df_ref", math.radians(30))
    sa = al + s2 * al ** 2 + s3 * al ** 3
    dflap = np.array([aero.cz_flap(x, dfr)[0] for x in al]) / dfr
    f0, f1 = _lstsq([np.ones_like(sa), sa], dflap)
    # Z thrust as a function of throttle only, fitted over the flight conditions' (M, rho)
    th = np.linspace(0, 1, 21)
    conds = ([(f.mach, f.rho) for f in ac.flight_conditions.values()]
             or [(mc, 0.0023769)])
    zts = np.array([[aero.z_thrust(t, mm, rho) for t in th] for mm, rho in conds])
    # through zero: no thrust, no thrust term
    t1, t2 = _lstsq([np.tile(th, len(zts)), np.tile(th, len(zts)) ** 2], zts.ravel())
    zt = (0.0, float(t1), float(t2))
    f = Fit(ac.name, fit_mach, alpha_range, {"c0": c0, "c1": c1, "cde": cde},
            float(s2), float(s3), float(f0), float(f1), zt, ac.W, ac.S, mc, mr, path=ac.path,
            df_fs=flap_scale(ac), cw=cw, split=msplit, seg_range=mrs)
    err = np.degrees((f.cz(A, M) - cz) / slope_safe)
    f.report = {
        "alpha_error_deg_max": float(np.abs(err).max()),
        "alpha_error_deg_rms": float(np.sqrt((err ** 2).mean())),
        "zt_error_lb_max": float(np.abs(np.polynomial.polynomial.polyval(th, zt) - zts).max()),
        "per_fc": {}, "weighting": weighting, "alpha_shape_scale": shape_scale,
    }
    for fc in ac.flight_conditions.values():
        near = np.abs(M - fc.mach) <= ENVELOPE_MACH * fc.mach * 1.0001
        if near.any():
            e = err[near]
            f.report["per_fc"][fc.id] = (float(np.abs(e).max()), float(np.sqrt((e ** 2).mean())))
    f.scales = scales(f)
    f.report["scales"] = {"WT_FS": f.scales.wt_fs, "CZ_FS": f.scales.cz_fs, "DF_FS": f.df_fs,
                          "Q_SHIFT": f.scales.q_shift}
    return f


def _seg_polyfit(u, y, side: int) -> np.ndarray:
    """Least squares of degree SEG_DEGREE on one side of u = 0 (low order first); a side with
    too few points takes the other side's points nearest the split."""
    m = (u >= 0) if side else (u < 0)
    if m.sum() <= SEG_DEGREE:
        m = np.argsort(np.abs(u))[:SEG_DEGREE + 2]
    return np.polynomial.polynomial.polyfit(u[m], y[m], SEG_DEGREE)


def _fit_segments(a, M, y, w, msplit, mrs, s2, s3, iters):
    """c0, c1 quadratic in u on each side of the split, alternating with the alpha shape
    s2, s3 (``iters`` rounds; 0: the shape as given)."""
    u = np.clip((M - msplit) / mrs, -1, 1)
    sides = [(u < 0).astype(float), (u >= 0).astype(float)]
    pw = [sd * u ** j for sd in sides for j in range(SEG_DEGREE + 1)]
    n = len(pw)
    for k in range(max(iters, 1)):
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = _lstsq(pw + [s * p for p in pw], y, w)
        c0v, c1v = sum(c * p for c, p in zip(coef[:n], pw)), sum(c * p for c, p in
                                                                 zip(coef[n:], pw))
        if iters:
            s2, s3 = _lstsq([c1v * a ** 2, c1v * a ** 3], y - c0v - c1v * a, w)
    if iters:
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = _lstsq(pw + [s * p for p in pw], y, w)
    d = SEG_DEGREE + 1
    cw = {"c0": np.array([coef[0:d], coef[d:2 * d]]),
          "c1": np.array([coef[n:n + d], coef[n + d:n + 2 * d]])}
    return cw, float(s2), float(s3)


def _near_trim(aero):
    """Sample points where each flight condition flies (Mach +-3 %, alpha 3 deg below to 5 deg
    above trim): (alpha, Mach, C_z, 1/|slope|), or None for an aircraft without any."""
    pts = []
    for fc in aero.ac.flight_conditions.values():
        for m in (fc.mach * 0.97, fc.mach, fc.mach * 1.03):
            for al in np.linspace(fc.alpha0 - math.radians(3), fc.alpha0 + math.radians(5), 9):
                cz, sl = aero.cz_basic(al, m)
                pts.append((al, m, cz, 1.0 / max(abs(sl), 0.1)))
    return np.array(pts).T if pts else None


def _choose_split(aero, a, M, y, w, fit_mach, s2, s3) -> float:
    """The split Mach from a grid over the middle of the fitted range: the one with the smallest
    largest alpha error near the flight conditions' trim points (or, for an aircraft without
    flight conditions, the smallest weighted r.m.s. error over the fit's samples)."""
    lo, hi = fit_mach
    near = _near_trim(aero)
    best, best_m = float("inf"), (lo + hi) / 2
    for m in np.linspace(lo + 0.15 * (hi - lo), hi - 0.15 * (hi - lo), 41):
        ms, mr = seg_mach(lo, hi, float(m))
        cw, q2, q3 = _fit_segments(a, M, y, w, ms, mr, s2, s3, 4)
        if near is not None:
            na, nm, ny, nw = near
            pv = seg_poly(cw, ms, mr, nm)
            s = na + q2 * na ** 2 + q3 * na ** 3
            e = float(np.max(np.abs((pv["c0"] + pv["c1"] * s - ny) * nw)))
        else:
            pv = seg_poly(cw, ms, mr, M)
            s = a + q2 * a ** 2 + q3 * a ** 3
            e = float(np.sqrt(np.mean(((pv["c0"] + pv["c1"] * s - y) * w) ** 2)))
        if e < best:
            best, best_m = e, float(m)
    return best_m


# --- scales and fixed-point constants --------------------------------------------------------

_U = np.linspace(-1.0, 1.0, 2001)     # the Mach variable, saturated to [-1, 1] by alpha.s
MAX_FRACTION = 32767 / 32768
LIMIT = 0.98                          # a bound checked on a grid keeps 2 % from the wrap


def _pow2_at_least(x: float) -> float:
    return float(2.0 ** math.ceil(math.log2(max(x, 1e-30))))


def _horner_max(coefs_high_first, u=_U) -> float:
    """The largest |partial sum| of Horner's rule over ``u`` (each one a stored A)."""
    acc = np.zeros_like(u)
    worst = 0.0
    for k, c in enumerate(coefs_high_first):
        acc = acc * u + c if k else np.full_like(u, c)
        worst = max(worst, float(np.abs(acc).max()), float(np.abs(acc * u).max()))
    return worst


def _bounds(f: Fit, cz_fs: float) -> dict[str, tuple[float, float]]:
    """(value, limit) of every quantity alpha.s adds or subtracts, at C_z scale ``cz_fs``:
    each row's Horner sums on its own side of the split (alpha.s picks the side by u's sign)."""
    sides = (_U[_U < 0], _U[_U >= 0])
    out, mx = {}, {}
    for r in ROWS:
        k = (S_UNIT if r == "c1" else 1.0) / cz_fs
        rows = [np.asarray(f.cw[r][i]) * k for i in (0, 1)]
        out[f"Horner sum of the {r} row"] = (max(_horner_max(rows[i][::-1], sides[i])
                                                 for i in (0, 1)), LIMIT)
        mx[r] = max(float(np.abs(np.polynomial.polynomial.polyval(sides[i], rows[i])).max())
                    for i in (0, 1))
    out["|B0| = |c0 + cde de + F0 df|"] = (mx["c0"] + mx["cde"] + abs(f.f0) * f.df_fs / cz_fs,
                                           LIMIT / 2)
    out["|B1| = |c1 + F1 df|"] = (mx["c1"] + abs(f.f1) * f.df_fs * S_UNIT / cz_fs, LIMIT / 2)
    return out


def _s_bounds_q(s2: float, s3: float) -> dict[str, tuple[float, float]]:
    """(value, limit) of the sums of s(a) = a + a^2 (S2 + S3 a) for every a the words hold,
    with the constants as quantized; the last sum a + T reaches -1 and MAX itself when the
    shape is a straight line, so it is checked as a margin from the ends (3 LSB of rounding)."""
    q2, q3 = round(s2 * ALPHA_FS * 32768) / 32768, round(s3 * ALPHA_FS ** 2 * 32768) / 32768
    a = np.linspace(-1, MAX_FRACTION, 4001)
    t = a * a * (q2 + q3 * a)
    out = {"|S2| + |S3| (s(alpha) shape)": (abs(q2) + abs(q3), LIMIT),
           "|a^2 (S2 + S3 a)|": (float(np.abs(t).max()), LIMIT)}
    if q2 or q3:
        slack = 3 / 32768
        out["s(a) beyond the word's ends"] = (max(float((a + t).max()) + slack - MAX_FRACTION,
                                                  -1 - float((a + t).min()) + slack) + 1.0, 1.0)
    return out


def _s_fits(s2: float, s3: float) -> bool:
    return all(v < lim for v, lim in _s_bounds_q(s2, s3).values())


def _s_bounds(f: Fit) -> dict[str, tuple[float, float]]:
    return _s_bounds_q(f.s2, f.s3)


def scales(f: Fit) -> Scales:
    """Choose the weight scale, the numerator shift and the C_z scale for ``f``'s aircraft, or
    refuse, naming the quantity, its value and its limit.

    - WT_FS: the power of two at least 2.5 x the initial weight (the estimate may grow until
      it saturates at WT_FS/2).
    - Q_SHIFT: the smallest right shift with which the quotient (W Az - Z_T)/(q S) carries
      |C_z| up to CZ_SAT unsaturated.
    - CZ_FS: the smallest power of two from 8 up at which every sum alpha.s forms stays in its
      word (:func:`_bounds`) and C_QS < 1/2."""
    wt_fs = _pow2_at_least(W_HEADROOM * f.weight)
    df_fs = f.df_fs
    q_shift = 0
    while wt_fs * 2 ** q_shift / (32.0 * f.wing_area) < CZ_SAT and q_shift < 16:
        q_shift += 1
    for name, (v, lim) in _s_bounds(f).items():
        if v >= lim:
            raise UserError(f"fit: {name} = {v:.4g} is not below {lim:g}: the alpha shape "
                            "of this C_z cannot be held; try a smaller --alpha-range",
                            file=f.path)
    cz_fs = 8.0
    while True:
        sc = Scales(wt_fs, df_fs, cz_fs, q_shift, f.wing_area)
        bad = [(k, v, lim) for k, (v, lim) in _bounds(f, cz_fs).items() if v >= lim]
        if sc.c_qs >= LIMIT / 2:
            bad.append(("C_QS = WT_FS 2^Q_SHIFT / (32 S CZ_FS)", sc.c_qs, LIMIT / 2))
        if not bad:
            break
        if cz_fs >= CZ_FS_MAX:
            k, v, lim = bad[0]
            raise UserError(f"fit: {k} = {v:.4g} at the largest C_z scale {cz_fs:g}, limit "
                            f"{lim:g}: the program cannot represent this aircraft", file=f.path)
        cz_fs *= 2
    zmax = (abs(f.zt[1]) + abs(f.zt[2])) / (8.0 * wt_fs)
    if zmax >= 0.24:
        raise UserError(f"fit: Z thrust up to {zmax * 8 * wt_fs:.0f} lb is not below "
                        f"{0.24 * 8 * wt_fs:.0f} lb (2 x the weight scale)", file=f.path)
    return sc


def _q15(name: str, value: float, path=None) -> int:
    n = round(value * 32768)
    if not -32768 <= n <= 32767:
        raise UserError(f"fit: constant {name} = {value:.6g} is outside the 16-bit fraction's "
                        "-1..1 at the scales chosen", file=path)
    return n


def constants(f: Fit) -> dict[str, float]:
    """The firmware constants (real values at 15 fraction bits), by assembler symbol name."""
    sc = f.scales or scales(f)
    out: dict[str, float] = {}
    for row in ROWS:
        per_rad = {"c0": 1.0, "c1": S_UNIT, "cde": 1.0}[row]     # c1 multiplies s per radian
        for i, side in enumerate(SEGMENTS):
            for j, cj in enumerate(f.cw[row][i]):
                out[f"CZ_{row.upper()}_{side.upper()}_{j}"] = cj * per_rad / sc.cz_fs
    out["CZ_S2"] = f.s2 * ALPHA_FS
    out["CZ_S3"] = f.s3 * ALPHA_FS ** 2
    out["CZ_F0"] = f.f0 * sc.df_fs / sc.cz_fs
    out["CZ_F1"] = f.f1 * sc.df_fs * S_UNIT / sc.cz_fs
    for j in (1, 2):
        out[f"ZT_{j}"] = f.zt[j] / (8.0 * sc.wt_fs)
    out["C_QS"] = sc.c_qs
    out["K_MC"] = f.split / (2 * MACH_FS)
    out["K_MR"] = f.seg_range / (2 * MACH_FS)
    out["K_CZMIN"] = -0.3 / sc.cz_fs
    for k, v in out.items():
        _q15(k, v, f.path)
    return out


def include_text(f: Fit, source: str) -> str:
    c = constants(f)
    sc = f.scales
    lines = [
        f"; Generated by `alpha69 fit {source}`: do not edit (rebuild with alpha69 fit).",
        f"; Aircraft: {f.aircraft}",
        f"; C_z model fitted ({f.report.get('weighting', 'envelope')} weighting) within Mach "
        f"{f.mach_range[0]:.3f}..{f.mach_range[1]:.3f}, alpha "
        f"{math.degrees(f.alpha_range[0]):.1f}..{math.degrees(f.alpha_range[1]):.1f} deg",
        f"; fit error in alpha: max {f.report['alpha_error_deg_max']:.3f} deg, "
        f"rms {f.report['alpha_error_deg_rms']:.3f} deg",
        f"; Scales chosen by the fit: weight/{sc.wt_fs:g} lb, C_z/{sc.cz_fs:g}, numerator shift "
        f"{sc.q_shift}, flap/{math.degrees(sc.df_fs):.1f} deg; fixed: Mach/4, u = (M - Ms)/Mr, "
        f"alpha/0.5 rad, Z thrust/"
        f"(8 x {sc.wt_fs:g} lb) (docs/firmware.md)",
        "",
        f"        .equ    MACH_DEGREE, {SEG_DEGREE}",
        f"        .equ    WT_FS, {sc.wt_fs:.1f}",
        f"        .equ    CZ_FS, {sc.cz_fs:.1f}",
        f"        .equ    Q_SHIFT, {sc.q_shift}",
        f"        .equ    DF_FS, {sc.df_fs:.6f}   ; rad: flap word, full scale = flap travel",
        f"        .equ    ALPHA_FIT_LO, {f.alpha_range[0]:.6f}   ; rad: the fitted alpha range",
        f"        .equ    ALPHA_FIT_HI, {f.alpha_range[1]:.6f}",
        "",
        f"        .equ    X_SUB, {X_SUB}   ; X at the start of the Mach loop for u < 0 ...",
        f"        .equ    X_SUP, {X_SUP}   ; ... and u >= 0: {SEG_WORDS} ROM words further "
        "(mod 256), the same scratchpad words (mod 32)",
        f"        .equ    MACH_SPLIT, {f.split:.6f}   ; the Mach number at u = 0",
        "",
        "; C_z coefficient tables, one per side of the split (sub: u < 0, then sup), column by",
        "; Mach power (highest first), rows c0, c1, cde two ROM words apart, so that",
        "; `LOAD CZ_M2 - X_SUB,X` with X = X_SUB, +2, +4 reads row (X - X_SUB)/2 of the sub table",
        f"; and with X = X_SUP, +2, +4 the sup table, {SEG_WORDS} words on (alpha.s); between",
        "; them, 14 words of other constants",
    ]

    def table(side, prefix):
        for j in range(SEG_DEGREE, -1, -1):
            for i, row in enumerate(ROWS):
                label = f"{prefix}{j}:" if i == 0 else ""
                name = f"CZ_{row.upper()}_{side.upper()}_{j}"
                lines.append(f"{label:<8}.fix    {c[name]: .9f}, 15    ; {name}")

    table("sub", "CZ_M")
    for name in ("CZ_S2", "CZ_S3", "CZ_F0", "CZ_F1", "ZT_1", "ZT_2", "C_QS"):
        lines.append(f"{name + ':':<8}.fix    {c[name]: .9f}, 15")
    table("sup", "CZ_P")
    # one-word constants (W5): each reads its low six bits from the next word
    w_mr = round(c["K_MR"] * 32768) >> 6
    w_mc = round(c["K_MC"] * 32768) >> 6
    v_z = round(c["K_CZMIN"] * 32768)
    w_z = round((v_z - (w_mc & 63)) / 64) & 0x3FF
    lines += [
        "; one-word constants: each one's bits 5..0 are the next word's low six bits (W5)",
        f"K_CZMIN: .word  {w_z:#05x}   ; {(_signed10(w_z) * 64 + (w_mc & 63)) / 32768:.6f}: "
        "-0.3 / CZ_FS, the lift gate",
        f"K_MC:   .word   {w_mc:#05x}   ; {c['K_MC']:.6f}: the split Mach / 8",
        f"K_MR:   .word   {w_mr:#05x}   ; {c['K_MR']:.6f}: the half range / 8",
        "; X's two start values, overlapping (W5): XT reads X_SUB, XT + 1 reads X_SUP",
        f"XT:     .word   {X_TABLE[0]}, {X_TABLE[1]}, {X_TABLE[2]}",
    ]
    lines.append(f"        .equ    W_INIT_LB, {f.weight:.1f}   ; initial weight (IV.4.8: an "
                 "initial condition input at power-up)")
    return "\n".join(lines) + "\n"


def _signed10(w: int) -> int:
    return w - 1024 if w & 512 else w


def write_include(f: Fit, path: Path, source: str) -> None:
    write_text_atomic(path, include_text(f, source))
