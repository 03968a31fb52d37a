"""The C_z model the alpha patch computes (report V.1.3, V.3.5): the Mach polynomials its chains
hold, chosen from the fit (``firmware.fit``), and the alpha where the model meets a measured C_z;
shared by the patch writer (``firmware.dda.alpha``), the float twin and the error budget.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["poly", "mach_polys", "solve_alpha", "alpha_per_lb", "MACH_POLYS"]

MACH_POLYS = ("segment", "taylor", "quartic")


def poly(coef_low_first):
    return np.polynomial.Polynomial(np.asarray(coef_low_first, dtype=float))


def alpha_per_lb(b0, b1, s, W, S, reset, zt) -> float:
    """d alpha / d W at the reset point (rad per lb), by the model's own solution."""
    def alpha_at(w):
        czw = (w * reset.az_g - zt) / (reset.qbar * S)
        return solve_alpha(lambda a: b0 + b1 * s(a) - czw)
    return abs(alpha_at(W * 1.001) - alpha_at(W * 0.999)) / (0.002 * W)


def taylor(p, u0: float, degree: int):
    """p's Taylor polynomial of ``degree`` about u0, as a polynomial in u."""
    coef = [float(p.deriv(k)(u0)) / math.factorial(k) for k in range(degree + 1)]
    return np.polynomial.Polynomial(coef)(np.polynomial.Polynomial([-u0, 1.0]))


def mach_polys(f, mach: float, how: str):
    """c0, c1, cde as polynomials in the patch's u = (M - Mc)/Mr. With Method II the chains are
    quadratics (V.1.3: "a functional relationship ... expressing C_z as a function of powers of
    alpha and Mach"; the units they free carry Method II): ``segment``, the whole-number
    program's quadratic of the reset Mach's side of the split (the fit follows the transonic
    knee with two; B-1), or ``taylor``, the quartic's Taylor quadratic about the reset Mach
    (0.2-0.28 deg of model error at FC-3 and FC-7, measured by the budget); ``quartic``: the
    fit's quartics (Method III alone)."""
    quart = [poly(f.c[k]) for k in ("c0", "c1", "cde")]
    if how == "quartic":
        return quart
    if how == "taylor":
        u0 = (mach - f.mach_center) / f.mach_half_range
        return [taylor(p, u0, 2) for p in quart]
    if how != "segment":
        raise ValueError(f"mach_polys {how!r}: segment, taylor or quartic")
    side = 1 if mach >= f.split else 0
    # u' = (M - split)/seg_range = (Mc + Mr u - split)/seg_range
    to_u = np.polynomial.Polynomial([(f.mach_center - f.split) / f.seg_range,
                                     f.mach_half_range / f.seg_range])
    return [poly(f.cw[k][side])(to_u) for k in ("c0", "c1", "cde")]


def solve_alpha(fun, lo=-0.45, hi=0.45):
    """The alpha where the model's C_z meets the measured one (bisection; C_z falls with
    alpha)."""
    flo, fhi = fun(lo), fun(hi)
    if flo * fhi > 0:
        return 0.0 if abs(flo) < abs(fhi) else (lo if abs(flo) < abs(fhi) else hi)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        fm = fun(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)
