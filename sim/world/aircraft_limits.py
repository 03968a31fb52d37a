"""What an aircraft file's numbers must satisfy beyond being finite: the physics that ties them
together (q = rho V^2 / 2, Mach = V / a, W = m g), the atmosphere the simulation has, and the
ranges the models assume (docs/aircraft.md, "Limits"). A number outside them is refused when the
file is read, naming the key, so nothing downstream (the fit, the trim, the 6-DOF) meets a value
that overflows or divides by zero. Each limit is the physics' or the model's, with its number
and its reason beside it.
"""

from __future__ import annotations

import math

from alpha69.errors import describe_number
from alpha69.sim.world.atmosphere import speed_of_sound
from alpha69.sim.world.channels import G

__all__ = ["H_RANGE_FT", "IDENTITY_TOLERANCE", "MACH_TOLERANCE", "THRUST_EXPONENT", "CZ_DE_MAX",
           "RIGHT_ANGLE_DEG", "check_flight_condition", "check_constants", "check_thrust",
           "check_elevator", "check_limits", "COEFFICIENT_MAX", "check_cz", "check_flap",
           "check_drag"]

# the Dead Sea shore (-1,410 ft) to the top of the atmosphere model (20 km; atmosphere.py)
H_RANGE_FT = (-1_500.0, 65_617.0)
# q = rho V^2 / 2 and W = m g hold to this (printed values are rounded: Table IV's to 0.5 %)
IDENTITY_TOLERANCE = 0.05
# Mach = V / a(h) to this: a day whose temperature is up to about 20 % off the standard one
MACH_TOLERANCE = 0.10
# T_max ~ sigma^n: thrust falls as the air thins (n >= 0), not faster than its square (n <= 2;
# turbojets and turbofans are 0.7-1.2)
THRUST_EXPONENT = (0.0, 2.0)
# per rad: no control surface lifts more per radian than a whole thin wing (2 pi, thin-aerofoil
# theory), and C_z_de is referenced to the wing's area
CZ_DE_MAX = 2 * math.pi
# no aircraft's force coefficient comes near this (the highest lift coefficients, of blown
# flaps, are about 5); C_z, its flap increment and the drag are held to it over the stall range
COEFFICIENT_MAX = 10.0
# deg: an angle of attack of a flight condition (the aircraft flies forward) and a control
# surface's travel are less than a right angle
RIGHT_ANGLE_DEG = 90.0


def _off(a: float, b: float) -> float:
    """|a - b| relative to b (inf where the product overflowed, or b is 0 and a is not)."""
    if not math.isfinite(a) or (b == 0 and a != 0):
        return math.inf
    return abs(a - b) / abs(b) if b else 0.0


def check_flight_condition(fc, err) -> None:
    """``fc``: a FlightCondition as read; ``err(key, message)``: the reader's error."""
    if not H_RANGE_FT[0] <= fc.h <= H_RANGE_FT[1]:
        raise err("h_ft", f"{describe_number(fc.h)} ft is outside the atmosphere the simulation "
                          f"has ({H_RANGE_FT[0]:,.0f} to {H_RANGE_FT[1]:,.0f} ft)")
    for key, v in (("mach", fc.mach), ("rho_slugft3", fc.rho), ("va_fps", fc.va),
                   ("q_psf", fc.q)):
        if not v > 0:
            raise err(key, f"must be positive (got {describe_number(v)}): a flight condition "
                           "flies")
    for key, rad in (("alpha0_deg", fc.alpha0), ("de0_deg", fc.de0), ("df_deg", fc.df)):
        if not abs(math.degrees(rad)) < RIGHT_ANGLE_DEG:
            raise err(key, f"{describe_number(math.degrees(rad))} deg: more than a right angle")
    speed = math.hypot(fc.u0, fc.w0)
    if _off(speed, fc.va) > IDENTITY_TOLERANCE:
        raise err("u0_fps", f"u0_fps and w0_fps give a speed of {describe_number(speed)} ft/s, "
                            f"not va_fps = {describe_number(fc.va)} within "
                            f"{IDENTITY_TOLERANCE:.0%}")
    q = 0.5 * fc.rho * fc.va * fc.va
    if _off(q, fc.q) > IDENTITY_TOLERANCE:
        shown = describe_number(q) if math.isfinite(q) else "more than a double holds"
        raise err("q_psf", f"{describe_number(fc.q)} is not rho V^2 / 2 = {shown} "
                           f"(rho_slugft3, va_fps) within {IDENTITY_TOLERANCE:.0%}")
    mach = fc.va / speed_of_sound(fc.h)
    if _off(mach, fc.mach) > MACH_TOLERANCE:
        raise err("mach", f"{describe_number(fc.mach)} is not va_fps over the speed of sound at "
                          f"h_ft ({describe_number(mach)}) within {MACH_TOLERANCE:.0%}")


def check_constants(mass: float, W: float, err) -> None:
    """A full aircraft flies with ``mass`` and the alpha program weighs it with ``W``."""
    if not W > 0:
        raise err("W_lb", f"must be positive (got {describe_number(W)})")
    if _off(mass * G, W) > IDENTITY_TOLERANCE:
        raise err("W_lb", f"{describe_number(W)} lb is not mass_slug x g = "
                          f"{describe_number(mass * G)} lb within {IDENTITY_TOLERANCE:.0%}")


