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

__all__ = ["Scales", "scales", "seg_mach", "s_fits", "q15", "resolution", "SEG_DEGREE",
           "SEGMENTS", "SEG_WORDS", "X_TABLE", "X_SUB", "X_SUP", "MACH_FS", "ALPHA_FS", "S_UNIT",
           "ROWS", "QB_FS", "VT_FS", "STEP_LIMIT_DEG", "Q_SHIFT_MIN", "PITCH_RATE_MAX"]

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
CZ_FS_MAX = 4096.0       # the last C_z scale tried; the alpha step (resolution) decides before
ROWS = ("c0", "c1", "cde")
QB_FS = 4096.0           # lb/ft^2: the dynamic-pressure A/D word (alpha.s, .equ QB_FS)
VT_FS = 4096.0           # ft/s: the airspeed A/D word (alpha.s, .equ VT_FS)
QB_LOW = QB_FS / 16      # below this q alpha.s divides by a left-shifted q (K_16TH)
Q_SHIFT_MIN = -4         # the numerator's shift is 4 + Q_SHIFT above QB_LOW: at least 0
STEP_LIMIT_DEG = (0.5, 0.2)    # the words' steps in alpha may add up to the report's target
# (+-0.5 deg up to 125 kt, +-0.2 deg above, Section IV.4): rounding, half a step each, then
# takes at most half of it
PITCH_RATE_MAX = 1.0     # rad/s: the pitch rate (57 deg/s) the q term carries unsaturated
# at the lowest speed of the envelope; a rate gyro channel reads +-QR_FS


@dataclass
class Scales:
    """The scales `alpha69 fit` chooses for one aircraft (recorded in the include)."""
    wt_fs: float          # lb: full scale of the weight word (a power of two)
    df_fs: float          # rad: full scale of the flap word (the aircraft's flap travel)
    cz_fs: float          # full scale of every C_z word (a power of two)
    q_shift: int          # extra right shift of q S C_z before the division by q (-4 .. 16)
    wing_area: float      # ft^2
    qr_fs: float | None = None   # rad/s: the pitch-rate word's full scale (None: no q term)
    qr_shift: int = 0     # the q term's right shift after q/V (alpha.s, generated/pitch.inc)

    @property
    def c_qs(self) -> float:
        # (W Az - Z_T)/(8 WT_FS) >> (4 + Q_SHIFT), over q/4096, times C_QS = C_z/CZ_FS
        return quotient_fs(self.wt_fs, self.wing_area, self.q_shift) / self.cz_fs

    @property
    def shift_field(self) -> int:
        """The SR field of the numerator's shift (the index adds 0 below QB_LOW)."""
        return max(self.q_shift, 0)

    @property
    def low_q_sl(self) -> int:
        """Below QB_LOW alpha.s divides by q rotated left this far (4; less for Q_SHIFT < 0)."""
        return 4 + min(self.q_shift, 0)

    @property
    def high_q_x(self) -> int:
        """The index register above QB_LOW: with the field, a right shift of 4 + Q_SHIFT."""
        return 4 + min(self.q_shift, 0)


def quotient_fs(wt_fs: float, wing_area: float, q_shift: int) -> float:
    """The |C_z| at which alpha.s's quotient (W Az - Z_T)/(q S) saturates."""
    return wt_fs * 2.0 ** q_shift / (32.0 * wing_area)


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
    """(value, limit) of the sums alpha.s forms with the shape s(a) = a + a^2 (S2 + S3 a), for
    every a the words hold, with the constants as quantized (stored halved): Horner's partial
    sum (S2 + S3 a)/2; Method III's a^2 (S2 + S3 a)/2, which it subtracts from s/2 (|s/2| <=
    1/2); and the weight path's 1/2 + a (S2 + S3 a)/2, whose product with a is s/2. s itself is
    never formed whole: it may pass 1 where |a| nears 1 (alpha_i at 0.5 rad) and its half
    cannot, so a shape that steepens toward the word's ends is held (interpretations F5)."""
    h2 = round(s2 * ALPHA_FS / 2 * 32768) / 32768
    h3 = round(s3 * ALPHA_FS ** 2 / 2 * 32768) / 32768
    a = np.linspace(-1, MAX_FRACTION, 4001)
    inner = h2 + h3 * a
    return {"|S2| + |S3| (s(alpha) shape, halved)": (abs(h2) + abs(h3), LIMIT),
            "|a^2 (S2 + S3 a)|/2": (float(np.abs(a * a * inner).max()), LIMIT / 2),
            "|1/2 + a (S2 + S3 a)/2|": (float(np.abs(0.5 + a * inner).max()), LIMIT)}


