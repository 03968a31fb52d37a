"""Command-line option values, checked where argparse reads them (a bad value is a usage error:
one line and exit 1, README "Command line"), and the option choices the help lists.

The choice lists are written here, not imported from the simulation (importing it costs a third
of a second on every ``alpha69`` start); ``tests/test_hardening.py`` checks that they match
``sim.world.maneuvers.MANEUVERS`` and ``sim.world.turbulence.INTENSITY_FPS``.
"""

from __future__ import annotations

import argparse
import math

__all__ = ["MANEUVER_NAMES", "TURBULENCE_NAMES", "FLIGHT_CONDITIONS", "ENGINES", "seconds",
           "seed", "count", "flight_condition", "MAX_SECONDS"]

MANEUVER_NAMES = ("steady", "doublet", "gentle", "pullup", "pushover", "bank-sideslip")
TURBULENCE_NAMES = ("none", "slight", "moderate", "heavy", "very-heavy")
FLIGHT_CONDITIONS = (1, 3, 7, 8, 10, 11)          # Table IV
ENGINES = ("verilator", "amaranth", "golden", "gates")
ENGINE_HELP = ("machine that runs the program: verilator (the RTL compiled, fast), amaranth "
               "(the RTL in Amaranth's simulator, slow), golden (the Python reference model), "
               "gates (the TTL gate netlist of alpha69 gates, compiled)")
MAX_SECONDS = 3600.0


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
