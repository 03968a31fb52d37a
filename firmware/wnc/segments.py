"""The whole-number program's C_z model in Mach (report Section V.1.3, docs/firmware.md): c0, c1
and cde as quadratics in u = (M - Ms) / Mr, one for u < 0 and one for u >= 0, the split Ms where
the lift slope bends (the transonic knee one polynomial cannot follow), chosen by
:func:`choose_split`; fitted alternately with the alpha shape s(alpha).
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.firmware.polyfit import lstsq, seg_poly
from alpha69.firmware.wnc.words import SEG_DEGREE, seg_mach

__all__ = ["fit_segments", "choose_split", "side_polyfit"]


def side_polyfit(u, y, side: int) -> np.ndarray:
    """Least squares of degree SEG_DEGREE on one side of u = 0 (low order first); a side with
    too few points takes the other side's points nearest the split."""
    m = (u >= 0) if side else (u < 0)
    if m.sum() <= SEG_DEGREE:
        m = np.argsort(np.abs(u))[:SEG_DEGREE + 2]
    return np.polynomial.polynomial.polyfit(u[m], y[m], SEG_DEGREE)


def fit_segments(a, M, y, w, msplit, mrs, s2, s3, iters):
    """c0, c1 quadratic in u on each side of the split, alternating with the alpha shape
    s2, s3 (``iters`` rounds; 0: the shape as given)."""
    u = np.clip((M - msplit) / mrs, -1, 1)
    sides = [(u < 0).astype(float), (u >= 0).astype(float)]
    pw = [sd * u ** j for sd in sides for j in range(SEG_DEGREE + 1)]
    n = len(pw)
    for k in range(max(iters, 1)):
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = lstsq(pw + [s * p for p in pw], y, w)
        c0v, c1v = sum(c * p for c, p in zip(coef[:n], pw)), sum(c * p for c, p in
                                                                 zip(coef[n:], pw))
        if iters:
            s2, s3 = lstsq([c1v * a ** 2, c1v * a ** 3], y - c0v - c1v * a, w)
    if iters:
        s = a + s2 * a ** 2 + s3 * a ** 3
        coef = lstsq(pw + [s * p for p in pw], y, w)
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


def choose_split(aero, a, M, y, w, fit_mach, s2, s3) -> float:
    """The split Mach from a grid over the middle of the fitted range: the one with the smallest
    largest alpha error near the flight conditions' trim points (or, for an aircraft without
    flight conditions, the smallest weighted r.m.s. error over the fit's samples)."""
    lo, hi = fit_mach
    near = _near_trim(aero)
    best, best_m = float("inf"), (lo + hi) / 2
    for m in np.linspace(lo + 0.15 * (hi - lo), hi - 0.15 * (hi - lo), 41):
        ms, mr = seg_mach(lo, hi, float(m))
        cw, q2, q3 = fit_segments(a, M, y, w, ms, mr, s2, s3, 4)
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
