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


def run_segment(prog, seg: Segment, engine, vcd=None, vcd_window=None) -> None:
    from alpha69.firmware.model import run_float
    n = len(seg.record)
    scratch = prog.initial_scratchpad(seg.words)
    io = IOSchedule(prog.schedule(seg.words, FRAME_CLOCKS))
    kwargs = {}
    if vcd:
        kwargs = {"vcd": vcd, "vcd_window": vcd_window}
    # one frame more than there are samples: the D/A words of frame k are read at the boundary
    # that ends it, so the last sample's results are read at the start of frame n
    res = engine.run(prog.image.rom, scratch, frames=n + 1, io=io, readout=prog.readout,
                     trace=False, watch_pc=prog.idle, **kwargs)
    if len(res.frames) != n:
        raise RuntimeError(f"engine returned {len(res.frames)} frame readouts for {n} frames")
    seg.outputs = prog.decode_outputs(res.frames)
    seg.busy = list(res.busy[:n])
    seg.clocks_per_second = res.clocks_per_second
    seg.float_outputs = run_float(prog, seg.words)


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
    return out
