"""The main job: the alpha program on the simulated whole-number computer, flying the Appendix
aircraft (report Sections IV-V, Figure 23).

For each flight segment: fly the aircraft (sim.flight), pass the truth through the sensor models
(sim.sensors), sample one A/D word set per 20 ms frame, let the machine (golden model, Amaranth
RTL or Verilator RTL) run every frame clock by clock from power-up, read its D/A words at every
frame end, and compare its alpha with true alpha and with the double-precision twin of the
program fed the same words (firmware.model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from alpha69.isa.golden import IOSchedule
from alpha69.isa.tables import CLOCK_HZ, FRAME_CLOCKS
from alpha69.sim.world.channels import FlightRecord

FRAME_S = FRAME_CLOCKS / CLOCK_HZ
SETTLE_S = 0.5        # excluded from the statistics: the lead-lag and alpha_i start from zero
KNOT = 1.68781        # ft/s


def target_deg(vt_fps: float) -> float:
    """The report's accuracy target (IV.4): +-0.5 deg from 90 to 125 knots, else +-0.2 deg."""
    return 0.5 if vt_fps < 125 * KNOT else 0.2

# The embedded default: every flight condition of Table IV, each in a maneuver of the report's
# worst-case study (IV.3.1) or a plain control doublet.
DEFAULT_SEGMENTS = [
    (1, "bank-sideslip", 10.0), (3, "pullup", 8.0), (3, "pushover", 6.0), (7, "doublet", 6.0),
    (8, "doublet", 6.0), (10, "gentle", 6.0), (11, "doublet", 6.0),
]


@dataclass
class Segment:
    fc: int | None
    maneuver: str
    record: FlightRecord          # one sample per frame
    words: dict
    outputs: dict = field(default_factory=dict)
    float_outputs: dict = field(default_factory=dict)
    busy: list = field(default_factory=list)
    clocks_per_second: float = 0.0
    limits: dict = field(default_factory=dict)     # the program's alpha limits (run_segment)

    @property
    def label(self) -> str:
        return f"FC-{self.fc} {self.maneuver}" if self.fc is not None else self.maneuver


def frame_samples(record: FlightRecord) -> FlightRecord:
    """One sample per 20 ms frame (the A/D words a frame starts with), by interpolation in t."""
    t = record["t"]
    n = int(math.floor((t[-1] - t[0]) / FRAME_S + 1e-9)) + 1
    tf = t[0] + np.arange(n) * FRAME_S
    data = {k: np.interp(tf, t, v) for k, v in record.data.items() if np.ndim(v) == 1}
    data["t"] = tf
    return FlightRecord(data, dict(record.meta))


def sensor_config(path):
    """The sensors' error model from ``path`` (default: perfect sensors), with their own
    quantization switched off: the A/D conversion is the alpha program's, at the full scales it
    declares (firmware.interface), so a word is quantized once."""
    from dataclasses import replace
    from alpha69.sim.world.sensors import SENSOR_CHANNELS, load_sensor_config
    cfg = load_sensor_config(path)
    return replace(cfg, specs={n: replace(cfg.spec(n), quantize=False) for n in SENSOR_CHANNELS})


def fly_segment(fc, maneuver, seconds, turbulence, sensor_errors, seed, aircraft):
    from alpha69.sim.world.flight import fly
    from alpha69.sim.world.sensors import measure
    rec = fly(fc, maneuver, seconds=seconds, turbulence=turbulence, seed=seed, aircraft=aircraft)
    rec = measure(rec, sensor_config(sensor_errors), seed=seed)
    return frame_samples(rec)


def run_segment(prog, seg: Segment, engine, vcd=None, vcd_window=None, progress=None) -> None:
    """Run one segment on ``engine``. ``progress``: called with frames done, where the engine
    reports them (the Amaranth simulator: seconds a frame)."""
    from alpha69.firmware.model import TwinError, run_float
    n = len(seg.record)
    scratch = prog.initial_scratchpad(seg.words)
    io = IOSchedule(prog.schedule(seg.words, FRAME_CLOCKS))
    kwargs = {}
    if vcd:
        kwargs = {"vcd": vcd, "vcd_window": vcd_window}
    if progress is not None and getattr(engine, "name", "") == "amaranth":
        kwargs["progress"] = progress
    # one frame more than there are samples: the D/A words of frame k are read at the boundary
    # that ends it, so the last sample's results are read at the start of frame n
    res = engine.run(prog.image.rom, scratch, frames=n + 1, io=io, readout=prog.readout,
                     trace=False, watch_pc=prog.idle, **kwargs)
    if len(res.frames) != n:
        raise RuntimeError(f"engine returned {len(res.frames)} frame readouts for {n} frames")
    seg.outputs = prog.decode_outputs(res.frames)
    seg.busy = list(res.busy[:n])
    seg.clocks_per_second = res.clocks_per_second
    try:
        seg.float_outputs = run_float(prog, seg.words)
    except TwinError as exc:        # an error, never a row of NaN in the summary
        from alpha69.errors import UserError
        raise UserError(f"{seg.label}: {exc}") from None
    seg.limits = program_limits(prog)


