"""The 1962 U.S. Standard Atmosphere below 65,617 ft: density and speed of sound versus altitude.

The report's simulation computes dynamic pressure from the local density ("the varying dynamic
pressure implicit in the dimensional stability derivatives", Section II.1) and Mach from the local
speed of sound; Table IV's densities are this atmosphere's (0.002378 at sea level, 0.001496 at
15,000 ft, 0.000736 vs our 0.000738 at 35,000 ft). Below sea level the troposphere formula is
simply continued (a sea-level flight that dives keeps a smooth, slightly denser atmosphere).
"""

from __future__ import annotations

import math

T0 = 518.67            # deg R, sea-level temperature
P0 = 2116.22           # lb/ft^2, sea-level pressure
RHO0 = 0.0023769       # slug/ft^3
R_AIR = 1716.49        # ft lb / (slug deg R)
GAMMA = 1.4
LAPSE = 0.00356616     # deg R / ft, troposphere
H_TROP = 36089.24      # ft, tropopause
G0 = 32.174
_T_TROP = T0 - LAPSE * H_TROP
_EXP = G0 / (LAPSE * R_AIR)                                    # 5.2559
_P_TROP = P0 * (_T_TROP / T0) ** _EXP


def temperature(h: float) -> float:
    """Static temperature (deg R) at geometric altitude h (ft)."""
    return T0 - LAPSE * h if h < H_TROP else _T_TROP


def pressure(h: float) -> float:
    """Static pressure (lb/ft^2)."""
    if h < H_TROP:
        return P0 * (temperature(h) / T0) ** _EXP
    return _P_TROP * math.exp(-G0 * (h - H_TROP) / (R_AIR * _T_TROP))


def density(h: float) -> float:
    """Air density (slug/ft^3)."""
    return pressure(h) / (R_AIR * temperature(h))


def speed_of_sound(h: float) -> float:
    """Speed of sound (ft/s)."""
    return math.sqrt(GAMMA * R_AIR * temperature(h))


def density_and_sound(h: float) -> tuple[float, float]:
    """(rho, a) in one call: the 6-DOF model needs both at every step."""
    t = temperature(h)
    p = P0 * (t / T0) ** _EXP if h < H_TROP else \
        _P_TROP * math.exp(-G0 * (h - H_TROP) / (R_AIR * _T_TROP))
    return p / (R_AIR * t), math.sqrt(GAMMA * R_AIR * t)