def s_fits(s2: float, s3: float) -> bool:
    return all(v < lim for v, lim in _s_bounds_q(s2, s3).values())


def _s_bounds(f) -> dict[str, tuple[float, float]]:
    return _s_bounds_q(f.s2, f.s3)


def _q_shift_floor(wt_fs: float, wing_area: float, path) -> int:
    """Today's numerator shift: the smallest from 0 with which the quotient carries CZ_SAT."""
    q_shift = 0
    while quotient_fs(wt_fs, wing_area, q_shift) < CZ_SAT and q_shift < 16:
        q_shift += 1
    if quotient_fs(wt_fs, wing_area, q_shift) < CZ_SAT:
        raise UserError(f"fit: the quotient (W Az - Z_T)/(q S) carries |C_z| up to "
                        f"{quotient_fs(wt_fs, wing_area, q_shift):.3g} at the largest numerator "
                        f"shift 16, not {CZ_SAT:g}: the wing loading "
                        f"{describe_number(wt_fs / W_HEADROOM / wing_area)} lb/ft^2 is too low "
                        "for the weight word", file=path)
    return q_shift


def _pitch_shift(kq: float, v_min: float, cz_fs: float) -> tuple[float, int]:
    """The pitch-rate word's full scale and the q term's shift (alpha.s, generated/pitch.inc):
    the term -Kq q/V / CZ_FS is (QR/VT) >> n, so QR_FS = -4096 CZ_FS / (Kq 2^n); n is the
    largest that keeps PITCH_RATE_MAX unsaturated at the lowest speed v_min (the finest q step)."""
    need = VT_FS * PITCH_RATE_MAX / max(v_min, 1.0)          # |QR_FS| at least this
    n = int(math.floor(math.log2(VT_FS * cz_fs / (abs(kq) * need))))
    n = min(max(n, 1), 15)
    return -VT_FS * cz_fs / (kq * 2 ** n), n


