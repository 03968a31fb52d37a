"""Fly a JSBSim aircraft as the world the alpha computers measure (the report's
Sections III-IV simulation, with JSBSim's flight dynamics instead of sim.sixdof).

``fly_jsbsim(model, h, mach, maneuver, seconds, turbulence, seed)`` trims the JSBSim model in
level flight, flies one of the project's maneuvers by stick, aileron and rudder commands (a
simple "pilot" whose gains come from three short probe flights: g per unit stick, roll rate per
unit aileron, side-slip per unit rudder), optionally in JSBSim's own MIL-F-8785C turbulence, and
returns a :class:`FlightRecord` with the channels of sim.world.channels, so that sim.sensors,
sim.trace and the computers' runs take it as they take a flight of our 6-DOF.

Conversions (docs/jsbsim.md, "Conventions"):
- accelerations: the body-axis specific force ``forces/fb{x,y,z}-total-lbs`` (aerodynamic +
  propulsive + ground, no gravity) over ``inertia/mass-slugs``: the project's Ax, Ay, Az of
  eq. (1)-(6), so Az = -g cos(theta) in level flight (JSBSim's ``accelerations/Nz`` is -Az/g);
- angles in radians, rates ``velocities/{p,q,r}-rad_sec`` (body rates, the rate gyros);
- de: the elevator position the model's lift reads (sim.world.jsbsim_xml: ``-rad``, ``-deg``, or
  ``-norm`` times the deflection limits its XML gives), in radians, in the sign convention the
  extraction uses (``jsbsim_model.elevator_convention``: positive trailing edge down = nose
  down, from the pitching moment; reversed where the model's lift falls with it);
  da, dr: ``fcs/left-aileron-pos-rad`` (or ``fcs/aileron-pos-rad``), ``fcs/rudder-pos-rad``;
  df: the flap position the lift reads, in radians, or 0 where the model has no flap;
- throttle: the mean engine throttle position over its value at full command, so that the
  trace's 0..1 is idle..full afterburner for models whose afterburner range is above 1;
- gusts: inertial minus air-relative body velocity (``velocities/u-fps`` - ``u-aero-fps``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.aircraft import default_aircraft
from alpha69.sim.world.channels import CHANNELS, G, FlightRecord
from alpha69.sim.world.jsbsim_model import (DT, ENVELOPE, engines_of, has_property, quiet,
                                             require_jsbsim, throttle_full)
from alpha69.sim.world.jsbsim_trim import JTrim, Surfaces, surfaces, trim
from alpha69.sim.world.jsbsim_envelope import flown_band, lift_band
from alpha69.sim.world.maneuvers import MANEUVERS, pulse, ramp

_DEG = math.pi / 180
STALL_MARGIN = 3 * _DEG      # the pull-up's alpha limit below the lift's peak
PULLUP_G_SHARE = 0.35        # the pull-up's g limit: this share of the g above 1 available
# g per unit of stick below which the first probe is taken to be inside a dead band: full stick
# giving less than 1 g at the fleet's speeds is no elevator a pilot could fly
PROBE_G_MIN = 1.0
# the pull-up's g the stick is probed at again where it has a dead band (probe_gains): the
# middle of its 4-5 g, or less where the limits below give less
PULL_G_PROBE = 4.5
# the pull-up's alpha limiter: on alpha LIMIT_LEAD_S ahead (alpha + 0.15 s x its rate: the X-15's
# alpha rose 35 deg/s in its pull), it asks for LIMIT_GAIN x the g that the lift's slope gives
# for the alpha beyond the limit. The limiter it replaces asked for 20 rad/s of path rate per
# rad beyond (20 V/g g per rad): on the X-15 7.2 g per deg, 30 times its lift's 0.22, a bang of
# the stick (its elevator from -15 to +35 deg in one 5 ms step) whose own lift gave 10 g
LIMIT_LEAD_S = 0.15
LIMIT_GAIN = 2.0
LIMIT_G_PER_RAD_V = 20.0     # its g per rad (x V/g) where the lift's slope is not given
# the pull-up keeps alpha this far inside the band where the lift is attached (sampled over the
# Mach band flown, as the fit detects it; jsbsim_envelope.lift_band): the fit takes the band
# flown +-1 deg (sim/loop/fits.py), which then ends 0.5 deg inside the attached band's edge
EDGE_MARGIN = 1.5 * _DEG
RUN_SECONDS_PER_SIM_S = 5.0  # wall-clock limit of a flight: this much per simulated second + 10

# JSBSim MIL-F-8785C turbulence: probability-of-exceedance curve index (JSBSim's POE table, 1..7;
# 3 light, 4 moderate, 6 severe as FlightGear uses them) and the wind at 20 ft (kt: 15 light,
# 30 moderate, 45 severe, MIL-F-8785C) for the low-altitude model
TURBULENCE = {"none": (0, 0.0), "slight": (3, 15.0), "moderate": (4, 30.0), "heavy": (5, 37.5),
              "very-heavy": (6, 45.0)}

# --- the pilot ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class Gains:
    """Responses of the trimmed aircraft to unit commands (from short probe flights)."""
    g_per_stick: float        # normal load factor change (g) per unit elevator-cmd-norm
    p_per_aileron: float      # roll rate (rad/s) per unit aileron-cmd-norm
    beta_per_rudder: float    # side-slip (rad) per unit rudder-cmd-norm


def _probe(model, h, mach, dt, cmd: str, step: float, seconds: float, read):
    fdm, tp = trim(model, h, mach, dt)
    base = fdm[f"fcs/{cmd}"]
    n = int(round(seconds / dt))
    vals = []
    for k in range(n):
        fdm[f"fcs/{cmd}"] = base + step * ramp(k * dt, 0.0, 0.2)
        fdm.run()
        if k * dt > 0.5 * seconds:
            vals.append(read(fdm))
    return float(np.mean(vals)) / step


def probe_gains(model: str, h: float, mach: float, dt: float = DT,
                pull_g: float | None = None) -> Gains:
    """The Gains from probe flights; ``pull_g``: the g above trim the maneuver pulls, at which
    the stick is probed again (twice: the secant at the pull's own stick)."""
    def nz(f):
        return -f["forces/fbz-total-lbs"] / f["inertia/mass-slugs"] / G - 1.0
    g = _probe(model, h, mach, dt, "elevator-cmd-norm", -0.03, 1.2, nz)
    if not g < -PROBE_G_MIN:
        # a pull of 0.03 inside the model's elevator dead band (the Cessna 172X: +0.11 g per
        # unit, the DHC-6 -0.45; at 0.1 they give -1.8 and -1.2): probe again, harder
        g = _probe(model, h, mach, dt, "elevator-cmd-norm", -0.1, 1.2, nz)
        for _ in range(2 if pull_g and g < -PROBE_G_MIN else 0):
            # past a dead band the stick's g is not linear in it (the Cessna 172X: -2.8 g per
            # unit at 0.1, -6.3 at 0.5, and its pull-up went to 6.8 g for 3.9): probe twice
            # more at the pull's own stick (the secant there)
            step = min(1.0, pull_g / -g)
            g_pull = _probe(model, h, mach, dt, "elevator-cmd-norm", -step, 1.2, nz)
            if not g_pull < -PROBE_G_MIN:
                break
            g = g_pull
    p = _probe(model, h, mach, dt, "aileron-cmd-norm", 0.05, 0.8,
               lambda f: f["velocities/p-rad_sec"])
    b = _probe(model, h, mach, dt, "rudder-cmd-norm", 0.05, 2.0, lambda f: f["aero/beta-rad"])

    def safe(x, fallback):
        return x if math.isfinite(x) and abs(x) > 1e-6 else fallback
    return Gains(safe(g, -5.0), safe(p, 1.0), safe(b, -0.1))


def pilot(maneuver: str, tp: JTrim, gains: Gains, rng, alpha_max: float | None = None,
          n_max: float | None = None, alpha_min: float | None = None,
          n_alpha: float | None = None):
    """``controls(t, fdm) -> (elevator, aileron, rudder)`` normalised commands for a maneuver of
    sim.world.maneuvers, re-expressed in g, roll rate and side-slip through ``gains``;
    ``alpha_max``: the pull-up's alpha limit (default trim + 14 deg); ``n_max``: its g limit
    (default none: 4-5 g); ``alpha_min``: its low alpha limit (default none); ``n_alpha``: the g
    per rad of alpha the lift's slope gives at the trim (default 20 V/g).

    The pull-up keeps alpha between its limits: the high one, the low one the higher of
    ``alpha_min`` and the alpha of 0 g on the lift's slope (trim - 1 / n_alpha), both at most
    the trim's; it pulls no more g than the slope gives at the high limit, and its recovery
    pushes to no less than the g at the low one; the limiter asks for LIMIT_GAIN x n_alpha x
    the alpha (LIMIT_LEAD_S ahead) beyond a limit."""
    kg, kp, kb = gains.g_per_stick, gains.p_per_aileron, gains.beta_per_rudder
    e0, a0, r0 = tp.elevator_cmd, tp.aileron_cmd, tp.rudder_cmd
    v_g = tp.vt / G

    def stick(dn):                    # elevator command for dn g
        return e0 + dn / kg

    def wings_level(f, phi_c=0.0):    # aileron loop: roll rate 1.5 rad/s per rad of bank error
        p_c = 1.5 * (phi_c - f["attitude/phi-rad"])
        return a0 + (p_c - 0.3 * f["velocities/p-rad_sec"]) / kp

    def attitude_g(f, theta_ref, n_ff=0.0):  # pitch attitude loop: the g it asks for
        return n_ff + v_g * (1.0 * (theta_ref - f["attitude/theta-rad"])
                             - 0.6 * f["velocities/q-rad_sec"])

    def attitude(f, theta_ref, n_ff=0.0):   # elevator loop on pitch attitude, in g
        dn = attitude_g(f, theta_ref, n_ff)
        # 0 to 4 g: a pilot levelling off from a zoom pushes to zero g, not through it (at -1 g
        # a light aircraft's alpha leaves its lift table's slope: J-6)
        return stick(max(-1.0, min(3.0, dn)))

    u = rng.uniform
    if maneuver == "steady":
        return lambda t, f: (e0, a0, r0)
    if maneuver == "doublet":
        ke, ka, kr = (1 + 0.2 * u(-1, 1) for _ in range(3))
        t0 = 1.0 + 0.2 * u(0, 1)

        def doublet(t, f):
            de = 0.3 * ke * (pulse(t, t0, 0.1, 0.3) - pulse(t, t0 + 0.5, 0.1, 0.3))
            da = 0.25 * ka * (pulse(t, t0 + 3, 0.1, 0.4) - pulse(t, t0 + 3.6, 0.1, 0.4))
            dr = 1.5 * _DEG * kr * (pulse(t, t0 + 6, 0.1, 0.4) - pulse(t, t0 + 6.6, 0.1, 0.4))
            return stick(de), a0 + da / kp, r0 + dr / kb
        return doublet
    if maneuver == "gentle":
        ph = rng.uniform(0, 2 * math.pi, size=(3, 3))

        def s(i, t):
            return sum(math.sin(2 * math.pi * fr * t + ph[i, j])
                       for j, fr in enumerate((0.15, 0.4, 0.9))) / 3

        def gentle(t, f):
            env = ramp(t, 0.0, 1.0)
            return (stick(0.1 * env * s(0, t)), a0 + 0.05 * env * s(1, t) / kp,
                    r0 + 0.5 * _DEG * env * s(2, t) / kb)
        return gentle
    if maneuver == "pullup":
        a_hi = tp.alpha + 14 * _DEG if alpha_max is None else min(tp.alpha + 14 * _DEG,
                                                                   alpha_max)
        n_a = LIMIT_G_PER_RAD_V * v_g if n_alpha is None else n_alpha
        # the low limit: the attached band's (alpha_min), or the alpha of 0 g on the lift's slope
        # where that is higher (the recovery's floor, kept by alpha whatever the stick gain)
        a_lo = max(-math.inf if alpha_min is None else alpha_min, tp.alpha - 1.0 / n_a)
        a_lo = min(a_lo, tp.alpha)
        n_t = u(4.0, 5.0)
        n_t = n_t if n_max is None else min(n_t, n_max)
        # no more g than the lift gives, on its slope, at the alpha limit
        n_t = max(1.0, min(n_t, 1.0 + n_a * (a_hi - tp.alpha)))
        # the recovery's floor: 0 g, or the g at the low alpha limit where that is higher
        n_floor = max(0.0, min(1.0, 1.0 - n_a * (tp.alpha - a_lo)))
        hold = u(1.5, 2.0)
        b_amp = 3 * _DEG * u(0.9, 1.1)
        t_rec = 1.0 + 0.8 + hold          # the pull ends: back to the trim attitude

        def limiter(f):                   # g (<0 pushes) keeping alpha inside a_lo..a_hi
            pred = f["aero/alpha-rad"] + LIMIT_LEAD_S * f["aero/alphadot-rad_sec"]
            return -LIMIT_GAIN * n_a * (max(0.0, pred - a_hi) - max(0.0, a_lo - pred))

        def pullup(t, f):
            dn = (n_t - 1) * pulse(t, 1.0, 0.8, hold)
            w = ramp(t, t_rec, t_rec + 0.8)
            dn_att = max(n_floor - 1.0, min(3.0, attitude_g(f, tp.theta)))
            dr = b_amp * (pulse(t, 5.5, 0.3, 0.7) - pulse(t, 6.8, 0.3, 0.7))
            return (stick((1 - w) * dn + w * dn_att + limiter(f)), wings_level(f),
                    r0 + dr / kb)
        return pullup
    if maneuver == "pushover":
        n_low = u(-1.0, -0.5)
        hold = u(1.0, 1.4)
        t_rec = 1.5 + hold

        def pushover(t, f):
            push = (n_low - 1) * pulse(t, 1.0, 0.5, hold)
            w = ramp(t, t_rec, t_rec + 0.5)
            e = (1 - w) * stick(push) + w * attitude(f, tp.theta)
            return e, wings_level(f), r0
        return pushover
    if maneuver == "bank-sideslip":
        phi_c = u(55.0, 65.0) * _DEG * (1 if u() < 0.5 else -1)
        beta_c = u(5.0, 7.0) * _DEG
        sgn = math.copysign(1.0, phi_c)

        def bank(t, f):
            phic = phi_c * (ramp(t, 1.0, 2.5) - ramp(t, 7.0, 9.0))
            phi = f["attitude/phi-rad"]
            # hold the trim attitude, with the turn's extra g fed forward (capped at 2 g)
            n_ff = min(1.0, 1.0 / max(math.cos(phi), 0.5) - 1.0)
            dr = beta_c * (ramp(t, 3.0, 4.0) - ramp(t, 5.8, 6.8)) * sgn
            return attitude(f, tp.theta, n_ff), wings_level(f, phic), r0 + dr / kb
        return bank
    raise UserError(f"unknown maneuver '{maneuver}' (choose from {', '.join(MANEUVERS)})")


# --- the flight --------------------------------------------------------------------------------

def _turbulence(fdm, category: str) -> None:
    if category not in TURBULENCE:
        raise UserError(f"unknown turbulence '{category}' (choose from {', '.join(TURBULENCE)})")
    severity, w20 = TURBULENCE[category]
    if severity == 0:
        fdm["atmosphere/turb-type"] = 0
        return
    fdm["atmosphere/turb-type"] = 3                 # MIL-F-8785C Dryden
    fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = w20 * 1.68781
    fdm["atmosphere/turbulence/milspec/severity"] = severity


def _engines_sum(fdm, n, prop):
    return sum(fdm[f"propulsion/engine[{i}]/{prop}"] for i in range(n))


def _sample(fdm, sf: Surfaces, n_eng: int, thr_full: float, t: float) -> dict:
    m = fdm["inertia/mass-slugs"]
    u, v, w = fdm["velocities/u-fps"], fdm["velocities/v-fps"], fdm["velocities/w-fps"]
    ua, va, wa = (fdm["velocities/u-aero-fps"], fdm["velocities/v-aero-fps"],
                  fdm["velocities/w-aero-fps"])
    vi = math.sqrt(u * u + v * v + w * w)
    thr = np.mean([fdm[f"fcs/throttle-pos-norm[{i}]"] for i in range(n_eng)]) if n_eng else 0.0
    return dict(
        t=t, ax=fdm["forces/fbx-total-lbs"] / m, ay=fdm["forces/fby-total-lbs"] / m,
        az=fdm["forces/fbz-total-lbs"] / m, theta=fdm["attitude/theta-rad"],
        phi=fdm["attitude/phi-rad"], vt=fdm["velocities/vt-fps"],
        hdot=fdm["velocities/h-dot-fps"], mach=fdm["velocities/mach"],
        rho=fdm["atmosphere/rho-slugs_ft3"], qbar=fdm["aero/qbar-psf"],
        de=sf.de(fdm), df=sf.df(fdm),
        throttle=min(1.0, max(0.0, thr / thr_full)),
        p=fdm["velocities/p-rad_sec"], q=fdm["velocities/q-rad_sec"],
        r=fdm["velocities/r-rad_sec"], alpha=fdm["aero/alpha-rad"], beta=fdm["aero/beta-rad"],
        alpha_i=math.atan2(w, u), beta_i=math.asin(max(-1.0, min(1.0, v / vi))),
        mass=m, thrust=_engines_sum(fdm, n_eng, "thrust-lbs") if n_eng else 0.0,
        h=fdm["position/h-sl-ft"], ug=u - ua, vg=v - va, wg=w - wa,
        da=fdm[sf.aileron] if sf.aileron else 0.0, dr=fdm[sf.rudder] if sf.rudder else 0.0,
        psi=fdm["attitude/psi-rad"], u=u, v=v, w=w)


def fly_jsbsim(model: str, h: float, mach: float, maneuver: str = "steady",
               seconds: float = 10.0, turbulence: str = "none", seed: int = 0,
               dt: float = DT, label: str | None = None) -> FlightRecord:
    """Trim ``model`` at ``h`` ft and ``mach``, fly ``maneuver`` for ``seconds``; the record has
    the channels of sim.world.channels (plus da, dr, psi, u, v, w in meta["extra"])."""
    require_jsbsim()
    if maneuver not in MANEUVERS:
        raise UserError(f"unknown maneuver '{maneuver}' (choose from {', '.join(MANEUVERS)})")
    if turbulence not in TURBULENCE:
        raise UserError(f"unknown turbulence '{turbulence}' (choose from "
                        f"{', '.join(TURBULENCE)})")
    if not seconds > 0:
        raise UserError("seconds must be positive")
    thr_full = throttle_full(model, dt)
    fdm, tp = trim(model, h, mach, dt)
    sf = surfaces(fdm, model)
    n_eng = engines_of(fdm)
    ss = np.random.SeedSequence(seed)
    s_pilot, s_air = ss.spawn(2)
    # the pull-up stops short of the stall (STALL_MARGIN below the lift's peak at this Mach) and
    # EDGE_MARGIN inside the band where the lift is attached, and pulls at most PULLUP_G_SHARE
    # of the g above 1 the aircraft has there: a light aircraft's 4-5 g would zoom it below its
    # stall speed
    a_max = n_max = a_min = n_alpha = pull_g = None
    band = lift_band(model, h, mach, flown_band(mach))
    a_stall, cz_max = band.alpha_stall, band.cz_max
    # the airspeed floor: the study envelope's, or where the aircraft flies slower, its own 1-g
    # stall speed here (below it no pilot holds it in flight; J-6)
    w_lb, s_ft2 = fdm["inertia/weight-lbs"], fdm["metrics/Sw-sqft"]
    v_stall = math.sqrt(2 * w_lb / (fdm["atmosphere/rho-slugs_ft3"] * s_ft2 * max(-cz_max, 1e-3)))
    vt_min = min(ENVELOPE["vt_min"], v_stall)
    if maneuver == "pullup":
        a_max = min(a_stall - STALL_MARGIN, band.hi - EDGE_MARGIN)
        a_min = band.lo + EDGE_MARGIN
        q_trim = fdm["aero/qbar-psf"]
        n_avail = -cz_max * q_trim * s_ft2 / w_lb
        n_max = 1.0 + PULLUP_G_SHARE * max(n_avail - 1.0, 0.0)
        n_alpha = -band.cz_alpha * q_trim * s_ft2 / w_lb
        a_hi = min(a_max, tp.alpha + 14 * _DEG)
        pull_g = max(0.0, min(PULL_G_PROBE, n_max, 1.0 + n_alpha * (a_hi - tp.alpha)) - 1.0)
    gains = probe_gains(model, h, mach, dt, pull_g) if maneuver != "steady" else Gains(1, 1, 1)
    controls = pilot(maneuver, tp, gains, np.random.default_rng(s_pilot), a_max, n_max, a_min,
                     n_alpha)
    if has_property(fdm, "simulation/randomseed"):
        fdm["simulation/randomseed"] = int(s_air.generate_state(1)[0] % 2 ** 31)
    _turbulence(fdm, turbulence)
    n = int(round(seconds / dt))
    rows = []
    where = f"JSBSim '{model}' {maneuver}"
    limit = 10.0 + RUN_SECONDS_PER_SIM_S * seconds
    t_wall = time.monotonic()
    with quiet():
        for k in range(n + 1):
            t = k * dt
            row = _sample(fdm, sf, n_eng, thr_full, t)
            rows.append(row)
            _check_envelope(row, where, vt_min)
            if k == n:
                break
            e, a, r = controls(t, fdm)
            fdm["fcs/elevator-cmd-norm"] = max(-1.0, min(1.0, e))
            fdm["fcs/aileron-cmd-norm"] = max(-1.0, min(1.0, a))
            fdm["fcs/rudder-cmd-norm"] = max(-1.0, min(1.0, r))
            if not fdm.run():
                raise UserError(f"{where}: JSBSim stopped at t = {t:.3f} s")
            if k % 200 == 0 and time.monotonic() - t_wall > limit:
                raise UserError(f"{where}: the flight took longer than {limit:.0f} s")
    data = {key: np.array([r[key] for r in rows]) for key in rows[0]}
    data["vt_dot"] = np.gradient(data["vt"], data["t"])
    extra = {key: data.pop(key) for key in ("da", "dr", "psi", "u", "v", "w")}
    meta = dict(jsbsim_model=model, maneuver=maneuver, seed=seed, dt=dt, seconds=seconds,
                turbulence=turbulence, aircraft=label or Path(model).stem, h_ft=h, mach=mach,
                elevator=sf.convention, alpha_max=a_max, n_max=n_max, alpha_min=a_min,
                trim=dict(alpha=tp.alpha, de=tp.de, throttle=tp.throttle, va=tp.vt, h=h),
                gains=dict(g_per_stick=gains.g_per_stick, p_per_aileron=gains.p_per_aileron,
                           beta_per_rudder=gains.beta_per_rudder),
                extra=extra)
    assert set(data) <= set(CHANNELS)
    return FlightRecord(data, meta)


def _check_envelope(row: dict, where: str, vt_min: float = ENVELOPE["vt_min"]) -> None:
    t = row["t"]
    vals = (row["alpha"], row["az"], row["vt"], row["h"])
    if not all(math.isfinite(v) for v in vals):
        raise UserError(f"{where}: the aircraft left the flight envelope at t = {t:.2f} s "
                        "(the state is not finite)")
    lo, hi = ENVELOPE["alpha"]
    nz = -row["az"] / G
    why = None
    if not lo <= row["alpha"] <= hi:
        why = f"alpha {math.degrees(row['alpha']):.1f} deg"
    elif not ENVELOPE["nz_g"][0] <= nz <= ENVELOPE["nz_g"][1]:
        why = f"load factor {nz:.1f} g"
    elif row["vt"] < vt_min:
        why = (f"airspeed {row['vt']:.0f} ft/s, below "
               + ("the study envelope's 100 ft/s" if vt_min >= ENVELOPE["vt_min"] else
                  f"its 1-g stall speed here, {vt_min:.0f} ft/s"))
    elif row["h"] < ENVELOPE["h_min"]:
        why = f"altitude {row['h']:.0f} ft"
    if why:
        raise UserError(f"{where}: the aircraft left the flight envelope at t = {t:.2f} s ({why})")


def condition(fc: int | None, altitude: float | None, mach: float | None) -> tuple[float, float]:
    """(h ft, Mach) from a report flight condition (Table IV) or an altitude and a Mach."""
    if fc is not None:
        if altitude is not None or mach is not None:
            raise UserError("give either --fc or --altitude/--mach, not both")
        f = default_aircraft().fc(fc)
        return f.h, f.mach
    if mach is None:
        raise UserError("--jsbsim needs --fc N or --mach M (and --altitude FT, default 20000)")
    return (20000.0 if altitude is None else altitude), mach
