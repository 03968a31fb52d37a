"""Method II and the weight estimate of Figure 23 on the DDA (report V.1.2-1.3, eq. 63-72; V.3).

``firmware/dda/alpha.py`` writes the Method III part of the alpha patch; this module writes the
rest of Figure 23 beside it, in the DDA's own way:

- inertial alpha_i by Method II solved implicitly (eq. 70-72, beta terms dropped as V.1.3 allows):
  a servo holds ``e = Vdot/g + hdot/V - Ax cos(alpha_i) - Az sin(alpha_i)`` and steps alpha_i by
  the sign of ``e dB/dalpha``, dB/dalpha = Az cos - Ax sin taken by its polarity, the sign of Az
  ("This technique provides a stable computation when Az passes through zero and reverses
  polarity", V.1.2);
- sin and cos of alpha_i by an integrator pair (the circle: "if a DDA is used for the
  computations, derivation of the sine and cosine is a simple matter", V.1.3), the products by
  integrator pairs, ``hdot/V`` by a divider servo, the airspeed rate by a lag integrator (the
  pseudo-rate of IV.4.3: Vdot = (V - V_f)/tau);
- the Az ~ 0 hold of V.1.2 (Figure 24: "Two polarity detectors are used having a region of overlap
  around Az = 0. Thus, in this region the input to the integrator is shorted to ground"): two
  servos hold Az - a and Az + a; two copies of the error servo are gated by them, and their
  outputs cancel inside the band;
- the weight: "use Method I or II to compute inertial angle of attack, and use this in the
  z-force equation to compute mass" (V.1.3). The DDA's way is one more implicit loop: an
  integrator with Y = alpha_i - alpha and dx = dt moves the weight slowly (time constant about
  180 s, the whole-number program's filter) until Method III's alpha agrees with alpha_i; the
  weight's increments enter the measured C_z through Az dW (an integrator with Y = Az).

Deliberate simplifications (docs/interpretations.md D19): the term Ax d(cos alpha_i) of e and the
term (W - W0) dAz of W Az are left out (no servo input is left for them: the patch uses all 16
servos); the weight loop keeps integrating through the Az hold (alpha_i is held there, the
weight moves by (alpha - alpha_i) x the band's duration / 180 s).

Scales: the circle's registers hold sin and cos at LSB 1/FILL; every product into e sends
increments of weight ``de`` (in g); q of every product is the circle's q, ``P dalpha_i``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from alpha69.errors import UserError
from alpha69.isa.dda.tables import CYCLE_SECONDS

__all__ = ["Method2Scales", "write_method2", "M2_CHANNELS", "solve_alpha_i", "CIRCLE_Q",
           "AZ_HOLD_G", "AZ_M2_MAX_G", "LAG_Q", "WEIGHT_TAU_S"]

P = float(1 << 20)
FILL = 0.9 * (1 << 19)
G = 32.174
CYCLE_S = CYCLE_SECONDS    # the report's cycle; a variant's comes as write_method2's cycle_s
CIRCLE_Q = 46            # alpha_i increment = 46 / 2^20 rad = 0.00251 deg (13 deg/s slew)
Q_FINE = 4               # hdot/V steps per e increment: the divider resolves 4 x finer
AZ_M2_MAX_G = 6.0        # |Ax|, |Az| the Method II products hold
AZ_HOLD_G = 0.5          # the polarity detectors' overlap: |Az| < 0.5 g holds alpha_i (as alpha.s)
LAG_Q = 512              # the airspeed lag: tau = 2^20 x 192 us / 512 = 0.39 s
V_MARGIN = 1.5           # the V registers hold 1.5 x the reset airspeed
WEIGHT_TAU_S = 1800.0    # the weight loop's time constant (alpha.s: 180 s; D19)
QMAX = 1.0               # |hdot/V| the quotient register holds
AZ_MAX = 12.0            # |Az| the weight loop's Az register holds

# patch input -> (A/D channel, scale name); the Method III inputs are channels 0-3
M2_CHANNELS = {"azf": (4, "azf_g"), "ax": (5, "ax_g"), "vt": (6, "vt"), "hd": (7, "hdot")}


@dataclass
class Method2Scales:
    azf_g: float          # the fine Az count (g), also the Ax count
    ax_g: float
    vt: float             # ft/s
    hdot: float           # ft/s
    dalpha_i: float       # rad per alpha_i increment
    de: float             # g: the increment weight of every stream into e
    dweight: float        # lb per weight increment
    weight_lsb: float     # lb per LSB of the weight register (D/A 2)
    alpha_i_lsb: float    # rad per LSB of the alpha_i register (D/A 1)
    weight_gain: float    # lb/s per rad of alpha_i - alpha (the weight loop)
    lag_tau: float        # s: the airspeed lag (pseudo-rate)

    def word(self, name: str, value: float) -> int:
        return int(round(value / getattr(self, name)))


def solve_alpha_i(ax_g: float, az_g: float, c_g: float) -> float:
    """Ax cos a + Az sin a = C (eq. 46/70) in closed form, a = atan2(Az, Ax) +- acos(C / R),
    the root continuous with level flight (eq. 48: + while Az < 0, positive lift)."""
    r = math.hypot(ax_g, az_g)
    sign = 1.0 if az_g <= 0 else -1.0
    a = math.atan2(az_g, ax_g) + sign * math.acos(max(-1.0, min(1.0, c_g / r if r else 1.0)))
    return (a + math.pi) % (2 * math.pi) - math.pi


def _int(v: float, what: str, lo: int = 1) -> int:
    n = int(round(v))
    if not lo <= n < 1 << 19:
        raise UserError(f"alpha.dda: {what} = {v:.4g} is outside {lo}..2^19 (Method II scales)")
    return n


def write_method2(wr, w, reset, *, weight: float, wing_area: float, dF: float, daz_iii: float,
                  alpha0: float, alpha_step: float, alpha_per_lb: float, notes: list,
                  cycle_s: float = CYCLE_S):
    """Write the Method II units and the weight loop with ``wr`` (alpha_dda._Writer); ``w`` is
    alpha_dda's word formatter. Returns the channel scales and the alpha_i reset value. The
    caller feeds ``azw`` (Az dW, weight dF) into the measured C_z's servo. ``cycle_s``: the
    machine's cycle (a variant's clock or units): the lag's and the weight loop's time
    constants are kept in seconds."""
    da = CIRCLE_Q / P                               # rad per alpha_i increment
    l = 1.0 / FILL                                  # LSB of sin and cos
    w_circ = P * l * da                             # the dsin / -dcos streams' weight
    l_a = AZ_M2_MAX_G / FILL                        # LSB of Az (and Ax) in the products
    de = P * l_a * w_circ                           # weight of every stream into e (g)
    daz = de / (P * l)                              # the fine Az (and Ax) count (g)
    lag_q = max(1, int(round(LAG_Q * cycle_s / CYCLE_S)))
    tau = P * cycle_s / lag_q
    dv = de * G * tau                               # ft/s per airspeed count
    vmax = V_MARGIN * max(reset.vt, 100.0)
    q_v = max(1, int(math.floor(dv * FILL / vmax)))
    l_v = dv / q_v
    dqv = de / Q_FINE                               # hdot/V per divider step
    l_q = dqv / q_v
    if QMAX / l_q > FILL:
        raise UserError("alpha.dda: hdot/V does not fit its register (Method II scales)")
    dh = P * l_v * dqv                              # ft/s per hdot count
    # the reset point: alpha_i by Method II with the lag at rest (V_f = V: Vdot = 0)
    q0 = reset.hdot / max(reset.vt, 1.0)
    c0 = q0
    ai0 = solve_alpha_i(reset.ax_g, reset.az_g, c0)
    e0 = c0 - reset.ax_g * math.cos(ai0) - reset.az_g * math.sin(ai0)
    # the weight loop: Y = alpha_i - alpha (alpha's steps), dx = dt; its increments move W
    q_zw = _int(daz_iii * FILL / AZ_MAX, "q of azw")   # Y = Az from Method III's Az channel
    l_zw = daz_iii / q_zw
    dW = dF * wing_area / (P * l_zw)                # lb per weight increment (Az dW/S = dF)
    alpha_w = max(alpha_per_lb, 1e-12)               # rad of alpha per lb
    q_w = max(1, _int(alpha_step * P * cycle_s / (WEIGHT_TAU_S * dW * alpha_w), "the weight "
                          "loop's q", lo=0))      # at least 1: a shorter time constant
    l_w = alpha_step / q_w
    tau_w = P * cycle_s * l_w / (dW * alpha_w)
    k_crs = P * da / alpha_step                      # alpha_i increments -> alpha's increments
    if k_crs > FILL:
        raise UserError("alpha.dda: alpha_i's increment is coarser than alpha's (scales)")
    l_ai = da / 32

    wr.raw("; --- Method II's inputs: Az again at a fine count (the same accelerometer), Ax, V, hdot")
    for name, (ch, _), value, count in zip(M2_CHANNELS, M2_CHANNELS.values(),
                                           (reset.az_g, reset.ax_g, reset.vt, reset.hdot),
                                           (daz, daz, dv, dh)):
        wr.raw(f"input {name:<5} ad={ch}  w={w(value / count)}")
    wr.raw("; --- Method II (eq. 70-72): e = Vdot/g + hdot/V - Ax cos(alpha_i) - Az sin(alpha_i)")
    wr.unit("integrator", "lag", f"Y = V - V_f = tau Vdot, tau {tau:.3f} s (pseudo-rate)",
            dx="dt", dy="vt, -lag", q=f"#{lag_q}", y="#0")
    wr.unit("integrator", "vdq", "Y = V; sends V d(hdot/V)", dx="dq", dy="vt", q=f"#{q_v}",
            y=w(reset.vt / l_v))
    wr.unit("integrator", "qdv", "Y = hdot/V; sends (hdot/V) dV", dx="vt", dy="dq",
            q=f"#{q_v}", y=w(q0 / l_q))
    wr.unit("servo", "dq", "register hdot - V (hdot/V): the divider; sends d(hdot/V)",
            dy="hd, -vdq, -qdv", q="#1", y=w((reset.hdot - reset.vt * q0) / dh))
    wr.unit("integrator", "ci", "Y = cos(alpha_i); sends d sin", dx="fai", dy="-si",
            q=f"#{CIRCLE_Q}", y=w(math.cos(ai0) / l))
    wr.unit("integrator", "si", "Y = sin(alpha_i); sends -d cos", dx="fai", dy="ci",
            q=f"#{CIRCLE_Q}", y=w(math.sin(ai0) / l))
    wr.unit("integrator", "pxc", "Y = cos(alpha_i); sends cos dAx", dx="ax", dy="-si",
            q=f"#{CIRCLE_Q}", y=w(math.cos(ai0) / l))
    wr.unit("integrator", "pzs", "Y = sin(alpha_i); sends sin dAz", dx="azf", dy="ci",
            q=f"#{CIRCLE_Q}", y=w(math.sin(ai0) / l))
    wr.unit("integrator", "pzc", "Y = Az; sends Az d sin", dx="ci", dy="azf",
            q=f"#{CIRCLE_Q}", y=w(reset.az_g / l_a))
    wr.unit("servo", "fe1", "follows dVdot/g", dy="vt, -lag, -fe1", q="#1")
    wr.unit("integrator", "qsc", f"constant Y: d(hdot/V) at e's increment (1/{Q_FINE})",
            dx="dq", y=w(P / Q_FINE))
    wr.unit("servo", "fe2", "follows d(hdot/V) - cos dAx", dy="qsc, -pxc, -fe2", q="#1")
    wr.unit("servo", "fe3", "follows -d(Az sin)", dy="-pzs, -pzc, -fe3", q="#1")
    wr.raw("; --- the Az ~ 0 hold (V.1.2): two polarity detectors overlapping by "
           f"+-{AZ_HOLD_G} g")
    wr.unit("servo", "shi", f"register Az - {AZ_HOLD_G} g", dy="azf", q="#1",
            y=w((reset.az_g - AZ_HOLD_G) / daz))
    wr.unit("servo", "slo", f"register Az + {AZ_HOLD_G} g", dy="azf", q="#1",
            y=w((reset.az_g + AZ_HOLD_G) / daz))
    for name, det in (("ehi", "shi"), ("elo", "slo")):
        wr.unit("servo", name, f"register e; sends sign(e) x sign of {det}", dx=det,
                dy="fe1, fe2, fe3", q="#1", y=w(e0 / de))
    wr.unit("servo", "fai", "alpha_i's increments: (ehi + elo)/2 steps; 0 inside the band",
            dy="ehi, elo, -fai", q="#1")
    wr.unit("integrator", "alphai", "Y = alpha_i (D/A 1)", dy="fai", q="#32", y=w(ai0 / l_ai))
    wr.raw("; --- the weight (V.1.3): W moves until Method III's alpha agrees with alpha_i")
    wr.unit("integrator", "crs", "constant Y: alpha_i's increments at alpha's", dx="fai",
            y=w(k_crs))
    wr.unit("integrator", "wl", f"Y = alpha_i - alpha; dx = dt: the weight's increments "
            f"(tau {tau_w:.0f} s)", dx="dt", dy="crs, -aerr", q=f"#{q_w}",
            y=w((ai0 - alpha0) / l_w))
    wr.unit("integrator", "azw", "Y = Az; sends Az dW (weight dF)", dx="wl", dy="az",
            q=f"#{q_zw}", y=w(reset.az_g / l_zw))
    q_wt = max(1, int(FILL * dW / (2.0 * weight)))    # the weight's display: up to 2 W0
    wr.unit("integrator", "wt", "Y = W, the weight estimate (D/A 2)", dy="wl",
            q=f"#{q_wt}", y=w(weight / (dW / q_wt)))
    notes.append(f"Method II: dalpha_i {math.degrees(da):.5f} deg, e increment {de:.3g} g, "
                 f"Az/Ax count {daz:.3g} g, V count {dv:.4g} ft/s, hdot count {dh:.3g} ft/s, "
                 f"weight step {dW:.3g} lb, weight loop tau {tau_w:.0f} s")
    return Method2Scales(daz, daz, dv, dh, da, de, dW, dW / q_wt, l_ai,
                         dW / (l_w * P * cycle_s), tau), ai0
