"""A double-precision twin of ``alpha.s``: the same Figure 23 chain, step for step, with real
arithmetic instead of the whole-number computer's 16-bit words.

Fed the same A/D words as the machine, its alpha differs from the machine's only by fixed-point
error (rounding of products and quotients, shifts dropping bits, the 16-bit state words): the
issue-5 accuracy target "within 0.05 deg RMS of the float Method III fed the same sensor words"
is measured against this model. It uses the program's own ROM constants (read from the image), so
constant quantization is common to both and what remains is the arithmetic.
"""

from __future__ import annotations

import numpy as np

from .interface import AlphaProgram, from_words


def _constants(image) -> dict[str, float]:
    out = {}
    for name, s in image.symbols.items():
        if s.kind != "rom":
            continue
        info = image.words[int(s.value)]
        if info is not None and info.role == "constant-hi" and info.constant is not None:
            out[name] = info.constant / 32768.0     # every word as the fraction the machine uses
    return out


def run_float(prog: AlphaProgram, words: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Run the twin over every frame; returns alpha, alpha_i (rad) and the weight (lb) at the
    end of each frame, like the machine's D/A words."""
    c = _constants(prog.image)
    x = {n: from_words(words[n], 1.0) for n in words}      # fractions, as the program sees them
    n = len(x["AZ"])
    degree = int(prog.image.symbols["MACH_DEGREE"].value)
    table = {j: [c[f"CZ_M{j}"], _next(prog.image, f"CZ_M{j}", 2), _next(prog.image, f"CZ_M{j}", 4)]
             for j in range(degree + 1)}
    vp = x["VT"][0]
    vd = 0.0
    w = prog.w_init / 32768.0
    ai = al = 0.0
    out = {"ALPHA": np.empty(n), "ALPHAI": np.empty(n), "WT": np.empty(n)}
    for k in range(n):
        az, ax, vt, hd = x["AZ"][k], x["AX"][k], x["VT"][k], x["HD"][k]
        ma, qb, de, df, th = x["MA"][k], x["QB"][k], x["DE"][k], x["DF"][k], x["TH"][k]
        # 1. airspeed rate and K/2
        vd = vd * c["K_LAG"] + _div(vt - vp, c["K_DV"])       # VD is kept at half scale
        vp = vt
        kh = vd + _div(hd, vt) / 16
        # 2. Mach polynomials
        u = _div(ma - c["K_MC"], c["K_MR"])
        c0, c1, cde = (_horner([table[j][i] for j in range(degree, -1, -1)], u)
                       for i in range(3))
        b0 = c0 + cde * de + c["CZ_F0"] * df
        b1 = c1 + c["CZ_F1"] * df
        # 3. W Az/(qS), Z_T/(qS)
        zt = (c["ZT_2"] * th + c["ZT_1"]) * th
        czw = _div(w * az / 16, qb) * c["C_QS"]
        b0 = b0 + _div(zt / 16, qb) * c["C_QS"]              # Z_T/(q S) folded into B0
        # 4. Method II and the weight
        if not -c["K_AZLIM"] <= az < c["K_AZLIM"]:
            a2 = ai * ai
            f2 = ax * (0.5 - a2 / 16) / 2 + az * ai * (0.25 - a2 / 96) - kh
            ai = ai - 4 * _div(f2, az)
            if c["K_CZMIN"] - czw >= 0:                      # enough lift to observe the weight
                s = ai + ai * ai * (c["CZ_S2"] + c["CZ_S3"] * ai)
                ratio = _div((b0 + b1 * s) / 2, czw)
                w = w + (ratio - 0.5) * w * c["K_MF"] / 128
        # 5. Method III
        st = _div(czw - b0, b1)
        al = st - al * al * (c["CZ_S2"] + c["CZ_S3"] * al)
        out["ALPHA"][k], out["ALPHAI"][k], out["WT"][k] = al * 0.5, ai * 0.5, w * 32768.0
    return out


def _div(a, d):
    """The machine's Divide saturates outside [-1, 1) (W8); the twin does the same."""
    if d == 0 or abs(a) >= abs(d):
        return 1.0 if (a >= 0) == (d >= 0) else -1.0
    return a / d


def _horner(coefs, x):
    acc = 0.0
    for cj in coefs:
        acc = acc * x + cj
    return acc


def _next(image, label: str, offset: int) -> float:
    """The constant ``offset`` ROM words after a label (the rows of the C_z table)."""
    addr = int(image.symbols[label].value) + offset
    return image.words[addr].constant / 32768.0
