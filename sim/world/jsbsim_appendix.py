"""The report's Appendix aircraft (Table IV, sim/world/data/appendix_aircraft.toml) as a JSBSim
aircraft, generated from the aircraft file, never typed by hand (our 6-DOF,
sim.sixdof, checked against JSBSim on the same aircraft).

``write_appendix_xml(folder, fc)`` writes ``folder/appendix_fc<N>/appendix_fc<N>.xml`` with the
force and moment model of sim.world.aero for flight condition ``fc``, tabulated:
- Z: C_z(alpha, Mach) (basic + the condition's flap increment) + C_z_de(M) de, body axis;
- X: the drag polar of sim.aero (cd0(M) + k(M) C_L^2 + ..., C_L from that C_z) turned into the
  body-x coefficient, as JSBSim functions of the total C_z (exactly our cx_from_cz);
- Y, roll, pitch, yaw: the condition's Table IV derivatives, rates as p b / 2V, q c / 2V;
- thrust: an external body force T = throttle T_max(rho, M) along the thrust line, placed
  offset_z below the c.g. (the thrust moment of sim.aero);
- surfaces: ``fcs/elevator-pos-rad``, ``fcs/left-aileron-pos-rad``, ``fcs/rudder-pos-rad`` and
  ``alpha69/throttle`` set directly by the caller (no flight control system).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import Aircraft, default_aircraft
from alpha69.sim.world.atmosphere import RHO0
from alpha69.sim.world.flight import fly
from alpha69.sim.world.jsbsim_model import open_model, quiet
from alpha69.sim.world.trim import trim

_ALPHA = np.radians(np.arange(-30.0, 40.5, 0.5))


def _mach_grid(fc_mach: float, breaks=()) -> list[float]:
    """Mach breakpoints over +-30 % of the condition's Mach: fine enough that JSBSim's linear
    interpolation follows our cubic Mach curves (a 0.045 spacing was 2 % off in C_z near the
    FC-3/FC-7 transonic bend), plus the curves' own breakpoints."""
    lo, hi = max(0.05, fc_mach * 0.7), fc_mach * 1.3
    xs = set(np.round(np.linspace(lo, hi, 121), 6)) | {round(b, 6) for b in breaks if lo < b < hi}
    return sorted(float(x) for x in xs)


def _table2(rows, cols, f, row_prop="aero/alpha-rad", col_prop="velocities/mach") -> str:
    lines = ["<table>", f"  <independentVar lookup=\"row\">{row_prop}</independentVar>",
             f"  <independentVar lookup=\"column\">{col_prop}</independentVar>", "  <tableData>",
             "              " + " ".join(f"{c:.6f}" for c in cols)]
    for r in rows:
        lines.append(f"    {r:.6f} " + " ".join(f"{f(r, c):.8f}" for c in cols))
    lines += ["  </tableData>", "</table>"]
    return "\n".join(lines)


def _table1(xs, f, prop="velocities/mach") -> str:
    body = "\n".join(f"    {x:.6f} {f(x):.8f}" for x in xs)
    return (f"<table>\n  <independentVar>{prop}</independentVar>\n  <tableData>\n{body}\n"
            "  </tableData>\n</table>")


def _fn(name: str, desc: str, *factors: str) -> str:
    inner = "\n".join(factors)
    return (f"<function name=\"aero/alpha69/{name}\">\n<description>{desc}</description>\n"
            f"<product>\n<property>aero/qbar-psf</property>\n<property>metrics/Sw-sqft</property>"
            f"\n{inner}\n</product>\n</function>")


def _coefficients(am: AeroModel, f, machs, cz_tab: str, czde_tab: str) -> str:
    """The total C_z and the body-x coefficient of sim.aero.AeroModel.cx_from_cz as JSBSim
    functions: C_L = -C_z cos(alpha), C_D = cd0(M) + k(M) C_L^2 + cd_beta2 beta^2 + flap drag,
    C_x = (-C_z sin(alpha) - C_D) / cos(alpha); cd0 and k linear in Mach, held at the ends."""
    ac = am.ac
    dr, fl = ac.drag, ac.flap
    P = "<property>{}</property>".format
    V = "<value>{:.10g}</value>".format
    a, cz = P("aero/alpha-rad"), P("aero/alpha69/cz-total")
    cd0 = _table1(dr["mach"], dict(zip(dr["mach"], dr["cd0"])).get)
    kk = _table1(dr["mach"], dict(zip(dr["mach"], dr["k"])).get)
    flap_cd = fl["dcd0"] * f.df / fl["df_ref"]
    return f"""<function name="aero/alpha69/cz-total">
<sum>
{cz_tab}
<product>
{P('fcs/elevator-pos-rad')}
{czde_tab}
</product>
</sum>
</function>
<function name="aero/alpha69/cl">
<product>{V(-1.0)}{cz}<cos>{a}</cos></product>
</function>
<function name="aero/alpha69/cd">
<sum>
{cd0}
<product>
{kk}
<pow>{P('aero/alpha69/cl')}{V(2.0)}</pow>
</product>
<product>{V(dr['cd_beta2'])}{P('aero/beta-rad')}{P('aero/beta-rad')}</product>
{V(flap_cd)}
</sum>
</function>
<function name="aero/alpha69/cx">
<quotient>
<difference>
<product>{V(-1.0)}{cz}<sin>{a}</sin></product>
{P('aero/alpha69/cd')}
</difference>
<cos>{a}</cos>
</quotient>
</function>"""


