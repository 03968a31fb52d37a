"""Two flight conditions inside a JSBSim aircraft's own envelope, for the fleet (docs/jsbsim.md,
"The fleet"): the report flies its Appendix aircraft at the flight conditions of Table IV; a
JSBSim model comes with no such table, so its conditions are chosen from its own numbers.

A condition is an altitude by engine kind (piston aircraft low, turboprops in between, jets
high) and the Mach at which the aircraft's weight is carried at a chosen lift coefficient
(q = (W/S) / C_L): a cruise-like C_L for the doublet, a lower one (faster: room for the
pull-up's g before the stall) for the pull-up. Where JSBSim cannot trim it there (the engine
cannot hold the speed, or the trim does not converge), the next C_L is tried; the reason of the
last failure is kept (``Condition.why``) when none trims.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from alpha69.errors import UserError
from alpha69.sim.world.atmosphere import density, speed_of_sound
from alpha69.sim.world.jsbsim_model import full_thrust, open_model, quiet
from alpha69.sim.world.jsbsim_trim import trim
from alpha69.sim.world.jsbsim_xml import read_model

__all__ = ["Condition", "ALTITUDES_FT", "LIFT_COEFFICIENTS", "conditions", "MACH_MAX"]

# (doublet, pull-up) altitude by the engines' kind (ft)
ALTITUDES_FT = {"piston": (6000.0, 3000.0), "electric": (3000.0, 2000.0),
                "turboprop": (15000.0, 8000.0), "turbine": (25000.0, 12000.0),
                "rocket": (25000.0, 12000.0), "unknown": (10000.0, 5000.0)}
# C_L tried in order: the doublet near cruise, the pull-up faster (lower C_L)
LIFT_COEFFICIENTS = {"doublet": (0.3, 0.45, 0.6), "pullup": (0.2, 0.3, 0.45)}
MACH_MAX = 0.95               # subsonic conditions: the report's target is for its envelope
MACH_MIN = 0.06               # the trim needs airspeed (above 100 ft/s, ENVELOPE)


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
