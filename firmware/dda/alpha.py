"""The alpha computer of Figure 23 as a DDA patch (report Section V.3.5, Figure 27; V.1.3).

Our copy of Figure 27 is illegible, so the patch is designed anew from Figure 23 and Section V.3:
this module writes ``firmware/dda/alpha.dda`` (the text of the patch) from the same C_z(alpha,
Mach) fit as the whole-number program (``firmware.fit``), so that a new aircraft rebuilds both.

What the patch computes, per 192 us cycle, all incrementally (docs/dda-alpha.md):

- the measured normal-force coefficient ``CZW = (W Az - Z_T)/(q S)`` by a servo in an implicit
  loop (the division of divide.dda: the servo drives ``W Az/S - q CZW`` to zero, with
  ``d(q CZW) = q dCZW + CZW dq`` from an integrator pair);
- the model coefficient ``C_z(alpha, M, de) = c0(u) + cde(u) de + (c1(u) + F1 df) s(alpha)``, the
  polynomials in the Mach variable ``u = (M - Mc)/Mr`` and ``s(alpha) = alpha + s2 alpha^2 +
  s3 alpha^3`` by chains of integrators (an integrator whose Y is p^(k)(v) and whose dx is dv
  sends the increments of p^(k-1)), the products ``c1 s`` and ``cde de`` by integrator pairs;
- true alpha by Method III solved implicitly (eq. 63-69): a servo whose register is
  ``e = C_z(alpha) - CZW`` (summed through three follower servos, a servo taking three inputs)
  steps alpha by one increment a cycle towards ``e = 0``; dC_z/dalpha < 0, so the sign of e is
  the sign of the step (eq. 69 with the sign of dB/dalpha fixed);
- alpha on D/A channel 0 (Y of the alpha summer, 2^19 = ALPHA_FS).

Decisions (docs/interpretations.md): the weight is the initial-condition weight (the aircraft's W,
as the whole-number program's power-up WT), the throttle's Z thrust and the flap term F0 df are
constants of the reset point (the flights hold throttle and flap); the dynamic-pressure scale is
chosen per flight (``q_fs``), because a 20-bit word with 10 data bits cannot carry Method III
over the 62:1 range of q at 0.5 degree (measured in docs/dda-vs-wnc.md).

Every unit's scale is computed here: a product integrator with Y holding x (LSB l) and dx
increments of weight w sends increments of weight 2^20 l w; |Y| stays below 0.9 x 2^19.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from alpha69.errors import UserError
from alpha69.firmware.dda.method2 import M2_CHANNELS, write_method2
from alpha69.firmware.dda.model import alpha_per_lb, poly, solve_alpha
from alpha69.firmware.dda.model import mach_polys as choose_polys

__all__ = ["DDAScales", "ResetPoint", "AlphaPatch", "build_patch", "P", "ALPHA_INC_DEG",
           "ALPHA_FS", "poly", "solve_alpha"]

P = float(1 << 20)            # the R register's overflow point p
FILL = 0.9 * (1 << 19)        # the most of a Y register a scale may use
REPORT_INC_DEG = 0.025        # V.3.5: "an increment of 0.025 degree"
ALPHA_FS = 1024 * math.radians(REPORT_INC_DEG)  # alpha summer: 2^19 LSB = 25.6 deg
# the patch's alpha increment: a quarter of the report's (B-3): every C_z stream of the loop,
# the divider's and the Az count scale with it (the error budget, docs/dda-alpha.md), and the
# slew falls to a quarter, 32.6 deg/s, four times the fastest built-in flight's alpha rate
ALPHA_Q = 128                 # the alpha summer's q: 512 would be the report's 0.025 deg
ALPHA_INC_DEG = REPORT_INC_DEG * ALPHA_Q / 512
AZ_MAX_G = 12.0               # |Az| the Az whole word must hold
CZW_MAX = 3.5                 # |measured C_z| the quotient must hold
DE_MAX = 0.45                 # rad: elevator travel the de register must hold
ALPHA_MAX = 0.35              # rad: the alpha range the s(alpha) chain is scaled for
MACH_WINDOW = 0.15            # the Mach registers are scaled for the reset Mach +- this
Q_MARGIN = 1.4               # the q register holds 1.4 x the reset point's dynamic pressure
# the streams' increments (docs/dda-alpha.md, B-2): the divider's quotient (and with it the Az
# count) DIV_FINE x finer than the slew rate needs, the elevator count DE_FINE x finer than
# fills pc's Y (16 was measured: the F-15's pull-up then outruns the elevator channel's one
# count a cycle), the Mach count the finest whose chains fit (1, coarsest: the first patch's)
DIV_FINE = 1
DE_FINE = 1


@dataclass
class ResetPoint:
    """The inputs the reset (power-up and periodic reload, 3.3) sets every register to: the
    increment generator's whole words and every unit's initial condition consistent with
    them."""
    az_g: float
    qbar: float
    mach: float
    de: float
    df: float = 0.0
    throttle: float = 0.0
    ax_g: float = 0.0             # Method II's inputs (alpha_dda_m2)
    vt: float = 0.0               # ft/s; 0: from Mach at sea level
    hdot: float = 0.0


@dataclass
class DDAScales:
    """The increment weights of the A/D channels (one count each) and of the C_z streams."""
    az_g: float
    qbar: float
    mach: float
    de: float
    dc: float               # C_z increment of the alpha loop
    dc_div: float           # C_z increment of the divider's quotient
    q_fs: float             # dynamic pressure the q register holds at 2^19
    azf_g: float = 0.0      # Method II's channels (alpha_dda_m2.Method2Scales)
    ax_g: float = 0.0
    vt: float = 0.0
    hdot: float = 0.0

    def word(self, name: str, value: float) -> int:
        return int(round(value / getattr(self, name)))


@dataclass
class AlphaPatch:
    text: str
    scales: DDAScales
    reset: ResetPoint
    alpha0: float                       # rad: alpha at the reset point (the model's solution)
    channels: dict = field(default_factory=dict)    # input name -> (ad channel, scale name)
    notes: list = field(default_factory=list)
    method2: object = None              # alpha_dda_m2.Method2Scales, or None (Method III only)
    exact: dict = field(default_factory=dict)       # unit -> {"q"/"y": the unrounded value}
    model: dict = field(default_factory=dict)       # the Mach polynomials the chains compute


# The check points (3.3, first method; D18): a unit whose Y is an exact function of one input
# (or of alpha) takes that input's return to its reset value as its check point. ``!``: alpha's
# flag must be read in the same cycle, as the chain reads the alpha servo's increments with the
# same one-cycle delay as the alpha summer does (a channel's flag travels with its increments).
CHECK_POINTS = {"mach": ("cz0_1", "cz0_2", "cz0_3", "cz0_4", "cz1_1", "cz1_2", "cz1_3",
                         "cz1_4", "cze_1", "cze_2", "cze_3", "cze_4", "pa1", "pa2", "pc"),
                "de": ("pd",), "qbar": ("den",), "alpha!": ("sd2", "sd1a", "sd1b", "pb")}


class _Writer:
    def __init__(self, check_points: bool = False):
        self.lines: list[str] = []
        self.integrators = 0
        self.servos = 0
        self.check = ({u: src for src, units in CHECK_POINTS.items() for u in units}
                      if check_points else {})
        self.exact: dict[str, dict] = {}        # the values before rounding (the budget's)

    def unit(self, kind, name, comment="", **keys):
        if name in self.check:
            keys["check"] = self.check[name]
        parts = [f"{k}={v}" for k, v in keys.items() if v is not None]
        for k in ("q", "y"):
            if isinstance(keys.get(k), _Word):
                self.exact.setdefault(name, {})[k] = keys[k].exact
        line = f"{kind:<10} {name:<8} " + "  ".join(parts)
        self.lines.append(line + (f"   ; {comment}" if comment else ""))
        if kind == "integrator":
            self.integrators += 1
        else:
            self.servos += 1

    def raw(self, text=""):
        self.lines.append(text)


class _Word(str):
    """A raw word ``#n`` of the patch text that remembers the value it was rounded from (the
    error budget switches the 20-bit word's rounding off with it)."""
    exact: float


