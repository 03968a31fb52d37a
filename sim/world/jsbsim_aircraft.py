"""The firmware's aircraft file from a JSBSim model (the C_z(alpha, Mach) relation of
Method III, Section V.1.3, and the Appendix's Table IV layout).

``extract(model)`` samples the model's aerodynamic functions with JSBSim's initial-condition
pass (``run_ic``: every model evaluated once, no time step), so at zero body rates and zero
alpha-dot: the body-z force coefficient C_z = ``forces/fbz-aero-lbs`` / (qbar S) on a grid of
alpha and Mach (at SAMPLE_ALT_FT, surfaces at zero command, automatic surfaces such as the F-16's
leading-edge flap where the model's schedule puts them), the elevator term C_z_de(M) by a finite
difference of the elevator position, the flap increment, a drag polar, and a few level-flight
trims with their Table IV derivatives (finite differences at the trim). ``format_toml`` writes
the existing aircraft-file format (docs/aircraft.md) with ``[cz] model = "table"``, which
``alpha69 fit`` and ``alpha69 run --aircraft`` read.
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.aircraft import DERIVATIVES
from alpha69.sim.world.jsbsim_model import has_property, open_model, quiet, surfaces, trim

SAMPLE_ALT_FT = 20000.0
ALPHA_DEG = tuple(range(-8, 27, 2))
MACH = (0.2, 0.4, 0.6, 0.8, 0.9, 0.95, 1.05, 1.2, 1.5, 2.0)
TRIM_POINTS = ((1, 5000.0, 0.4), (2, 20000.0, 0.7), (3, 30000.0, 0.9), (4, 35000.0, 1.2))
_DEG = math.pi / 180


class Sampler:
    """Aerodynamic coefficients of one model at a static state (run_ic)."""

    def __init__(self, model: str):
        self.model = model
        self.fdm = open_model(model)
        self.sf = surfaces(self.fdm, model)
        if has_property(self.fdm, "fcs/fbw-override"):
            self.fdm["fcs/fbw-override"] = 1        # surfaces follow the commands directly
        f = self.fdm
        self.S, self.b, self.c = f["metrics/Sw-sqft"], f["metrics/bw-ft"], f["metrics/cbarw-ft"]

    def sample(self, h, mach, alpha, beta=0.0, p=0.0, q=0.0, r=0.0, cmds=None) -> dict:
        f = self.fdm
        f["ic/h-sl-ft"], f["ic/mach"] = h, mach
        f["ic/alpha-rad"], f["ic/beta-rad"], f["ic/gamma-deg"] = alpha, beta, 0.0
        f["ic/p-rad_sec"], f["ic/q-rad_sec"], f["ic/r-rad_sec"] = p, q, r
        cmds = dict({"elevator-cmd-norm": 0.0, "aileron-cmd-norm": 0.0, "rudder-cmd-norm": 0.0,
                     "pitch-trim-cmd-norm": 0.0, "flap-cmd-norm": 0.0}, **(cmds or {}))
        for k, v in cmds.items():
            if has_property(f, f"fcs/{k}"):
                f[f"fcs/{k}"] = v
        last = None
        with quiet():
            # actuators and rate limits move only in time steps: fly half a second (the surfaces
            # move to their commands), then restore the state with run_ic, until they are still
            f.run_ic()
            for _ in range(8):
                for _ in range(100):
                    f.run()
                f.run_ic()
                pos = self.positions()
                if last is not None and max(abs(a - b) for a, b in zip(pos, last)) < 1e-6:
                    break
                last = pos
        qs = f["aero/qbar-psf"] * self.S
        de, da, dr, df = self.positions()
        return dict(cx=f["forces/fbx-aero-lbs"] / qs, cy=f["forces/fby-aero-lbs"] / qs,
                    cz=f["forces/fbz-aero-lbs"] / qs,
                    cl=f["moments/l-aero-lbsft"] / (qs * self.b),
                    cm=f["moments/m-aero-lbsft"] / (qs * self.c),
                    cn=f["moments/n-aero-lbsft"] / (qs * self.b),
                    de=de, da=da, dr=dr, df=df, qbar=f["aero/qbar-psf"],
                    vt=f["velocities/vt-fps"], rho=f["atmosphere/rho-slugs_ft3"])

    def positions(self):
        f, sf = self.fdm, self.sf
        return (f[sf.elevator], f[sf.aileron] if sf.aileron else 0.0,
                f[sf.rudder] if sf.rudder else 0.0,
                f[sf.flap] * sf.flap_scale if sf.flap else 0.0)


def _diff(s: Sampler, base: dict, key_pos: str, **kw) -> dict:
    """Coefficient changes per unit change of a surface position (finite difference)."""
    d = s.sample(**kw)
    dpos = d[key_pos] - base[key_pos]
    if abs(dpos) < 1e-5:
        return {k: 0.0 for k in ("cy", "cz", "cl", "cm", "cn")}
    return {k: (d[k] - base[k]) / dpos for k in ("cy", "cz", "cl", "cm", "cn")}


def extract(model: str, full: bool = False, check: bool = True) -> dict:
    """What the aircraft file needs, from the JSBSim model (see the module docstring); with
    ``full`` also the inertias, trims and Table IV derivatives of the 6-DOF format. ``check``:
    refuse a C_z_de the aircraft file cannot hold (docs/aircraft.md: negative)."""
    s = Sampler(model)
    f = s.fdm
    with quiet():
        f["ic/h-sl-ft"], f["ic/mach"] = SAMPLE_ALT_FT, 0.6
        f.run_ic()
    out = dict(model=model, S=s.S, b=s.b, c=s.c, W=f["inertia/weight-lbs"],
               mass=f["inertia/mass-slugs"], Ix=f["inertia/ixx-slugs_ft2"],
               Iy=f["inertia/iyy-slugs_ft2"], Iz=f["inertia/izz-slugs_ft2"],
               Ixz=f["inertia/ixz-slugs_ft2"], alpha_deg=list(ALPHA_DEG), mach=list(MACH))
    cz_de, table, cd0, kk = [], [], [], []
    for m in MACH:
        base = s.sample(SAMPLE_ALT_FT, m, 4 * _DEG)
        czde = _diff(s, base, "de", h=SAMPLE_ALT_FT, mach=m, alpha=4 * _DEG,
                     cmds={"elevator-cmd-norm": 0.5})["cz"]
        cz_de.append(czde)
        # the next sample starts from the deflected elevator: settle back at zero command
        row, cls, cds = [], [], []
        for a in ALPHA_DEG:
            d = s.sample(SAMPLE_ALT_FT, m, a * _DEG)
            cz = d["cz"] - czde * d["de"]
            row.append(cz)
            ar = a * _DEG
            cls.append(-cz * math.cos(ar) + d["cx"] * math.sin(ar))
            cds.append(-d["cx"] * math.cos(ar) - d["cz"] * math.sin(ar))
        table.append(row)
        k, c0 = np.polyfit(np.square(cls[2:10]), cds[2:10], 1)      # -4..10 deg: the polar
        cd0.append(max(float(c0), 1e-4))
        kk.append(max(float(k), 0.0))
    out.update(cz=table, cz_de=cz_de, cd0=cd0, k=kk)
    bad = [(m, v) for m, v in zip(MACH, cz_de) if not v < 0]
    if bad and check:
        m, v = bad[0]
        if abs(v) < 1e-9:
            raise UserError(f"JSBSim '{model}': {s.sf.elevator} does not change its lift (no "
                            "elevator term found, or the model keeps its elevator in another "
                            "property); the aircraft file needs C_z_de < 0 (docs/jsbsim.md)")
        raise UserError(f"JSBSim '{model}': its lift falls with a trailing-edge-down elevator "
                        f"(C_z_de = {v:+.3f} per rad at Mach {m:g}); the aircraft file needs "
                        "C_z_de < 0 (docs/aircraft.md, docs/jsbsim.md)")
    out["fcs"] = _trims(model, s) if full else []
    # flap increment at Mach 0.3 (flaps are low-speed devices), on a fresh copy: a deployed
    # flap retracts over many initial-condition passes and must not leak into other samples
    s = Sampler(model)
    out["flap"] = dict(df_ref_deg=30.0, dcz0=0.0, dcz_alpha=0.0)
    if s.sf.flap:
        b0, b8 = s.sample(10000.0, 0.3, 0.0), s.sample(10000.0, 0.3, 8 * _DEG)
        f0 = s.sample(10000.0, 0.3, 0.0, cmds={"flap-cmd-norm": 1.0})
        f8 = s.sample(10000.0, 0.3, 8 * _DEG, cmds={"flap-cmd-norm": 1.0})
        if f0["df"] > 1e-3 and f8["df"] > 1e-3:
            # each increment per unit of its own flap position (the flap may still be moving)
            inc0, inc8 = (f0["cz"] - b0["cz"]) / f0["df"], (f8["cz"] - b8["cz"]) / f8["df"]
            ref = max(f0["df"], f8["df"])
            out["flap"] = dict(df_ref_deg=math.degrees(ref), dcz0=inc0 * ref,
                               dcz_alpha=(inc8 - inc0) * ref / (8 * _DEG))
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
        base = s.sample(h, m, a0)
        de_pos = fdm["fcs/elevator-pos-rad"]
        d = {}
        da_ = _diff(s, base, "de", h=h, mach=m, alpha=a0, cmds={"elevator-cmd-norm": 0.2})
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
        fdm["fcs/throttle-cmd-norm"] = 1.0
        for _ in range(600):               # three seconds: the engine spools up
            fdm.run()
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
         f"# C_z sampled at {SAMPLE_ALT_FT:g} ft, zero rates, elevator term removed"
         + ("; the derivatives are finite differences at each trim." if full else "."),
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