def check_thrust(thrust: dict, machs, err) -> None:
    """``thrust`` as read (tmax_sl, density_exponent, mach_gain); ``machs``: the Mach numbers it
    must give a thrust at (the flight conditions')."""
    lo, hi = THRUST_EXPONENT
    n = thrust["density_exponent"]
    if not lo <= n <= hi:
        raise err("density_exponent", f"{describe_number(n)} is outside {lo:g} to {hi:g}: thrust "
                                      "falls as the air thins, not faster than its square")
    if thrust["tmax_sl"] < 0:
        raise err("tmax_sl_lb", f"must not be negative (got {describe_number(thrust['tmax_sl'])})")
    for m in machs:
        if 1.0 + thrust["mach_gain"] * m < 0:
            raise err("mach_gain", f"{describe_number(thrust['mach_gain'])} makes the thrust "
                                   f"negative at Mach {m:g} (1 + mach_gain x Mach < 0)")


def check_limits(limits: dict, err) -> None:
    """``limits``: key -> (low, high) as read (degrees; the throttle a fraction of T_max)."""
    for key, (lo, hi) in limits.items():
        if key == "throttle":
            if not 0.0 <= lo < hi <= 1.0:
                raise err(key, f"[{describe_number(lo)}, {describe_number(hi)}] is not within "
                               "[0, 1]: the throttle is a fraction of the engine's T_max")
        elif not -RIGHT_ANGLE_DEG < lo < hi < RIGHT_ANGLE_DEG:
            raise err(key, f"[{describe_number(lo)}, {describe_number(hi)}] deg: a control "
                           "surface travels less than a right angle either way")


def check_elevator(values, err, key: str = "C_z_de") -> None:
    if any(abs(v) > CZ_DE_MAX for v in values):
        worst = max(values, key=abs)
        raise err(key, f"{describe_number(worst)} per rad is more than a whole thin wing lifts "
                       f"per radian (2 pi = {CZ_DE_MAX:.2f}): C_z_de is per radian, on the wing's "
                       "area")


def _reach(c0, slope, spec) -> float:
    """The largest |c0 + slope s| over the stall range (s: at most the angle, in rad)."""
    return abs(c0) + abs(slope) * max(abs(spec.alpha_stall), abs(spec.alpha_stall_neg))


def check_cz(spec, err) -> None:
    """The basic C_z(alpha, Mach) as read (``aircraft.CzSpec``)."""
    if spec.model == "reconstructed":
        if not 0 < math.degrees(spec.alpha_stall) < RIGHT_ANGLE_DEG:
            raise err("alpha_stall_deg", "must lie between 0 and 90 deg")
        if not -RIGHT_ANGLE_DEG < math.degrees(spec.alpha_stall_neg) < 0:
            raise err("alpha_stall_neg_deg", "must lie between -90 and 0 deg")
        for m, c0, ca in zip(spec.mach, spec.cz0, spec.cz_alpha):
            if _reach(c0, ca, spec) > COEFFICIENT_MAX:
                raise err("cz0", f"at Mach {m:g}, cz0 = {describe_number(c0)} and cz_alpha = "
                                 f"{describe_number(ca)} reach a C_z beyond "
                                 f"{COEFFICIENT_MAX:g} before the stall: no wing lifts so much")
        return
    if not all(abs(math.degrees(a)) < RIGHT_ANGLE_DEG for a in spec.alpha):
        raise err("alpha_deg", "an angle of attack of the table is more than a right angle")
    for i, row in enumerate(spec.cz):
        worst = max(row, key=abs)
        if abs(worst) > COEFFICIENT_MAX:
            raise err(f"cz[{i}]", f"C_z = {describe_number(worst)}: no wing lifts so much "
                                  f"(|C_z| at most {COEFFICIENT_MAX:g})")


def check_flap(flap: dict, df_max: float, spec, err) -> None:
    """``flap`` as read (angles in rad); ``df_max``: the largest flap travel (rad)."""
    if not 0 < math.degrees(flap["df_ref"]) < RIGHT_ANGLE_DEG:
        raise err("df_ref_deg", "the full-flap deflection must lie between 0 and 90 deg")
    scale = abs(df_max) / flap["df_ref"]
    reach = scale * (abs(flap["dcz0"]) + abs(flap["dcz_alpha"]) * max(
        abs(spec.alpha_stall), abs(spec.alpha_stall_neg), 0.5))
    if reach > COEFFICIENT_MAX or abs(flap["dcd0"]) * scale > COEFFICIENT_MAX:
        raise err("dcz0", f"the flaps at their travel ({math.degrees(df_max):g} deg) change C_z "
                          f"or C_D by more than {COEFFICIENT_MAX:g}: no flap does")


def check_drag(drag: dict, err) -> None:
    """``drag`` as read: cd0 and k per Mach, cd_beta2; each at least 0 (drag holds back)."""
    for key in ("cd0", "k"):
        for v in drag[key]:
            if not 0 <= v <= COEFFICIENT_MAX:
                raise err(key, f"{describe_number(v)} is outside 0 to {COEFFICIENT_MAX:g}: "
                               "drag holds the aircraft back, and no coefficient is larger")
    if not 0 <= drag["cd_beta2"] <= COEFFICIENT_MAX:
        raise err("cd_beta2", f"{describe_number(drag['cd_beta2'])} is outside 0 to "
                              f"{COEFFICIENT_MAX:g}")
