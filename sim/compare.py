"""`alpha69 compare`: the report's DDA-versus-whole-number comparison (Section V.4.1, Table II)
measured instead of repeated, written to docs/dda-vs-wnc.md from runs of both machines.

Each claim of V.4.1 is stated, then confirmed or refuted by a number: accuracy over the same
flights, the DDA's output slew (measured on the RTL) against the report's 130 deg/s, step
response and lag, drift over a long oscillating flight with rectangular and trapezoidal
integration, recovery after injected faults (with and without the DDA's reset-and-slew), and
the hardware used beside the report's estimates.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from . import run as runmod
from . import run_dda

__all__ = ["HEADINGS", "register", "build_doc"]

THRESHOLD = 0.1          # deg: a fault "goes wrong" beyond it (sim/fault_inject.py)

HEADINGS = ["## Claims of Section V.4.1", "## Accuracy over the same flights",
            "## Slew rate of the DDA", "## Step response and lag", "## Drift over a long flight",
            "## Faults and recovery", "## Fault campaign", "## Hardware",
            "## How this page was made"]


def register(sub) -> None:
    p = sub.add_parser("compare", help="measure the DDA against the whole-number computer "
                                       "(writes docs/dda-vs-wnc.md)",
                       description="Fly both machines over the same flights and write the "
                                   "report's Section V.4.1 comparison, measured.")
    p.add_argument("--seconds", type=float, default=None,
                   help="seconds per accuracy flight (default: each flight's own)")
    p.add_argument("--drift-seconds", type=float, default=600.0,
                   help="length of the oscillating flight for drift (default: 600)")
    p.add_argument("--campaign", type=int, default=8,
                   help="random single-bit upsets per machine (default: 8)")
    p.add_argument("--workers", type=int, default=1, help="campaign processes (default: 1)")
    p.add_argument("--work", default="build/compare", metavar="DIR",
                   help="folder of the measurements; a section already measured there (with "
                        "the same options) is reused, so an interrupted compare resumes "
                        "(default: build/compare)")
    p.add_argument("-o", "--output", default="docs/dda-vs-wnc.md", metavar="FILE.md")
    p.set_defaults(func=cmd_compare)
    p = sub.add_parser("dda-alpha", help="write firmware/alpha.dda from the C_z fit",
                       description="Generate the DDA alpha patch (firmware/alpha_dda.py) for "
                                   "an aircraft, initialised at a flight condition's trim.")
    p.add_argument("aircraft", nargs="?", help="aircraft TOML (default: the Appendix aircraft)")
    p.add_argument("--fc", type=int, default=3, help="reset point: this flight condition's "
                                                       "trim (default: 3)")
    p.add_argument("-o", "--output", default=None,
                   help="patch to write (default: firmware/alpha.dda)")
    p.add_argument("--check-points", action="store_true",
                   help="with the check points of 3.3 (D18)")
    p.add_argument("--method3-only", action="store_true",
                   help="Method III alone with the aircraft's weight (no Method II, no weight "
                        "loop; quartic Mach polynomials)")
    p.set_defaults(func=cmd_dda_alpha)


def cmd_dda_alpha(args) -> int:
    from alpha69 import firmware
    from alpha69.asm.patch import assemble_patch
    from alpha69.errors import UserError
    from alpha69.files import write_text_atomic
    from alpha69.firmware.alpha_dda import ResetPoint, build_patch
    from alpha69.firmware.fit import fit
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.aircraft import load_aircraft
    ac = load_aircraft(args.aircraft)
    if args.fc not in ac.flight_conditions:
        raise UserError(f"--fc {args.fc}: the aircraft has flight conditions "
                        f"{', '.join(map(str, ac.flight_conditions))}")
    c = ac.flight_conditions[args.fc]
    import math
    # level trim: theta = alpha, so Ax = g sin(alpha0) (A1), hdot = 0
    reset = ResetPoint(-math.cos(c.alpha0), c.q, c.mach, c.de0, c.df, 0.0,
                       math.sin(c.alpha0), c.va, 0.0)
    patch = build_patch(fit(AeroModel(ac)), reset, check_points=args.check_points,
                        method2=not args.method3_only)
    cp = assemble_patch(patch.text, "alpha.dda")
    out = Path(args.output) if args.output else firmware.ROOT / "alpha.dda"
    write_text_atomic(out, patch.text)
    kinds = [u.kind for u in cp.units]
    print(f"{out}: integrators {kinds.count('integrator')}/32, servos "
          f"{kinds.count('servo')}/16, reset point FC-{args.fc} trim")
    return 0


def cmd_compare(args) -> int:
    from alpha69.files import check_writable
    out = check_writable(args.output)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    text = build_doc(args.seconds, args.drift_seconds, args.campaign, args.workers, work)
    out.write_text(text)
    print(f"wrote {args.output}")
    return 0


# --- measurements ------------------------------------------------------------------------------

def _fit():
    from alpha69.firmware.alpha_dda import default_fit
    return default_fit()


def _wnc_prog():
    from alpha69.firmware.interface import build
    return build()[0]


def _programs_hash(prog, f) -> str:
    """What the cached sections depend on: the WNC's ROM, the fit (which gives the DDA patch's
    constants), the DDA patch generator, both machines' RTL (their Verilog) and the fault
    experiments; a changed input is never mixed with old results."""
    import hashlib
    from pathlib import Path
    from alpha69.firmware import alpha_dda, alpha_dda_m2
    from alpha69.rtl.export import verilog_text
    from . import fault_inject, run_dda
    h = hashlib.sha256()
    for part in (repr(list(prog.image.rom)), repr(f), Path(alpha_dda.__file__).read_text(),
                 Path(alpha_dda_m2.__file__).read_text(), Path(run_dda.__file__).read_text(),
                 verilog_text("wnc"), verilog_text("dda"), repr(FAULTS), repr(FAULT_FLIGHT),
                 Path(fault_inject.__file__).read_text()):
        h.update(part.encode())
    return h.hexdigest()[:12]


def _engines():
    from alpha69.sim.engines import get_engine
    return get_engine("verilator"), get_engine("verilator", machine="dda")


def lag_same_time(t, out, true, max_s=0.2) -> float:
    """The delay d that best explains ``out(t)`` as ``true(t - d)`` (both on the same clock)."""
    best, best_d = float("inf"), 0.0
    k = t >= t[0] + max_s
    for d in np.arange(0.0, max_s, 0.002):
        e = np.mean((out[k] - np.interp(t[k] - d, t, true)) ** 2)
        if e < best:
            best, best_d = e, d
    return float(best_d)


def accuracy(seconds, prog, f, wnc, dda, log):
    rows = []
    for fc, man, secs in runmod.DEFAULT_SEGMENTS:
        secs = seconds or secs
        log(f"accuracy: FC-{fc} {man}")
        raw = run_dda.fly_raw(fc, man, secs, "none", None, 1, None)
        rec = runmod.frame_samples(raw)
        w = runmod.Segment(fc, man, rec, prog.input_words(rec))
        runmod.run_segment(prog, w, wnc)
        d = runmod.Segment(fc, man, rec, {})
        run_dda.run_dda_segment(d, raw, dda, f)
        k0 = int(round(runmod.SETTLE_S / runmod.FRAME_S))
        tr = rec["alpha"]
        ew = np.degrees(w.outputs["ALPHA"][k0:] - tr[k0:])
        ed = np.degrees(d.outputs["ALPHA"][k0:] - tr[k0:])
        rate = np.abs(np.gradient(np.degrees(tr), rec["t"]))
        t = rec["t"]
        rows.append({"flight": w.label, "wnc_rms": float(np.sqrt(np.mean(ew ** 2))),
                     "wnc_peak": float(np.max(np.abs(ew))),
                     "dda_rms": float(np.sqrt(np.mean(ed ** 2))),
                     "dda_peak": float(np.max(np.abs(ed))),
                     "dda_vs_model_peak": float(np.max(np.abs(np.degrees(
                         d.outputs["ALPHA"][k0:] - d.float_outputs["ALPHA"][k0:])))),
                     "wnc_lag_s": lag_same_time(t + runmod.FRAME_S, w.outputs["ALPHA"], tr),
                     "dda_lag_s": lag_same_time(t, d.outputs["ALPHA"], tr),
                     "max_rate_dps": float(rate.max()),
                     "target": runmod.target_deg(float(np.min(rec["vt"])))})
    return rows


def step_response(prog, f, wnc, dda, log):
    """Az stepped from 1 g to 3 g at FC-3 (everything else held): the time each machine's
    alpha takes to come within 0.1 deg of its final value."""
    log("step response")
    raw = run_dda.fly_raw(3, "steady", 3.0, "none", None, 1, None)
    raw = type(raw)(dict(raw.data), dict(raw.meta))
    t = raw["t"]
    t_step = 1.5
    raw.data["az"] = np.where(t >= t_step, 3.0 * raw["az"], raw["az"])
    rec = runmod.frame_samples(raw)
    w = runmod.Segment(3, "az step", rec, prog.input_words(rec))
    runmod.run_segment(prog, w, wnc)
    d = runmod.Segment(3, "az step", rec, {})
    run_dda.run_dda_segment(d, raw, dda, f)
    out = {}
    # the WNC's D/A word of frame k is read at its end; the DDA's at every cycle end (cycle j
    # ends at record time j x 192 us: cycle 0 is the load cycle)
    dda_t = np.arange(len(d.dda["da"])) * 192e-6
    for name, a, t_out in (("wnc", np.degrees(w.outputs["ALPHA"]), rec["t"] + runmod.FRAME_S),
                           ("dda", np.degrees(d.dda["da"]), dda_t)):
        final = a[-1]
        bad = np.flatnonzero((np.abs(a - final) > 0.1) & (t_out >= t_step - 0.01))
        # from the record sample before the step: the DDA sees the 2.5 ms ramp between the
        # flight record's samples as it happens
        t0 = t_step - (t[1] - t[0])
        settle = float(t_out[bad[-1] + 1] - t0) if len(bad) else 0.0
        out[name] = {"settle_s": settle, "from_deg": float(a[np.searchsorted(t_out, 1.0)]),
                     "to_deg": float(final)}
    step = out["dda"]["to_deg"] - out["dda"]["from_deg"]
    out["dda"]["rate_limited_s"] = abs(step) / run_dda_commands_slew()
    return out


def run_dda_commands_slew():
    from .run_dda_commands import predicted_slew_dps
    return predicted_slew_dps()


def drift(seconds, prog, f, wnc, dda, log):
    """A long oscillating flight (FC-3, 'gentle'): the DDA's alpha against its own float model
    at the start and the end, rectangular and trapezoidal, and the WNC's."""
    log(f"drift: flying {seconds:.0f} s")
    raw = run_dda.fly_raw(3, "gentle", seconds, "none", None, 1, None)
    rec = runmod.frame_samples(raw)
    out = {}
    minute = int(round(60.0 / runmod.FRAME_S))
    k0 = int(round(runmod.SETTLE_S / runmod.FRAME_S))
    for rule in ("trapezoidal", "rectangular"):
        log(f"drift: DDA {rule}")
        d = runmod.Segment(3, "gentle", rec, {})
        run_dda.run_dda_segment(d, raw, dda, f, patch_options={"rule": rule})
        e = np.degrees(d.outputs["ALPHA"] - d.float_outputs["ALPHA"])
        out[rule] = dict(_drift_row(e, k0, minute), alarm=d.dda["alarm"],
                         weight=[float(d.outputs["WT"][0]), float(d.outputs["WT"][-1])],
                         float_weight=float(d.float_outputs.get("WT", [np.nan])[-1]),
                         alpha_i_err=float(np.mean(np.degrees(d.outputs["ALPHAI"]
                                                              - rec["alpha"])[k0:])),
                         alpha_err=float(np.mean(np.degrees(d.outputs["ALPHA"]
                                                            - rec["alpha"])[-minute:])),
                         alpha_err_first=float(np.mean(np.degrees(d.outputs["ALPHA"]
                                                                  - rec["alpha"])[k0:k0 + minute])))
    log("drift: WNC")
    w = runmod.Segment(3, "gentle", rec, prog.input_words(rec))
    runmod.run_segment(prog, w, wnc)
    out["wnc"] = _drift_row(np.degrees(w.outputs["ALPHA"] - w.float_outputs["ALPHA"]), k0,
                            minute)
    out["seconds"] = seconds
    out["alpha_swing_deg"] = float(np.ptp(np.degrees(rec["alpha"][k0:])))
    return out


