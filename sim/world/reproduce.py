"""Reproduce the report's numerical results with our models, side by side (``alpha69 reproduce``).

What is reproduced (AFFDL-TR-69-93 section numbers):

* Table I (IV.2): the alpha error at trim from a 5-percent error in one sensor or parameter, six
  flight conditions, three methods; cells placed as explained in :data:`TABLE_I_PLACEMENT`.
* Eq. (57) (IV.3.2): the RMS sensitivity of Method III to 1-percent errors in all seven
  sensors/parameters (report: 0.20 deg at FC-1, 0.034 deg at FC-3).
* The turbulence table of III.3 (Methods I and II in turbulence at FC-1 and FC-3).
* The side-slip approximation errors of Figures 5-6 (III.4).
* Checks of our own: float Method III with perfect sensors in still air recovers the true alpha
  through every maneuver; in turbulence it stays on the true alpha while Methods I and II show
  the gust (inertial vs air-mass) error; the dynamic 5-percent sensor-error study of Figures 12-18.

Every number on our side comes from running the models (trim, 6-DOF flight, sensors, float
methods); nothing is fitted to the report here. ``build_report()`` returns the Markdown of
``docs/reproduction.md``; ``make_plots(dir)`` writes Figures 11-18-style PNGs.
"""

from __future__ import annotations

import math
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from alpha69.sim.world import methods as M
from alpha69.sim.world.channels import G, FlightRecord

__all__ = [
    "REPORT_TABLE_I", "TABLE_I_COLUMNS", "TABLE_I_PLACEMENT", "REPORT_EQ57", "REPORT_TURBULENCE",
    "TrimSensors", "trim_sensors", "method_alphas", "table_i", "eq57", "eq57_from_cells",
    "sideslip_errors", "turbulence_table", "method3_recovery", "sensor_error_study",
    "build_report", "make_plots", "run",
]

_DEG = 180.0 / math.pi
FCS = (1, 3, 7, 8, 10, 11)

# --- the report's numbers ---------------------------------------------------------------------

# Table I as we place the OCR'd cells (degrees of alpha error for a 5 % error). Columns:
# Method I: theta; Method II: Ax, Az; Method III: T'z (thrust Z term), de, qbar, m, C_z_de, Az,
# C_z(alpha).
REPORT_TABLE_I: dict[int, dict] = {
    1: dict(alpha=11.2, I={"theta": 0.560}, II={"ax": 0.544, "az": 0.479},
            III={"tz": 0.046, "de": 0.054, "q": 0.506, "m": 0.482, "czde": 0.054, "az": 0.460,
                 "cz": 0.533}),
    3: dict(alpha=2.1, I={"theta": 0.105}, II={"ax": 0.105, "az": 0.100},
            III={"tz": 0.058, "de": 0.018, "q": 0.086, "m": 0.082, "czde": 0.018, "az": 0.028,
                 "cz": 0.100}),
    7: dict(alpha=2.9, I={"theta": 0.145}, II={"ax": 0.145, "az": 0.138},
            III={"tz": 0.099, "de": 0.016, "q": 0.128, "m": 0.123, "czde": 0.016, "az": 0.028,
                 "cz": 0.139}),
    8: dict(alpha=7.5, I={"theta": 0.375}, II={"ax": 0.375, "az": 0.354},
            III={"tz": 0.046, "de": 0.038, "q": 0.337, "m": 0.322, "czde": 0.038, "az": 0.290,
                 "cz": 0.358}),
    10: dict(alpha=7.5, I={"theta": 0.375}, II={"ax": 0.375, "az": 0.354},
             III={"tz": 0.206, "de": 0.019, "q": 0.355, "m": 0.339, "czde": 0.019, "az": 0.560,
                  "cz": 0.358}),
    11: dict(alpha=0.8, I={"theta": 0.040}, II={"ax": 0.040, "az": 0.039},
             III={"tz": 0.023, "de": 0.009, "q": 0.031, "m": 0.030, "czde": 0.009, "az": 0.053,
                  "cz": 0.038}),
}
TABLE_I_COLUMNS = (("I", "theta"), ("II", "ax"), ("II", "az"), ("III", "tz"), ("III", "de"),
                   ("III", "q"), ("III", "m"), ("III", "czde"), ("III", "az"), ("III", "cz"))
_COLUMN_LABEL = {"theta": "theta", "ax": "Ax_cg", "az": "Az_cg", "tz": "T'z (Z thrust)",
                 "de": "delta_e", "q": "qbar", "m": "mass", "czde": "C_z_de",
                 "cz": "C_z(alpha)", "ay": "Ay_cg", "phi": "phi", "hdot": "hdot",
                 "vt": "V_a", "vt_dot": "V_a dot", "beta": "beta"}

TABLE_I_PLACEMENT = """\
Our copy of Table I is an OCR of a table whose Method II and III rows were merged: for each
flight condition the "II" line carries eight numbers under the nine column headings theta ... C_z(alpha),
and the "III" line one or two numbers under the last headings. We place them so:

* Method I has only the theta column: the first number (0.560 at FC-1). Eq. (47) says Method I's
  static alpha is theta itself, so a 5 % theta error must be 5 % of alpha: 0.05 x 11.2 = 0.560,
  0.05 x 2.1 = 0.105, ... which every flight condition's first number is.
* Method II uses Ax and Az only (eq. 48): the "II" line's first number is its Ax cell (eq. 48
  gives alpha - atan(1.05 tan alpha) = 0.545 deg at 11.2 deg, printed 0.544) and its seventh number, under the Az
  heading, its Az cell (0.100 at FC-3 = 2.1 x (1 - 1/1.05)).
* The "II" line's second to sixth numbers (T'z, delta_e, qbar, m, C_z_de) and its eighth number
  (under C_z(alpha)) are Method III's: Method II reads none of those inputs, and delta_e and C_z_de
  carry the same number in every flight condition, as they must (eq. 36 contains only their
  product).
* The "III" line holds Method III's Az cell and, except at FC-1, a repeat of the C_z(alpha) cell.
  At FC-3 the Method III Az cell is therefore 0.028, not 0.100, and the cross-check is eq. (57):
  the root sum square of the seven Method III cells divided by 5 (1 % instead of 5 %) is
  0.034 deg with 0.028 (the report's 0.034) and 0.039 with 0.100. At FC-1 the "III" line has a
  single number, 0.460; eq. (57) gives 0.199 with it and 0.201 with 0.479 (report: 0.20), so it
  cannot decide; we keep the positional reading (the seventh "II" number, 0.479, is Method II's
  Az, as at every other condition, and 0.460 is Method III's).
"""

