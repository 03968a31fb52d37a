"""The flight the panel shows (report Sections III-IV): one flight condition of Table IV, a
manoeuvre of the worst-case study (IV.3.1) or a doublet, in a turbulence category, flown by the
6-DOF model and measured by the sensor models (``sim.loop.flights.fly``), and what the page's
instruments show of it at each 20 ms sample: true alpha, attitude, Az, airspeed and the
report's target band (IV.4, ``sim.loop.metrics.target_deg``).

A flight is flown whole before the machine starts (a 12 s flight takes about a second); when the
machine has read its last sample, the panel flies it again from its start (docs/interpretations.md
P2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly, frame_samples
from alpha69.sim.loop.metrics import KNOT, target_deg
from alpha69.sim.world.aircraft import default_aircraft
from alpha69.sim.world.channels import G
from alpha69.sim.world.maneuvers import MANEUVERS
from alpha69.sim.world.turbulence import INTENSITY_FPS

__all__ = ["Choice", "LiveFlight", "flight_conditions", "MANEUVER_NAMES", "TURBULENCE_NAMES",
           "DEFAULT_SECONDS"]

DEFAULT_SECONDS = 12.0          # every condition of Table IV flies every manoeuvre this long
MAX_SECONDS = 120.0
MANEUVER_NAMES = tuple(MANEUVERS)
TURBULENCE_NAMES = tuple(INTENSITY_FPS)


def flight_conditions() -> list[dict]:
    """The flight conditions of the Appendix aircraft (Table IV), for the page's choice."""
    out = []
    for n, f in sorted(default_aircraft().flight_conditions.items()):
        out.append({"fc": n, "label": f"FC-{n}: Mach {f.mach:g}, {f.h:,.0f} ft"})
    return out


@dataclass(frozen=True)
class Choice:
    """What the page chose: the machine and its engine, the flight and its air."""
    machine: str = "wnc"
    engine: str = "verilator"
    fc: int = 3
    maneuver: str = "pullup"
    turbulence: str = "none"
    seconds: float = DEFAULT_SECONDS
    seed: int = 1

    def checked(self, machines: dict[str, list[str]]) -> "Choice":
        """This choice, or a UserError naming what is wrong (the page's 400 answer);
        ``machines``: machine name -> its engines."""
        if self.machine not in machines:
            raise UserError(f"unknown machine {self.machine!r} (choose {', '.join(machines)})")
        if self.engine not in machines[self.machine]:
            raise UserError(f"{self.machine} has no engine {self.engine!r} (choose "
                            f"{', '.join(machines[self.machine])})")
        fcs = [f["fc"] for f in flight_conditions()]
        if self.fc not in fcs:
            raise UserError(f"unknown flight condition {self.fc!r} (choose "
                            f"{', '.join(map(str, fcs))})")
        if self.maneuver not in MANEUVER_NAMES:
            raise UserError(f"unknown manoeuvre {self.maneuver!r} (choose "
                            f"{', '.join(MANEUVER_NAMES)})")
        if self.turbulence not in TURBULENCE_NAMES:
            raise UserError(f"unknown turbulence {self.turbulence!r} (choose "
                            f"{', '.join(TURBULENCE_NAMES)})")
        if not (isinstance(self.seconds, (int, float)) and 1.0 <= self.seconds <= MAX_SECONDS):
            raise UserError(f"seconds {self.seconds!r}: give 1 to {MAX_SECONDS:g}")
        return self

    @property
    def spec(self) -> FlightSpec:
        return FlightSpec(self.fc, self.maneuver, float(self.seconds))

    @property
    def label(self) -> str:
        air = "" if self.turbulence == "none" else f", {self.turbulence} turbulence"
        return f"{self.spec.label}{air}"


class LiveFlight:
    """One flight, flown and measured: ``record`` at the flight model's rate (what a machine is
    fed from), ``samples`` at the 20 ms samples (what alpha is compared at)."""

    def __init__(self, choice: Choice):
        self.choice = choice
        self.record = fly(choice.spec, turbulence=choice.turbulence, seed=choice.seed)
        self.samples = frame_samples(self.record)
        s = self.samples
        self.n = len(s["t"])
        self._deg = {k: np.degrees(s[k]) for k in ("alpha", "theta", "phi") if k in s}

    @property
    def seconds(self) -> float:
        return self.n * SAMPLE_S

    def time(self, k: int) -> float:
        return float(self.samples["t"][min(k, self.n - 1)])

    def truth(self, k: int) -> dict:
        """What the instruments show at sample ``k``: degrees, g, knots."""
        s, k = self.samples, min(max(k, 0), self.n - 1)
        vt = float(s["vt"][k])
        return {"t": float(s["t"][k]), "alpha_true": float(self._deg["alpha"][k]),
                "theta": float(self._deg["theta"][k]), "phi": float(self._deg["phi"][k]),
                "az": float(-s["az"][k] / G), "vt_kt": vt / KNOT,
                "mach": float(s["mach"][k]), "band": target_deg(vt)}


def reading(flight: LiveFlight, k: int, alpha_rad: float) -> dict:
    """The instruments at sample ``k`` with the machine's alpha (rad) beside the truth."""
    out = flight.truth(k)
    a = math.degrees(alpha_rad) if math.isfinite(alpha_rad) else float("nan")
    out["alpha"] = a
    out["error"] = a - out["alpha_true"]
    out["in_band"] = bool(abs(out["error"]) <= out["band"])
    return out


def fly_choice(choice: Choice) -> LiveFlight:
    """The flight of ``choice``; a flight that leaves the envelope is a UserError."""
    try:
        return LiveFlight(choice)
    except (ValueError, RuntimeError) as exc:
        raise UserError(f"{choice.label}: {exc}") from None
