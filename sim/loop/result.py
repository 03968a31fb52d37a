"""One flight of one machine: what the closed loop hands every report (the summary table, the
CSV, the plot, the JSON summary, the studies)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from alpha69.sim.world.channels import FlightRecord

__all__ = ["FlightRun", "OUTPUTS"]

# the outputs every machine gives at each 20 ms sample: alpha (rad, Method III), alpha_i (rad,
# Method II; NaN where the program has none) and the weight estimate (lb)
OUTPUTS = ("ALPHA", "ALPHAI", "WT")


@dataclass
class FlightRun:
    """A machine's run over one flight.

    ``record``: the flight at its 20 ms samples (``sim.loop.flights.frame_samples``), the truth
    and the sensors; ``outputs`` and ``float_outputs``: the machine's and its double-precision
    twin's ``OUTPUTS`` at the same samples; ``busy``: per sample, the clocks the frame's work took
    (None: the machine has no frames, or the frame overran); ``limits``: where the program's
    outputs saturate (``sim.loop.metrics.saturation_events``); ``detail``: what only this machine
    has (the DDA's patch, its D/A words per cycle, its final registers ...).
    """
    fc: int | None
    maneuver: str
    record: FlightRecord
    outputs: dict = field(default_factory=dict)
    float_outputs: dict = field(default_factory=dict)
    busy: list = field(default_factory=list)
    clocks_per_second: float = 0.0
    limits: dict = field(default_factory=dict)
    detail: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        return f"FC-{self.fc} {self.maneuver}" if self.fc is not None else self.maneuver

    def __len__(self) -> int:
        return len(self.record)

    def error_deg(self) -> np.ndarray | None:
        """alpha - true alpha (deg) at every sample; None for a trace without true alpha."""
        if "alpha" not in self.record:
            return None
        return np.degrees(self.outputs["ALPHA"] - self.record["alpha"])
