"""The C_z fit that both machines' programs are built from (report Section V.1.3), for an
aircraft file or the report's Appendix aircraft: the world's aircraft and aerodynamic model
(``sim.world``) given to the firmware's fit (``firmware.fit``), which knows no world."""

from __future__ import annotations

import functools

import numpy as np

from alpha69.errors import UserError
from alpha69.firmware.fit import Fit, attached_range, fit, parse_range
from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import load_aircraft

__all__ = ["appendix_fit", "fit_aircraft", "fit_options", "flown_alpha_range", "ALPHA_MARGIN_DEG",
           "ALPHA_LOW_DEG", "PITCH_TERM_MIN", "has_pitch_term"]

ALPHA_MARGIN_DEG = 1.0    # the flown alpha band's widening on each side (interpretations J-8)
# |C_z_q| per rad of q c/(2V) from which a JSBSim model's fit on the WNC takes the pitch-rate
# term (beyond the report, J-9): a model whose lift reads no pitch rate measures below 1e-6 (a
# finite difference of nothing); those that do, 2 and more
PITCH_TERM_MIN = 0.01
ALPHA_LOW_DEG = 0.0       # where the model's lift is flat below zero alpha, the fit starts here:
                          # no lift slope, so Method III cannot see alpha there (J-8)
# a JSBSim flight's fit makes its largest alpha error least (J-13): its band is the band the
# flights cross, and the target they are judged by is a peak
JSBSIM_FIT_NORM = "peak"


@functools.lru_cache(maxsize=1)
def appendix_fit() -> Fit:
    """The fit of the Appendix aircraft (Table IV) with the default options."""
    return fit(AeroModel(load_aircraft(None)))


def fit_aircraft(path: str | None, aircraft=None, **options) -> Fit:
    """The fit of the aircraft file ``path`` (or of ``aircraft`` already loaded); ``options``:
    ``alpha_range`` (rad), ``mach_range``, ``weighting``, ``pitch_rate``, ``chord``, ``norm``."""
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
                pitch_rate: float | None = None, chord: float | None = None,
                norm: str = "l2") -> dict:
    """The fit's keyword arguments from the command line's ``LO:HI`` texts (degrees of alpha);
    ``pitch_rate``: C_z_q per rad of q c/(2V), with ``chord`` (ft), beyond the report; ``norm``:
    l2 or peak (firmware.shape)."""
    out = {"weighting": weighting, "norm": norm}
    if pitch_rate is not None:
        out.update(pitch_rate=pitch_rate, chord=chord)
    if alpha_range:
        lo, hi = parse_range(alpha_range, "--alpha-range")
        out["alpha_range"] = (np.radians(lo), np.radians(hi))
    if mach_range:
        out["mach_range"] = parse_range(mach_range, "--mach-range")
    return out


def flown_alpha_range(path: str, alphas) -> tuple[tuple[float, float], str]:
    """((lo, hi) rad, a note): the alpha band a fit for these flights takes (interpretations
    J-8): the band the flights' true alpha ``alphas`` (rad) reaches, widened by
    ALPHA_MARGIN_DEG and containing zero (the report's fit must: J-6), within the attached flow
    the fit detects; where that starts above zero alpha (a model whose lift table stops at zero
    and is held flat below it: the Fokker 100, the Concorde), from ALPHA_LOW_DEG, zero."""
    aero = AeroModel(load_aircraft(path))
    att_lo, att_hi = attached_range(aero, (aero.ac.cz.mach[0], aero.ac.cz.mach[-1]))
    a = np.asarray(alphas, dtype=float)
    a = a[np.isfinite(a)]
    if not len(a):
        raise UserError("the flights give no finite alpha to fit a band to", file=path)
    m = np.radians(ALPHA_MARGIN_DEG)
    lo, hi = min(0.0, float(a.min())) - m, max(0.0, float(a.max())) + m
    note = ""
    if att_lo >= 0:
        att_lo = float(np.radians(ALPHA_LOW_DEG))
        note = (f"its lift is flat below zero alpha: fitted from {ALPHA_LOW_DEG:g} deg")
    return (max(lo, att_lo), min(hi, att_hi)), note


def has_pitch_term(cz_q: float) -> bool:
    """Whether a model's measured pitch-rate lift C_z_q (per rad of q c/2V) is a term of it."""
    return abs(cz_q) >= PITCH_TERM_MIN
