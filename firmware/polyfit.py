"""Least squares and the two-sided polynomials in Mach that the programs' C_z models are made of
(report Section V.1.3: "expressing C_z as a function of powers of alpha and Mach"): shared by the
fit (``firmware.fit``) and the whole-number program's Mach segments (``firmware.wnc.segments``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["lstsq", "seg_poly"]


def lstsq(cols, y, w=None):
    """Least squares; with weights ``w`` on the rows (weighted residuals)."""
    a = np.stack(cols, 1)
    if w is not None:
        a, y = a * w[:, None], y * w
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    return coef


def seg_poly(cw: dict, split: float, seg_range: float, mach) -> dict:
    """Each row's segmented Mach polynomial at ``mach``: the sub side below the split."""
    u = np.clip((np.asarray(mach, dtype=float) - split) / seg_range, -1, 1)
    up = u >= 0
    pv = np.polynomial.polynomial.polyval
    return {k: np.where(up, pv(u, v[1]), pv(u, v[0])) for k, v in cw.items()}