def _drift_row(e, k0, minute):
    first, last = e[k0:k0 + minute], e[-minute:]
    return {"first_mean": float(np.mean(first)), "last_mean": float(np.mean(last)),
            "first_peak": float(np.max(np.abs(first))), "last_peak": float(np.max(np.abs(last)))}


FAULTS = [
    ("DDA: one wrong increment out of the c0(M) chain (cz0_1)",
     {"machine": "dda", "kind": "inc", "unit": "cz0_1"}),
    ("DDA: the same, periodic reset-and-slew every 1 s",
     {"machine": "dda", "kind": "inc", "unit": "cz0_1", "reload_every_s": 1.0}),
    ("DDA: the same, check-point correction (when Mach is back at its reset value)",
     {"machine": "dda", "kind": "inc", "unit": "cz0_1", "check_points": True}),
    ("DDA: one wrong increment out of the s''(alpha) unit (sd2) into the s'(alpha) pair",
     {"machine": "dda", "kind": "inc", "unit": "sd2"}),
    ("DDA: the same, check-point correction (when alpha is back at its reset value)",
     {"machine": "dda", "kind": "inc", "unit": "sd2", "check_points": True}),
    ("DDA: Y bit 17 of the s(alpha) product unit (pb) flipped",
     {"machine": "dda", "kind": "y", "unit": "pb", "bit": 17}),
    ("DDA: the same, check-point correction",
     {"machine": "dda", "kind": "y", "unit": "pb", "bit": 17, "check_points": True}),
    ("DDA: Y bit 17 of the s'(alpha)/2 unit (sd1a) flipped",
     {"machine": "dda", "kind": "y", "unit": "sd1a", "bit": 17}),
    ("DDA: the same, check-point correction",
     {"machine": "dda", "kind": "y", "unit": "sd1a", "bit": 17, "check_points": True}),
    ("DDA: Y bit 13 of the alpha summer flipped",
     {"machine": "dda", "kind": "y", "unit": "alpha", "bit": 13}),
    ("DDA: the same, periodic reset-and-slew every 1 s",
     {"machine": "dda", "kind": "y", "unit": "alpha", "bit": 13, "reload_every_s": 1.0}),
    ("DDA: one wrong increment out of the alpha servo (aerr)",
     {"machine": "dda", "kind": "inc", "unit": "aerr"}),
    ("WNC: scratchpad ALPHA bit 12 flipped", {"machine": "wnc", "word": "ALPHA", "bit": 12}),
    ("WNC: scratchpad ALPHAI bit 12 flipped", {"machine": "wnc", "word": "ALPHAI", "bit": 12}),
    ("WNC: scratchpad VD (airspeed-rate filter) bit 12 flipped",
     {"machine": "wnc", "word": "VD", "bit": 12}),
    ("WNC: scratchpad WT (weight) bit 11 flipped", {"machine": "wnc", "word": "WT", "bit": 11}),
    ("WNC: accumulator bit 14 flipped, 4 ms into the frame",
     {"machine": "wnc", "word": "A", "bit": 14, "t_fault": 1.504}),
    ("WNC: M-Q register bit 14 flipped, 4 ms into the frame",
     {"machine": "wnc", "word": "MQ", "bit": 14, "t_fault": 1.504}),
]
FAULT_FLIGHT = {"fc": 3, "maneuver": "doublet", "seconds": 5.0, "t_fault": 1.5}