def _word(n: int, v: float) -> _Word:
    out = _Word(f"#{n}")
    out.exact = float(v)
    return out


def _w(v: float) -> _Word:
    """A raw word, checked to fit a signed 20-bit register."""
    n = int(round(v))
    if not -(1 << 19) <= n < (1 << 19):
        raise UserError(f"alpha.dda: a register value {n} does not fit 20 bits (scales)")
    return _word(n, v)


def _q(v: float, what: str) -> _Word:
    n = int(round(v))
    if n < 1 or n >= 1 << 19:
        raise UserError(f"alpha.dda: scale constant q of {what} = {v:.3g} is outside "
                        "1..2^19 (scales)")
    return _word(n, v)


def _chain(wr, name, poly, var, dv, v0, vrange, w_out, dx_src, urange, notes):
    """Integrators computing the increments of ``poly(v)`` (weight ``w_out``) from increments of
    ``v`` (weight ``dv``, source ``dx_src``): I_k holds p^(k)(v), dx = dv, and its output feeds
    I_(k-1)'s dy; the top one takes dv on its dy with q = p^(n)(v) dv / l (p^(n) constant)."""
    n = poly.degree()
    grid = np.linspace(*vrange, 401)
    ders = [poly.deriv(k) for k in range(n + 1)]
    rng = [max(float(np.max(np.abs(d(grid)))), 1e-9) for d in ders]
    lsb = {1: w_out / (P * dv)}
    if rng[1] / lsb[1] > FILL:
        raise UserError(f"alpha.dda: {name}'s derivative does not fit its register at the "
                        f"chosen increments (scales)")
    qs = {}
    for k in range(1, n):
        need = rng[k + 1] / FILL
        qs[k] = max(2, 2 * math.ceil(P * need * dv / lsb[k] / 2))       # even: trapezoidal
        lsb[k + 1] = qs[k] * lsb[k] / (P * dv)
    names = {k: f"{name}{k}" for k in range(1, n + 1)}
    for k in range(n, 0, -1):
        y0 = ders[k](v0) / lsb[k]
        if k < n:
            wr.unit("integrator", names[k], f"{name}^({k}), l = {lsb[k]:.3g}",
                    dx=dx_src, dy=names[k + 1], q=f"#{qs[k]}", y=_w(y0))
        else:
            wr.unit("integrator", names[k], f"{name}^({k}) = const", dx=dx_src, y=_w(y0))
    notes.append(f"{name}: degree {n} in {var}, q {qs}, top |p^(n)| {rng[n]:.3g}")
    return names[1]


