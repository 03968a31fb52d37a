"""A double-precision twin of ``alpha.s``: the same Figure 23 chain, step for step, with real
arithmetic instead of the whole-number computer's 16-bit words.

Fed the same A/D words as the machine, its alpha differs from the machine's only by fixed-point
error (rounding of products and quotients, shifts dropping bits, the 16-bit state words): the
target "within 0.05 deg RMS of the float Method III fed the same sensor words" is measured
against this model. It uses the program's own ROM constants (read from the image), so constant
quantization is common to both and what remains is the arithmetic.

It mirrors every saturation of the program (alpha.s cannot wrap: its sums are bounded by its
scales and by the bounds ``alpha69 fit`` checks), at the same place and level: every Divide
(W8), the airspeed-rate input, alpha_i at +-0.5 rad, the weight below WT_FS/2, alpha at
+-0.5 rad, the holds (small |Az|, little lift, a model C_z of the wrong sign) and the
multiply of -1 by -1 (W7). It does not mirror rounding: at a singular input (a divisor of a
few LSB, B1 near zero) the integer machine and the real twin can part, legitimately. A twin
that goes non-finite raises :class:`TwinError`.
"""

from __future__ import annotations

import numpy as np

from alpha69.isa.wnc.golden import rom_constant

from alpha69.firmware.wnc.interface import AlphaProgram, from_words

MAX = 32767 / 32768          # the largest fraction a word holds


# The range every state word of alpha.s stays in, for any A/D words (its comments give the
# reasons): name -> (low, high) as fractions of the word. A wrap would leave it.
STATE_BOUNDS = {
    "VD": (-0.79, 0.79), "KH": (-0.26, 0.26), "U": (-1.0, MAX), "B0": (-0.5, 0.5), "B0H": (-0.25, 0.25),
    "B1": (-0.5, 0.5), "CZW": (-0.5, 0.5), "ZT": (-0.25, 0.25), "WL": (-64 / 32768, 63 / 32768),
    "WT": (-0.5, 0.5), "ALPHA": (-1.0, MAX), "ALPHAI": (-1.0, MAX),
}
# with the pitch-rate term CZW is below C_QS + 2^-QR_SHIFT < 1/2 (the fit's bound): the same


class TwinError(RuntimeError):
    """The float twin produced a non-finite number: a bug in the twin, never a table entry."""


def _constants(image) -> dict[str, float]:
    """Every ROM label as the 16-bit fraction an extended operand there reads."""
    out = {}
    for name, s in image.symbols.items():
        if s.kind == "rom":
            out[name] = _signed(rom_constant(image.rom, int(s.value))) / 32768.0
    return out


def _signed(w: int) -> int:
    return w - 0x10000 if w & 0x8000 else w