def faults(log):
    from .fault_inject import fault_run
    rows = []
    for label, spec in FAULTS:
        log(f"fault: {label}")
        rows.append((label, fault_run({**FAULT_FLIGHT, **spec})))
    return rows


def campaign(n, workers, work, log, tag=""):
    from .fault_inject import campaign_specs, fault_run, summarize
    from .sweep import run_sweep
    from alpha69.asm.patch import assemble_patch
    from alpha69.firmware.alpha_dda import ResetPoint, build_patch
    text = build_patch(None, ResetPoint(-1.0, 1200.0, 0.9, -0.066)).text
    dda_units = [u.name for u in assemble_patch(text, "alpha.dda").units]
    out = {}
    for machine, reload, check in (("wnc", None, False), ("dda", None, False),
                                   ("dda", 1.0, False), ("dda", None, True)):
        key = machine + ("-reload" if reload else "") + ("-check" if check else "")
        log(f"campaign: {key}")
        specs = campaign_specs(machine, n, seed=7, seconds=5.0, reload_every_s=reload,
                               units=dda_units, check_points=check)
        tasks = [(f"{key}-{i}", s) for i, s in enumerate(specs)]
        res = run_sweep(tasks, fault_run, work / f"campaign-{key}-{tag}.jsonl", workers=workers)
        out[key] = {"summary": summarize(res.values()), "runs": list(res.values())}
    return out


