"""The alpha patch's double-precision twin (report Section V.3.5, Figure 23): the equations the
patch computes incrementally, solved exactly at every 20 ms sample, so that the DDA's own error
(the 20-bit words, the increments, the products' remainders) can be told from the equations'.

Method III: the alpha where the patch's C_z model meets the measured C_z = (W Az - Z_T)/(q S).
With Method II (the whole of Figure 23, D19): alpha_i from eq. (46) with the airspeed rate from
the patch's lag, held while |Az| < AZ_HOLD_G (V.1.2), and the weight loop dW/dt = gain
(alpha_i - alpha) that the patch integrates.
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.firmware.dda.alpha import poly, solve_alpha
from alpha69.firmware.dda.method2 import AZ_HOLD_G
from alpha69.sim.world.channels import G
from alpha69.sim.world.methods import method2

__all__ = ["float_alpha", "float_method2"]


def float_alpha(f, rec_frames, m2=None, model=None):
    """The patch's equations on the frame samples ``rec_frames``, the weight the aircraft's, or
    (``m2``, the patch's Method II scales) the weight loop's estimate from Method II's alpha_i.
    ``model``: the patch's Mach polynomials (``AlphaPatch.model``; default the fit's quartics).
    Returns alpha, or (alpha, alpha_i, weight) with ``m2``."""
    c0, c1, cde = ((poly(f.c[k]) for k in ("c0", "c1", "cde")) if not model else
                   (model["c0"], model["c1"], model["cde"]))
    s = poly([0.0, 1.0, f.s2, f.s3])
    df = float(rec_frames["df"][0]) if "df" in rec_frames else 0.0
    th = float(rec_frames["throttle"][0]) if "throttle" in rec_frames else 0.0
    zt = f.zt[0] + f.zt[1] * th + f.zt[2] * th * th

    def alpha_at(k, weight):
        u = (rec_frames["mach"][k] - f.mach_center) / f.mach_half_range
        czw = (weight * rec_frames["az"][k] / G - zt) / (rec_frames["qbar"][k] * f.wing_area)
        b0 = c0(u) + cde(u) * rec_frames["de"][k] + f.f0 * df
        b1 = c1(u) + f.f1 * df
        return solve_alpha(lambda a: b0 + b1 * s(a) - czw)

    if m2 is not None:
        return float_method2(m2, rec_frames, alpha_at, f.weight)
    return np.array([alpha_at(k, f.weight) for k in range(len(rec_frames))])


def float_method2(m2, rec, alpha_of_weight, w0: float):
    """The Method II part's equations in double precision on the frame samples (the DDA's float
    twin): alpha_i from eq. (46) with the airspeed rate from the same lag, held while |Az| <
    AZ_HOLD_G, and the weight loop dW/dt = gain (alpha_i - alpha). ``alpha_of_weight(k, W)``:
    Method III's alpha at frame k. Returns (alpha, alpha_i, weight) arrays."""
    t = np.asarray(rec["t"], float)
    n = len(t)
    a, ai, wt = np.empty(n), np.empty(n), np.empty(n)
    vf = float(rec["vt"][0])
    w = w0
    hold = None
    for k in range(n):
        dt = t[k] - t[k - 1] if k else 0.0
        v = float(rec["vt"][k])
        vf += (v - vf) * (1.0 - math.exp(-dt / m2.lag_tau)) if dt > 0 else 0.0
        vdot = (v - vf) / m2.lag_tau
        az = float(rec["az"][k])
        if abs(az) >= AZ_HOLD_G * G or hold is None:
            hold = float(method2(float(rec["ax"][k]), 0.0, az, vdot, float(rec["hdot"][k]), v,
                                 variant="no_beta"))
        ai[k] = hold
        w += m2.weight_gain * (ai[k - 1] - a[k - 1]) * dt if k else 0.0
        wt[k] = w
        a[k] = alpha_of_weight(k, w)
    return a, ai, wt
