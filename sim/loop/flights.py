"""The flights every machine flies (report Sections IV-V): the embedded default, one flight
through the world's sensors, and the 20 ms samples its alpha is compared at.

A flight is flown by the 6-DOF model (``sim.world.flight``) and measured by the sensor models
(``sim.world.sensors``) at the model's own rate; a machine takes what it needs from that record
(the whole-number computer one A/D word set per 20 ms frame, the DDA every channel at its own
word time). Each machine's alpha is read every 20 ms (the report's computation interval, V.4:
fifty a second), at the frame samples of :func:`frame_samples`, and compared there with true
alpha.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.channels import FlightRecord
from alpha69.sim.world.flight import fly as fly_6dof
from alpha69.sim.world.sensors import SENSOR_CHANNELS, load_sensor_config, measure

__all__ = ["FlightSpec", "DEFAULT_FLIGHTS", "SAMPLE_S", "fly", "frame_samples", "sensor_config"]

SAMPLE_S = 0.020        # s: alpha is read, and compared with true alpha, every 20 ms (V.4)


@dataclass(frozen=True)
class FlightSpec:
    """A flight of the built-in world: a flight condition of Table IV, a manoeuvre, seconds."""
    fc: int
    maneuver: str
    seconds: float

    @property
    def label(self) -> str:
        return f"FC-{self.fc} {self.maneuver}"


# The embedded default: every flight condition of Table IV, each in a maneuver of the report's
# worst-case study (IV.3.1) or a plain control doublet.
DEFAULT_FLIGHTS = (
    FlightSpec(1, "bank-sideslip", 10.0), FlightSpec(3, "pullup", 8.0),
    FlightSpec(3, "pushover", 6.0), FlightSpec(7, "doublet", 6.0),
    FlightSpec(8, "doublet", 6.0), FlightSpec(10, "gentle", 6.0),
    FlightSpec(11, "doublet", 6.0),
)


def sensor_config(path):
    """The sensors' error model from ``path`` (default: perfect sensors), with their own
    quantization switched off: the A/D conversion is the machine's, at the full scales its
    program declares, so a word is quantized once."""
    cfg = load_sensor_config(path)
    return replace(cfg, specs={n: replace(cfg.spec(n), quantize=False) for n in SENSOR_CHANNELS})


def fly(spec: FlightSpec, turbulence: str = "none", sensor_errors=None, seed: int = 1,
        aircraft=None) -> FlightRecord:
    """``spec`` flown and measured: the sensor record at the flight model's own rate. A flight
    that leaves the envelope, or a trim that fails, is the user's choice of inputs: an error
    naming the flight."""
    try:
        rec = fly_6dof(spec.fc, spec.maneuver, seconds=spec.seconds, turbulence=turbulence,
                       seed=seed, aircraft=aircraft)
    except RuntimeError as exc:
        raise UserError(f"{spec.label}: {exc}") from None
    return measure(rec, sensor_config(sensor_errors), seed=seed)


def frame_samples(record: FlightRecord) -> FlightRecord:
    """One sample per 20 ms (what a frame starts with), by interpolation in t."""
    t = record["t"]
    n = int(math.floor((t[-1] - t[0]) / SAMPLE_S + 1e-9)) + 1
    tf = t[0] + np.arange(n) * SAMPLE_S
    data = {k: np.interp(tf, t, v) for k, v in record.data.items() if np.ndim(v) == 1}
    data["t"] = tf
    return FlightRecord(data, dict(record.meta))
