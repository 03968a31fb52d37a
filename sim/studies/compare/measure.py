"""The measurements of ``alpha69 compare`` (report Section V.4.1, Table II): both machines over
the same flights, the DDA's step response and lag, drift over a long oscillating flight with
rectangular and trapezoidal integration, recovery after chosen faults, the lane campaigns'
figures (read from the results files of ``alpha69 upsets`` and ``alpha69 faults``), and the
hardware each uses. Each function returns JSON-able figures (cached by ``sim.studies.compare``);
``page.py`` writes them up.
"""

from __future__ import annotations

import numpy as np

from alpha69.isa.dda.tables import CHANNELS, CYCLE_SECONDS, INC_ADDRS, PROG_BITS, UNITS, WORD_BITS
from alpha69.isa.wnc.tables import INSTR_BITS, ROM_WORDS, SCRATCH_WORDS, WORD_BITS as WNC_WORD_BITS
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly
from alpha69.sim.loop.metrics import lag_s, settle_index, target_deg
from alpha69.sim.machines.dda.timing import predicted_slew_dps
from alpha69.sim.studies import fault_page, lane_flights as lf, stuck_at_report
from alpha69.sim.studies.upsets import fault_run

__all__ = ["accuracy", "step_response", "drift", "FAULTS", "FAULT_FLIGHT", "faults", "campaign",
           "hardware", "campaign"]

STEP_AT_S = 1.5          # the step response's Az step
STEP_SETTLE_DEG = 0.1    # "settled": within this of the final alpha


def accuracy(seconds, machines, log):
    """Both machines over the built-in flights: rms and peak against true alpha, the DDA against
    its float model, each one's lag, the flights' alpha rates beside the DDA's slew."""
    (wnc, wprog, weng), (dda, dprog, deng) = machines
    rows = []
    k0 = settle_index()
    for spec in wnc.default_flights:
        spec = FlightSpec(spec.fc, spec.maneuver, seconds or spec.seconds)
        log(f"accuracy: {spec.label}")
        raw = fly(spec)
        w = wnc.fly(wprog, raw, weng, fc=spec.fc, maneuver=spec.maneuver)
        d = dda.fly(dprog, raw, deng, fc=spec.fc, maneuver=spec.maneuver)
        rec = w.record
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
                     "wnc_lag_s": lag_s(t, w.outputs["ALPHA"], tr, delay=0.0),
                     "dda_lag_s": lag_s(t, d.outputs["ALPHA"], tr, delay=0.0),
                     "max_rate_dps": float(rate.max()),
                     "target": target_deg(float(np.min(rec["vt"])))})
    return rows


def step_response(machines, log):
    """Az stepped from 1 g to 3 g at FC-3 (everything else held): the time each machine's
    alpha takes to come within 0.1 deg of its final value."""
    (wnc, wprog, weng), (dda, dprog, deng) = machines
    log("step response")
    raw = fly(FlightSpec(3, "steady", 3.0))
    raw = type(raw)(dict(raw.data), dict(raw.meta))
    t = raw["t"]
    raw.data["az"] = np.where(t >= STEP_AT_S, 3.0 * raw["az"], raw["az"])
    w = wnc.fly(wprog, raw, weng, fc=3, maneuver="az step")
    d = dda.fly(dprog, raw, deng, fc=3, maneuver="az step")
    out = {}
    # the WNC's D/A word of frame k is read at its end; the DDA's at every cycle end (cycle j
    # ends at record time j x 192 us: cycle 0 is the load cycle)
    dda_t = np.arange(len(d.detail["da"])) * CYCLE_SECONDS
    for name, a, t_out in (("wnc", np.degrees(w.outputs["ALPHA"]), w.record["t"] + SAMPLE_S),
                           ("dda", np.degrees(d.detail["da"]), dda_t)):
        final = a[-1]
        bad = np.flatnonzero((np.abs(a - final) > STEP_SETTLE_DEG)
                             & (t_out >= STEP_AT_S - 0.01))
        # from the record sample before the step: the DDA sees the 2.5 ms ramp between the
        # flight record's samples as it happens
        t0 = STEP_AT_S - (t[1] - t[0])
        settle = float(t_out[bad[-1] + 1] - t0) if len(bad) else 0.0
        out[name] = {"settle_s": settle, "from_deg": float(a[np.searchsorted(t_out, 1.0)]),
                     "to_deg": float(final)}
    step = out["dda"]["to_deg"] - out["dda"]["from_deg"]
    out["dda"]["rate_limited_s"] = abs(step) / predicted_slew_dps()
    return out


