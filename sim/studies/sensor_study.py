"""The sensor-error study through the firmware (report Section IV.3.2 and Table I): the alpha
error that each sensor's stated error causes, the alpha program on the simulated machine beside
the float Method III (eq. 36 with the true mass and the aircraft's exact C_z), at every flight
condition of Table IV in steady flight.

The report: "assuming each of the sensors and parameters is in error by 1 percent" (IV.3.2); its
Table I gives the alpha error for one input in error at a time, and eq. (57) their root sum. Here:

- one sensor at a time at +1 % scale error (and the initial weight 1 % high: the parameter the
  program is given at power-up, IV.4.8);
- the root sum of those single errors (eq. 57's combination);
- a Monte Carlo: every sensor's scale error drawn at once from a normal distribution of 1 %
  standard deviation, ``MC_RUNS`` draws per flight condition, the RMS of the alpha errors.

The alpha error of one run is the mean over the last second of the flight, less the same
figure with perfect sensors (so that the C_z fit error, common to both, drops out). Every run
is one task of the sweep runner (sim.studies.sweep), on local processes or a Dask cluster.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import replace

import numpy as np

from alpha69.sim.loop.flights import sensor_config
from alpha69.sim.machines import machine
from alpha69.sim.world import aero, methods
from alpha69.sim.world.flight import fly
from alpha69.sim.world.reference import float_methods
from alpha69.sim.world.sensors import measure

SENSORS = ("az", "ax", "vt", "hdot", "mach", "qbar", "de", "df", "throttle")
PARAMETERS = ("weight",)            # the initial weight, an input at power-up (IV.4.8)
ERROR = 0.01                        # IV.3.2: "in error by 1 percent"
FCS = (1, 3, 7, 8, 10, 11)
SECONDS = 3.0
MC_RUNS = 8
AVERAGE_S = 1.0                     # the error of a run: its mean over the last second

_cache: dict = {}


def tasks(seconds: float = SECONDS, mc_runs: int = MC_RUNS, engine: str = "verilator",
          prefix: str = ""):
    """(key, argument) pairs: per flight condition, the perfect run, one run per sensor and
    parameter, and ``mc_runs`` Monte Carlo runs. ``prefix`` (the program's hash) makes the keys
    of another program's sweep differ, so a resumed sweep never mixes two programs."""
    out = []
    rng = np.random.default_rng(69)
    for fc in FCS:
        base = {"fc": fc, "seconds": seconds, "engine": engine}
        out.append((f"{prefix}fc{fc}/perfect", {**base, "errors": {}}))
        for name in SENSORS + PARAMETERS:
            out.append((f"{prefix}fc{fc}/{name}", {**base, "errors": {name: ERROR}}))
        for k in range(mc_runs):
            draw = {n: float(e) for n, e in zip(SENSORS + PARAMETERS,
                                                rng.normal(0.0, ERROR, len(SENSORS) + 1))}
            out.append((f"{prefix}fc{fc}/mc{k}", {**base, "errors": draw}))
    return out


def program_tag(prog) -> str:
    """A short hash of the program's ROM: a sweep of another program has other keys."""
    return hashlib.sha1(bytes(w & 0xFF for w in prog.image.rom)
                        + bytes(w >> 8 for w in prog.image.rom)).hexdigest()[:10]


def run_task(arg: dict) -> dict:
    """One run: fly (cached per process), measure with the scale errors, run the program on the
    machine and the float Method III; mean alpha errors (deg) over the last second."""
    wnc = machine("wnc")
    if "prog" not in _cache:
        _cache["prog"] = wnc.program()
    prog = _cache["prog"]
    key = (arg["fc"], arg["seconds"])
    if key not in _cache:
        _cache[key] = fly(arg["fc"], "steady", seconds=arg["seconds"], seed=1)
    truth = _cache[key]
    errors = dict(arg["errors"])
    w_err = errors.pop("weight", 0.0)
    cfg = sensor_config(None)
    cfg = replace(cfg, specs={n: (replace(s, scale_error=errors[n]) if n in errors else s)
                              for n, s in cfg.specs.items()})
    raw = measure(truth, cfg, seed=1)
    if w_err:
        prog = replace(prog, w_init=prog.w_init * (1 + w_err))
    run = wnc.fly(prog, raw, wnc.engine(arg["engine"]), fc=arg["fc"], maneuver="steady")
    rec = run.record
    k = rec["t"] >= rec["t"][-1] - AVERAGE_S
    m3 = float_methods(rec)["Method III (true mass)"]
    if w_err:                       # the float Method III given the same 1 % high mass
        am = aero.model(None)
        zt = np.vectorize(am.z_thrust)(rec["throttle"], rec["mach"], rec["rho"])
        m3 = methods.method3(rec["az"], rec["qbar"], rec["mach"], rec["de"], rec["df"],
                             rec["mass"] * (1 + w_err), np.vectorize(am.cz), am.ac.S,
                             z_thrust=zt)
    mean = lambda a: float(np.degrees(np.mean(a[k] - rec["alpha"][k])))
    return {"machine": mean(run.outputs["ALPHA"]), "method3": mean(m3)}


def table(results: dict) -> dict:
    """Per flight condition and input: (machine, Method III) alpha errors, deg, less the
    perfect run's; plus the root sum and the Monte Carlo RMS."""
    results = {k.split("/", 1)[1] if k.count("/") > 1 else k: v for k, v in results.items()}
    out = {}
    for fc in FCS:
        p = results[f"fc{fc}/perfect"]
        row = {}
        for name in SENSORS + PARAMETERS:
            r = results[f"fc{fc}/{name}"]
            row[name] = (r["machine"] - p["machine"], r["method3"] - p["method3"])
        row["root sum"] = tuple(math.sqrt(sum(v[i] ** 2 for n, v in row.items()))
                                for i in (0, 1))
        mc = [results[k] for k in results if k.startswith(f"fc{fc}/mc")]
        if mc:
            row["Monte Carlo RMS"] = tuple(
                math.sqrt(np.mean([(r[w] - p[w]) ** 2 for r in mc])) for w in ("machine",
                                                                                "method3"))
        out[fc] = row
    return out


def render(tab: dict, mc_runs: int) -> list[str]:
    names = list(SENSORS + PARAMETERS) + ["root sum", "Monte Carlo RMS"]
    L = ["## Sensor errors through the firmware (Table I style)", "",
         "Alpha error (deg) in steady flight at each flight condition from a 1 % scale error "
         "(IV.3.2: \"each of the sensors and parameters is in error by 1 percent\"): one sensor "
         "at a time (and the initial weight, the parameter given at power-up), their root sum "
         f"(eq. 57), and a Monte Carlo of {mc_runs} runs per condition with every sensor's error "
         "drawn at once (normal, 1 % standard deviation). Each cell: the machine running "
         "alpha.s / the float Method III (eq. 36, exact C_z, true mass). Each figure is the "
         "mean over the last second of a 3 s flight less the perfect-sensor run's "
         "(`alpha69 accuracy`, sim/studies/sensor_study.py, run through "
         "sim/studies/sweep.py).", "",
         "| input | " + " | ".join(f"FC-{fc}" for fc in FCS) + " |",
         "|---|" + "---|" * len(FCS)]
    for n in names:
        if not all(n in tab[fc] for fc in FCS):
            continue
        L.append(f"| {n} | " + " | ".join(f"{tab[fc][n][0]:+.3f} / {tab[fc][n][1]:+.3f}"
                                          if n not in ("root sum", "Monte Carlo RMS") else
                                          f"{tab[fc][n][0]:.3f} / {tab[fc][n][1]:.3f}"
                                          for fc in FCS) + " |")
    L += ["", "The machine follows the float Method III wherever the sensor enters both the same "
          "way (Az, q, Mach, elevator). They part where the program differs from eq. (36): the "
          "weight the program holds is its own estimate, which a 1 % error in Az or q does not "
          "move in 3 s (tau = 180 s), and the thrust and flap terms are the program's fitted "
          "polynomials. The float Method III's figures for Vt, hdot and Ax are zero: those "
          "sensors feed only Method II, and through it the weight filter.", ""]
    return L