def build_patch(f, reset: ResetPoint | None = None, q_fs: float | None = None,
                dc: float | None = None, dc_div: float | None = None,
                rule: str = "trapezoidal", mach_inc: float | None = None,
                check_points: bool = False, method2: bool = True,
                mach_polys: str = "segment", div_fine: int = DIV_FINE,
                de_fine: int = DE_FINE, mach_fine: bool = True,
                alpha_q: int = ALPHA_Q, cycle_s: float | None = None) -> AlphaPatch:
    """The patch text for fit ``f`` (a :class:`alpha69.firmware.fit.Fit`), with every register
    initialised at ``reset`` (default: level flight at the fit's centre Mach). The Mach count
    is the coarsest of 2^-12 .. 2^-15 whose polynomial chains fit their registers.
    ``check_points``: the units of ``CHECK_POINTS`` get their check-point source (3.3).
    ``method2``: the whole of Figure 23, alpha_i by Method II and the weight estimate
    (``alpha_dda_m2``), the Mach polynomials as quadratics about the reset Mach (the units they
    free carry Method II); else Method III alone with the fixed weight and quartics in Mach."""
    if mach_inc is None:
        err = None
        for k in (range(15, 11, -1) if mach_fine else range(12, 16)):
            try:
                return build_patch(f, reset, q_fs, dc, dc_div, rule, 2.0 ** -k, check_points,
                                   method2, mach_polys, div_fine, de_fine, mach_fine, alpha_q,
                                   cycle_s)
            except UserError as exc:
                err = exc
        raise err
    W, S = f.weight, f.wing_area
    mc, mr = f.mach_center, f.mach_half_range
    if reset is None:
        reset = ResetPoint(-1.0, 300.0, mc, 0.0)
    if method2 and reset.vt <= 0:
        reset = replace(reset, vt=1116.4 * reset.mach)      # sea-level speed of sound
    q_fs = q_fs or Q_MARGIN * reset.qbar
    notes = []
    da = ALPHA_FS / (1 << 19) * alpha_q            # rad per alpha increment
    c0, c1, cde = choose_polys(f, reset.mach, mach_polys if method2 else "quartic")
    s = poly([0.0, 1.0, f.s2, f.s3])
    urange = tuple(np.clip([(reset.mach - MACH_WINDOW - mc) / mr,
                            (reset.mach + MACH_WINDOW - mc) / mr], -1.0, 1.0))
    ug = np.linspace(*urange, 201)
    ag = np.linspace(-ALPHA_MAX, ALPHA_MAX, 181)
    c1max = float(np.max(np.abs(c1(ug) + f.f1 * reset.df)))
    cdemax = float(np.max(np.abs(cde(ug))))
    smax = float(np.max(np.abs(s(ag))))
    sdmax = float(np.max(np.abs(s.deriv()(ag))))
    # the alpha loop's C_z increment: the smallest power of two the c1 x s pair can carry
    # ds comes as two streams (sd1a, sd1b each hold s'/2, so each may send twice as finely)
    ds_min = 0.5 * sdmax * da / FILL * P
    dc = dc or ds_min * c1max / FILL * P * 1.02
    ds = dc * FILL / (P * c1max)                  # each ds stream's weight: c1 fills pa's Y
    ds = max(ds, ds_min)
    # the quotient's increment: as small as lets CZW follow alpha at the slew rate (one alpha
    # increment changes C_z by at most c1 s' dalpha), below the loop's (czp's Y < 2^19)
    dc_div = dc_div or min(1.1 * c1max * sdmax * da, dc / 2.1) / div_fine
    # divider: q register (den), quotient register (quot); weights of d(q CZW): dF
    qd = 2 ** math.floor(math.log2(FILL * dc_div / CZW_MAX))
    dq = q_fs * qd / (1 << 19)
    dF = P * (dq / qd) * dc_div
    daz = dF * S / W
    if AZ_MAX_G / daz > FILL:
        raise UserError("alpha.dda: the Az word cannot hold 12 g at this q scale")
    dde = 0.45 * dc / cdemax * 0.98 / de_fine
    dde = 2.0 ** math.floor(math.log2(dde))
    du = mach_inc / mr
    sc = DDAScales(daz, dq, mach_inc, dde, dc, dc_div, q_fs)
    # model C_z and the reset point's alpha
    u0 = (reset.mach - mc) / mr
    zt = f.zt[0] + f.zt[1] * reset.throttle + f.zt[2] * reset.throttle ** 2
    czw0 = (W * reset.az_g - zt) / (reset.qbar * S)
    b0 = c0(u0) + cde(u0) * reset.de + f.f0 * reset.df
    b1 = c1(u0) + f.f1 * reset.df
    alpha0 = solve_alpha(lambda a: b0 + b1 * s(a) - czw0)

    wr = _Writer(check_points)
    wr.raw("; alpha.dda: Figure 23's high-accuracy alpha computer on the DDA (report V.3.5,")
    wr.raw("; Figure 27 designed anew). Generated by `alpha69 dda-alpha` from the C_z fit")
    wr.raw(f"; of {f.aircraft}: do not edit (firmware/dda/alpha.py explains every unit).")
    wr.raw(f"; increments: alpha {math.degrees(da):.5f} deg, C_z {dc:g} (loop), "
           f"{dc_div:g} (divider), Az {daz:.5g} g, q {dq:.5g} psf, Mach {mach_inc:g}, "
           f"de {math.degrees(dde):.4f} deg")
    wr.raw(f"; reset point: Az {reset.az_g:.4f} g, q {reset.qbar:.2f} psf, Mach "
           f"{reset.mach:.4f}, de {math.degrees(reset.de):.3f} deg, df "
           f"{math.degrees(reset.df):.2f} deg, throttle {reset.throttle:.3f}: alpha "
           f"{math.degrees(alpha0):.4f} deg")
    wr.raw(f".rule {rule}")
    wr.raw()
    wr.raw(f"input az    ad=0  w={_w(reset.az_g / daz)}")
    wr.raw(f"input qbar  ad=1  w={_w(reset.qbar / dq)}")
    wr.raw(f"input mach  ad=2  w={_w(reset.mach / mach_inc)}")
    wr.raw(f"input de    ad=3  w={_w(reset.de / dde)}")
    wr.raw()
    wr.raw("; --- CZW = (W Az - Z_T)/(q S) by a servo: W Az/S - q CZW -> 0 (divide.dda)")
    wr.unit("integrator", "den", "Y = q; sends q dCZW", dx="czs", dy="qbar", q=f"#{qd}",
            y=_w(reset.qbar / (dq / qd)))
    wr.unit("integrator", "quot", "Y = CZW; sends CZW dq", dx="qbar", dy="czs", q=f"#{qd}",
            y=_w(czw0 / (dc_div / qd)))
    wr.unit("servo", "czs", "register W Az/S - q CZW (weight dF)",
            dy=("fw" if method2 else "az") + ", -den, -quot", q="#1")
    if method2:     # W Az/S: the reset weight's W dAz and the weight loop's Az dW (azw)
        wr.unit("servo", "fw", "follows W0 dAz + Az dW", dy="az, azw, -fw", q="#1")
    # the quotient's increments at the loop's weight: an integrator with a constant Y
    wr.unit("integrator", "czp", "constant Y: CZW at the loop's C_z increment", dx="czs",
            y=_w(P * dc_div / dc))
    wr.raw()
    wr.raw("; --- s(alpha) by a chain driven by the alpha servo's increments")
    s_names = _s_chain(wr, s, da, alpha0, ds, notes)
    wr.raw("; --- Mach polynomials c0(u), c1(u), cde(u)")
    # A: Y = c1 + F1 df, dx = ds -> dc; B: Y = s, dx = dc1 -> dc; q_A = q_B
    l_a = dc / (P * ds)
    q_b = max(2, 2 * math.floor(ds * FILL / smax / 2))
    l_b = ds / q_b
    w_c1 = dc * q_b / (P * ds)
    q_a = w_c1 / l_a
    ch = lambda p: p            # the chains compute _mach_polys' polynomials
    c0n = _chain(wr, "cz0_", ch(c0), "u", du, u0, urange, dc, "mach", urange, notes)
    c1n = _chain(wr, "cz1_", ch(c1), "u", du, u0, urange, w_c1, "mach", urange, notes)
    l_d = dde / max(2, 2 * math.floor(dde * FILL / DE_MAX / 2))
    q_d = dde / l_d
    w_cde = dc * q_d / (P * dde)
    cden = _chain(wr, "cze_", ch(cde), "u", du, u0, urange, w_cde, "mach", urange, notes)
    wr.raw("; --- products c1 s and cde de by integrator pairs")
    for k, src in enumerate(s_names):
        wr.unit("integrator", f"pa{k + 1}", f"Y = c1 + F1 df; sends (c1 + F1 df) ds/2 ({src})",
                dx=src, dy=c1n, q=_q(q_a, 'pa'), y=_w(b1 / l_a))
    wr.unit("integrator", "pb", "Y = s(alpha); sends s dc1", dx=c1n, dy=", ".join(s_names),
            q=f"#{q_b}", y=_w(s(alpha0) / l_b))
    l_c = dc / (P * dde)
    wr.unit("integrator", "pc", "Y = cde(u); sends cde d(de)", dx="de", dy=cden,
            q=_q(w_cde / l_c, 'pc'), y=_w(cde(u0) / l_c))
    wr.unit("integrator", "pd", "Y = de; sends de dcde", dx=cden, dy="de",
            q=_q(q_d, 'pd'), y=_w(reset.de / l_d))
    wr.raw("; --- e = C_z(alpha) - CZW through three followers; the alpha servo steps alpha")
    wr.unit("servo", "sum1", "follows (c1 + F1 df) ds", dy="pa1, pa2, -sum1", q="#1")
    wr.unit("servo", "sum2", "follows d(cde de)", dy="pc, pd, -sum2", q="#1")
    wr.unit("servo", "sum5", "follows dc0 - dCZW", dy=f"{c0n}, -czp, -sum5", q="#1")
    wr.unit("servo", "sum3", "follows s dc1 + dc0 - dCZW", dy="pb, sum5, -sum3", q="#1")
    wr.unit("servo", "aerr", "register e; one alpha increment a cycle of its sign",
            dy="sum1, sum2, sum3", q="#1")
    wr.unit("integrator", "alpha", f"Y = alpha, 2^19 = {math.degrees(ALPHA_FS):.1f} deg",
            dy="aerr", q=f"#{alpha_q}", y=_w(alpha0 / (ALPHA_FS / (1 << 19))))
    chans = {"az": (0, "az_g"), "qbar": (1, "qbar"), "mach": (2, "mach"), "de": (3, "de")}
    outputs = ["output da0 = alpha"]
    if method2:
        m2, ai0 = write_method2(
            wr, _w, reset, weight=W, wing_area=S, dF=dF, daz_iii=daz, alpha0=alpha0,
            alpha_step=da, alpha_per_lb=alpha_per_lb(b0, b1, s, W, S, reset, zt),
            notes=notes, **({"cycle_s": cycle_s} if cycle_s else {}))
        for name, (c, scale) in M2_CHANNELS.items():
            setattr(sc, scale, getattr(m2, scale))
            chans[name] = (c, scale)
        outputs += ["output da1 = alphai", "output da2 = wt"]
    wr.raw()
    wr.lines += outputs
    notes.append(f"units: {wr.integrators} integrators, {wr.servos} servos")
    model = {"c0": ch(c0), "c1": ch(c1), "cde": ch(cde), "s": s, "mc": mc, "mr": mr,
             "zt": zt, "f0": f.f0, "f1": f.f1, "df": reset.df}
    return AlphaPatch("\n".join(wr.lines) + "\n", sc, reset, alpha0, chans, notes,
                      m2 if method2 else None, wr.exact, model)


