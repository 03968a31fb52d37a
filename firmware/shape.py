"""The C_z model's alpha shape s(alpha) and Mach polynomials, fitted to sampled lift (report
Section V.1.3: "expressing C_z as a function of powers of alpha and Mach"): the part of
``firmware.fit`` that turns samples into coefficients, in either of two norms.

- ``"l2"``: least squares of the alpha error (the C_z error over the lift slope).
- ``"peak"``: the least largest alpha error (minimax), by Lawson's iteration: the least-squares
  fit repeated with each sample's weight multiplied by its own alpha error, so that the worst
  samples pull hardest. The report's accuracy target (IV.4) is a peak error, and a pull-up
  crosses the whole fitted band, so the fit's largest error is what a flight meets; on a lift
  table with a corner (the 787-8's at 2 deg) least squares spreads its error and leaves the
  peaks at the band's ends.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from alpha69.firmware.polyfit import lstsq, seg_poly
from alpha69.firmware.wnc.segments import choose_split, fit_segments
from alpha69.firmware.wnc.words import s_fits, seg_mach

__all__ = ["Shape", "fit_shape", "alpha_error", "NORMS", "LAWSON_ROUNDS", "MACH_DEGREE"]

NORMS = ("l2", "peak")
LAWSON_ROUNDS = 12       # Lawson's iteration: most of the peak's fall comes in the first ten
MACH_DEGREE = 4          # the DDA patch's c0, c1, cde: quartic in u over the whole range


@dataclass
class Shape:
    s2: float
    s3: float
    c0: np.ndarray            # the DDA's quartics in the normalised Mach m
    c1: np.ndarray
    cw: dict                  # the WNC's segmented quadratics (firmware.wnc.segments)
    split: float
    seg_range: float
    shape_scale: float        # how far the alpha shape was flattened to fit its words


def _flatten(s2, s3):
    """The largest factor k in [0, 1] (to 1/1024) by which the alpha shape's words hold k s2,
    k s3: the shape flattened toward a straight line only as far as the words need (a lift
    table's corner in a narrow band asks for an s3 of 70 per rad^3: the DHC-6's)."""
    if s_fits(s2, s3):
        return 1.0
    lo, hi = 0.0, 1.0                 # the bounds grow with k: s_fits(0, 0) always holds
    for _ in range(10):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if s_fits(s2 * mid, s3 * mid) else (lo, mid)
    return lo


def _least_squares(aero, a, m, M, y, w, fit_mach, split) -> Shape:
    pw = [m ** j for j in range(MACH_DEGREE + 1)]
    s2 = s3 = 0.0
    for _ in range(40):                       # alternate: Mach polynomials, then the alpha shape
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = lstsq(pw + [s * p for p in pw], y, w)
        c0, c1 = coef[:MACH_DEGREE + 1], coef[MACH_DEGREE + 1:]
        c0v = np.polynomial.polynomial.polyval(m, c0)
        c1v = np.polynomial.polynomial.polyval(m, c1)
        s2, s3 = lstsq([c1v * a ** 2, c1v * a ** 3], y - c0v - c1v * a, w)
    shape_scale = _flatten(s2, s3)
    if shape_scale < 1.0:
        s2, s3 = s2 * shape_scale, s3 * shape_scale
    # the WNC program's two quadratic segments, split where the lift slope bends (the DDA
    # keeps the single quartic, refitted with the segments' alpha shape)
    split = choose_split(aero, a, M, y, w, fit_mach, s2, s3) if split is None else float(split)
    msplit, mrs = seg_mach(fit_mach[0], fit_mach[1], split)
    cw, s2, s3 = fit_segments(a, M, y, w, msplit, mrs, s2, s3, 40)
    scale2 = _flatten(s2, s3)
    if scale2 < 1.0:
        s2, s3 = s2 * scale2, s3 * scale2
        cw, s2, s3 = fit_segments(a, M, y, w, msplit, mrs, s2, s3, 0)
        shape_scale = min(shape_scale, scale2)
    s = a + s2 * a ** 2 + s3 * a ** 3
    coef = lstsq(pw + [s * p for p in pw], y, w)
    return Shape(float(s2), float(s3), coef[:MACH_DEGREE + 1], coef[MACH_DEGREE + 1:], cw,
                 msplit, mrs, shape_scale)


def alpha_error(sh: Shape, a, M, y, w) -> np.ndarray:
    """The WNC model's alpha error (rad) at the samples: its C_z error times 1/|slope| (``w``)."""
    s = a + sh.s2 * a ** 2 + sh.s3 * a ** 3
    pv = seg_poly(sh.cw, sh.split, sh.seg_range, M)
    return (pv["c0"] + pv["c1"] * s - y) * w


def fit_shape(aero, a, m, M, y, w, fit_mach, split=None, norm: str = "l2") -> Shape:
    """The model's coefficients over the samples (alpha ``a`` rad, normalised Mach ``m``, Mach
    ``M``, C_z ``y``, 1/|slope| ``w``) in ``norm``; ``split``: the WNC's split Mach (default:
    chosen by ``choose_split`` on the least-squares fit, then kept)."""
    sh = _least_squares(aero, a, m, M, y, w, fit_mach, split)
    if norm == "l2":
        return sh
    best, best_peak = sh, float(np.abs(alpha_error(sh, a, M, y, w)).max())
    v = np.ones_like(y)
    for _ in range(LAWSON_ROUNDS):
        e = np.abs(alpha_error(sh, a, M, y, w))
        v = v * e
        v = v / max(float(v.sum()), 1e-300) * len(v) + 1e-9   # row weight on squared errors
        sh = _least_squares(aero, a, m, M, y, w * np.sqrt(v), fit_mach, best.split)
        peak = float(np.abs(alpha_error(sh, a, M, y, w)).max())
        if peak < best_peak:
            best, best_peak = sh, peak
    return best
