"""The report's studies run on our models (AFFDL-TR-69-93 Sections III-IV): the trim sensors of
Table IV, Table I's single-error sensitivities (IV.2), eq. (57) (IV.3.2), the side-slip
approximation errors of Figures 5-6 (III.4), the turbulence table (III.3), float Method III's
recovery of the true alpha through every maneuver, and the dynamic 5-percent sensor-error study
of Figures 12-18. Every number comes from running the models; nothing is fitted to the report."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from alpha69.sim.world import methods as M
from alpha69.sim.world.aero import model
from alpha69.sim.world.aircraft import default_aircraft
from alpha69.sim.world.channels import G, FlightRecord
from alpha69.sim.world.flight import fly
from alpha69.sim.world.reproduce.data import DEG as _DEG, FCS, REPORT_TURBULENCE, TABLE_I_COLUMNS
from alpha69.sim.world.sensors import load_sensor_config, measure, perfect_config
from alpha69.sim.world.trim import trim

__all__ = ["TrimSensors", "trim_sensors", "method_alphas", "table_i", "eq57", "eq57_from_cells",
           "sideslip_errors", "sideslip_maneuver", "turbulence_table", "method3_recovery",
           "STUDY_INPUTS", "sensor_error_study"]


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


def _fly(fc, maneuver, seconds, turbulence="none", seed=0, aircraft=None):
    return fly(fc, maneuver=maneuver, seconds=seconds, turbulence=turbulence, seed=seed,
               aircraft=aircraft)


def _perfect(rec: FlightRecord, rate_hz: float | None = 50.0) -> FlightRecord:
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