REPORT_EQ57 = {1: 0.20, 3: 0.034}   # deg, 1 % errors in all seven Method III inputs (IV.3.2)

# III.3: flight condition, Mach, altitude, turbulence, Az RMS (g), Method I RMS/peak, II RMS/peak
REPORT_TURBULENCE = [
    dict(fc=1, mach=0.25, level="slight", az_rms=0.1, e1_rms=0.35, e1_peak=0.8, e2_rms=0.34,
         e2_peak=0.8),
    dict(fc=3, mach=0.9, level="very heavy", az_rms=0.35, e1_rms=0.24, e1_peak=0.56,
         e2_rms=0.24, e2_peak=0.60),
]


# --- models: trim, aerodynamic functions --------------------------------------------------------

@dataclass
class TrimSensors:
    """What every sensor reads at a level, unaccelerated trim (Python units)."""
    fc: int
    alpha: float
    theta: float
    phi: float
    hdot: float
    vt: float
    vt_dot: float
    ax: float
    ay: float
    az: float
    qbar: float
    mach: float
    rho: float
    de: float
    df: float
    throttle: float
    mass: float
    beta: float = 0.0


class _Aero:
    """Vectorized views of ``sim.aero`` for the float methods (the model itself is scalar)."""

    def __init__(self, aircraft=None, fc: int | None = None):
        from alpha69.sim.world.aero import model
        from alpha69.sim.world.aircraft import default_aircraft
        self.ac = aircraft if aircraft is not None else default_aircraft()
        self.am = model(self.ac, fc)
        self.S = self.ac.S
        self.cz = np.vectorize(self.am.cz, otypes=[float])
        self.z_thrust = np.vectorize(self.am.z_thrust, otypes=[float])

    def perturbed_cz(self, k_cz: float = 1.0, k_czde: float = 1.0):
        """C_z with its alpha-dependent part (the "stability derivative C_z(alpha)", with the
        flap increment) scaled by k_cz and its elevator part C_z_de de scaled by k_czde."""
        cz = self.cz

        def f(alpha, mach, de, df):
            base = cz(alpha, mach, 0.0, df)
            zero = cz(0.0, mach, 0.0, df)
            return zero + k_cz * (base - zero) + k_czde * (cz(alpha, mach, de, df) - base)
        return f


def trim_sensors(fc: int, aircraft=None) -> TrimSensors:
    """Sensor readings at Table IV's trim of flight condition ``fc`` (sim.trim)."""
    from alpha69.sim.world.trim import trim
    ae = _Aero(aircraft, fc)
    tp = trim(fc, ae.ac)
    q = 0.5 * tp.rho * tp.va ** 2
    az = (q * ae.S * ae.am.cz(tp.alpha, tp.mach, tp.de, tp.df)
          + ae.am.z_thrust(tp.throttle, tp.mach, tp.rho)) / ae.ac.mass
    return TrimSensors(fc=fc, alpha=tp.alpha, theta=tp.alpha, phi=0.0, hdot=0.0, vt=tp.va,
                       vt_dot=0.0, ax=G * math.sin(tp.alpha), ay=0.0, az=az, qbar=q,
                       mach=tp.mach, rho=tp.rho, de=tp.de, df=tp.df, throttle=tp.throttle,
                       mass=ae.ac.mass)


def method_alphas(s: TrimSensors, ae: _Aero, k: dict[str, float] | None = None) -> dict:
    """Alpha (rad) from Methods I, II (exact) and III (eq. 36, given mass) with the inputs
    scaled by ``k`` (e.g. {"theta": 1.05}); keys: theta, phi, hdot, vt, vt_dot, beta, ax, ay,
    az, tz, de, q, m, czde, cz."""
    k = {} if k is None else k
    g = lambda name: k.get(name, 1.0)                     # noqa: E731
    a1 = M.method1(s.theta * g("theta"), s.phi * g("phi"), s.hdot * g("hdot"), s.vt * g("vt"),
                   s.beta * g("beta"))
    a2 = M.method2(s.ax * g("ax"), s.ay * g("ay"), s.az * g("az"), s.vt_dot * g("vt_dot"),
                   s.hdot * g("hdot"), s.vt * g("vt"), s.beta * g("beta"))
    zt = ae.am.z_thrust(s.throttle, s.mach, s.rho) * g("tz")
    a3 = M.method3(s.az * g("az"), s.qbar * g("q"), s.mach, s.de * g("de"), s.df,
                   s.mass * g("m"), ae.perturbed_cz(g("cz"), g("czde")), ae.S, zt)
    return {"I": float(a1), "II": float(a2), "III": float(a3)}


def table_i(aircraft=None, error: float = 0.05) -> dict[tuple[int, str, str], float]:
    """Our Table I: |alpha error| (deg) at trim for a ``error`` fractional error in one input."""
    out = {}
    for fc in FCS:
        ae = _Aero(aircraft, fc)
        s = trim_sensors(fc, ae.ac)
        for method, col in TABLE_I_COLUMNS:
            a = method_alphas(s, ae, {col: 1.0 + error})[method]
            out[(fc, method, col)] = abs(a - s.alpha) * _DEG
    return out


def eq57(aircraft=None, error: float = 0.01) -> dict[int, float]:
    """Eq. (57): root sum square of Method III's alpha errors (deg) for ``error`` in each of
    Az, C_z(alpha), thrust, de, C_z_de, m, qbar (finite differences of the actual solution)."""
    out = {}
    for fc in FCS:
        ae = _Aero(aircraft, fc)
        s = trim_sensors(fc, ae.ac)
        terms = [(method_alphas(s, ae, {c: 1.0 + error})["III"] - s.alpha) * _DEG
                 for c in ("az", "cz", "tz", "de", "czde", "m", "q")]
        out[fc] = float(np.sqrt(np.sum(np.square(terms))))
    return out


def eq57_from_cells(cells: dict[str, float], error: float = 0.05) -> float:
    """Eq. (57) evaluated on a Table I column set (scaled from 5 % to 1 %: linear)."""
    return float(np.sqrt(sum(v * v for v in cells.values()))) * 0.01 / error


