"""The JSBSim fleet (docs/jsbsim.md, "The fleet"): every fixed-wing powered aircraft shipped with
the ``jsbsim`` package, flown at two conditions inside its own envelope (sim.world.
jsbsim_envelope: a doublet and a pull-up), calm and in moderate turbulence, and measured by the
alpha program of both machines (the WNC of Section V.4 and the DDA of Section V.3) against the
report's target (IV.4: +-0.2 deg above 125 kt, +-0.5 deg below), through the sweep runner
(sim.studies.sweep: local processes or Dask).

One task per aircraft (``fly_aircraft``): choose its conditions, and at each: fly the two
flights, extract the aircraft file over the Mach band flown (sim.world.jsbsim_aircraft), fit
the firmware to it over the alpha band the flights reach (interpretations J-8), run both
machines. Every stage that refuses records its one-line reason, so the
table names the measured cause of every aircraft that does not trim, fit or meet the target.
``fleet_models`` says which shipped models are in the fleet and why the others are not.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.jsbsim_model import model_names

__all__ = ["fleet_models", "fly_aircraft", "run_fleet", "task_key", "TURBULENCE", "MACHINES", "SECONDS",
           "NOT_FIXED_WING"]

TURBULENCE = ("none", "moderate")
MACHINES = ("wnc", "dda")
SECONDS = 8.0
SEED = 1
# shipped models the XML cannot tell are not fixed-wing aircraft (the rest is decided by it)
NOT_FIXED_WING = {"paraglider": "a paraglider (a flexible wing)",
                  "Pterosaur": "an animal (a pterosaur)"}


def fleet_models() -> tuple[list[str], dict[str, str]]:
    """(the fleet, {excluded model: why}) among the shipped models: in it, every model with an
    engine, a lift axis and an elevator, that floats on no gas (no buoyant forces)."""
    # deferred: the XML reader is only needed when the fleet is listed
    import xml.etree.ElementTree as ET
    from alpha69.sim.world.jsbsim_xml import model_file, read_model
    fleet, out = [], {}
    for m in model_names():
        if m in NOT_FIXED_WING:
            out[m] = NOT_FIXED_WING[m]
            continue
        try:
            x = read_model(m)
        except UserError as exc:
            out[m] = exc.message.split(": ", 1)[-1]
            continue
        if not x.powered:
            out[m] = "no engine (a glider or re-entry vehicle)"
        elif ET.parse(model_file(m)).getroot().find("buoyant_forces") is not None:
            out[m] = "lighter than air (buoyant forces)"
        else:
            fleet.append(m)
    return fleet, out


def _weights(run) -> list[float] | None:
    # deferred: the loop's metrics are imported with the machines, in the worker
    from alpha69.sim.loop.metrics import settle_index
    w = run.outputs.get("WT")
    if w is None:
        return None
    w = np.asarray(w[settle_index():], dtype=float)
    return [float(w.min()), float(w.max())] if len(w) else None


def _fly(model, c, turb, seconds, cfg):
    """(the measured flight or None, its row): one flight of a condition, its true numbers."""
    # deferred: the simulation is imported in the worker that runs the task
    from alpha69.sim.world.jsbsim_fly import fly_jsbsim
    from alpha69.sim.world.sensors import measure
    row = {"turbulence": turb}
    try:
        rec = fly_jsbsim(model, c.h, c.mach, c.maneuver, seconds, turb, seed=SEED)
    except UserError as exc:
        row["why"] = f"flight: {exc.message}"
        return None, row
    rec = measure(rec, cfg, seed=SEED)
    row["weight_true"] = float(np.mean(rec["mass"])) * 32.174
    row["alpha_max_deg"] = float(np.degrees(np.max(rec["alpha"])))
    row["vt_min_kt"] = float(np.min(rec["vt"])) / 1.68781
    return rec, row


def _run(rec, row, c, progs, engine) -> None:
    """Both machines' alpha programs on one measured flight, into its row."""
    # deferred: the machines are imported in the worker that runs the task
    from alpha69.sim.loop.metrics import summary_row
    from alpha69.sim.machines import machine
    from alpha69.sim.studies.fleet_cause import cause
    for name, prog in progs.items():
        if isinstance(prog, str):
            row[name] = {"why": prog}
            continue
        m = machine(name)
        try:
            run = m.fly(prog, rec, m.engine(engine), maneuver=c.maneuver)
        except UserError as exc:
            row[name] = {"why": f"run: {exc.message}"}
            continue
        s = summary_row(run, delay=m.readout_delay_s)
        row[name] = {"rms": s["rms_deg"], "peak": s["peak_deg"], "target": s["target_deg"],
                     "met": s["verdict"] == "met", "weight": _weights(run),
                     "twin_rms": s["twin_rms_deg"]}
        if not row[name]["met"]:
            row[name]["cause"] = cause(run, rec)