def appendix_xml(fc: int, aircraft: Aircraft | None = None) -> str:
    ac = aircraft if aircraft is not None else default_aircraft()
    f = ac.fc(fc)
    am = AeroModel(ac, f)
    d = f.d
    tp = trim(fc, ac)
    machs = _mach_grid(tp.mach, list(am._cz_mach) + list(am._de_mach))
    cz_tab = _table2(_ALPHA, machs, lambda a, m: am.cz_basic(a, m)[0] + am.cz_flap(a, f.df)[0])
    czde_tab = _table1(machs, am.cz_de)
    th = ac.thrust
    eps = th["line_angle"]
    ft_in = 12.0
    P = "<property>{}</property>".format
    V = "<value>{:.10g}</value>".format
    b, c = "<property>metrics/bw-ft</property>", "<property>metrics/cbarw-ft</property>"
    axes = {
        "X": [_fn("fx", "C_x from the polar", P("aero/alpha69/cx"))],
        "Y": [_fn("cy_beta", "C_y_beta", P("aero/beta-rad"), V(d["C_y_beta"])),
              _fn("cy_da", "C_y_da", P("fcs/left-aileron-pos-rad"), V(d["C_y_da"])),
              _fn("cy_dr", "C_y_dr", P("fcs/rudder-pos-rad"), V(d["C_y_dr"]))],
        "Z": [_fn("fz", "C_z(alpha, M, de) + flap", P("aero/alpha69/cz-total"))],
        "ROLL": [_fn("cl_beta", "C_l_beta", b, P("aero/beta-rad"), V(d["C_l_beta"])),
                 _fn("cl_p", "C_l_p", b, P("aero/bi2vel"), P("velocities/p-rad_sec"),
                     V(d["C_l_p"])),
                 _fn("cl_r", "C_l_r", b, P("aero/bi2vel"), P("velocities/r-rad_sec"),
                     V(d["C_l_r"])),
                 _fn("cl_da", "C_l_da", b, P("fcs/left-aileron-pos-rad"), V(d["C_l_da"])),
                 _fn("cl_dr", "C_l_dr", b, P("fcs/rudder-pos-rad"), V(d["C_l_dr"]))],
        "PITCH": [_fn("cm0", "C_m_0", c, V(f.cm0)),
                  _fn("cm_alpha", "C_m_alpha", c, P("aero/alpha-rad"), V(d["C_m_alpha"])),
                  _fn("cm_de", "C_m_de", c, P("fcs/elevator-pos-rad"), V(d["C_m_de"])),
                  _fn("cm_q", "C_m_q", c, P("aero/ci2vel"), P("velocities/q-rad_sec"),
                      V(d["C_m_q"]))],
        "YAW": [_fn("cn_beta", "C_n_beta", b, P("aero/beta-rad"), V(d["C_n_beta"])),
                _fn("cn_p", "C_n_p", b, P("aero/bi2vel"), P("velocities/p-rad_sec"),
                    V(d["C_n_p"])),
                _fn("cn_r", "C_n_r", b, P("aero/bi2vel"), P("velocities/r-rad_sec"),
                    V(d["C_n_r"])),
                _fn("cn_da", "C_n_da", b, P("fcs/left-aileron-pos-rad"), V(d["C_n_da"])),
                _fn("cn_dr", "C_n_dr", b, P("fcs/rudder-pos-rad"), V(d["C_n_dr"]))],
    }
    aero = _coefficients(am, f, machs, cz_tab, czde_tab) + "\n" + "\n".join(
        f"<axis name=\"{k}\">\n" + "\n".join(v) + "\n</axis>" for k, v in axes.items())
    thrust = (f"<product>\n{P('alpha69/throttle')}\n{V(th['tmax_sl'])}\n<pow>\n<quotient>\n"
              f"{P('atmosphere/rho-slugs_ft3')}\n{V(RHO0)}\n</quotient>\n"
              f"{V(th['density_exponent'])}\n</pow>\n<sum>\n{V(1.0)}\n<product>\n"
              f"{V(th['mach_gain'])}\n{P('velocities/mach')}\n</product>\n</sum>\n</product>")
    return f"""<?xml version="1.0"?>
<!-- Generated by alpha69 (sim/world/jsbsim_appendix.py) from {Path(ac.path).name},
     flight condition {fc}. Do not edit: regenerate. -->
<fdm_config name="appendix_fc{fc}" version="2.0" release="ALPHA">
<metrics>
  <wingarea unit="FT2">{ac.S}</wingarea>
  <wingspan unit="FT">{ac.b}</wingspan>
  <chord unit="FT">{ac.c}</chord>
  <location name="AERORP" unit="IN"><x>0</x><y>0</y><z>0</z></location>
  <location name="EYEPOINT" unit="IN"><x>0</x><y>0</y><z>0</z></location>
  <location name="VRP" unit="IN"><x>0</x><y>0</y><z>0</z></location>
</metrics>
<mass_balance negated_crossproduct_inertia="false">
  <ixx unit="SLUG*FT2">{ac.Ix}</ixx>
  <iyy unit="SLUG*FT2">{ac.Iy}</iyy>
  <izz unit="SLUG*FT2">{ac.Iz}</izz>
  <ixz unit="SLUG*FT2">{ac.Ixz}</ixz>
  <emptywt unit="SLUG">{ac.mass}</emptywt>
  <location name="CG" unit="IN"><x>0</x><y>0</y><z>0</z></location>
</mass_balance>
<ground_reactions/>
<propulsion/>
<external_reactions>
  <property>alpha69/throttle</property>
  <force name="thrust" frame="BODY">
    <function>{thrust}</function>
    <location unit="IN"><x>0</x><y>0</y><z>{-th['offset_z'] * ft_in:.6f}</z></location>
    <direction><x>{math.cos(eps):.10f}</x><y>0</y><z>{-math.sin(eps):.10f}</z></direction>
  </force>
</external_reactions>
<aerodynamics>
{aero}
</aerodynamics>
</fdm_config>
"""