# --- side-slip approximations (Figures 5-6) -------------------------------------------------

def sideslip_errors(alpha_deg: float = 11.2, beta_deg: float = 10.0, theta_deg: float = 11.2,
                    phis=(5.0, 10.0, 20.0, 30.0, 40.0), vt: float = 279.3) -> list[dict]:
    """Method I's error (deg) from eq. (43) (sin b = b, cos b = 1) and eq. (45) (beta ignored)
    at one attitude, for bank angles ``phis``: hdot from the exact eq. (25)."""
    rows = []
    a, b, th = np.radians([alpha_deg, beta_deg, theta_deg])
    for ph_d in phis:
        ph = math.radians(ph_d)
        hd = vt * (math.cos(b) * math.cos(a) * math.sin(th) - math.sin(b) * math.cos(th) * math.sin(ph)
                   - math.cos(b) * math.sin(a) * math.cos(th) * math.cos(ph))
        rows.append(dict(phi=ph_d,
                         e43=float(M.method1(th, ph, hd, vt, b, "small_beta") - a) * _DEG,
                         e45=float(M.method1(th, ph, hd, vt, b, "no_beta") - a) * _DEG))
    return rows


def sideslip_maneuver(fc: int = 1, maneuver: str = "bank-sideslip", seconds: float = 10.0,
                      aircraft=None) -> dict:
    """Figures 5-6 on a flight: peak error of eq. (43)/(45) (Method I) and (44)/(46) (Method II)
    against the exact equations, perfect sensors, still air."""
    rec = _perfect(_fly(fc, maneuver, seconds, "none", 0, aircraft))
    exact1, exact2 = _m1(rec), _m2(rec)
    out = {"fc": fc, "maneuver": maneuver,
           "beta_max": float(np.max(np.abs(rec["beta"])) * _DEG),
           "phi_max": float(np.max(np.abs(rec["phi"])) * _DEG),
           "ay_max": float(np.max(np.abs(rec["ay"])) / G)}
    ok = np.abs(rec["az"]) > M.AZ_SMALL
    for key, a, ref in (("e43", _m1(rec, variant="small_beta"), exact1),
                        ("e45", _m1(rec, variant="no_beta"), exact1),
                        ("e44", _m2(rec, variant="small_beta"), exact2),
                        ("e46", _m2(rec, variant="no_beta"), exact2)):
        e = np.abs(a - ref) * _DEG
        if key in ("e44", "e46"):
            e = np.where(ok, e, 0.0)
        i = int(np.argmax(e))
        out[key] = float(e[i])
        out[key + "_at"] = (float(rec["beta"][i] * _DEG), float(rec["phi"][i] * _DEG))
    return out


# --- flight-based results ---------------------------------------------------------------------

def _fly(fc, maneuver, seconds, turbulence="none", seed=0, aircraft=None):
    from alpha69.sim.world.flight import fly
    return fly(fc, maneuver=maneuver, seconds=seconds, turbulence=turbulence, seed=seed,
               aircraft=aircraft)


def _perfect(rec: FlightRecord, rate_hz: float | None = 50.0) -> FlightRecord:
    from alpha69.sim.world.sensors import measure, perfect_config
    return measure(rec, perfect_config(quantize=False, sample_rate_hz=rate_hz))


def _beta_of(rec):
    return rec["beta_vane"] if "beta_vane" in rec else rec["beta"]


def _m1(rec, **k):
    return M.method1(rec["theta"], rec["phi"], rec["hdot"], rec["vt"], _beta_of(rec), **k)


def _m2(rec, vdot=None, **k):
    vdot = rec["vt_dot"] if vdot is None else vdot
    return M.method2(rec["ax"], rec["ay"], rec["az"], vdot, rec["hdot"], rec["vt"],
                     _beta_of(rec), **k)


def _m3(rec, ae: _Aero, mass=None):
    zt = ae.z_thrust(rec["throttle"], rec["mach"], rec["rho"])
    return M.method3(rec["az"], rec["qbar"], rec["mach"], rec["de"], rec["df"],
                     rec["mass"] if mass is None else mass, ae.cz, ae.S, zt)


def _inertial_vdot(raw: FlightRecord, rec: FlightRecord) -> np.ndarray:
    """d|V_inertial|/dt from the flight's body velocities, at ``rec``'s sample times."""
    ex = raw.meta.get("extra", {})
    if not all(k in ex for k in ("u", "v", "w")):
        return rec["vt_dot"]
    vi = np.sqrt(ex["u"] ** 2 + ex["v"] ** 2 + ex["w"] ** 2)
    vd = np.gradient(vi, raw["t"])
    return np.interp(rec["t"], raw["t"], vd)


def turbulence_table(seconds: float = 60.0, seed: int = 1, aircraft=None,
                     levels: dict[str, str] | None = None) -> list[dict]:
    """III.3's runs: steady flight in turbulence, perfect sensors; alpha error of Methods I, II
    (inertial alpha vs the true, air-mass alpha) and, ours, III."""
    rows = []
    for ref in REPORT_TURBULENCE:
        level = (levels or {}).get(ref["level"], ref["level"])
        raw = _fly(ref["fc"], "steady", seconds, level, seed, aircraft)
        rec = _perfect(raw)
        ae = _Aero(aircraft, ref["fc"])
        skip = rec["t"] >= min(2.0, rec["t"][-1] / 4)          # let the filters settle
        true = rec["alpha"][skip]
        e1 = (_m1(rec)[skip] - true) * _DEG
        # Method II's Vdot: the inertial speed's rate (what eq. 33 was derived with); V_a's own
        # rate carries the gust's derivative and is shown separately (pseudo-differentiated)
        # held where |Az| < 0.2 g (V.1.2): heavy turbulence can take Az through zero
        e2 = (M.hold_when_small(_m2(rec, vdot=_inertial_vdot(raw, rec)), rec["az"])[skip]
              - true) * _DEG
        e2p = (M.hold_when_small(_m2(rec, vdot=M.pseudo_rate(rec["vt"], rec["t"], 0.1)),
                                 rec["az"])[skip] - true) * _DEG
        e3 = (_m3(rec, ae)[skip] - true) * _DEG
        daz = rec["az"][skip] / G
        s = trim_sensors(ref["fc"], ae.ac)
        slope = abs(ae.am.dcz_dalpha(s.alpha, s.mach, s.de, s.df))
        # alpha swing that the report's Az RMS means for this aircraft: dAz = qS Cz_a da / m
        implied = ref["az_rms"] * G * s.mass / (s.qbar * ae.S * slope) * _DEG
        rows.append(dict(ref=ref, level=level, e2p_rms=float(np.sqrt(np.mean(e2p ** 2))),
                         implied_alpha_rms=float(implied),
                         az_rms=float(np.sqrt(np.mean((daz - daz.mean()) ** 2))),
                         e1_rms=float(np.sqrt(np.mean(e1 ** 2))), e1_peak=float(np.max(np.abs(e1))),
                         e2_rms=float(np.sqrt(np.mean(e2 ** 2))), e2_peak=float(np.max(np.abs(e2))),
                         e3_rms=float(np.sqrt(np.mean(e3 ** 2))), e3_peak=float(np.max(np.abs(e3))),
                         wg_rms=float(np.sqrt(np.mean(rec["wg"][skip] ** 2))) if "wg" in rec else
                         float("nan")))
    return rows