def _fit(ac_file: str, recs, d: dict):
    """(fits by machine, the alpha band, a note): the fit over the alpha band the condition's
    flights reach (sim.loop.fits.flown_alpha_range: widened by 1 deg, containing zero, within
    the attached flow; interpretations J-8), as over the Mach band flown (J-3); where the
    model's lift has a pitch-rate term (``d["C_z_q"]``, measured by the extraction), the WNC's
    fit takes it (``--pitch-rate``, beyond the report: J-9) and the DDA's, which has no unit for
    it, does not."""
    # deferred: the fit is imported in the worker that runs the task
    from alpha69.sim.loop.fits import (JSBSIM_FIT_NORM, fit_aircraft, flown_alpha_range,
                                       has_pitch_term)
    band, note = flown_alpha_range(ac_file, np.concatenate([r["alpha"] for r in recs]))
    plain = fit_aircraft(ac_file, alpha_range=band, norm=JSBSIM_FIT_NORM)
    fits = {name: plain for name in MACHINES}
    if has_pitch_term(d["C_z_q"]):
        fits["wnc"] = fit_aircraft(ac_file, alpha_range=band, pitch_rate=d["C_z_q"],
                                   chord=d["c"], norm=JSBSIM_FIT_NORM)
    return fits, band, note


def fly_aircraft(arg: dict) -> dict:
    """One aircraft of the fleet (a sweep task): ``arg`` = {"model", "machines", "engine"} and
    optionally "seconds" (default SECONDS) and "turbulence" (default TURBULENCE)."""
    # deferred: the simulation is imported in the worker that runs the task
    from alpha69.sim.loop.flights import sensor_config
    from alpha69.sim.machines import machine
    from alpha69.sim.world.jsbsim_aircraft import extract, format_toml
    from alpha69.sim.world.jsbsim_envelope import conditions
    from alpha69.sim.world.jsbsim_fly import flown_band
    from alpha69.sim.world.jsbsim_model import model_errors
    model, t0 = arg["model"], time.monotonic()
    out = {"model": model, "conditions": []}
    cfg = sensor_config(None)                  # perfect sensors, as `alpha69 run`
    try:
        with model_errors(model):
            conds = conditions(model)
    except UserError as exc:
        out["why"] = exc.message
        return out
    with tempfile.TemporaryDirectory() as tmp:
        for c in conds:
            row = {"maneuver": c.maneuver, "h": c.h, "mach": c.mach, "cl": c.cl,
                   "vt_kt": c.vt_kt, "gamma": c.gamma, "flights": []}
            out["conditions"].append(row)
            if not c.ok:
                row["why"] = f"trim: {c.why}"
                continue
            # the flights first: the fit takes the alpha band they reach (J-8)
            flown = [_fly(model, c, turb, arg.get("seconds", SECONDS), cfg)
                     for turb in arg.get("turbulence", TURBULENCE)]
            row["flights"] = [r for _, r in flown]
            recs = [rec for rec, _ in flown if rec is not None]
            if not recs:
                continue
            ac_file = str(Path(tmp) / f"{Path(model).stem}-{c.maneuver}.toml")
            try:
                with model_errors(model):
                    d = extract(model, mach_range=flown_band(c.mach), altitudes=[c.h])
                Path(ac_file).write_text(format_toml(d))
                row["W"], row["convention"] = d["W"], d["convention"]
                fits, band, row["alpha_note"] = _fit(ac_file, recs, d)
                row["alpha_band_deg"] = [float(np.degrees(b)) for b in band]
                row["C_z_q"] = d["C_z_q"]
                row["pitch_term"] = fits["wnc"].kq is not None
                row["fit_rms"] = float(fits["wnc"].report["alpha_error_deg_rms"])
                row["fit_max"] = float(fits["wnc"].report["alpha_error_deg_max"])
            except UserError as exc:
                row["why"] = f"extract/fit: {exc.message.replace(ac_file, 'the aircraft file')}"
                continue
            progs = {}
            for name in arg["machines"]:
                try:
                    progs[name] = machine(name).program(fits[name], ac_file)
                except UserError as exc:
                    progs[name] = f"program: {exc.message.replace(ac_file, 'the aircraft file')}"
            for rec, frow in flown:
                if rec is not None:
                    _run(rec, frow, c, progs, arg["engine"])
    out["seconds"] = time.monotonic() - t0
    return out


def run_fleet(pairs, out_path, engine: str = "verilator", workers: int = 2, scheduler=None,
              progress=None, seconds: float = SECONDS, turbulence=TURBULENCE) -> dict:
    """{(model, machine): fly_aircraft result} for ``pairs`` of (model, machine) through the
    sweep runner (results kept in ``out_path``, a JSON-lines file: an interrupted fleet
    resumes, and a fleet run again with more pairs runs only the new ones)."""
    # deferred: the sweep runner is imported when a fleet runs
    from alpha69.sim.studies.sweep import run_sweep
    tasks = [(task_key(m, mach, engine), {"model": m, "machines": [mach], "engine": engine,
                                          "seconds": seconds, "turbulence": list(turbulence)})
             for m, mach in pairs]
    res = run_sweep(tasks, fly_aircraft, out_path, scheduler=scheduler, workers=workers,
                    progress=progress)
    return {tuple(k.split("|")[:2]): v for k, v in res.items()}


def task_key(model: str, machine: str, engine: str) -> str:
    return f"{model}|{machine}|{engine}"