def scales(f) -> Scales:
    """Choose the weight scale, the numerator shift and the C_z scale for ``f``'s aircraft, or
    refuse, naming the quantity, its value and its limit.

    - WT_FS: the power of two at least 2.5 x the initial weight (the estimate may grow until
      it saturates at WT_FS/2).
    - Q_SHIFT: the smallest right shift from 0 with which the quotient (W Az - Z_T)/(q S)
      carries |C_z| up to CZ_SAT unsaturated; for a high wing loading, less (down to -4: the
      numerator is then shifted 4 + Q_SHIFT places above QB_LOW and q rotated 4 + Q_SHIFT
      below it) when C_QS < 1/2 would otherwise force a coarser C_z scale.
    - CZ_FS: the smallest power of two from 8 up at which every sum alpha.s forms stays in its
      word (:func:`_bounds`), C_QS (+ the q term's bound) < 1/2.
    - with a pitch-rate term (``f.kq``): QR_FS and the term's shift (:func:`_pitch_shift`).
    Then the words' steps in alpha at the envelope's points (:func:`resolution`) must add up
    to no more than the report's target there (their rounding: half of it)."""
    wt_fs = _pow2_at_least(W_HEADROOM * f.weight)
    df_fs = f.df_fs
    s0 = _q_shift_floor(wt_fs, f.wing_area, f.path)
    kq = getattr(f, "kq", None)
    for name, (v, lim) in _s_bounds(f).items():
        if v >= lim:
            raise UserError(f"fit: {name} = {v:.4g} is not below {lim:g}: the alpha shape "
                            "of this C_z cannot be held; try a smaller --alpha-range",
                            file=f.path)
    cz_fs = 8.0
    while True:
        qr_fs, qr_shift = _pitch_shift(kq, f.v_min, cz_fs) if kq else (None, 0)
        term = 2.0 ** -qr_shift if kq else 0.0              # the q term's bound in CZW
        q_shift = s0
        while (q_shift > Q_SHIFT_MIN and quotient_fs(wt_fs, f.wing_area, q_shift) / cz_fs
               + term >= LIMIT / 2 and quotient_fs(wt_fs, f.wing_area, q_shift - 1) >= CZ_SAT):
            q_shift -= 1
        sc = Scales(wt_fs, df_fs, cz_fs, q_shift, f.wing_area, qr_fs, qr_shift)
        bad = [(k, v, lim) for k, (v, lim) in _bounds(f, cz_fs).items() if v >= lim]
        if sc.c_qs + term >= LIMIT / 2:
            what = "C_QS + 2^-QR_SHIFT (the q term)" if kq else "C_QS"
            bad.append((f"{what} = WT_FS 2^Q_SHIFT / (32 S CZ_FS)", sc.c_qs + term, LIMIT / 2))
        if kq and abs(qr_fs) * f.v_min / VT_FS < PITCH_RATE_MAX:
            # a larger C_z scale gives the gyro word a larger full scale
            bad.append((f"the pitch rate the q term carries at {f.v_min:.0f} ft/s (rad/s)",
                        abs(qr_fs) * f.v_min / VT_FS, PITCH_RATE_MAX))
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
    steps = resolution(f, sc)
    for p in steps:
        if p["q"] >= QB_FS * MAX_FRACTION:
            raise UserError(f"fit: the aircraft flies 1 g at q = {describe_number(p['q'])} "
                            f"lb/ft^2 (|C_z| {p['cz']:.3g}), beyond the q word's full scale "
                            f"{QB_FS:g} lb/ft^2", file=f.path)
        if p["total"] > p["limit"]:
            raise UserError(
                f"fit: at q = {describe_number(p['q'])} lb/ft^2 (1 g, |C_z| {p['cz']:.3g}) the "
                f"words' steps add up to {p['total']:.3g} deg of alpha (C_z word "
                f"{p['cz_word']:.3g}, numerator {p['numerator']:.3g}, q word {p['q_word']:.3g}), "
                f"more than {p['limit']:g} deg (the report's target at {p['kt']:.0f} kt; rounding "
                "takes half)", file=f.path)
    return sc


KT_FPS = 1.6878           # ft/s per knot
TARGET_SPLIT_KT = 125.0   # where the report's target tightens (IV.4)


def resolution(f, sc: Scales) -> list[dict]:
    """The alpha steps (deg) of the words alpha.s measures C_z with, at each of the fit's
    envelope points (``f.report["points"]``: q, |C_z| at 1 g, |dC_z/dalpha|, airspeed): the
    C_z word's step, the numerator's (W Az - Z_T, shifted) and the q word's, relative to that
    C_z; and the limit there, the report's target at that speed (rounding is half a step)."""
    out = []
    n_1g = f.weight / (8.0 * sc.wt_fs)                      # W x 1 g in the numerator's word
    for q, cz, slope, v in f.report.get("points", ()):
        shift = 4 + sc.q_shift if q >= QB_LOW else sc.shift_field
        lsb_n = 2.0 ** shift / (n_1g * 32768)                # relative step of the numerator
        lsb_q = QB_FS / 32768 / q                             # relative step of the q word
        d = {k: math.degrees(x / max(slope, 1e-6)) for k, x in
             (("cz_word", sc.cz_fs / 32768), ("numerator", cz * lsb_n), ("q_word", cz * lsb_q))}
        kt = v / KT_FPS
        d.update(q=q, cz=cz, kt=kt, total=sum(d.values()),
                 limit=STEP_LIMIT_DEG[kt >= TARGET_SPLIT_KT])
        out.append(d)
    return out


def q15(name: str, value: float, path=None) -> int:
    if not math.isfinite(value):
        raise UserError(f"fit: constant {name} is {value}: the aircraft's numbers overflow the "
                        "fit", file=path)
    n = round(value * 32768)
    if not -32768 <= n <= 32767:
        raise UserError(f"fit: constant {name} = {value:.6g} is outside the 16-bit fraction's "
                        "-1..1 at the scales chosen", file=path)
    return n