def method3_recovery(maneuvers, fcs=(1, 3), seconds: float = 10.0, aircraft=None,
                     progress=None) -> list[dict]:
    """Float Method III (eq. 36, true mass) with perfect sensors in still air, every maneuver:
    max |alpha error| (deg), unquantized and with the default 16-bit A/D words; and the Figure 23
    chain (mass estimated through Method II) for comparison."""
    from alpha69.sim.world.sensors import load_sensor_config, measure
    rows = []
    default = load_sensor_config()
    for fc in fcs:
        ae = _Aero(aircraft, fc)
        for man in maneuvers:
            raw = _fly(fc, man, seconds, "none", 0, aircraft)
            rec = _perfect(raw, rate_hz=None)
            err = np.max(np.abs(_m3(rec, ae) - rec["alpha"])) * _DEG
            q = measure(raw, default)
            errq = np.max(np.abs(_m3(q, ae) - q["alpha"])) * _DEG
            r50 = _perfect(raw, rate_hz=50.0)
            f23 = M.figure23(r50, ae.cz, ae.S,
                             z_thrust=lambda th, mach, _r=r50: ae.z_thrust(th, mach, _r["rho"]),
                             mass0=float(r50["mass"][0]))
            e23 = np.max(np.abs(f23.alpha - r50["alpha"])) * _DEG
            e2 = np.abs(_m2(r50) - r50["alpha"]) * _DEG
            rows.append(dict(fc=fc, maneuver=man, err=float(err), err_quantized=float(errq),
                             err_fig23=float(e23),
                             alpha_range=(float(np.min(rec["alpha"]) * _DEG),
                                          float(np.max(rec["alpha"]) * _DEG)),
                             az_range=(float(np.min(rec["az"]) / G), float(np.max(rec["az"]) / G)),
                             m2_err=float(np.nanmax(np.where(np.abs(r50["az"]) > M.AZ_SMALL,
                                                             e2, np.nan)))))
            if progress:
                progress()
    return rows


# Inputs of each method (the report's Figures 12-14/16-18): channel -> label
STUDY_INPUTS = {
    "I": ("theta", "phi", "hdot", "vt", "beta"),
    "II": ("ax", "ay", "az", "hdot", "vt", "vt_dot", "beta"),
    "III": ("az", "q", "m", "de", "tz", "czde", "cz"),
}


def sensor_error_study(fc: int, maneuver: str, seconds: float = 10.0, error: float = 0.05,
                       aircraft=None) -> dict:
    """IV.3.1's worst-case study: fly ``maneuver``, then give one input at a time a 5 % scale
    error; alpha error (computed - true) histories per method and input (deg)."""
    rec = _perfect(_fly(fc, maneuver, seconds, "none", 0, aircraft))
    ae = _Aero(aircraft, fc)
    true = rec["alpha"]
    beta = _beta_of(rec)
    base = {"theta": rec["theta"], "phi": rec["phi"], "hdot": rec["hdot"], "vt": rec["vt"],
            "beta": beta, "ax": rec["ax"], "ay": rec["ay"], "az": rec["az"],
            "vt_dot": rec["vt_dot"], "q": rec["qbar"], "m": rec["mass"], "de": rec["de"]}
    zt = ae.z_thrust(rec["throttle"], rec["mach"], rec["rho"])
    out = {"t": rec["t"], "record": rec, "errors": {}}
    for method, inputs in STUDY_INPUTS.items():
        for name in inputs:
            v = dict(base)
            k_tz = k_cz = k_czde = 1.0
            if name == "tz":
                k_tz = 1 + error
            elif name == "cz":
                k_cz = 1 + error
            elif name == "czde":
                k_czde = 1 + error
            else:
                v[name] = base[name] * (1 + error)
            if method == "I":
                a = M.method1(v["theta"], v["phi"], v["hdot"], v["vt"], v["beta"])
            elif method == "II":
                a = M.method2(v["ax"], v["ay"], v["az"], v["vt_dot"], v["hdot"], v["vt"],
                              v["beta"])
                a = M.hold_when_small(a, v["az"])
            else:
                a = M.method3(v["az"], v["q"], rec["mach"], v["de"], rec["df"], v["m"],
                              ae.perturbed_cz(k_cz, k_czde), ae.S, zt * k_tz)
            out["errors"][(method, name)] = (a - true) * _DEG
    return out


# --- plots ------------------------------------------------------------------------------------