def _s_chain(wr, s, da, alpha0, ds, notes):
    """s(alpha) = alpha + s2 alpha^2 + s3 alpha^3: I2 holds s'' (dy = dalpha, q from s''' =
    6 s3), I1 holds s' (dy = I2), dx = dalpha for both; I1 sends ds."""
    d1, d2, d3 = s.deriv(1), s.deriv(2), float(s.deriv(3)(0.0))
    ag = np.linspace(-ALPHA_MAX, ALPHA_MAX, 181)
    l1 = ds / (P * da)                   # sd1a, sd1b: Y = s'/2 each
    if 0.5 * float(np.max(np.abs(d1(ag)))) / l1 > FILL:
        raise UserError("alpha.dda: s'(alpha) does not fit its register (scales)")
    r2 = max(float(np.max(np.abs(d2(ag)))), 1e-6)
    # one sd2 increment (weight w2 of s') moves each half by w2/2: q1 = w2 / (2 l1)
    q1 = max(2, 2 * math.ceil(P * (r2 / FILL) * da / (2 * l1) / 2))
    l2 = 2 * q1 * l1 / (P * da)
    q2 = d3 * da / l2
    wr.unit("integrator", "sd2", "Y = s''(alpha); dy: s''' = 6 s3", dx="aerr", dy="aerr",
            q=f"#{int(round(q2))}",
            y=_w(d2(alpha0) / l2))
    for half in ("sd1a", "sd1b"):
        wr.unit("integrator", half, "Y = s'(alpha)/2; sends ds/2", dx="aerr", dy="sd2",
                q=f"#{q1}", y=_w(0.5 * d1(alpha0) / l1))
    notes.append(f"s chain: q1 {q1}, q2 {q2:.2f} (s''' = {d3:.3f})")
    return ["sd1a", "sd1b"]
