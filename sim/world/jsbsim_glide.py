"""A steady glide of a JSBSim model whose engines give it (almost) no thrust (docs/jsbsim.md,
interpretations J-10): JSBSim's own trim gives up at once when its throttle moves nothing
("udot doesn't appear to be trimmable": the C-130's and L-410's engines as the fleet starts
them, the X-15's rocket), but the aircraft still has a steady flight, the glide, in which the
report's Method III works as in level flight (it reads Az, q and the elevator, not the path).

``glide(fdm, h, mach)`` finds the angle of attack, the path angle and the elevator command that
make udot, wdot and qdot zero, wings level, at full throttle, by bisection on JSBSim's own
forces and accelerations at static states (run_ic with the actuators at their input), and
leaves the model there.
"""

from __future__ import annotations

import math

from alpha69.sim.world.jsbsim_model import quiet

__all__ = ["glide", "GLIDE_BOUNDS", "HOLD_SECONDS", "HOLD_ACCEL"]

_DEG = math.pi / 180
# the solver's box: alpha as the flight envelope's (ENVELOPE), a path from a dive at lift-to-drag
# 1 (45 deg: below it drag exceeds lift, no longer wing-borne flight) to level, the elevator's
# command range
GLIDE_BOUNDS = ((-20 * _DEG, 35 * _DEG), (-45 * _DEG, 0.0), (-1.0, 1.0))
# at the solution: ft/s^2 on udot and wdot (0.006 g: the flight starts closer to steady than
# light turbulence keeps it; JSBSim's own rotating-Earth terms leave about 0.1), and 1/100 of it
# in rad/s^2 on qdot
TOLERANCE = 0.2
# a glide found on a static state is accepted only if a flight from it stays steady: within
# HOLD_ACCEL ft/s^2 (0.03 g) on udot and wdot over its first HOLD_SECONDS (the engines spin up
# in flight: a piston engine gives no thrust at a static state, its full throttle 45 % of the
# weight once running, the P-51D)
HOLD_SECONDS = 1.0
HOLD_ACCEL = 1.0
_HALVINGS = 30               # bisection steps: 2^-30 of the elevator's and alpha's ranges


def _state(fdm, h: float, mach: float, alpha: float, gamma: float, elevator: float) -> None:
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = h, mach
    fdm["ic/alpha-rad"], fdm["ic/gamma-deg"] = alpha, math.degrees(gamma)
    fdm["ic/beta-rad"] = fdm["ic/p-rad_sec"] = fdm["ic/q-rad_sec"] = fdm["ic/r-rad_sec"] = 0.0
    fdm["fcs/elevator-cmd-norm"] = elevator
    with quiet():
        fdm.set_trim_status(True)             # actuators at their input at once
        fdm.run_ic()
        fdm.run_ic()


def _bisect(fun, lo: float, hi: float) -> float | None:
    """A root of ``fun`` between ``lo`` and ``hi`` where it changes sign there, else None."""
    f_lo, f_hi = fun(lo), fun(hi)
    if not (math.isfinite(f_lo) and math.isfinite(f_hi)) or f_lo * f_hi > 0:
        return None
    for _ in range(_HALVINGS):
        mid = (lo + hi) / 2
        f_mid = fun(mid)
        if not math.isfinite(f_mid):
            return None
        if (f_mid > 0) == (f_lo > 0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return (lo + hi) / 2


def _balanced(fdm, h: float, mach: float, alpha: float):
    """(elevator command, Fx, Fz) with the pitching moment balanced at ``alpha`` (None where
    the elevator cannot balance it): the forces but gravity, body axes, lb."""
    def qdot(e):
        _state(fdm, h, mach, alpha, 0.0, e)
        return fdm["accelerations/qdot-rad_sec2"]
    e = _bisect(qdot, *GLIDE_BOUNDS[2])
    if e is None:
        return None
    _state(fdm, h, mach, alpha, 0.0, e)
    return e, fdm["forces/fbx-total-lbs"], fdm["forces/fbz-total-lbs"]


def glide(fdm, h: float, mach: float, dt: float) -> tuple[float, float] | None:
    """(alpha rad, gamma deg) of the steady glide of ``fdm`` (its engines started, throttles
    set; ``dt`` its time step), with the model left there; None where none lies inside
    GLIDE_BOUNDS or a flight from it does not stay steady.

    In steady wings-level flight with no rotation the forces but gravity (aerodynamic and
    propulsive) carry the weight exactly: their resultant is W and points straight up. So
    alpha is the root of |F(alpha)| = W, the pitching moment balanced by the elevator at each
    alpha, and the attitude is the resultant's direction: theta = atan2(Fx, -Fz), gamma =
    theta - alpha."""
    # the weight at this altitude (inertia/weight-lbs is the mass at standard gravity)
    w = fdm["inertia/mass-slugs"] * fdm["accelerations/gravity-ft_sec2"]

    def excess(alpha):
        b = _balanced(fdm, h, mach, alpha)
        return float("nan") if b is None else math.hypot(b[1], b[2]) / w - 1.0
    # the first sign change of the excess on a 1-degree scan up from zero alpha (then down),
    # where the elevator balances the moment, then bisection inside it
    alpha = None
    for start, end in ((0, GLIDE_BOUNDS[0][1]), (0, GLIDE_BOUNDS[0][0])):
        step = math.copysign(_DEG, end - start)
        a, f_a = start, excess(start)
        while alpha is None and math.isfinite(f_a) and abs(a + step) <= abs(end) + 1e-12:
            f_b = excess(a + step)
            if math.isfinite(f_b) and f_a * f_b <= 0:
                alpha = _bisect(excess, min(a, a + step), max(a, a + step))
            a, f_a = a + step, f_b
        if alpha is not None:
            break
    if alpha is None:
        return None
    e, fx, fz = _balanced(fdm, h, mach, alpha)
    gamma = math.atan2(fx, -fz) - alpha
    if not GLIDE_BOUNDS[1][0] <= gamma <= GLIDE_BOUNDS[1][1]:
        return None
    _state(fdm, h, mach, alpha, gamma, e)
    r = (fdm["accelerations/udot-ft_sec2"], fdm["accelerations/wdot-ft_sec2"],
         100 * fdm["accelerations/qdot-rad_sec2"])
    if not all(math.isfinite(v) and abs(v) < TOLERANCE for v in r):
        return None
    fdm.set_trim_status(False)
    if not _holds(fdm, dt):
        return None
    _state(fdm, h, mach, alpha, gamma, e)      # back to the glide's first instant
    fdm.set_trim_status(False)
    return alpha, math.degrees(gamma)


def _holds(fdm, dt: float) -> bool:
    """Whether a flight from the model's state stays steady for HOLD_SECONDS (udot, wdot)."""
    with quiet():
        for _ in range(max(1, round(HOLD_SECONDS / dt))):
            if not fdm.run():
                return False
            if not all(abs(fdm[f"accelerations/{k}"]) < HOLD_ACCEL
                       for k in ("udot-ft_sec2", "wdot-ft_sec2")):
                return False
    return True
