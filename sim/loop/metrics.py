"""How a flight's alpha is judged (report Section IV.4): the target, the errors after the
settling time, the lag, the saturation events, and the JSON summary of ``alpha69 run --json``.
"""

from __future__ import annotations

import numpy as np

from alpha69.sim.loop.flights import SAMPLE_S
from alpha69.sim.loop.result import FlightRun

__all__ = ["SETTLE_S", "KNOT", "FAULT_THRESHOLD_DEG", "settle_index", "target_of", "target_deg",
           "stats", "errors", "lag_s", "alpha_rate_dps", "saturation_events", "summary_row",
           "summary_json", "finite"]

SETTLE_S = 0.5        # excluded from the statistics: the lead-lag and alpha_i start from zero
KNOT = 1.68781        # ft/s
FAULT_THRESHOLD_DEG = 0.1   # a fault "goes wrong" when alpha leaves the fault-free alpha by more


def target_deg(vt_fps: float) -> float:
    """The report's accuracy target (IV.4): +-0.5 deg from 90 to 125 knots, else +-0.2 deg."""
    return 0.5 if vt_fps < 125 * KNOT else 0.2


def settle_index() -> int:
    return int(round(SETTLE_S / SAMPLE_S))


def stats(err_deg: np.ndarray) -> tuple[float, float]:
    """rms and peak of an error (NaN, NaN for none)."""
    if len(err_deg) == 0:
        return float("nan"), float("nan")
    return float(np.sqrt(np.mean(err_deg ** 2))), float(np.max(np.abs(err_deg)))


def lag_s(t, out, true, max_s: float = 0.2, delay: float = SAMPLE_S) -> float:
    """The equivalent time constant of the computed alpha: the delay d that best explains the
    output as true(t - d) (least squares; for signals slow against d, a first-order lag of time
    constant d looks like this delay). ``delay``: how long after its sample an output is read
    (the whole-number computer's D/A word of frame k is computed from the words sampled at t_k
    and read at t_k + 20 ms; the DDA's is read at t_k itself, ``delay=0``)."""
    t_out = t + delay
    best, best_d = float("inf"), 0.0
    k = t_out >= t[0] + max_s
    for d in np.arange(0.0, max_s, 0.002):
        e = np.mean((out[k] - np.interp(t_out[k] - d, t, true)) ** 2)
        if e < best:
            best, best_d = e, d
    return float(best_d)


def alpha_rate_dps(run: FlightRun) -> np.ndarray:
    """|d alpha/dt| of the true alpha per sample (deg/s); NaN for a trace without it."""
    if "alpha" not in run.record:
        return np.full(len(run.record), np.nan)
    return np.abs(np.gradient(np.degrees(run.record["alpha"]), run.record["t"]))


def saturation_events(run: FlightRun) -> dict:
    """Samples (after the settling time) in which an output sits at a limit of the program
    (``run.limits``; none: no events): alpha at its full scale, alpha_i at its full scale, the
    weight at its clamp, alpha beyond the alpha range of the fit (flagged: the C_z model is
    extrapolated there)."""
    lim = run.limits
    if not lim:
        return {}
    k0 = settle_index()
    a, ai, w = (run.outputs[k][k0:] for k in ("ALPHA", "ALPHAI", "WT"))
    lsb = lambda fs: fs / 32768 * 1.5
    return {
        "alpha_at_full_scale": int(np.sum(np.abs(a) >= lim["alpha_fs"] - lsb(lim["alpha_fs"]))),
        "alpha_i_at_full_scale": int(np.sum(np.abs(ai) >= lim["alpha_i_fs"]
                                            - lsb(lim["alpha_i_fs"]))),
        "weight_at_clamp": int(np.sum(w >= lim["weight_max"] - 1e-6)),
        "alpha_beyond_fit": int(np.sum((a < lim["alpha_fit"][0]) | (a > lim["alpha_fit"][1]))),
    }


def errors(run: FlightRun) -> dict:
    """The flight's figures after the settling time: rms and peak against true alpha (when the
    record has it) and against the float twin, the frames' busy clocks, saturation events."""
    k0 = settle_index()
    a = run.outputs["ALPHA"][k0:]
    out = {"frames": len(run.record)}
    if "alpha" in run.record:
        out["vs_true"] = stats(np.degrees(a - run.record["alpha"][k0:]))
    out["vs_float"] = stats(np.degrees(a - run.float_outputs["ALPHA"][k0:]))
    busy = [b for b in run.busy if b is not None]
    out["busy_max"] = max(busy) if busy else None
    out["busy_mean"] = float(np.mean(busy)) if busy else None
    out["missed"] = sum(b is None for b in run.busy)
    out["saturation"] = saturation_events(run)
    return out


def target_of(run: FlightRun) -> float:
    return target_deg(float(np.min(run.record["vt"])))


def summary_row(run: FlightRun, delay: float = SAMPLE_S) -> dict:
    """One flight's figures for ``alpha69 run --json`` (docs/firmware.md): errors in degrees."""
    e = errors(run)
    row = {"flight": run.label, "fc": run.fc, "maneuver": run.maneuver, "frames": e["frames"],
           "worst_clocks": e["busy_max"], "mean_clocks": e["busy_mean"],
           "missed_idle": e["missed"], "saturation_events": e["saturation"],
           "twin_rms_deg": e["vs_float"][0], "twin_peak_deg": e["vs_float"][1]}
    if "vs_true" in e:
        target = target_of(run)
        rms, peak = e["vs_true"]
        row.update({"rms_deg": rms, "peak_deg": peak, "target_deg": target,
                    "verdict": "met" if peak <= target else "missed",
                    "lag_s": lag_s(run.record["t"], run.outputs["ALPHA"], run.record["alpha"],
                                   delay=delay)})
    else:
        row.update({"rms_deg": None, "peak_deg": None, "target_deg": None, "verdict": None,
                    "lag_s": None})
    return row


def summary_json(runs, engine: str, usage: str, frame_clocks: int, delay: float = SAMPLE_S
                 ) -> dict:
    """The JSON summary of a run of flights (``alpha69 run --json``)."""
    flights = [summary_row(r, delay) for r in runs]
    worst = max((f["worst_clocks"] or 0) for f in flights) if flights else 0
    return finite({"format": 1, "engine": engine, "program": usage, "settle_s": SETTLE_S,
                   "frame_clocks": frame_clocks, "worst_clocks": worst,
                   "all_met": all(f["verdict"] in ("met", None) for f in flights),
                   "flights": flights})


def finite(obj):
    """JSON has no NaN: a figure that does not exist is null."""
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    return obj