def run_float(prog: AlphaProgram, words: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Run the twin over every frame; returns alpha, alpha_i (rad) and the weight (lb) at the
    end of each frame, like the machine's D/A words."""
    c = _constants(prog.image)
    sym = prog.image.symbols
    x = {n: from_words(words[n], 1.0) for n in words}      # fractions, as the program sees them
    n = len(x["AZ"])
    degree = int(sym["MACH_DEGREE"].value)
    q_field = int(sym["Q_FIELD"].value)          # the SR field; the index adds Q_HIGH_X above
    high_x = int(sym["Q_HIGH_X"].value)           # 256 lb/ft^2, and q is rotated LOW_Q_SL below
    low_sl = int(sym["LOW_Q_SL"].value)
    qr_shift = int(sym["QR_SHIFT"].value) if "QR" in prog.inputs else None
    k_dv = round(c["K_DV"] * 32768) / 32768.0
    # the two sides' tables (u < 0: CZ_Mj, u >= 0: CZ_Pj), rows c0, c1, cde two words apart
    table = {side: {j: [_next(prog.image, f"{side}{j}", r) for r in (0, 2, 4)]
                    for j in range(degree + 1)} for side in ("CZ_M", "CZ_P")}
    vp = x["VT"][0] / 2
    vd = 0.0
    w = min(prog.w_init / prog.outputs["WT"][1], 0.5 - 1 / 32768)
    ai = al = 0.0
    out = {"ALPHA": np.empty(n), "ALPHAI": np.empty(n), "WT": np.empty(n)}
    for k in range(n):
        az, ax, vt, hd = x["AZ"][k], x["AX"][k], x["VT"][k], x["HD"][k]
        ma, de, df, th = x["MA"][k], x["DE"][k], x["DF"][k], x["TH"][k]
        # 1. airspeed rate (input saturated, at 1/64) and K/2
        vh = vt / 2
        vd = vd * c["K_LAG"] + _div(vh - vp, k_dv) / 16
        vp = vh
        kh = vd / 4 + _div(hd, vt) / 16
        # 2. Mach polynomials, u saturated at the ends of the fitted range; the side by u's sign
        u = _div(ma / 2 - c["K_MC"], c["K_MR"])
        side = table["CZ_M" if u < 0 else "CZ_P"]
        c0, c1, cde = (_horner([side[j][i] for j in range(degree, -1, -1)], u)
                       for i in range(3))
        b0 = c0 + cde * de + c["CZ_F0"] * df
        b1 = c1 + c["CZ_F1"] * df
        # 3. C_z measured = (W Az - Z_T)/(q S), the two ranges of q
        zt = (c["ZT_2"] * th + c["ZT_1"]) * th
        den, low = _den(int(words["QB"][k]), round(c["K_16TH"] * 32768), low_sl)
        shift = q_field + (0 if low else high_x)
        czw = _div((w * az - zt) / 2 ** shift, den) * c["C_QS"]
        if qr_shift is not None:                 # less the pitch-rate term (beyond the report)
            czw += _div(x["QR"][k], vt) / 2 ** qr_shift
        # 4. Method II and the weight, unless |Az| < 0.5 g (Az^2; -1 x -1 reads -1, W7)
        az2 = -1.0 if az == -1.0 else az * az
        if az2 - c["K_AZ2"] >= 0:
            a2 = ai * ai
            mf2 = ax * (a2 / 16 - 0.5) / 2 + az * ai * (a2 * c["K_48"] - 0.5) / 2 + kh  # -f/2
            ai = _sat(4 * (ai / 4 + _div(mf2, az) / 2))
            if c["K_CZMIN"] - czw >= 0:                      # enough lift to observe the weight
                a = ai
                s_half = a * (0.5 + a * (c["CZ_S2"] + c["CZ_S3"] * a))   # S2, S3 halved
                ratio = _div(b0 / 2 + b1 * s_half, czw)
                if ratio >= 0:                               # a model C_z of the right sign
                    w = w + (ratio - 0.5) * w * c["K_MF"] / 128
                    w = min(w, 0.5 - 1 / 32768)              # DIV by 1/2, SR 1: below WT_FS/2
        # 5. Method III, alpha saturated at +-0.5 rad
        t1 = al * al * (c["CZ_S2"] + c["CZ_S3"] * al)           # a^2 (S2 + S3 a)/2
        st = _div(czw - b0, b1)
        al = _sat(2 * (st / 2 - t1))
        out["ALPHA"][k], out["ALPHAI"][k] = al * prog.outputs["ALPHA"][1], ai * \
            prog.outputs["ALPHAI"][1]
        out["WT"][k] = w * prog.outputs["WT"][1]
        if not (np.isfinite(al) and np.isfinite(ai) and np.isfinite(w)):
            raise TwinError(f"the float twin of alpha.s went non-finite at frame {k}")
    return out


def _den(qb: int, k16: int, sl: int = 4) -> tuple[float, bool]:
    """The divisor of C_z and its range, on the words as alpha.s forms them: q - 1/16 (which
    wraps only for q below -15/16), then q rotated left ``sl`` places (LOW_Q_SL: 4, less for
    a high wing loading) for q < 256 lb/ft^2 (exact for the 0 <= q < 256 of flight; for an
    impossible negative q the rotation, as the machine)."""
    low = ((qb - k16) & 0xFFFF) >= 0x8000
    if low and sl:
        qb = ((qb << sl) | (qb >> (16 - sl))) & 0xFFFF
    return _signed(qb) / 32768.0, low


def _sat(v: float) -> float:
    """What a Divide leaves when the true quotient is outside [-1, 1) (W8)."""
    return min(max(v, -1.0), MAX)


def _div(a, d):
    """The machine's Divide saturates outside [-1, 1) (W8); the twin does the same."""
    if d == 0 or abs(a) >= abs(d):
        return MAX if (a >= 0) == (d >= 0) else -1.0
    return a / d


def _horner(coefs, x):
    acc = 0.0
    for cj in coefs:
        acc = acc * x + cj
    return acc


def _next(image, label: str, offset: int) -> float:
    """The constant ``offset`` ROM words after a label (the rows of the C_z table)."""
    addr = int(image.symbols[label].value) + offset
    return _signed(rom_constant(image.rom, addr)) / 32768.0