def program_limits(prog) -> dict:
    """Where the program's outputs saturate, and the alpha range its C_z was fitted over (rad,
    lb): outside it the program's alpha is limited (at the word's full scale) or unreliable."""
    sym = prog.image.symbols
    fit_range = (float(sym["ALPHA_FIT_LO"].value), float(sym["ALPHA_FIT_HI"].value)) \
        if "ALPHA_FIT_LO" in sym else (-math.inf, math.inf)
    return {"alpha_fs": prog.outputs["ALPHA"][1], "alpha_i_fs": prog.outputs["ALPHAI"][1],
            "weight_max": prog.outputs["WT"][1] * (0.5 - 1 / 32768), "alpha_fit": fit_range}


def saturation_events(seg: Segment) -> dict:
    """Frames (after the settling time) in which an output sits at a limit of alpha.s:
    alpha at its full scale, alpha_i at +-1 rad, the weight at its clamp, alpha beyond the
    alpha range of the fit (flagged: the C_z model is extrapolated there)."""
    lim = seg.limits
    k0 = int(round(SETTLE_S / FRAME_S))
    if not lim:
        return {}
    a, ai, w = (seg.outputs[k][k0:] for k in ("ALPHA", "ALPHAI", "WT"))
    lsb = lambda fs: fs / 32768 * 1.5
    return {
        "alpha_at_full_scale": int(np.sum(np.abs(a) >= lim["alpha_fs"] - lsb(lim["alpha_fs"]))),
        "alpha_i_at_full_scale": int(np.sum(np.abs(ai) >= lim["alpha_i_fs"]
                                            - lsb(lim["alpha_i_fs"]))),
        "weight_at_clamp": int(np.sum(w >= lim["weight_max"] - 1e-6)),
        "alpha_beyond_fit": int(np.sum((a < lim["alpha_fit"][0]) | (a > lim["alpha_fit"][1]))),
    }


def stats(err_deg: np.ndarray) -> tuple[float, float]:
    if len(err_deg) == 0:
        return float("nan"), float("nan")
    return float(np.sqrt(np.mean(err_deg ** 2))), float(np.max(np.abs(err_deg)))


def segment_errors(seg: Segment) -> dict:
    k0 = int(round(SETTLE_S / FRAME_S))
    a = seg.outputs["ALPHA"][k0:]
    out = {"frames": len(seg.record)}
    if "alpha" in seg.record:
        out["vs_true"] = stats(np.degrees(a - seg.record["alpha"][k0:]))
    out["vs_float"] = stats(np.degrees(a - seg.float_outputs["ALPHA"][k0:]))
    busy = [b for b in seg.busy if b is not None]
    out["busy_max"] = max(busy) if busy else None
    out["busy_mean"] = float(np.mean(busy)) if busy else None
    out["missed"] = sum(b is None for b in seg.busy)
    out["saturation"] = saturation_events(seg)
    return out


def segment_summary(seg: Segment) -> dict:
    """One flight's figures for `alpha69 run --json` (docs/run-json.md): errors in degrees."""
    from alpha69.sim.accuracy import lag_s
    e = segment_errors(seg)
    row = {"flight": seg.label, "fc": seg.fc, "maneuver": seg.maneuver, "frames": e["frames"],
           "worst_clocks": e["busy_max"], "mean_clocks": e["busy_mean"],
           "missed_idle": e["missed"], "saturation_events": e["saturation"],
           "twin_rms_deg": e["vs_float"][0], "twin_peak_deg": e["vs_float"][1]}
    if "vs_true" in e:
        target = target_deg(float(np.min(seg.record["vt"])))
        rms, peak = e["vs_true"]
        row.update({"rms_deg": rms, "peak_deg": peak, "target_deg": target,
                    "verdict": "met" if peak <= target else "missed",
                    "lag_s": lag_s(seg.record["t"], seg.outputs["ALPHA"], seg.record["alpha"])})
    else:
        row.update({"rms_deg": None, "peak_deg": None, "target_deg": None, "verdict": None,
                    "lag_s": None})
    return row


def summary_json(segs, engine: str, usage: str = "") -> dict:
    flights = [segment_summary(s) for s in segs]
    worst = max((f["worst_clocks"] or 0) for f in flights) if flights else 0
    return {"format": 1, "engine": engine, "program": usage, "settle_s": SETTLE_S,
            "frame_clocks": FRAME_CLOCKS, "worst_clocks": worst,
            "all_met": all(f["verdict"] in ("met", None) for f in flights), "flights": flights}
