"""Command-line option values, checked where argparse reads them (a bad value is a usage error:
one line and exit 1, README "Command line"), the option choices the help lists, and the option
groups several commands share (the machine and its engine, a flight, the C_z fit).

The choice lists are written here, not imported from the simulation (importing it costs a third
of a second on every ``alpha69`` start); ``tests/test_cli_options.py`` checks that they match
``sim.world.maneuvers.MANEUVERS``, ``sim.world.turbulence.INTENSITY_FPS`` and the machines'
engines.
"""

from __future__ import annotations

import argparse
import math

from alpha69.errors import UserError
from alpha69.sim.machines import ENGINE_NAMES, NAMES as MACHINE_NAMES, TITLES

__all__ = ["MANEUVER_NAMES", "TURBULENCE_NAMES", "FLIGHT_CONDITIONS", "ENGINES",
           "MACHINE_NAMES", "seconds", "seed", "count", "flight_condition", "finite",
           "MAX_SECONDS", "add_machine", "add_engine", "add_fit_options", "window"]

MANEUVER_NAMES = ("steady", "doublet", "gentle", "pullup", "pushover", "bank-sideslip")
TURBULENCE_NAMES = ("none", "slight", "moderate", "heavy", "very-heavy")
FLIGHT_CONDITIONS = (1, 3, 7, 8, 10, 11)          # Table IV
ENGINES = ENGINE_NAMES
ENGINE_HELP = ("machine that runs the program: verilator (the RTL compiled, fast), amaranth "
               "(the RTL in Amaranth's simulator, slow), golden (the Python reference model), "
               "gates (the TTL gate netlist of alpha69 gates, compiled)")
MAX_SECONDS = 3600.0        # the longest flight a run takes: an hour


def seconds(text: str) -> float:
    """A flight time in seconds: a finite number in (0, 3600]."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got '{text}'") from None
    if not (math.isfinite(v) and 0 < v <= MAX_SECONDS):
        raise argparse.ArgumentTypeError(f"must be more than 0 and at most {MAX_SECONDS:g} "
                                         f"seconds, got '{text}'")
    return v


def seed(text: str) -> int:
    """A random seed: a whole number 0 .. 2**63 - 1."""
    try:
        v = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if not 0 <= v < 2 ** 63:
        raise argparse.ArgumentTypeError(f"must be 0 or more (and below 2**63), got '{text}'")
    return v


def count(text: str) -> int:
    """A positive whole number (clocks, frames, instructions)."""
    try:
        v = int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if not 1 <= v < 2 ** 62:
        raise argparse.ArgumentTypeError(f"must be at least 1, got '{text}'")
    return v


def flight_condition(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"flight condition must be a number, got "
                                         f"'{text}'") from None
    return v


def finite(text: str) -> float:
    """Any finite number."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got '{text}'")
    return v


def window(text: str, option: str) -> tuple[int, int]:
    """``FIRST:LAST`` as two whole numbers 0 <= FIRST < LAST (a frame or cycle window)."""
    try:
        a, b = (int(x) for x in text.split(":"))
    except ValueError:
        raise UserError(f"{option} {text!r}: expected FIRST:LAST, e.g. 10:12") from None
    if not 0 <= a < b:
        raise UserError(f"{option} {text!r}: need 0 <= FIRST < LAST")
    return a, b


def add_machine(p, what: str = "") -> None:
    p.add_argument("--machine", choices=MACHINE_NAMES, default=MACHINE_NAMES[0],
                   help=(what or "the machine") + ": " + "; ".join(
                       f"{n}: {TITLES[n]}" for n in MACHINE_NAMES)
                   + f" (default: {MACHINE_NAMES[0]})")


def add_engine(p, default: str = "verilator", what: str = "") -> None:
    p.add_argument("--engine", choices=ENGINES, default=default,
                   help=(what + ": " if what else "") + ENGINE_HELP + f" (default: {default})")


def add_fit_options(p) -> None:
    p.add_argument("--alpha-range", metavar="LO:HI",
                   help="alpha range of the C_z fit in degrees, e.g. -6:18 (default: the "
                        "attached-flow range detected in the aircraft's C_z)")
    p.add_argument("--mach-range", metavar="LO:HI",
                   help="Mach range of the C_z fit, e.g. 0.2:0.95 (default: the flight "
                        "conditions' +-10 %%, or the C_z table's Mach range)")
    p.add_argument("--pitch-rate", type=float, default=None, metavar="C_Z_Q",
                   help="beyond the report: add the pitch-rate term C_z_q q c/(2V) (C_z_q per "
                        "rad, negative when pitch rate adds lift; a rate gyro on A/D word 30); "
                        "fit writes pitch.inc beside the include; run flies the trace column q_dps")
    p.add_argument("--chord", type=float, default=None, metavar="FT",
                   help="mean aerodynamic chord for --pitch-rate (default: the file's c_ft)")
    p.add_argument("--weighting", choices=("envelope", "uniform"), default="envelope",
                   help="fit points: where the flight conditions fly (-5..+8 g, Mach +-10 %%), "
                        "or a uniform alpha-Mach grid (default: envelope)")
    p.add_argument("--fit-norm", choices=("l2", "peak"), default="l2",
                   help="what the C_z fit makes least: the r.m.s. alpha error (l2), or the "
                        "largest (peak: minimax, for flights that cross the whole alpha band; "
                        "run --jsbsim and the fleet use it) (default: l2)")