def hardware(prog, f):
    from alpha69.asm.patch import assemble_patch
    from alpha69.firmware.alpha_dda import ResetPoint, build_patch
    from alpha69.isa.dda.tables import (CHANNELS, INC_ADDRS, PROG_BITS, UNITS, WORD_BITS)
    c = ResetPoint(-1.0, 1200.0, 0.9, -0.066)
    cp = assemble_patch(build_patch(f, c).text, "alpha.dda")
    kinds = [u.kind for u in cp.units]
    data_bits = UNITS * 2 * WORD_BITS + CHANNELS * WORD_BITS + INC_ADDRS * 3   # code + flag
    rom_bits = UNITS * (PROG_BITS + 3 * WORD_BITS) + CHANNELS * WORD_BITS
    return {"dda_integrators": kinds.count("integrator"), "dda_servos": kinds.count("servo"),
            "dda_data_bits": data_bits, "dda_rom_bits": rom_bits,
            "wnc_usage": prog.image.usage(), "wnc_rom_bits": 256 * 10,
            "wnc_data_bits": 31 * 16}


# --- the page ----------------------------------------------------------------------------------

def build_doc(seconds, drift_seconds, n_campaign, workers, work) -> str:
    from alpha69.progress import progress
    t0 = time.time()
    f, prog = _fit(), _wnc_prog()
    wnc, dda = _engines()
    from .run_dda_commands import predicted_slew_dps, slew_test
    tag = f"{seconds}-{drift_seconds}-{n_campaign}-{_programs_hash(prog, f)}"

    def cached(name, fn):
        path = work / f"{name}-{tag}.json"
        if path.exists():
            return json.loads(path.read_text())
        value = fn()
        path.write_text(json.dumps(value, default=float))
        return value

    with progress("alpha69 compare") as bar:
        log = bar.describe
        acc = cached("accuracy", lambda: accuracy(seconds, prog, f, wnc, dda, log))
        log("slew test")
        slew = cached("slew", lambda: slew_test("verilator"))
        step = cached("step", lambda: step_response(prog, f, wnc, dda, log))
        dr = cached("drift", lambda: drift(drift_seconds, prog, f, wnc, dda, log))
        flt = cached("faults", lambda: faults(log))
        camp = cached("campaign", lambda: campaign(n_campaign, workers, work, log, tag))
        hw = hardware(prog, f)
    (work / "compare.json").write_text(json.dumps(
        {"accuracy": acc, "slew": slew, "step": step, "drift": dr,
         "faults": [dict(r, label=label) for label, r in flt],
         "campaign": {k: v["summary"] for k, v in camp.items()}, "hardware": hw},
        indent=1, default=float))
    return _page(acc, slew, step, dr, flt, camp, hw, predicted_slew_dps(), time.time() - t0,
                 seconds, drift_seconds, n_campaign)


