"""Two flight conditions inside a JSBSim aircraft's own envelope, for the fleet (docs/jsbsim.md,
"The fleet"): the report flies its Appendix aircraft at the flight conditions of Table IV; a
JSBSim model comes with no such table, so its conditions are chosen from its own numbers.

A condition is an altitude by engine kind (piston aircraft low, turboprops in between, jets
high) and the Mach at which the aircraft's weight is carried at a chosen lift coefficient
(q = (W/S) / C_L): a cruise-like C_L for the doublet, a lower one (faster: room for the
pull-up's g before the stall) for the pull-up. Where JSBSim cannot trim it there (the engine
cannot hold the speed, or the trim does not converge), the next C_L is tried; the reason of the
last failure is kept (``Condition.why``) when none trims.

The pull-up's pilot keeps alpha inside the model's own lift band (``lift_band``: where the lift
is attached over the Mach band flown, and its peak), as the fit detects that band (J-8, J-12).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.aero import ATTACHED, attached_run
from alpha69.sim.world.atmosphere import density, speed_of_sound
from alpha69.sim.world.jsbsim_aircraft import ALPHA_DEG, Sampler
from alpha69.sim.world.jsbsim_model import full_thrust, open_model, quiet
from alpha69.sim.world.jsbsim_trim import trim
from alpha69.sim.world.jsbsim_xml import read_model

__all__ = ["Condition", "ALTITUDES_FT", "LIFT_COEFFICIENTS", "conditions", "MACH_MAX",
           "LiftBand", "lift_band", "ATTACHED", "BAND", "flown_band"]

# (doublet, pull-up) altitude by the engines' kind (ft)
ALTITUDES_FT = {"piston": (6000.0, 3000.0), "electric": (3000.0, 2000.0),
                "turboprop": (15000.0, 8000.0), "turbine": (25000.0, 12000.0),
                "rocket": (25000.0, 12000.0), "unknown": (10000.0, 5000.0)}
# C_L tried in order: the doublet near cruise, the pull-up faster (lower C_L)
LIFT_COEFFICIENTS = {"doublet": (0.3, 0.45, 0.6), "pullup": (0.2, 0.3, 0.45)}
MACH_MAX = 0.95               # subsonic conditions: the report's target is for its envelope
MACH_MIN = 0.06               # the trim needs airspeed (above 100 ft/s, ENVELOPE)
BAND = 0.2                   # the Mach band a flight is sampled and fitted over: its Mach +-20 %


def flown_band(mach: float) -> tuple[float, float]:
    """The Mach band a flight at ``mach`` is sampled and fitted over (its +-BAND)."""
    return round(max(0.05, (1 - BAND) * mach), 4), round((1 + BAND) * mach, 4)


@dataclass(frozen=True)
class Condition:
    maneuver: str
    h: float                  # ft
    mach: float
    cl: float                 # the lift coefficient it was chosen at
    vt_kt: float              # true airspeed at the trim
    why: str = ""             # non-empty: no trim (the last reason)
    gamma: float = 0.0        # deg: the trim's path (negative: a steady descent or glide, J-10)

    @property
    def ok(self) -> bool:
        return not self.why


def _mach_for(h: float, wing_loading: float, cl: float) -> float:
    q = wing_loading / cl
    v = math.sqrt(2 * q / density(h))
    return v / speed_of_sound(h)


def conditions(model: str) -> list[Condition]:
    """(doublet condition, pull-up condition) inside the model's envelope (module docstring)."""
    x = read_model(model)
    kind = x.engines[0] if x.engines else "unknown"
    alts = ALTITUDES_FT.get(kind, ALTITUDES_FT["unknown"])
    fdm = open_model(model)
    with quiet():
        fdm.run_ic()
    ws = fdm["inertia/weight-lbs"] / fdm["metrics/Sw-sqft"]
    out = []
    for maneuver, h in zip(("doublet", "pullup"), alts):
        why, found = "", None
        # level flight at any of the C_L first; a steady descent or glide only where none is
        # level (J-10): a cruise-like condition rather than a dive at the first C_L
        for descend in (False, True):
            for cl in LIFT_COEFFICIENTS[maneuver]:
                mach = round(_mach_for(h, ws, cl), 3)
                if not MACH_MIN <= mach <= MACH_MAX:
                    why = f"Mach {mach:g} at C_L {cl:g} is outside {MACH_MIN:g}..{MACH_MAX:g}"
                    continue
                try:
                    _, tp = trim(model, h, mach, descend=descend)
                except UserError as exc:
                    why = exc.message
                    continue
                found = Condition(maneuver, h, mach, cl, tp.vt / 1.68781, gamma=tp.gamma)
                break
            if found is not None:
                break
        if found is not None:
            out.append(found)
        else:
            if "trim" in why:
                # the measured cause: what the engines give at full throttle there
                t = full_thrust(model, h, mach)
                why += (f"; its engines give {t:,.0f} lb at full throttle there "
                        f"({100 * t / fdm['inertia/weight-lbs']:.1f} % of its weight)")
            out.append(Condition(maneuver, h, 0.0, 0.0, 0.0, why or "no condition tried"))
    return out


@dataclass(frozen=True)
class LiftBand:
    """The model's lift as the pilot of a maneuver needs it (sim/world/jsbsim_fly.py, ``pilot``):
    its peak at the flight's Mach and the alpha band over which it is attached (linear) at every
    Mach of the band the flight is fitted over, the band the fit detects (interpretations J-8)."""
    alpha_stall: float        # rad: the alpha of the peak lift (the most negative C_z)
    cz_max: float             # C_z there
    lo: float                 # rad: the attached band's lower edge (0 where the lift is flat below)
    hi: float                 # rad: its upper edge
    cz_alpha: float           # dC_z/d alpha (per rad) at the flight's Mach, just above zero alpha


def lift_band(model: str, h: float, mach: float, machs) -> LiftBand:
    """The LiftBand of ``model`` at ``h`` ft, ``mach``; the attached band over ``machs`` (the Mach
    band flown): from zero alpha out, while the slope of each 1-deg step of ALPHA_DEG is at least
    ATTACHED times the slope from 0 to 1 deg, at the worst Mach; the lift's slope from 0 to 1 deg
    is the reference because the fit's own is taken at zero (a table held flat below zero, the
    Concorde's at Mach 0.6, has its attached band start there)."""
    s = Sampler(model)
    a = np.radians(ALPHA_DEG)
    i0 = ALPHA_DEG.index(0)
    lo, hi, k_ref = a[0], a[-1], 0.0
    peak = None
    for m in sorted({mach, *machs}):
        cz = np.array([s.sample(h, m, x)["cz"] for x in a])
        slope = np.diff(cz) / np.diff(a)          # slope[i]: from ALPHA_DEG[i] to [i + 1]
        ref = slope[i0]
        if m == mach:
            i = int(np.argmin(cz))
            peak, k_ref = (float(a[i]), float(cz[i])), float(ref)
        if not ref < 0:
            continue                              # no lift slope at zero here: the fit's to refuse
        i, j = attached_run(slope / ref >= ATTACHED, i0)   # slope[i]: a[i] to a[i + 1]
        lo, hi = max(lo, a[i]), min(hi, a[j + 1])
    return LiftBand(peak[0], peak[1], float(lo), float(hi), k_ref)
