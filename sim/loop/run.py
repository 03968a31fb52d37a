"""The closed loop (report Sections IV-V, Figure 23): the world flies, the sensors measure, a
machine computes alpha, and every 20 ms its alpha is compared with true alpha and with its
double-precision twin. Written once for every machine: the machine is a descriptor
(``sim.machines``) that knows how to fly its program over one flight.

``flights(...)`` are the built-in flights (Table IV's flight conditions in the report's
manoeuvres) or a sensor trace; ``fly_all(machine, program, engine, flights)`` runs them and
returns a ``FlightRun`` each, which every report takes (``sim.loop.metrics``,
``sim.loop.outputs``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from alpha69.errors import UserError
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly, frame_samples
from alpha69.sim.loop.result import FlightRun
from alpha69.sim.world.channels import FlightRecord
from alpha69.sim.loop.traces import read_flyable

__all__ = ["Flight", "builtin_flights", "trace_flight", "fly_all"]


@dataclass
class Flight:
    """A flight to fly: its label and ``record()``, the measured record at the flight model's
    rate (flown when asked: a run shows which flight it is flying); ``frames``: its 20 ms
    samples, for the progress bar."""
    fc: int | None
    maneuver: str
    record: Callable[[], FlightRecord]
    frames: int = 1

    @property
    def label(self) -> str:
        return f"FC-{self.fc} {self.maneuver}" if self.fc is not None else self.maneuver


def builtin_flights(specs, turbulence: str = "none", sensor_errors=None, seed: int = 1,
                    aircraft=None) -> list[Flight]:
    """``specs`` (``FlightSpec``) flown in the world, through the sensor models."""
    def flown(spec: FlightSpec):
        return lambda: fly(spec, turbulence, sensor_errors, seed, aircraft)
    return [Flight(s.fc, s.maneuver, flown(s), int(s.seconds / SAMPLE_S) + 1) for s in specs]


def trace_flight(path: str, progress=None) -> Flight:
    """A sensor trace (docs/trace-format.md) as the flight, read now (a bad trace fails before
    any machine is built)."""
    rec = read_flyable(path, progress=progress)
    return Flight(None, Path(path).name, lambda: rec, len(frame_samples(rec)))


def fly_all(machine, program, engine, flights, *, upsets=(), vcd=None, bar=None,
            **options) -> list[FlightRun]:
    """Each flight flown and run on ``engine``; ``vcd`` (``path``, ``window`` in clocks and the
    option's ``text``) applies to the first flight only, and is refused before it runs if the
    window starts after the flight's end;
    ``bar``: a progress bar (``alpha69.progress``) in frames: each flight's frames once as the
    world flies it, once as the machine computes them (frame by frame on the engines that
    report it)."""
    runs = []
    if bar is not None:
        bar.set(0)
        bar.total(sum(2 * f.frames for f in flights))
    for flight in flights:
        if bar is not None:
            bar.describe(f"flying {flight.label}")
        record = flight.record()
        samples = len(frame_samples(record))
        machine.check_upsets(upsets, samples)           # before the machine runs
        if vcd is not None and not runs:
            steps = machine.flight_steps(samples)
            if vcd["window"][0] // machine.step_clocks >= steps:
                raise UserError(f"{machine.vcd_option} {vcd['text']}: {flight.label} has only "
                                f"{steps} {machine.step}s (0:{steps})")
        done = [0]                     # the machine's frames shown so far

        def moved(k):
            k = min(k, flight.frames)
            bar.advance(k - done[0])
            done[0] = k
        if bar is not None:
            bar.advance(flight.frames)
            bar.describe(f"{machine.short} ({engine.name}): {flight.label}")
        runs.append(machine.fly(program, record, engine, fc=flight.fc,
                                maneuver=flight.maneuver, upsets=upsets,
                                vcd=vcd if not runs else None,
                                progress=moved if bar is not None else None, **options))
        if bar is not None:
            moved(flight.frames)
    return runs