def drift(seconds, machines, log):
    """A long oscillating flight (FC-3, 'gentle'): the DDA's alpha against its own float model
    at the start and the end, rectangular and trapezoidal, and the WNC's."""
    (wnc, wprog, weng), (dda, dprog, deng) = machines
    log(f"drift: flying {seconds:.0f} s")
    raw = fly(FlightSpec(3, "gentle", seconds))
    out = {}
    minute = int(round(60.0 / SAMPLE_S))
    k0 = settle_index()
    for rule in ("trapezoidal", "rectangular"):
        log(f"drift: DDA {rule}")
        d = dda.fly(dda.program(dprog.fit, rule=rule), raw, deng, fc=3, maneuver="gentle")
        rec = d.record
        e = np.degrees(d.outputs["ALPHA"] - d.float_outputs["ALPHA"])
        err = np.degrees(d.outputs["ALPHA"] - rec["alpha"])
        out[rule] = dict(_drift_row(e, k0, minute), alarm=d.detail["alarm"],
                         weight=[float(d.outputs["WT"][0]), float(d.outputs["WT"][-1])],
                         float_weight=float(d.float_outputs.get("WT", [np.nan])[-1]),
                         alpha_i_err=float(np.mean(np.degrees(d.outputs["ALPHAI"]
                                                              - rec["alpha"])[k0:])),
                         alpha_err=float(np.mean(err[-minute:])),
                         alpha_err_first=float(np.mean(err[k0:k0 + minute])))
    log("drift: WNC")
    w = wnc.fly(wprog, raw, weng, fc=3, maneuver="gentle")
    out["wnc"] = _drift_row(np.degrees(w.outputs["ALPHA"] - w.float_outputs["ALPHA"]), k0,
                            minute)
    out["seconds"] = seconds
    out["alpha_swing_deg"] = float(np.ptp(np.degrees(w.record["alpha"][k0:])))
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
    rows = []
    for label, spec in FAULTS:
        log(f"fault: {label}")
        rows.append((label, fault_run({**FAULT_FLIGHT, **spec})))
    return rows


def campaign():
    """The lane campaigns' figures (docs/faults.md's files, ``fault_page.default_campaigns``):
    the upset campaigns' summaries (``upset_report.summary``) and the stuck-at campaigns' class
    counts, each with the command that produced it; a missing results file is one line
    naming that command (``fault_page.read``)."""
    stuck, ups = fault_page.read()
    return {"upsets": ups,
            "stuck_at": [{"machine": s["machine"], "faults": s["faults"],
                          "classes": dict(s["total"]), "flight": lf.flight_label(s["meta"]),
                          "command": stuck_at_report.command(s["meta"])} for s in stuck]}


def hardware(machines):
    """The alpha programs' units and memories beside the report's estimates (Table II)."""
    (wnc, wprog, _), (dda, dprog, _) = machines
    kinds = [u.kind for u in dprog.nominal()[1].units]
    data_bits = UNITS * 2 * WORD_BITS + CHANNELS * WORD_BITS + INC_ADDRS * 3   # code + flag
    rom_bits = UNITS * (PROG_BITS + 3 * WORD_BITS) + CHANNELS * WORD_BITS
    return {"dda_integrators": kinds.count("integrator"), "dda_servos": kinds.count("servo"),
            "dda_data_bits": data_bits, "dda_rom_bits": rom_bits,
            "wnc_usage": wprog.image.usage(), "wnc_rom_bits": ROM_WORDS * INSTR_BITS,
            "wnc_data_bits": SCRATCH_WORDS * WNC_WORD_BITS}
