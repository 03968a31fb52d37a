"""The generated tables of docs/jsbsim.md: our 6-DOF against JSBSim on the Appendix aircraft, and
the alpha error of Method III (Section V.1.3, eq. 36) and of the whole-number computer on
JSBSim fighters.

``python -m alpha69.sim.studies.jsbsim_report`` prints both tables as Markdown. JSBSim is an
optional extra (``pip install 'alpha69[jsbsim]'``), imported when a table is made
(``sim.world.jsbsim_fly.require_jsbsim``).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from alpha69.errors import UserError
from alpha69.sim.loop.fits import fit_aircraft
from alpha69.sim.loop.flights import sensor_config
from alpha69.sim.loop.metrics import errors
from alpha69.sim.machines import machine
from alpha69.sim.world.jsbsim_aircraft import extract, format_toml
from alpha69.sim.world.jsbsim_appendix import crosscheck
from alpha69.sim.world.jsbsim_fly import fly_jsbsim
from alpha69.sim.world.methods import method3
from alpha69.sim.world.sensors import measure

CROSSCHECK_CASES = [(3, "steady"), (3, "pullup"), (3, "pushover"), (1, "bank-sideslip"),
                    (7, "doublet"), (8, "doublet"), (10, "gentle"), (11, "doublet")]
FIGHTERS = ["f16", "f15", "F4N", "A4"]
FIGHTER_FLIGHTS = [(20000.0, 0.7, "doublet", "none"), (20000.0, 0.7, "doublet", "moderate"),
                   (10000.0, 0.8, "pullup", "none"), (10000.0, 0.8, "pullup", "moderate")]
SETTLE_S = 0.5


def crosscheck_table(seconds: float = 8.0) -> str:
    lines = ["| flight | alpha (deg) | q (deg/s) | theta (deg) | Az (g) | V_a (ft/s) |",
             "|---|---:|---:|---:|---:|---:|"]
    for fc, man in CROSSCHECK_CASES:
        d = crosscheck(fc, man, seconds)["max_diff"]
        lines.append(f"| FC-{fc} {man} | {math.degrees(d['alpha']):.4f} | "
                     f"{math.degrees(d['q']):.3f} | {math.degrees(d['theta']):.3f} | "
                     f"{d['az'] / 32.174:.4f} | {d['vt']:.2f} |")
    return "\n".join(lines)


def _stats(err_deg):
    return float(np.sqrt(np.mean(err_deg ** 2))), float(np.max(np.abs(err_deg)))


def cz_function(d: dict):
    """cz(alpha, mach, de, df), vectorised, from an :func:`extract` result: the C_z table
    (bilinear, clamped), C_z_de(M) and the flap increment, as sim.world.aero reads the file."""
    al, ms = np.radians(d["alpha_deg"]), np.asarray(d["mach"])
    grid = RegularGridInterpolator((ms, al), np.asarray(d["cz"]))
    fl = d["flap"]
    ref = math.radians(fl["df_ref_deg"])

    def cz(alpha, mach, de, df):
        a = np.clip(alpha, al[0], al[-1])
        m = np.clip(mach, ms[0], ms[-1])
        base = grid(np.stack(np.broadcast_arrays(m, a), axis=-1))
        flap = df / ref * (fl["dcz0"] + fl["dcz_alpha"] * a)
        return base + np.interp(m, ms, d["cz_de"]) * de + flap
    return cz


def method3_error(rec, d: dict) -> tuple[float, float]:
    """Float Method III (eq. 36) on a trace with the extracted C_z and the true mass (the
    fighters' thrust lines are along x: no Z thrust)."""
    a = method3(rec["az"], rec["qbar"], rec["mach"], rec["de"], rec["df"], rec["mass"],
                cz_function(d), d["S"], 0.0, lo=math.radians(-8), hi=math.radians(26))
    k0 = int(np.searchsorted(rec["t"], SETTLE_S))
    return _stats(np.degrees(a[k0:] - rec["alpha"][k0:]))


def wnc_error(rec, ac_file: str, mach: float, engine: str = "golden"):
    """(rms, peak) of the WNC's alpha on a trace, or the reason it cannot run (a string). The
    firmware is fitted over the flight's Mach +-20 %, as ``alpha69 jsbsim-run`` does."""
    wnc = machine("wnc")
    try:
        prog = wnc.program(fit_aircraft(ac_file, mach_range=(0.8 * mach, 1.2 * mach)), ac_file)
    except UserError as exc:
        return str(exc.message)
    return errors(wnc.fly(prog, rec, wnc.engine(engine), maneuver="jsbsim"))["vs_true"]


def fighters_table(seconds: float = 8.0) -> str:
    cfg = sensor_config(None)                   # perfect sensors, as `alpha69 run`
    lines = ["| aircraft | weight (lb) | flight | turbulence (r.m.s. w_g) | Method III float "
             "rms / peak (deg) | WNC rms / peak (deg) |", "|---|---:|---|---|---:|---:|"]
    notes = []
    with tempfile.TemporaryDirectory() as tmp:
        for model in FIGHTERS:
            ac_file = str(Path(tmp) / f"{model}.toml")
            try:
                d, extract_ok = extract(model), True
            except UserError as exc:        # no firmware file; Method III still flies its C_z
                d, extract_ok, why = extract(model, check=False), False, exc.message
            if extract_ok:
                Path(ac_file).write_text(format_toml(d))
            for h, mach, man, turb in FIGHTER_FLIGHTS:
                rec = measure(fly_jsbsim(model, h, mach, man, seconds, turb, seed=1), cfg, seed=1)
                m3 = method3_error(rec, d)
                w = wnc_error(rec, ac_file, mach) if extract_ok else why
                if isinstance(w, str):
                    notes.append(f"{model}: {w}")
                    wtxt = "no firmware (see notes)"
                else:
                    wtxt = f"{w[0]:.3f} / {w[1]:.3f}"
                gust = float(np.std(rec["wg"]))
                lines.append(f"| {model} | {d['W']:.0f} | {h:g} ft Mach {mach:g} {man} | {turb} "
                             f"({gust:.1f} ft/s) | {m3[0]:.3f} / {m3[1]:.3f} | {wtxt} |")
    text = "\n".join(lines)
    if notes:
        text += "\n\nNotes:\n" + "\n".join(f"- {n}" for n in sorted(set(notes)))
    return text


if __name__ == "__main__":
    print("### Cross-check: max |JSBSim - ours| over 8 s\n")
    print(crosscheck_table())
    print("\n### Alpha error on JSBSim fighters (perfect sensors, 8 s, after 0.5 s)\n")
    print(fighters_table())
