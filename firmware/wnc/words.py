"""The whole-number program's words for one aircraft (report Section V.4.2, docs/firmware.md): the
ROM layout of its Mach tables, the scales its words are held at, and the bounds every sum it forms
must keep so that nothing wraps. ``scales(fit)`` chooses them for a :class:`firmware.fit.Fit`, or
refuses in one line naming the quantity, its value and its limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from alpha69.errors import UserError, describe_number

__all__ = ["Scales", "scales", "seg_mach", "s_fits", "q15", "SEG_DEGREE", "SEGMENTS",
           "SEG_WORDS", "X_TABLE", "X_SUB", "X_SUP", "MACH_FS", "ALPHA_FS", "S_UNIT", "ROWS"]

SEG_DEGREE = 2           # c0, c1, cde: quadratic in u on each side of the split Mach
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
CZ_FS_MAX = 256.0        # beyond this the C_z words' step (CZ_FS / 2^15) is too coarse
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


def _bounds(f, cz_fs: float) -> dict[str, tuple[float, float]]:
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


def s_fits(s2: float, s3: float) -> bool:
    return all(v < lim for v, lim in _s_bounds_q(s2, s3).values())


def _s_bounds(f) -> dict[str, tuple[float, float]]:
    return _s_bounds_q(f.s2, f.s3)


def scales(f) -> Scales:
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
        raise UserError(f"fit: Z thrust up to {describe_number(zmax * 8 * wt_fs)} lb is not "
                        f"below {0.24 * 8 * wt_fs:.0f} lb (2 x the weight scale)", file=f.path)
    return sc


def q15(name: str, value: float, path=None) -> int:
    if not math.isfinite(value):
        raise UserError(f"fit: constant {name} is {value}: the aircraft's numbers overflow the "
                        "fit", file=path)
    n = round(value * 32768)
    if not -32768 <= n <= 32767:
        raise UserError(f"fit: constant {name} = {value:.6g} is outside the 16-bit fraction's "
                        "-1..1 at the scales chosen", file=path)
    return n