def write_appendix_xml(folder: str | Path, fc: int, aircraft: Aircraft | None = None) -> Path:
    """Write the generated model; returns the XML path (``DIR/NAME/NAME.xml``)."""
    name = f"appendix_fc{fc}"
    d = Path(folder) / name
    d.mkdir(parents=True, exist_ok=True)
    p = d / f"{name}.xml"
    p.write_text(appendix_xml(fc, aircraft))
    return p


# --- the cross-check ---------------------------------------------------------------------------

COMPARED = ("alpha", "q", "theta", "az", "vt")
LATERAL = ("phi", "beta", "p", "r")      # compared too: they check the lateral model and Ixz


def crosscheck(fc: int, maneuver: str, seconds: float = 8.0, dt: float = 1 / 400,
               folder: str | Path | None = None) -> dict:
    """Fly ``maneuver`` at ``fc`` with our 6-DOF (sim.world.flight.fly, still air), replay its
    surface and throttle histories open loop into the generated JSBSim aircraft started from the
    same trimmed state, and compare. Returns {"t", "ours", "jsbsim", "max_diff"} (Python units).

    JSBSim flies a round, rotating Earth; the start is placed at 45 deg latitude, where its
    effective gravity is closest to the g = 32.174 ft/s^2 of our flat Earth."""
    ours = fly(fc, maneuver, seconds=seconds, dt=dt)
    tp = trim(fc)
    ex = ours.meta["extra"]
    t = ours["t"]
    with tempfile.TemporaryDirectory() as tmp:
        p = write_appendix_xml(folder or tmp, fc)
        fdm = open_model(str(p), dt)
    fdm["ic/h-sl-ft"], fdm["ic/vt-fps"], fdm["ic/alpha-rad"] = tp.h, tp.va, tp.alpha
    fdm["ic/beta-rad"], fdm["ic/gamma-deg"], fdm["ic/lat-geod-deg"] = 0.0, 0.0, 45.0
    fdm["ic/psi-true-deg"] = 0.0

    def set_controls(k):
        # the surfaces at the middle of the step (our RK4 sees them continuously)
        j = min(k + 1, len(t) - 1)
        fdm["fcs/elevator-pos-rad"] = 0.5 * (ours["de"][k] + ours["de"][j])
        fdm["fcs/left-aileron-pos-rad"] = 0.5 * (ex["da"][k] + ex["da"][j])
        fdm["fcs/rudder-pos-rad"] = 0.5 * (ex["dr"][k] + ex["dr"][j])
        fdm["alpha69/throttle"] = 0.5 * (ours["throttle"][k] + ours["throttle"][j])

    js = {k: np.empty(len(t)) for k in COMPARED + LATERAL}
    with quiet():
        set_controls(0)
        fdm.run_ic()
        for k in range(len(t)):
            m = fdm["inertia/mass-slugs"]
            js["alpha"][k], js["q"][k] = fdm["aero/alpha-rad"], fdm["velocities/q-rad_sec"]
            js["theta"][k], js["vt"][k] = fdm["attitude/theta-rad"], fdm["velocities/vt-fps"]
            js["az"][k] = fdm["forces/fbz-total-lbs"] / m
            js["phi"][k], js["beta"][k] = fdm["attitude/phi-rad"], fdm["aero/beta-rad"]
            js["p"][k], js["r"][k] = fdm["velocities/p-rad_sec"], fdm["velocities/r-rad_sec"]
            if k + 1 < len(t):
                set_controls(k)
                fdm.run()
    diff = {k: float(np.max(np.abs(js[k] - ours[k]))) for k in COMPARED + LATERAL}
    return dict(t=t, ours={k: ours[k] for k in COMPARED + LATERAL}, jsbsim=js, max_diff=diff)
