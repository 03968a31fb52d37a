"""The C_z fit that both machines' programs are built from (report Section V.1.3), for an
aircraft file or the report's Appendix aircraft: the world's aircraft and aerodynamic model
(``sim.world``) given to the firmware's fit (``firmware.fit``), which knows no world."""

from __future__ import annotations

import functools

import numpy as np

from alpha69.errors import UserError
from alpha69.firmware.fit import Fit, fit, parse_range
from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import load_aircraft

__all__ = ["appendix_fit", "fit_aircraft", "fit_options"]


@functools.lru_cache(maxsize=1)
def appendix_fit() -> Fit:
    """The fit of the Appendix aircraft (Table IV) with the default options."""
    return fit(AeroModel(load_aircraft(None)))


def fit_aircraft(path: str | None, aircraft=None, **options) -> Fit:
    """The fit of the aircraft file ``path`` (or of ``aircraft`` already loaded); ``options``:
    ``alpha_range`` (rad), ``mach_range``, ``weighting``, ``pitch_rate`` and ``chord``."""
    if path is None and aircraft is None and not options:
        return appendix_fit()
    ac = aircraft if aircraft is not None else load_aircraft(path)
    try:
        return fit(AeroModel(ac), **options)
    except (OverflowError, ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError) as exc:
        # the reader's limits (sim/world/aircraft_limits.py) should leave nothing to get here
        raise UserError(f"the fit fails on this aircraft's numbers ({exc}): some value is far "
                        "outside any aircraft's", file=ac.path) from None


def fit_options(alpha_range: str | None, mach_range: str | None, weighting: str,
                pitch_rate: float | None = None, chord: float | None = None) -> dict:
    """The fit's keyword arguments from the command line's ``LO:HI`` texts (degrees of alpha);
    ``pitch_rate``: C_z_q per rad of q c/(2V), with ``chord`` (ft), beyond the report."""
    out = {"weighting": weighting}
    if pitch_rate is not None:
        out.update(pitch_rate=pitch_rate, chord=chord)
    if alpha_range:
        lo, hi = parse_range(alpha_range, "--alpha-range")
        out["alpha_range"] = (np.radians(lo), np.radians(hi))
    if mach_range:
        out["mach_range"] = parse_range(mach_range, "--mach-range")
    return out
