"""The firmware's aircraft file from a JSBSim model (the C_z(alpha, Mach) relation of
Method III, Section V.1.3, and the Appendix's Table IV layout).

``extract(model, mach_range, altitudes)`` samples the model's aerodynamic functions with
JSBSim's initial-condition pass (``run_ic``: every model evaluated once, no time step), so at
zero body rates, zero alpha-dot (``Sampler._zero_alphadot``), in the configuration flown (gear
up, engines running at full throttle), with the flight-control system bypassed: the elevator the
lift reads (sim.world.jsbsim_xml) is driven directly (``jsbsim_model.Drive``), in the sign
convention the model's pitching moment gives (``jsbsim_model.elevator_convention``), and the
automatic surfaces (the F-16's leading-edge flap) sit at their schedule (JSBSim's trim status).
The body-z force coefficient C_z = ``forces/fbz-aero-lbs`` / (qbar S) is sampled at the elevator
at zero, every ALPHA_STEP_DEG of alpha and at most MACH_STEP of Mach over the band to be flown,
at each altitude flown (the table is their mean); C_z_de(M) by a central difference of the
elevator; the flap increment, a drag polar, and with ``full`` a few level-flight trims with
their Table IV derivatives. ``format_toml`` writes the aircraft-file format (docs/aircraft.md)
with ``[cz] model = "table"`` and, in its header, the convention and the sampling used.
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.aircraft import DERIVATIVES
from alpha69.sim.world.jsbsim_model import (engines_of, flight_configuration, has_property,
                                             held, open_model, quiet, start_engines)
from alpha69.sim.world.jsbsim_trim import Drive, surfaces, trim
from alpha69.sim.world.jsbsim_xml import read_model

ALPHA_DEG = tuple(range(-8, 27))          # 1 deg: the "at most 1 deg of alpha"
MACH_STEP = 0.025
DEFAULT_MACH = (0.2, 0.9)                 # a band when none is given (the CLI gives one)
DEFAULT_ALT_FT = (20000.0,)
DE_STEP = 2 * math.pi / 180               # the elevator's finite difference (rad)
DE_ALPHAS_DEG = (0.0, 4.0, 8.0)           # C_z_de(M): the mean of these alphas' differences
Q_STEP = 0.05                             # rad/s: the pitch rate's finite difference (C_z_q)
ADOT_PHI_DEG = 180.0                      # the second, upside-down state (zero alpha-dot)
TRIM_POINTS = ((1, 5000.0, 0.4), (2, 20000.0, 0.7), (3, 30000.0, 0.9), (4, 35000.0, 1.2))
# a flap no command moves, which the flight-control system makes from other surfaces: its
# increment sampled with the node held at FLAP_HELD_DEG, and its travel +-FLAP_BOTH_DEG (the
# F-16's flaperon-mix reached -24..+32 deg in its fleet doublet; the flap word's full scale is a
# quarter more, 50 deg)
FLAP_HELD_DEG = 10.0
FLAP_BOTH_DEG = 40.0
_DEG = math.pi / 180


def mach_grid(lo: float, hi: float, step: float = MACH_STEP) -> list[float]:
    """lo..hi in equal steps of at most ``step`` (both ends included)."""
    n = max(1, int(math.ceil((hi - lo) / step - 1e-9)))
    return [round(float(m), 6) for m in np.linspace(lo, hi, n + 1)]


class Sampler:
    """Aerodynamic coefficients of one model at a static state (run_ic), the elevator driven."""

    def __init__(self, model: str):
        self.model = model
        self.fdm = open_model(model)
        self.sf = surfaces(self.fdm, model)
        self.drive = Drive(self.fdm, self.sf)
        f = self.fdm
        self.S, self.b, self.c = f["metrics/Sw-sqft"], f["metrics/bw-ft"], f["metrics/cbarw-ft"]
        self.adot, self.engines = read_model(model).reads_alphadot, engines_of(f)
        flight_configuration(f, self.engines)

    def sample(self, h, mach, alpha, de=0.0, beta=0.0, p=0.0, q=0.0, r=0.0, cmds=None) -> dict:
        """The coefficients at ``alpha``, ``mach``, ``h``, the elevator at ``de`` (rad, the
        file's convention); ``cmds``: other surfaces' normalised commands (flown to)."""
        f = self.fdm
        self.drive.set(de)
        f["ic/h-sl-ft"], f["ic/mach"] = h, mach
        f["ic/alpha-rad"], f["ic/beta-rad"], f["ic/gamma-deg"] = alpha, beta, 0.0
        f["ic/p-rad_sec"], f["ic/q-rad_sec"], f["ic/r-rad_sec"] = p, q, r
        cmds = dict({"aileron-cmd-norm": 0.0, "rudder-cmd-norm": 0.0, "flap-cmd-norm": 0.0},
                    **(cmds or {}))
        moved = False
        for k, v in cmds.items():
            if has_property(f, f"fcs/{k}"):
                moved |= v != 0.0 or f[f"fcs/{k}"] != v
                f[f"fcs/{k}"] = v
        with quiet():
            f.set_trim_status(True)             # actuators at their input at once
            f.run_ic()
            f.run_ic()
            last = None
            # commanded surfaces other than the elevator move through their actuators: fly half
            # a second and restore the state with run_ic, until they are still
            for _ in range(8 if moved else 0):
                for _ in range(100):
                    f.run()
                f.run_ic()
                pos = self.positions()
                if last is not None and max(abs(a - b) for a, b in zip(pos, last)) < 1e-6:
                    break
                last = pos
        de_, da, dr, df = self.positions()
        out = dict(self._coefficients(), de=de_, da=da, dr=dr, df=df, qbar=f["aero/qbar-psf"],
                   vt=f["velocities/vt-fps"], rho=f["atmosphere/rho-slugs_ft3"])
        if self.adot:
            out.update(self._zero_alphadot(out))
        if not all(math.isfinite(v) for v in out.values()):
            bad = next(k for k, v in out.items() if not math.isfinite(v))
            raise UserError(f"JSBSim '{self.model}': its aerodynamics give a non-finite (NaN) "
                            f"{bad} at alpha {math.degrees(alpha):.0f} deg, Mach {mach:g}, "
                            f"{h:g} ft")
        return out

    def _coefficients(self) -> dict:
        f = self.fdm
        qs = f["aero/qbar-psf"] * self.S
        return dict(cx=f["forces/fbx-aero-lbs"] / qs, cy=f["forces/fby-aero-lbs"] / qs,
                    cz=f["forces/fbz-aero-lbs"] / qs, cl=f["moments/l-aero-lbsft"] / (qs * self.b),
                    cm=f["moments/m-aero-lbsft"] / (qs * self.c),
                    cn=f["moments/n-aero-lbsft"] / (qs * self.b))

    def _zero_alphadot(self, first: dict) -> dict:
        """The coefficients at zero alpha-dot: JSBSim's alpha-dot at a static state is that of
        its unbalanced accelerations (the c310's at 8 deg: -0.33 rad/s, C_L_adot lift 0.010),
        so the state is evaluated again upside down (gravity's wdot reversed) and every
        coefficient extrapolated linearly (the models' alpha-dot terms are) to alpha-dot 0."""
        f = self.fdm
        a1 = f["aero/alphadot-rad_sec"]
        f["ic/phi-deg"] = ADOT_PHI_DEG
        with quiet():
            f.run_ic()
            f.run_ic()
        second, a2 = self._coefficients(), f["aero/alphadot-rad_sec"]
        f["ic/phi-deg"] = 0.0
        if abs(a2 - a1) < 1e-9:
            return {}
        return {k: first[k] - a1 * (second[k] - first[k]) / (a2 - a1) for k in second}

    def positions(self):
        f, sf = self.fdm, self.sf
        return (sf.de(f), f[sf.aileron] if sf.aileron else 0.0,
                f[sf.rudder] if sf.rudder else 0.0, sf.df(f))


def stall(model: str, h: float, mach: float) -> tuple[float, float]:
    """(alpha (rad), C_z) of the peak lift at ``h``, ``mach``: the most negative sampled C_z."""
    s = Sampler(model)
    cz = [s.sample(h, mach, a * _DEG)["cz"] for a in ALPHA_DEG]
    i = int(np.argmin(cz))
    return ALPHA_DEG[i] * _DEG, float(cz[i])


def _diff(s: Sampler, base: dict, key_pos: str, **kw) -> dict:
    """Coefficient changes per unit change of a surface position (finite difference)."""
    d = s.sample(**kw)
    dpos = d[key_pos] - base[key_pos]
    if abs(dpos) < 1e-5:
        return {k: 0.0 for k in ("cy", "cz", "cl", "cm", "cn")}
    return {k: (d[k] - base[k]) / dpos for k in ("cy", "cz", "cl", "cm", "cn")}


def _cz_de(s: Sampler, h: float, m: float) -> dict:
    """dC/d de (per rad, the file's convention) at Mach ``m``: central differences of the
    driven elevator, the mean over DE_ALPHAS_DEG."""
    out = {k: 0.0 for k in ("cz", "cm")}
    for a in DE_ALPHAS_DEG:
        up = s.sample(h, m, a * _DEG, de=DE_STEP)
        dn = s.sample(h, m, a * _DEG, de=-DE_STEP)
        for k in out:
            out[k] += (up[k] - dn[k]) / (2 * DE_STEP) / len(DE_ALPHAS_DEG)
    return out


def _cz_q(s: Sampler, alts, m: float) -> float:
    """dC_z / d(q c / 2V) (per rad) at Mach ``m``, the mean over DE_ALPHAS_DEG and ``alts``:
    the model's pitch-rate lift (C_L_q), which eq. (36) leaves out (the fit's option,
    ``--pitch-rate``)."""
    vals = []
    for h in alts:
        for a in DE_ALPHAS_DEG:
            up = s.sample(h, m, a * _DEG, q=Q_STEP)
            dn = s.sample(h, m, a * _DEG, q=-Q_STEP)
            vals.append((up["cz"] - dn["cz"]) / (2 * Q_STEP * s.c / (2 * up["vt"])))
    return float(np.mean(vals))


def _monotonic_check(model: str, alphas, rows, machs) -> None:
    """Method III inverts C_z in alpha: the sampled lift must rise with alpha near zero."""
    for m, row in zip(machs, rows):
        i0 = list(alphas).index(0)
        if not row[i0 + 2] < row[i0 - 2]:
            raise UserError(f"JSBSim '{model}': its C_z (forces/fbz-aero-lbs / qbar S) does not "
                            f"fall with alpha near zero at Mach {m:g} (no lift slope)")


def extract(model: str, full: bool = False, check: bool = True, mach_range=None,
            altitudes=None) -> dict:
    """What the aircraft file needs, from the JSBSim model (see the module docstring), C_z
    sampled over ``mach_range`` (default DEFAULT_MACH) at ``altitudes`` (ft; their mean); with
    ``full`` also the inertias, trims and Table IV derivatives of the 6-DOF format. ``check``:
    refuse a C_z_de the aircraft file cannot hold (docs/aircraft.md: negative)."""
    lo, hi = mach_range or DEFAULT_MACH
    if not 0 < lo < hi < 5:
        raise UserError(f"JSBSim '{model}': Mach range {lo:g}..{hi:g} is not within 0..5")
    machs = mach_grid(lo, hi)
    alts = list(altitudes or DEFAULT_ALT_FT)
    s = Sampler(model)
    f = s.fdm
    with quiet():
        f["ic/h-sl-ft"], f["ic/mach"] = alts[0], machs[0]
        f.run_ic()
    out = dict(model=model, S=s.S, b=s.b, c=s.c, W=f["inertia/weight-lbs"],
               mass=f["inertia/mass-slugs"], Ix=f["inertia/ixx-slugs_ft2"],
               Iy=f["inertia/iyy-slugs_ft2"], Iz=f["inertia/izz-slugs_ft2"],
               Ixz=f["inertia/ixz-slugs_ft2"], alpha_deg=list(ALPHA_DEG), mach=machs,
               altitudes=alts, convention=s.sf.convention)
    cz_de, table, cd0, kk, spread = [], [], [], [], 0.0
    for m in machs:
        cz_de.append(float(np.mean([_cz_de(s, h, m)["cz"] for h in alts])))
        per_alt = []
        for h in alts:
            per_alt.append([s.sample(h, m, a * _DEG) for a in ALPHA_DEG])
        czs = np.array([[d["cz"] for d in row] for row in per_alt])
        spread = max(spread, float(np.ptp(czs, axis=0).max()))
        row = list(czs.mean(axis=0))
        table.append(row)
        cls, cds = [], []
        for a, d in zip(ALPHA_DEG, per_alt[0]):
            ar = a * _DEG
            cls.append(-d["cz"] * math.cos(ar) + d["cx"] * math.sin(ar))
            cds.append(-d["cx"] * math.cos(ar) - d["cz"] * math.sin(ar))
        sel = [i for i, a in enumerate(ALPHA_DEG) if -4 <= a <= 10]      # the polar
        k, c0 = np.polyfit(np.square([cls[i] for i in sel]), [cds[i] for i in sel], 1)
        cd0.append(max(float(c0), 1e-4))
        kk.append(max(float(k), 0.0))
    _monotonic_check(model, ALPHA_DEG, table, machs)
    out.update(cz=table, cz_de=cz_de, cd0=cd0, k=kk, alt_spread=spread,
               C_z_q=_cz_q(s, alts, machs[len(machs) // 2]))
    bad = [(m, v) for m, v in zip(machs, cz_de) if not v < 0]
    if bad and check:
        m, v = bad[0]
        if abs(v) < 1e-9:
            raise UserError(f"JSBSim '{model}': {s.sf.elevator} does not change its lift at "
                            f"Mach {m:g} (driven directly, the flight-control system bypassed); "
                            "the aircraft file needs C_z_de < 0 (docs/jsbsim.md)")
        raise UserError(f"JSBSim '{model}': C_z_de changes sign across the band ({v:+.3f} per "
                        f"rad at Mach {m:g}, {s.sf.convention}); the aircraft file needs one "
                        "sign, C_z_de < 0 (docs/aircraft.md, docs/jsbsim.md)")
    s.drive.release()
    out["fcs"] = _trims(model, Sampler(model)) if full else []
    # flap increment at Mach 0.3 (flaps are low-speed devices), on a fresh copy: a deployed
    # flap retracts over many initial-condition passes and must not leak into other samples
    s = Sampler(model)
    out["flap"] = dict(df_ref_deg=30.0, dcz0=0.0, dcz_alpha=0.0, both_ways=False)
    if s.sf.flap:
        b0, b8 = s.sample(10000.0, 0.3, 0.0), s.sample(10000.0, 0.3, 8 * _DEG)
        f0 = s.sample(10000.0, 0.3, 0.0, cmds={"flap-cmd-norm": 1.0})
        f8 = s.sample(10000.0, 0.3, 8 * _DEG, cmds={"flap-cmd-norm": 1.0})
        if not (f0["df"] > 1e-3 and f8["df"] > 1e-3):
            # no flap command moves it: a position the flight-control system makes from other
            # surfaces (the F-16's flaperon-mix, from its aileron), which moves both ways in
            # flight; its increment with the node held where we put it (J-15)
            with held(s.fdm, s.sf.flap, s.sf.flap_travel.from_rad(FLAP_HELD_DEG * _DEG)):
                f0, f8 = s.sample(10000.0, 0.3, 0.0), s.sample(10000.0, 0.3, 8 * _DEG)
            out["flap"]["both_ways"] = f0["df"] > 1e-3 and f8["df"] > 1e-3
        if f0["df"] > 1e-3 and f8["df"] > 1e-3:
            # each increment per unit of its own flap position (the flap may still be moving)
            inc0, inc8 = (f0["cz"] - b0["cz"]) / f0["df"], (f8["cz"] - b8["cz"]) / f8["df"]
            ref = max(f0["df"], f8["df"])
            out["flap"].update(df_ref_deg=math.degrees(ref), dcz0=inc0 * ref,
                               dcz_alpha=(inc8 - inc0) * ref / (8 * _DEG))
    s.drive.release()
    out["thrust"] = _thrust(model)
    return out


def _trims(model: str, s: Sampler) -> list[dict]:
    fcs = []
    for n, h, m in TRIM_POINTS:
        try:
            fdm, tp = trim(model, h, m)
        except UserError:
            continue                      # outside this model's envelope: fewer conditions
        a0 = tp.alpha
        de_pos = tp.de
        d = {}
        da_ = {k: v for k, v in _cz_de(s, h, m).items()}
        base = s.sample(h, m, a0)
        up = s.sample(h, m, a0 + 1 * _DEG)
        d["C_z_de"], d["C_m_de"] = da_["cz"], da_["cm"]
        d["C_m_alpha"] = (up["cm"] - base["cm"]) / _DEG
        qs = s.sample(h, m, a0, q=0.05)
        d["C_m_q"] = (qs["cm"] - base["cm"]) / (0.05 * s.c / (2 * base["vt"]))
        bs = s.sample(h, m, a0, beta=1 * _DEG)
        for k, c in (("C_y_beta", "cy"), ("C_l_beta", "cl"), ("C_n_beta", "cn")):
            d[k] = (bs[c] - base[c]) / _DEG
        for rate, key in (("p", "p"), ("r", "r")):
            rs = s.sample(h, m, a0, **{rate: 0.05})
            hat = 0.05 * s.b / (2 * base["vt"])
            d[f"C_l_{key}"] = (rs["cl"] - base["cl"]) / hat
            d[f"C_n_{key}"] = (rs["cn"] - base["cn"]) / hat
        ail = _diff(s, s.sample(h, m, a0), "da", h=h, mach=m, alpha=a0,
                    cmds={"aileron-cmd-norm": 0.3})
        rud = _diff(s, s.sample(h, m, a0), "dr", h=h, mach=m, alpha=a0,
                    cmds={"rudder-cmd-norm": 0.3})
        d.update(C_y_da=ail["cy"], C_l_da=ail["cl"], C_n_da=ail["cn"],
                 C_y_dr=rud["cy"], C_l_dr=rud["cl"], C_n_dr=rud["cn"])
        cm0 = base["cm"] - d["C_m_alpha"] * a0 - d["C_m_de"] * base["de"]
        fcs.append(dict(id=n, h_ft=h, mach=m, rho=base["rho"], va=tp.vt, q=base["qbar"],
                        alpha0_deg=math.degrees(a0), de0_deg=math.degrees(de_pos),
                        C_m_0=cm0, d={k: d[k] for k in DERIVATIVES}))
    if not fcs:
        raise UserError(f"JSBSim '{model}': no level-flight trim at any of "
                        f"{', '.join(f'{h:g} ft Mach {m:g}' for _, h, m in TRIM_POINTS)}")
    return fcs


def _thrust(model: str) -> dict:
    """Full-throttle thrust near sea level and the thrust line's angle (from the body-axis
    propulsion forces); Z thrust is what Method III needs (eq. 36)."""
    fdm = open_model(model)
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 2000.0, 0.4
    with quiet():
        fdm["propulsion/set-running"] = -1
        fdm.run_ic()
        start_engines(fdm)
        fdm["fcs/throttle-cmd-norm"] = 1.0
        for _ in range(600):               # three seconds: the engine spools up
            fdm.run()
    if not engines_of(fdm):                # no engine (a glider): no thrust
        fx = fz = 0.0
    else:
        fx, fz = fdm["forces/fbx-prop-lbs"], fdm["forces/fbz-prop-lbs"]
    t = math.hypot(fx, fz)
    angle = math.degrees(math.atan2(-fz, fx)) if t > 0 else 0.0
    return dict(tmax_sl_lb=max(t, 1.0), density_exponent=0.7, mach_gain=0.0,
                line_angle_deg=angle, offset_z_ft=0.0)


def _nums(xs, fmt="{:.6g}") -> str:
    return "[" + ", ".join(fmt.format(x) for x in xs) + "]"


def format_toml(d: dict) -> str:
    """The aircraft TOML of an :func:`extract` result: the firmware aircraft file
    (docs/aircraft.md: no flight conditions) or, when ``d`` has trims, the full 6-DOF format."""
    full = bool(d["fcs"])
    L = [f"# Extracted from the JSBSim model '{d['model']}' by alpha69 jsbsim-aircraft "
         "(docs/jsbsim.md).",
         f"# C_z sampled at {', '.join(f'{h:g}' for h in d['altitudes'])} ft (the mean; they "
         f"differ by up to {d['alt_spread']:.2g}), Mach {d['mach'][0]:g}..{d['mach'][-1]:g} in "
         f"steps of {d['mach'][1] - d['mach'][0] if len(d['mach']) > 1 else 0:.4g}, alpha "
         f"{d['alpha_deg'][0]:g}..{d['alpha_deg'][-1]:g} deg by 1 deg, zero rates and alpha-dot, "
         "gear up, engines at full throttle,",
         "# the elevator at zero and driven directly (the flight-control system bypassed)"
         + ("; the derivatives are finite differences at each trim." if full else "."),
         f"# elevator convention: {d['convention']}",
         f"# pitch-rate lift: C_z_q = {d.get('C_z_q', 0.0):.4g} per rad of q c/(2V), chord "
         f"{d['c']:.4g} ft at Mach {d['mach'][len(d['mach']) // 2]:g} (beyond the report: "
         "fit --pitch-rate)",
         "format = 1", f'name = "JSBSim {d["model"]}"', "", "[constants]",
         f"S_ft2 = {d['S']:.6g}", f"W_lb = {d['W']:.6g}"]
    if full:
        L += [f"b_ft = {d['b']:.6g}", f"c_ft = {d['c']:.6g}", f"mass_slug = {d['mass']:.6g}",
              f"Ix_slugft2 = {d['Ix']:.6g}", f"Iy_slugft2 = {d['Iy']:.6g}",
              f"Iz_slugft2 = {d['Iz']:.6g}", f"Ixz_slugft2 = {d['Ixz']:.6g}"]
    L += ["", "[cz]", 'model = "table"', f"mach = {_nums(d['mach'])}",
          f"alpha_deg = {_nums(d['alpha_deg'])}", "cz = ["]
    L += [f"  {_nums(row)}," for row in d["cz"]]
    L += ["]"]
    if not full:
        L += ["", "[elevator]", f"mach = {_nums(d['mach'])}", f"C_z_de = {_nums(d['cz_de'])}"]
    fl = d["flap"]
    L += ["", "[flap]", f"df_ref_deg = {fl['df_ref_deg']:.6g}", f"dcz0 = {fl['dcz0']:.6g}",
          f"dcz_alpha = {fl['dcz_alpha']:.6g}", "dcd0 = 0.0"]
    if full:
        L += ["", "[drag]", f"mach = {_nums(d['mach'])}", f"cd0 = {_nums(d['cd0'])}",
              f"k = {_nums(d['k'])}", "cd_beta2 = 0.0"]
    L += ["", "[thrust]"]
    L += [f"{k} = {v:.6g}" for k, v in d["thrust"].items() if full or k != "offset_z_ft"]
    L += ["", "[limits]"]
    if full:
        L += ["de_deg = [-25.0, 25.0]", "da_deg = [-21.5, 21.5]", "dr_deg = [-30.0, 30.0]",
              "throttle = [0.0, 1.0]"]
    if fl.get("both_ways"):      # a flap the flight-control system moves both ways (J-15)
        L += [f"df_deg = [{-FLAP_BOTH_DEG:.6g}, {FLAP_BOTH_DEG:.6g}]"]
    else:
        L += [f"df_deg = [0.0, {max(fl['df_ref_deg'], 1.0):.6g}]"]
    for fc in d["fcs"]:
        a = math.radians(fc["alpha0_deg"])
        L += ["", "[[flight_condition]]", f"id = {fc['id']}", f"h_ft = {fc['h_ft']:g}",
              f"mach = {fc['mach']:g}", f"rho_slugft3 = {fc['rho']:.6g}",
              f"va_fps = {fc['va']:.6g}", f"q_psf = {fc['q']:.6g}",
              f"alpha0_deg = {fc['alpha0_deg']:.6g}", f"u0_fps = {fc['va'] * math.cos(a):.6g}",
              f"w0_fps = {fc['va'] * math.sin(a):.6g}", f"de0_deg = {fc['de0_deg']:.6g}",
              "df_deg = 0.0", f"C_m_0 = {fc['C_m_0']:.6g}"]
        L += [f"{k} = {v:.6g}" for k, v in fc["d"].items()]
    return "\n".join(L) + "\n"