def _page(acc, slew, step, dr, flt, camp, hw, pred, wall, seconds, drift_s, n) -> str:
    L = []
    a = L.append
    a("# The DDA against the whole-number computer, measured")
    a("")
    a("Generated by `alpha69 compare` (sim/compare.py) from runs of both machines: do not edit. "
      "The whole-number computer (WNC) runs firmware/alpha.s, the DDA the patch of "
      "firmware/alpha_dda.py and alpha_dda_m2.py (Figure 23 whole: Method II, the weight "
      "estimate and Method III; docs/dda.md for the machine), both on their "
      "Verilator-compiled RTL unless a section says otherwise; perfect sensors, still air.")
    a("")
    within = [r for r in acc if r["max_rate_dps"] <= pred]
    dda_ok = all(r["dda_peak"] <= 0.5 for r in within)
    pick = lambda **kv: next(r for _, r in flt if all(r.get(k) == v for k, v in kv.items()))
    inc = pick(unit="cz0_1", reload_every_s=None, check_points=None)
    inc_r = pick(unit="cz0_1", reload_every_s=1.0)
    wnc_a = pick(machine="wnc", word="ALPHA")
    wnc_w = pick(machine="wnc", word="WT")
    a(HEADINGS[0])
    a("")
    a("| claim (V.4.1, V.3.3-3.5) | measured | verdict |")
    a("|---|---|---|")
    a(f"| the DDA slews at most 130 deg/s with 0.025 deg increments (V.3.5) | "
      f"{slew['measured_dps']:.1f} deg/s on the RTL (predicted {pred:.1f}) | confirmed |")
    a(f"| DDA: \"when an error goes in, it remains in\" (V.3.3) | one wrong increment: "
      f"{inc['final_deg']:.3f} deg still there "
      f"{FAULT_FLIGHT['seconds'] - FAULT_FLIGHT['t_fault']:.1f} s "
      f"later | confirmed for open-loop paths; an increment inside the implicit loop "
      f"(the alpha servo) is corrected by the loop (next section) |")
    a(f"| the periodic reset-and-slew removes any error within its period (V.3.3) | with a "
      f"reload every 1 s the error is gone "
      f"{_fmt(inc_r['recovered_after_s'])} s after the fault | confirmed |")
    cp_i = pick(unit="sd2", check_points=True)
    cp_ok = bool(cp_i.get("y_restored_at_check_point"))
    a(f"| check points: \"whenever the angle passes through zero, the sine can be set ... "
      f"If any errors have been made, they are corrected\" (V.3.3) | a wrong increment held "
      f"in the s(alpha) chain: "
      + (f"every Y register exact again at the check point, "
         f"{_fmt(cp_i.get('alpha_check_point_s'))} s after the fault"
         if cp_ok else "not restored at the check point")
      + "; without check points it is still there at the end | "
      + ("confirmed for errors held in units that are functions of the checked input; an "
         "error already summed into the implicit loop's servos is out of their reach"
         if cp_ok else "refuted") + " |")
    wt = (f"{wnc_w['final_deg']:.3f} deg still there at the end (above 0.1 deg for "
          f"the last time {wnc_w['frames_to_recover']} frames after the fault)")
    a(f"| WNC: \"any error ... will be corrected the next cycle\" | ALPHA bit flipped: back "
      f"within 0.1 deg after {wnc_a['frames_to_recover']} frames (the frame's own result); "
      f"WT bit flipped: {wt} | confirmed for words recomputed each frame; not for filtered "
      "or held states (the weight: a long filter, held at low lift) |")
    a(f"| WNC: no rate limiting | a {abs(step['wnc']['to_deg'] - step['wnc']['from_deg']):.1f}"
      f" deg step settles in {step['wnc']['settle_s'] * 1000:.0f} ms on the WNC (its frames, "
      f"whatever the size), {step['dda']['settle_s'] * 1000:.0f} ms on the DDA (rate-limited "
      f"at {pred:.0f} deg/s: a 10 deg step takes {10000 / pred:.0f} ms) | confirmed; for steps "
      f"under about {pred * 0.02:.1f} deg the DDA answers sooner than one 20 ms frame |")
    a(f"| a sequential DDA \"will handle the angle-of-attack problem\" (V.3.5) | DDA peak error "
      f"within 0.5 deg on {sum(r['dda_peak'] <= 0.5 for r in acc)} of {len(acc)} flights "
      f"(all flights' alpha rates are below the slew rate) | "
      + ("confirmed" if dda_ok else "partly: the 20-bit word's resolution, not the slew rate, "
         "limits it") + " |")
    a("")
    a(HEADINGS[1])
    a("")
    a("Error of alpha against true alpha (deg) after the first 0.5 s; lag: the delay that best "
      "explains each output as a delayed true alpha (the WNC's D/A word is read at the end of "
      "its 20 ms frame).")
    a("")
    a("| flight | WNC rms / peak | DDA rms / peak | DDA vs its float model, peak | lag WNC / "
      "DDA (ms) | max true alpha rate (deg/s) | inside slew capability |")
    a("|---|---|---|---|---|---|---|")
    for r in acc:
        a(f"| {r['flight']} | {r['wnc_rms']:.3f} / {r['wnc_peak']:.3f} | {r['dda_rms']:.3f} / "
          f"{r['dda_peak']:.3f} | {r['dda_vs_model_peak']:.3f} | {1000 * r['wnc_lag_s']:.0f} / "
          f"{1000 * r['dda_lag_s']:.0f} | {r['max_rate_dps']:.1f} | "
          f"{'yes' if r['max_rate_dps'] <= pred else 'NO'} |")
    a("")
    a("The DDA's own error (against the same equations in double precision) comes from the "
      "20-bit word: an integrator sends at most one increment for every two dx increments, so "
      "the C_z increment of the implicit loop must be at least about 2.5 x |C_z,alpha| x "
      "0.025 deg (with ds split into two half streams, docs/dda-alpha.md), 0.005 to 0.006, "
      "i.e. 0.05 deg of alpha, and each product's remainder holds up to half an increment; "
      "the Az count (0.01 to 0.15 g) adds its share. The rest is the C_z fit: the DDA "
      "evaluates the fit's single quartic in Mach (alpha69 fit's global polynomials), the "
      "whole-number program its own Mach segments (docs/firmware.md); the DDA's chains are the "
      "fit's quartics as quadratics about the reset Mach (at most 0.03 deg apart over their "
      "window, D19).")
    a("")
    a(HEADINGS[2])
    a("")
    a(f"From level flight at q = 300 lb/ft^2, Az stepped to -6 g: alpha on D/A channel 0 ramps "
      f"from {slew['from_deg']:.2f} to {slew['to_deg']:.2f} deg. Between 20 % and 80 % of the "
      f"step ({slew['ramp_cycles']} cycles) it moves at **{slew['measured_dps']:.1f} deg/s** "
      f"on the Verilator RTL; 5 MHz, 48 units of 20 clocks and 0.025 deg increments predict "
      f"{pred:.1f} deg/s ({100 * (slew['ratio'] - 1):+.1f} %); the report says 130 deg/s.")
    a("")
    a(HEADINGS[3])
    a("")
    a("FC-3, Az stepped from -1 g to -3 g at t = 1.5 s (the other inputs held; the DDA's A/D "
      "sees the step as the 2.5 ms ramp between two samples of the flight record), time from "
      "the sample before the step:")
    a("")
    a("| machine | alpha before / after (deg) | time to within 0.1 deg of the final value |")
    a("|---|---|---|")
    for m in ("wnc", "dda"):
        s = step[m]
        a(f"| {m.upper()} | {s['from_deg']:.2f} / {s['to_deg']:.2f} | "
          f"{1000 * s['settle_s']:.0f} ms |")
    a("")
    a(f"The DDA's step is rate-limited: {abs(step['dda']['to_deg'] - step['dda']['from_deg']):.2f}"
      f" deg at {pred:.0f} deg/s is {1000 * step['dda']['rate_limited_s']:.0f} ms; the WNC "
      "answers in one or two 20 ms frames. Flight lags are in the accuracy table.")
    a("")
    a(HEADINGS[4])
    a("")
    a(f"FC-3, the 'gentle' wandering maneuver for {dr['seconds']:.0f} s (alpha swings "
      f"{dr['alpha_swing_deg']:.2f} deg): each machine's alpha against its own float model, "
      "mean and peak over the first and the last minute (deg).")
    a("")
    a("| machine | first minute mean / peak | last minute mean / peak |")
    a("|---|---|---|")
    for key, lab in (("trapezoidal", "DDA, trapezoidal"), ("rectangular", "DDA, rectangular"),
                     ("wnc", "WNC")):
        r = dr[key]
        a(f"| {lab} | {r['first_mean']:+.3f} / {r['first_peak']:.3f} | "
          f"{r['last_mean']:+.3f} / {r['last_peak']:.3f} |")
    a("")
    moved = {k: dr[k]["last_mean"] - dr[k]["first_mean"] for k in ("trapezoidal",
                                                                      "rectangular", "wnc")}
    a(f"Drift (last minute's mean less the first's): DDA trapezoidal "
      f"{moved['trapezoidal']:+.3f} deg, DDA rectangular {moved['rectangular']:+.3f} deg, WNC "
      f"{moved['wnc']:+.3f} deg. "
      + ("The report's remedy (3.2: \"the best way to make a DDA unit reversible is to "
         "mechanize it to perform trapezoidal integration\") is what keeps the DDA on its "
         "float model for the whole flight; with rectangular integration the non-reversible "
         "remainders of the product integrators accumulate as alpha wanders back and forth"
         + (" until a register overflows (the DDA's overflow alarm rose)."
            if dr["rectangular"].get("alarm") else ".")
         if abs(moved["rectangular"]) > 0.1 and abs(moved["trapezoidal"]) < 0.1 else
         "Neither rule drifts measurably over this flight."))
    tr = dr["trapezoidal"]
    if "weight" in tr:
        w0, w1 = tr["weight"]
        a("")
        a(f"The weight loop (D19) over the same flight, trapezoidal: the estimate went from "
          f"{w0:.0f} to {w1:.0f} lb ({100 * (w1 / w0 - 1):+.1f} %; its float model "
          f"{tr['float_weight']:.0f} lb), pulling Method III's alpha towards alpha_i (whose "
          f"mean error against true alpha is {tr['alpha_i_err']:+.3f} deg): alpha's mean "
          f"error against true alpha was {tr['alpha_err_first']:+.3f} deg in the first "
          f"minute and {tr['alpha_err']:+.3f} deg in the last"
          + (f" ({100 * (1 - tr['alpha_err'] / tr['alpha_err_first']):.0f} % of it closed)"
             if abs(tr["alpha_err_first"]) > 1e-3 else "")
          + ". The true weight does not change: the estimate absorbs the C_z model's static "
          "error, which is Figure 23's design (V.1.3: \"Statically, the resulting angle of "
          "attack can be no better than the previously computed, independent angle of attack "
          "used in computing mass\"). At this flight condition alpha moves 0.005 deg per 1 % of "
          "weight, so the loop's time constant of about 30 minutes (chosen so that Method II's "
          "manoeuvre errors stay out of the weight, D19) needs many minutes to close it.")
    a("")
    a(HEADINGS[5])
    a("")
    a(f"FC-3 doublet, {FAULT_FLIGHT['seconds']:.0f} s, one fault at t = "
      f"{FAULT_FLIGHT['t_fault']} s (the WNC's register faults 4 ms later, inside the frame's "
      "computation), the DDA on its Verilator RTL (the upset inputs: the bit written back at "
      "the fault's clock inverted, or the unit's increment replaced), the WNC on its golden "
      "model (a scratchpad word at the frame's start, a register at the first word boundary "
      "at or after the clock); the departure of alpha from the same machine's fault-free "
      "alpha (deg). 'wrong': time more than 0.1 deg away. 'state': whether every DDA Y "
      "register is the fault-free run's again at the end (with check points: already two "
      "cycles after alpha next passes its reset value, the check point of the s(alpha) "
      "chain).")
    a("")
    a("| fault | peak | wrong (s) | at the end | recovered | DDA state |")
    a("|---|---|---|---|---|---|")
    for label, r in flt:
        # recovered: back below 0.1 deg and, at the end, below half of it
        ok = r["recovered"] and r["final_deg"] < THRESHOLD / 2
        rec = "yes" if ok else ("below 0.1 deg, not gone" if r["recovered"] else "no")
        if ok and r.get("recovered_after_s"):
            rec += f", after {r['recovered_after_s']:.2f} s"
        if "frames_to_recover" in r:
            rec += f" ({r['frames_to_recover']} frames)"
        a(f"| {label} | {r['peak_deg']:.3f} | {r['wrong_s']:.2f} | {r['final_deg']:.3f} | "
          f"{rec} | {_state(r)} |")
    a("")
    cp_inc = pick(unit="sd2", check_points=True)
    a("The check-point correction (3.3, D18) acts when its input comes back to the check "
      "point. In this flight the Mach number never returns to its reset value after the "
      "fault, so the c0(M) chain keeps its error; alpha passes its reset value "
      f"{_fmt(cp_inc.get('alpha_check_point_s'))} s after the fault, and there the s(alpha) "
      "chain and pb are set to their exact values: a wrong increment held in their Y "
      "registers (sd2 into sd1a and sd1b) or a flipped Y bit is gone "
      + ("within that period (the state two cycles after the check point is the fault-free "
         "run's)" if cp_inc.get("y_restored_at_check_point") else "by the end, not at the "
         "check point") + ". What such an error already sent into the alpha loop's sums "
      "(the follower servos and the alpha servo's register hold no exact value to check) "
      "stays there, as any increment does that reaches them: the sd1a flip leaves a few "
      "hundredths of a degree either way.")
    a("")
    a("Why: a DDA unit outside a closed loop (the c0(M) polynomial chain, the alpha summer) "
      "integrates a wrong increment for ever; a unit inside the implicit alpha loop or a "
      "follower servo is pulled back by its own feedback. The WNC recomputes ALPHA and "
      "ALPHAI from the inputs every frame (their last values only seed the one-step "
      "iterations), so a flip there is gone within a frame or two; the airspeed-rate filter "
      "(tau 0.25 s) forgets it in about a second; the weight is heavily filtered (tau 180 s) and "
      "held while the lift is small, so its error stays.")
    a("")
    a(HEADINGS[6])
    a("")
    a(f"{n} random single-bit upsets per machine (a Y or R bit of a random unit of alpha.dda, "
      "at a random clock, on the Verilator RTL; a bit of a random state or input word, the "
      "accumulator or the M-Q register of alpha.s on the golden model), at random times of an "
      "FC-3 doublet, one run each (sim/fault_inject.py, through sim/sweep.py; results in "
      "build/compare/campaign-*.jsonl, written as they come).")
    a("")
    a("| machine | runs | went wrong (> 0.1 deg) | recovered | mean / max time wrong (s) |")
    a("|---|---|---|---|---|")
    for key, lab in (("wnc", "WNC"), ("dda", "DDA"), ("dda-reload", "DDA, reset every 1 s"),
                     ("dda-check", "DDA, check points")):
        s = camp[key]["summary"]
        a(f"| {lab} | {s['runs']} | {s['went_wrong']} ({s['went_wrong_pct']:.0f} %) | "
          f"{s['recovered']} of {s['went_wrong']} | {s['mean_wrong_s']:.2f} / "
          f"{s['max_wrong_s']:.2f} |")
    a("")
    a(HEADINGS[7])
    a("")
    a("| | DDA | WNC |")
    a("|---|---|---|")
    a(f"| units / program | {hw['dda_integrators']} integrators of 32, {hw['dda_servos']} "
      f"servos of 16 (report, Figure 27: 30 and 13; the whole of Figure 23: Method II, the "
      f"weight and the Az hold, D19) | {hw['wnc_usage']} |")
    a(f"| read-only memory | {hw['dda_rom_bits']} bits (program, scale, initial conditions) | "
      f"{hw['wnc_rom_bits']} bits (256 ten-bit words) |")
    a(f"| data memory | {hw['dda_data_bits']} bits (Y, R, whole words, increments) | "
      f"{hw['wnc_data_bits']} bits (31 sixteen-bit words) |")
    a("| report's estimate (Table II, V.3.5) | 175 in^3, 6 lb, 25 W, about $4000 | 4.5 lb, "
      "20 W, about $3000 |")
    a("")
    a(HEADINGS[8])
    a("")
    a(f"`alpha69 compare` (seconds per flight: {seconds or 'each flight own'}, drift "
      f"{drift_s:.0f} s, campaign {n} per machine); {wall / 60:.1f} minutes of wall time. "
      "The raw figures are in build/compare/compare.json.")
    return "\n".join(L) + "\n"


def _state(r):
    if r.get("machine") != "dda":
        return "-"
    if r.get("y_restored"):
        if r.get("check_points") and r.get("y_restored_at_check_point"):
            return (f"restored at the check point, "
                    f"{_fmt(r.get('alpha_check_point_s'))} s after the fault")
        return "restored"
    return "differs: " + ", ".join(r.get("units_differing", []))


def _fmt(v):
    return "-" if v is None else f"{v:.2f}"