def save_figure(fig, path, dpi: int = 100) -> None:
    """A PNG through alpha69.files: ``path`` is a file name or an :class:`~alpha69.files.Output`
    of an output set (staged now, committed with the command's other files)."""
    from alpha69.files import Output, atomic_path
    if isinstance(path, Output):
        fig.savefig(path.stage(), dpi=dpi, format="png")
        return
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_response(rec: FlightRecord, title: str, path: Path) -> Path:
    """Figures 11 / 15: aircraft response (alpha, beta; Ax, Ay, Az; theta, phi; V, Vdot, hdot)."""
    plt = _plt()
    t = rec["t"]
    fig, axs = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    axs[0].plot(t, rec["alpha"] * _DEG, label="alpha")
    axs[0].plot(t, rec["beta"] * _DEG, label="beta")
    axs[0].set_ylabel("deg")
    for n in ("ax", "ay", "az"):
        axs[1].plot(t, rec[n] / G, label=f"{n.upper()[0]}{n[1]}_cg")
    axs[1].set_ylabel("g")
    axs[2].plot(t, rec["theta"] * _DEG, label="theta")
    axs[2].plot(t, rec["phi"] * _DEG, label="phi")
    axs[2].set_ylabel("deg")
    axs[3].plot(t, rec["vt"] - rec["vt"][0], label=f"V_a - {rec['vt'][0]:.0f} fps")
    axs[3].plot(t, rec["vt_dot"], label="V_a dot (fps/s)")
    axs[3].plot(t, rec["hdot"], label="hdot (fps)")
    axs[3].set_xlabel("time (s)")
    for a in axs:
        a.grid(True, alpha=0.3)
        a.legend(loc="upper right", fontsize=8)
    axs[0].set_title(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def plot_study(study: dict, method: str, title: str, path: Path) -> Path:
    """Figures 12-14 / 16-18: alpha error per 5 % sensor error, one panel per input."""
    plt = _plt()
    inputs = STUDY_INPUTS[method]
    fig, axs = plt.subplots(len(inputs), 1, figsize=(8, 1.7 * len(inputs) + 1), sharex=True)
    for a, name in zip(np.atleast_1d(axs), inputs):
        a.plot(study["t"], study["errors"][(method, name)], lw=1)
        a.set_ylabel(f"{_COLUMN_LABEL.get(name, name)}\nerr (deg)", fontsize=8)
        a.grid(True, alpha=0.3)
    np.atleast_1d(axs)[0].set_title(title)
    np.atleast_1d(axs)[-1].set_xlabel("time (s)")
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def make_plots(directory, studies: dict | None = None, maneuver: str | None = None,
               aircraft=None, outputs=None) -> list[Path]:
    """Figures 11-18 as PNGs in ``directory``; with ``outputs`` (an OutputSet) they are staged
    and appear when the set commits."""
    from alpha69.files import OutputSet
    d = Path(directory)
    own = outputs is None
    outputs = OutputSet() if own else outputs
    out = []
    place = lambda name: outputs.add(d / name, ".png", folder=d)
    with (outputs if own else nullcontext()):
        _make_plots(d, studies, maneuver, aircraft, place, out)
    return out


def _make_plots(d, studies, maneuver, aircraft, place, out) -> None:
    for fc, figs in ((1, (11, 12, 13, 14)), (3, (15, 16, 17, 18))):
        man = maneuver or _study_maneuver(fc)
        st = (studies or {}).get(fc) or sensor_error_study(fc, man, aircraft=aircraft)
        man = st["record"].meta.get("maneuver", man)
        name = f"fig{figs[0]}_response_fc{fc}.png"
        plot_response(st["record"], f"Figure {figs[0]}: aircraft response, FC-{fc} ({man})",
                      place(name))
        out.append(d / name)
        for method, n in zip(("I", "II", "III"), figs[1:]):
            name = f"fig{n}_errors_fc{fc}_m{method}.png"
            plot_study(st, method, f"Figure {n}: sensor errors (5 %), FC-{fc}, Method {method}",
                       place(name))
            out.append(d / name)


# --- the report page --------------------------------------------------------------------------

def _maneuvers() -> list[str]:
    from alpha69.sim.world import maneuvers as mv
    for attr in ("MANEUVERS", "NAMES", "maneuver_names"):
        v = getattr(mv, attr, None)
        if v is not None:
            v = v() if callable(v) else v
            return list(v)
    raise RuntimeError("sim.maneuvers lists no maneuvers")


def _study_maneuver(fc: int = 3) -> str:
    """IV.3.1: "Large bank angles and side-slip angles were produced using FC-1, whereas FC-3
    provided large normal and lateral accelerations"."""
    names = _maneuvers()
    prefs = ("bank-sideslip", "pullup") if fc == 1 else ("pullup", "bank-sideslip")
    for pref in prefs:
        if pref in names:
            return pref
    return names[-1]


def _turbulence_levels() -> dict[str, str]:
    """Map the report's words to sim.turbulence's level names."""
    try:
        from alpha69.sim.world import turbulence as tu
    except ImportError:
        return {}
    names = None
    for attr in ("INTENSITY_FPS", "LEVELS", "INTENSITIES"):
        v = getattr(tu, attr, None)
        if v is not None:
            names = list(v)
            break
    if not names:
        return {}
    out = {}
    for word in ("slight", "very heavy"):
        cands = [n for n in names if n.replace("_", " ").replace("-", " ") == word]
        if not cands and word == "very heavy":
            cands = [n for n in names if "very" in n] or [n for n in names if "heavy" in n]
        if not cands and word == "slight":
            cands = [n for n in names if n in ("light", "slight", "low")]
        if cands:
            out[word] = cands[0]
    return out


def _rel(ours: float, ref: float) -> float:
    return (ours - ref) / ref if ref else float("nan")


def _table_i_note(fc: int, method: str, col: str, ours: float, ref: float, s: TrimSensors
                  ) -> str:
    rel = _rel(ours, ref)
    if abs(rel) <= 0.05:
        if method == "III" and col in ("de", "czde"):
            return "matches by construction: C_z_alpha was reconstructed from this column"
        return ""
    if method == "II" and col == "az":
        low = (math.atan(math.tan(s.alpha) / 0.95) - s.alpha) * _DEG
        return ("eq. (48) with Az 5 % high gives alpha - atan(tan alpha/1.05) = "
                f"{ours:.3f} (5 % low: {low:.3f}); the report's {ref:.3f} is smaller than "
                "either, i.e. not a 5 % Az error in eq. (48) or (33); it is close to the "
                f"report's Method III m cell here ({REPORT_TABLE_I[fc]['III']['m']:.3f})")
    if method == "III" and col == "m":
        return ("eq. (36) contains m only in the product m Az, so our m and Az cells are "
                "equal; the report's m cell is not the eq. (36) sensitivity at this condition "
                "(its Az cell is, see the Az row)")
    if method == "III" and col == "q":
        return ("a 5 % qbar error scales the whole required C_z by 1/1.05, i.e. the m/Az "
                "cell times 1/1.05; the report's qbar cell tracks its m cell (x1.05) instead, "
                "so it inherits the same discrepancy")
    if method == "III" and col == "az":
        return ("equal to our m cell (m Az product); the report's Az and m cells differ here, "
                "so it cannot match both; the difference is the aircraft model's C_z at trim "
                "(reconstructed, Figure 30 illegible) relative to its slope")
    if method == "III" and col == "tz":
        from alpha69.sim.world.aero import model
        am = model(None, fc)
        slope = abs(am.dcz_dalpha(s.alpha, s.mach, s.de, s.df))
        implied = ref / _DEG * s.qbar * am.ac.S * slope / 0.05
        zt = am.z_thrust(s.throttle, s.mach, s.rho)
        thrust = am.thrust(s.throttle, s.mach, s.rho)
        return (f"our thrust's Z force at trim is {zt:.0f} lb (assumed 1 deg thrust line, "
                "docs/aircraft.md); the report's cell needs a Z thrust term of about "
                f"{implied:.0f} lb (our whole trim thrust is {thrust:.0f} lb); the report "
                "prints no thrust data, and calls thrust 'not critical' (IV.2)")
    if method == "III" and col == "cz":
        return ("5 % on the alpha-dependent part of C_z; differs where our reconstructed C_z "
                "curve is not linear through alpha = 0")
    return "see text"


def _fmt_rel(rel: float) -> str:
    return "" if not np.isfinite(rel) else f"{rel * 100:+.1f} %"


def build_report(progress: bool = True, plots: str | Path | None = None,
                 seconds: float = 10.0, turbulence_seconds: float = 60.0, outputs=None) -> str:
    """Run everything and return the Markdown of docs/reproduction.md (the plots, if asked for,
    staged in ``outputs``). ``progress``: a bar on a terminal (alpha69.progress)."""
    from alpha69.progress import progress as bar_of
    lines: list[str] = []
    w = lines.append
    checks: list[tuple[str, bool]] = []
    with bar_of("reproduce: Table I", total=6, enabled=None if progress else False) as bar:

        def step(desc):
            bar.advance()
            bar.describe(f"reproduce: {desc}")

        # Table I
        ours = table_i()
        trims = {fc: trim_sensors(fc) for fc in FCS}
        step("Table I")
        e57 = eq57()
        step("eq. (57)")
        mans = _maneuvers()
        rec_rows = method3_recovery(mans, seconds=seconds)
        step("Method III recovery")
        levels = _turbulence_levels()
        turb = turbulence_table(seconds=turbulence_seconds, levels=levels)
        step("turbulence")
        study_man = {fc: _study_maneuver(fc) for fc in (1, 3)}
        studies = {fc: sensor_error_study(fc, study_man[fc], seconds=seconds) for fc in (1, 3)}
        step("sensor-error study")
        plot_paths = make_plots(plots, studies, outputs=outputs) if plots else []
        step("plots")

    w("# Reproduction of AFFDL-TR-69-93's results")
    w("")
    w("Generated by `alpha69 reproduce` (sim/world/reproduce.py): every number in the \"ours\" columns "
      "comes from running the trim, the 6-DOF flight, the sensor models and the float methods "
      "(sim/world/methods.py); nothing is tuned to the report here. Relative difference = "
      "(ours - report) / report. The aircraft's C_z(alpha) slope was reconstructed by sim/world/trim.py "
      "from Table I's Method III delta_e column (Figure 30 is illegible), so that column and "
      "C_z_de match by construction and are not an independent check.")
    w("")
    # --- Table I
    w("## Table I: alpha error at trim from a 5 % sensor error (degrees)")
    w("")
    w("Each sensor (or model parameter) 5 % high, all others exact, at each flight condition's "
      "level trim (sim/world/trim.py). Method I: eq. (26); Method II: eq. (33); Method III: eq. (36) "
      "with the true mass. \"C_z(alpha)\" scales the alpha-dependent part of C_z (the stability "
      "derivative); \"T'z\" scales the thrust's body-z force.")
    w("")
    w("| FC | alpha trim | method | input | report | ours | difference | explanation |")
    w("|---|---|---|---|---|---|---|---|")
    worst = {}
    for fc in FCS:
        ref = REPORT_TABLE_I[fc]
        for method, col in TABLE_I_COLUMNS:
            r = ref[method][col]
            o = ours[(fc, method, col)]
            rel = _rel(o, r)
            worst[(method, col)] = max(worst.get((method, col), 0.0), abs(rel))
            note = _table_i_note(fc, method, col, o, r, trims[fc])
            w(f"| {fc} | {ref['alpha']} | {method} | {_COLUMN_LABEL[col]} | {r:.3f} | {o:.3f} "
              f"| {_fmt_rel(rel)} | {note} |")
    w("")
    ok_theta = worst[("I", "theta")] <= 0.05
    ok_ax = worst[("II", "ax")] <= 0.05
    checks.append(("Table I Method I theta column within 5 % of the report", ok_theta))
    checks.append(("Table I Method II Ax column within 5 % of the report", ok_ax))
    n_in = sum(1 for fc in FCS for m, c in TABLE_I_COLUMNS
               if abs(_rel(ours[(fc, m, c)], REPORT_TABLE_I[fc][m][c])) <= 0.20)
    w(f"{n_in} of {len(FCS) * len(TABLE_I_COLUMNS)} cells are within 20 % of the report; "
      "the others are explained in the last column.")
    w("")
    w("Worst relative difference per column: " + ", ".join(
        f"{m} {_COLUMN_LABEL[c]} {worst[(m, c)] * 100:.1f} %" for m, c in TABLE_I_COLUMNS) + ".")
    w("")
    w("### How the OCR'd cells were placed")
    w("")
    w(TABLE_I_PLACEMENT)
    w("Why Methods I and II agree so closely: at a level trim they reduce to eq. (47) and (48), "
      "pure geometry (alpha = theta, tan alpha = Ax/-Az) with no aircraft data, so the report's "
      "and our numbers must agree to rounding. Method III depends on the aircraft's C_z curve, "
      "thrust line and trim, which the report does not print in full (Figure 30 illegible).")
    w("")
    # --- eq 57
    w("## Eq. (57): Method III RMS error for 1 % errors in all seven inputs (degrees)")
    w("")
    w("| FC | report | ours (eq. 57 on our model) | report's Table I cells through eq. (57) "
      "| difference (ours vs report) |")
    w("|---|---|---|---|---|")
    for fc in (1, 3):
        cells = REPORT_TABLE_I[fc]["III"]
        w(f"| {fc} | {REPORT_EQ57[fc]:.3f} | {e57[fc]:.3f} | {eq57_from_cells(cells):.3f} | "
          f"{_fmt_rel(_rel(e57[fc], REPORT_EQ57[fc]))} |")
    w("")
    w("The third column checks the report against itself: its seven Method III cells of Table I, "
      "root-sum-squared and scaled from 5 % to 1 %, give its eq. (57) numbers (this is what "
      "places the FC-3 Az cell at 0.028). Ours follow from our Table I cells; where our m, qbar "
      "and T'z cells differ from the report's (FC-3 above: the report's m and qbar cells are "
      "three times its own Az cell) the RMS differs accordingly.")
    w("")
    w("Other flight conditions (ours): " + ", ".join(f"FC-{fc} {e57[fc]:.3f}" for fc in FCS)
      + " deg.")
    w("")
    # --- turbulence
    w("## Turbulence (III.3): inertial-alpha methods in turbulence")
    w("")
    w(f"Steady flight, {turbulence_seconds:.0f} s, perfect sensors, seed 1; turbulence levels "
      f"mapped to sim.turbulence's {levels or '(same names)'}. Errors = method alpha - true "
      "(air-mass) alpha. Method III (ours only) for comparison.")
    w("")
    w("| FC | turbulence | quantity | report | ours | difference |")
    w("|---|---|---|---|---|---|")
    for row in turb:
        ref = row["ref"]
        for key, label in (("az_rms", "Az_cg RMS (g)"), ("e1_rms", "Method I RMS (deg)"),
                           ("e1_peak", "Method I peak (deg)"), ("e2_rms", "Method II RMS (deg)"),
                           ("e2_peak", "Method II peak (deg)")):
            w(f"| {ref['fc']} | {ref['level']} | {label} | {ref[key]:.2f} | {row[key]:.3f} | "
              f"{_fmt_rel(_rel(row[key], ref[key]))} |")
        w(f"| {ref['fc']} | {ref['level']} | Method II RMS, Vdot pseudo-differentiated from "
          f"V_a (deg), ours | - | {row['e2p_rms']:.2f} | |")
        w(f"| {ref['fc']} | {ref['level']} | Method III RMS / peak (deg), ours | - | "
          f"{row['e3_rms']:.4f} / {row['e3_peak']:.4f} | |")
        w(f"| {ref['fc']} | {ref['level']} | alpha RMS implied by the report's Az RMS, "
          f"m dAz/(qbar S dCz/dalpha) (deg) | - | {row['implied_alpha_rms']:.2f} | |")
    w("")
    for row in turb:
        ok = row["e3_rms"] < 0.25 * min(row["e1_rms"], row["e2_rms"])
        checks.append((f"FC-{row['ref']['fc']} {row['ref']['level']} turbulence: Method III "
                       "stays on true alpha while Methods I/II show the gust error", ok))
    w("Method II uses the inertial speed's rate for Vdot in the rows above (eq. 33 is derived "
      "with it; the report's Method II errors equal its Method I errors, which only happens so). "
      "With Vdot pseudo-differentiated from the air-data V_a, the gust's own rate du_g/dt "
      "enters eq. (33) and Method II is useless in turbulence unless Vdot is low-passed, as "
      "IV.4.1 recommends (Figure 19).")
    w("")
    w("The last row of each block is the air-mass alpha swing that the report's Az RMS means "
      "for this aircraft (a change da of the true alpha changes Az by qbar S |dCz/dalpha| da / "
      "m): " + ", ".join(
          f"FC-{r['ref']['fc']} {r['implied_alpha_rms']:.2f} deg for {r['ref']['az_rms']} g"
          for r in turb) + ". Methods I and II, however, err by the gust angle alpha_i - alpha "
      "~ w_g / V_a, not by the alpha swing: how the two compare depends on how far the "
      "aircraft's heave and pitch follow the gust, i.e. on its short-period dynamics and on the "
      "gust spectrum (scale length), which the report does not give. So matching the report's "
      "Az RMS (sim.turbulence is calibrated on it) does not by itself reproduce its alpha "
      "errors; ours are larger for the same Az. Method II is held where |Az| < 0.2 g.")
    w("")
    w("Methods I and II compute the inertial alpha (eq. 19), so in turbulence their error is "
      "essentially the gust's w_g / V_a (RMS of w_g: " + ", ".join(
          f"FC-{r['ref']['fc']} {r['wg_rms']:.2f} fps" for r in turb) + "). Our numbers scale "
      "with the RMS gust velocity of sim.turbulence's model at that level and with the "
      "aircraft's response to it; the report names only \"slight\" and \"very heavy\" "
      "(Reference 2) without intensities or scale lengths, so the size of the differences "
      "reflects the intensity chosen for those words, not the methods.")
    w("")
    # --- side slip
    w("## Side-slip approximations (Figures 5-6)")
    w("")
    w("Method I at alpha = theta = 11.2 deg (FC-1), beta = 10 deg, hdot from the exact eq. (25); "
      "error of eq. (43) (sin b = b, cos b = 1) and eq. (45) (beta ignored):")
    w("")
    w("| bank phi (deg) | eq. (43) error (deg) | eq. (45) error (deg) | report (eq. 45) |")
    w("|---|---|---|---|")
    for r in sideslip_errors():
        rep = {5.0: "up to 1.5", 30.0: "8 to 10 (30-40 deg bank)", 40.0: "8 to 10"}.get(r["phi"], "")
        w(f"| {r['phi']:.0f} | {r['e43']:+.3f} | {r['e45']:+.3f} | {rep} |")
    w("")
    sm = sideslip_maneuver(seconds=seconds)
    w(f"On a flight (FC-{sm['fc']} `{sm['maneuver']}`, |beta| up to {sm['beta_max']:.1f} deg, "
      f"|phi| up to {sm['phi_max']:.1f} deg, |Ay| up to {sm['ay_max']:.2f} g), peak error "
      "against the exact equations:")
    w("")
    w("| approximation | peak error (deg) | at beta, phi (deg) |")
    w("|---|---|---|")
    for key, label in (("e43", "Method I, eq. (43) small beta"),
                       ("e45", "Method I, eq. (45) beta ignored"),
                       ("e44", "Method II, eq. (44) small beta"),
                       ("e46", "Method II, eq. (46) beta ignored")):
        b, ph = sm[key + "_at"]
        w(f"| {label} | {sm[key]:.3f} | {b:+.1f}, {ph:+.1f} |")
    w("")
    st = {r["phi"]: r for r in sideslip_errors()}
    b17 = sideslip_errors(beta_deg=17.0, phis=(5.0,))[0]["e45"]
    th30 = sideslip_errors(theta_deg=30.0, phis=(5.0,))[0]["e45"]
    w("The eq. (43) approximation is small (Figure 5: \"the error which occurs is small\"). "
      f"Ignoring beta entirely (eq. 45) gives {st[5.0]['e45']:.2f} deg at 5 deg of bank in this "
      f"steady geometry and {st[40.0]['e45']:.1f} deg at 40 deg, inside the report's 8-10 deg. "
      "The report's \"as much as 1.5 degrees ... if phi is only 5 degrees\" comes from the time "
      "history of its Figures 2-4 maneuver (Figure 6, illegible in our copy); a steady point "
      "with beta = 10 deg and phi = 5 deg gives about half of it: the neglected term is "
      "sin(beta) cos(theta) sin(phi) / (cos(theta) cos(phi)) plus the cos(beta) factor, which "
      f"reach {b17:.2f} deg at 5 deg of bank only with beta = 17 deg, or {th30:.2f} deg with "
      "beta = 10 deg in a 30 deg climb. Our own maneuver (table above) reaches much larger "
      "errors because it banks to 60 deg with beta near 10 deg.")
    w("")
    # --- Method III recovery
    w("## Check: float Method III recovers the true alpha in still air")
    w("")
    w(f"Every maneuver of sim.maneuvers ({', '.join(mans)}), {seconds:.0f} s, FC-1 and FC-3, "
      "still air. Eq. (36) with the true mass; \"perfect\" = no sensor error at all, \"16-bit\" "
      "= sensors_default.toml (quantization only, 50 Hz); \"Figure 23\" = mass estimated from "
      "Method II (series sin/cos, pseudo-differentiated V_a, 120 s mass filter starting from "
      "the take-off mass, mass update held when |Az| < 0.5 g and limited to +-10 %), "
      "perfect sensors at 50 Hz.")
    w("")
    w("| FC | maneuver | alpha range (deg) | Az range (g) | max error perfect (deg) | "
      "max error 16-bit (deg) | max error Figure 23 (deg) | Method II max error, |Az| > 0.2 g |")
    w("|---|---|---|---|---|---|---|---|")
    all_ok = True
    for r in rec_rows:
        all_ok &= r["err"] < 0.01
        w(f"| {r['fc']} | {r['maneuver']} | {r['alpha_range'][0]:.1f} .. {r['alpha_range'][1]:.1f} "
          f"| {r['az_range'][0]:.2f} .. {r['az_range'][1]:.2f} | {r['err']:.2e} | "
          f"{r['err_quantized']:.4f} | {r['err_fig23']:.4f} | {r['m2_err']:.3f} |")
    w("")
    checks.append(("float Method III with perfect sensors in still air within 0.01 deg of true "
                   "alpha through every maneuver", all_ok))
    # --- sensor error study
    w("## Dynamic 5 % sensor-error study (IV.3.1, Figures 12-14 and 16-18)")
    w("")
    w(f"FC-1 `{study_man[1]}` (large bank and side-slip), FC-3 `{study_man[3]}` (large normal "
      f"acceleration), {seconds:.0f} s, perfect sensors at 50 Hz except one input 5 % high at a "
      "time; peak |alpha error| over the run (deg). Method II uses the true Vdot and is held "
      "where |Az| < 0.2 g (V.1.2). The report shows these as time histories (Figures 12-14, "
      "16-18, illegible in our copy); `alpha69 reproduce --plots DIR` draws ours.")
    w("")
    w("| method | input | FC-1 peak | FC-3 peak |")
    w("|---|---|---|---|")
    for method, inputs in STUDY_INPUTS.items():
        for name in inputs:
            vals = []
            for fc in (1, 3):
                e = studies[fc]["errors"][(method, name)]
                vals.append(float(np.nanmax(np.abs(e))))
            w(f"| {method} | {_COLUMN_LABEL.get(name, name)} | {vals[0]:.3f} | {vals[1]:.3f} |")
    w("")
    pk = {(m, n, fc): float(np.nanmax(np.abs(studies[fc]["errors"][(m, n)])))
          for m, ins in STUDY_INPUTS.items() for n in ins for fc in (1, 3)}
    w("Against the report's conclusions (IV.3.1): \"Bank angle is not critical at high speeds "
      f"but does require accuracy at low speeds\" (phi: FC-1 {pk[('I', 'phi', 1)]:.2f}, FC-3 "
      f"{pk[('I', 'phi', 3)]:.2f} deg); theta is the most critical Method I input in level "
      "flight (Table I); the large Method II errors for hdot, V_a and Vdot \"are correlated "
      "with normal acceleration passing through or close to zero\" (FC-3 pull-up, Az through "
      f"zero: hdot {pk[('II', 'hdot', 3)]:.2f} deg against {pk[('II', 'hdot', 1)]:.2f} at FC-1 "
      "where Az stays below -0.8 g); in Method III thrust, C_z_de and delta_e are not critical "
      f"(peaks {pk[('III', 'tz', 1)]:.3f}, {pk[('III', 'czde', 1)]:.3f}, "
      f"{pk[('III', 'de', 1)]:.3f} deg at FC-1) while Az, m, qbar and C_z(alpha) are.")
    w("")
    if plot_paths:
        w("Plots written: " + ", ".join(f"`{p.name}`" for p in plot_paths) + ".")
        w("")
    # --- summary at the top
    head = ["## Acceptance checks", ""]
    head += [f"- [{'x' if ok else ' '}] {name}" for name, ok in checks]
    head += [""]          # no run time here: the tracked page changes only when a result does
    i = lines.index("## Table I: alpha error at trim from a 5 % sensor error (degrees)")
    lines[i:i] = head
    return "\n".join(lines) + "\n"


def run(output: str | Path | None = "docs/reproduction.md", plots: str | Path | None = None,
        progress: bool = True) -> str:
    """Build the page and write it (and the plots) together, every path checked first."""
    from alpha69.files import OutputSet, check_folder
    outputs = OutputSet()
    page = outputs.add(output) if output else None
    if plots:
        check_folder(plots)
    with outputs:
        text = build_report(progress=progress, plots=plots, outputs=outputs)
        if page is not None:
            with open(page.stage(), "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
    return text
