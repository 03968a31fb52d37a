"""The generated tables of docs/jsbsim.md (issue 13): our 6-DOF against JSBSim on the Appendix
aircraft, and the alpha error of Method III (Section V.1.3, eq. 36) on JSBSim fighters.

``python -m alpha69.sim.world.jsbsim_report`` prints both tables as Markdown.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from alpha69.errors import UserError

CROSSCHECK_CASES = [(3, "steady"), (3, "pullup"), (3, "pushover"), (1, "bank-sideslip"),
                    (7, "doublet"), (8, "doublet"), (10, "gentle"), (11, "doublet")]
FIGHTERS = ["f16", "f15", "F4N"]
FIGHTER_FLIGHTS = [(20000.0, 0.7, "doublet", "none"), (20000.0, 0.7, "doublet", "moderate"),
                   (10000.0, 0.8, "pullup", "none"), (10000.0, 0.8, "pullup", "moderate")]
SETTLE_S = 0.5


def crosscheck_table(seconds: float = 8.0) -> str:
    from alpha69.sim.world.jsbsim_appendix import crosscheck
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


def method3_error(rec, ac) -> tuple[float, float]:
    """Float Method III (eq. 36) on a trace with the extracted C_z and the true mass."""
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.methods import method3
    am = AeroModel(ac)
    cz = np.vectorize(am.cz)
    zt = np.vectorize(am.z_thrust)(rec["throttle"], rec["mach"], rec["rho"])
    a = method3(rec["az"], rec["qbar"], rec["mach"], rec["de"], rec["df"], rec["mass"], cz,
                ac.S, zt, lo=math.radians(-8), hi=math.radians(26))
    k0 = int(np.searchsorted(rec["t"], SETTLE_S))
    return _stats(np.degrees(a[k0:] - rec["alpha"][k0:]))


def wnc_error(rec, ac_file: str, engine: str = "golden"):
    """(rms, peak) of the WNC's alpha on a trace, or the reason it cannot run (a string)."""
    from alpha69.firmware.interface import build
    from alpha69.sim import run as runmod
    from alpha69.sim.engines import get_engine
    try:
        prog, _ = build(ac_file)
    except UserError as exc:
        return str(exc.message)
    seg = runmod.Segment(None, "jsbsim", runmod.frame_samples(rec), None)
    seg.words = prog.input_words(seg.record)
    runmod.run_segment(prog, seg, get_engine(engine))
    return runmod.segment_errors(seg)["vs_true"]


def fighters_table(seconds: float = 8.0) -> str:
    from alpha69.sim.run import sensor_config
    from alpha69.sim.world.aircraft import load_aircraft
    from alpha69.sim.world.jsbsim_aircraft import extract, format_toml
    from alpha69.sim.world.jsbsim_fly import fly_jsbsim
    from alpha69.sim.world.sensors import measure
    cfg = sensor_config(None)                   # perfect sensors, as `alpha69 run`
    lines = ["| aircraft | weight (lb) | flight | turbulence | Method III float rms / peak "
             "(deg) | WNC rms / peak (deg) |", "|---|---:|---|---|---:|---:|"]
    notes = []
    with tempfile.TemporaryDirectory() as tmp:
        for model in FIGHTERS:
            ac_file = str(Path(tmp) / f"{model}.toml")
            Path(ac_file).write_text(format_toml(extract(model)))
            ac = load_aircraft(ac_file)
            for h, mach, man, turb in FIGHTER_FLIGHTS:
                rec = measure(fly_jsbsim(model, h, mach, man, seconds, turb, seed=1), cfg, seed=1)
                m3 = method3_error(rec, ac)
                w = wnc_error(rec, ac_file)
                if isinstance(w, str):
                    notes.append(f"{model}: {w}")
                    wtxt = "no firmware (see note)"
                else:
                    wtxt = f"{w[0]:.3f} / {w[1]:.3f}"
                lines.append(f"| {model} | {ac.W:.0f} | {h:g} ft Mach {mach:g} {man} | {turb} "
                             f"| {m3[0]:.3f} / {m3[1]:.3f} | {wtxt} |")
    text = "\n".join(lines)
    if notes:
        text += "\n\nNotes: " + "; ".join(sorted(set(notes)))
    return text


if __name__ == "__main__":
    print("### Cross-check: max |JSBSim - ours| over 8 s\n")
    print(crosscheck_table())
    print("\n### Alpha error on JSBSim fighters (perfect sensors, 8 s, after 0.5 s)\n")
    print(fighters_table())
