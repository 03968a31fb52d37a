"""A steady flight of a JSBSim model solved on its own forces where JSBSim's trim cannot find one
(docs/jsbsim.md, "The trim"; interpretations J-10, J-11): the report's Method III works in any
steady flight (it reads Az, q and the elevator, not the path), level, gliding or climbing.

``glide(fdm, h, mach)``: JSBSim's own trim gives up at once when its throttle moves nothing
("udot doesn't appear to be trimmable": the C-130's and L-410's engines as the fleet starts
them, the X-15's rocket), but the aircraft still glides. It finds the angle of attack, the path
angle and the elevator command that make udot, wdot and qdot zero, wings level, at the throttle
set, by bisection on JSBSim's own forces and accelerations at static states (run_ic with the
actuators at their input), and leaves the model there.

``flown(fdm, h, mach)``: JSBSim's trim runs the engines to their steady state at a standstill
(``FGPropulsion::GetSteadyState``, no time passing), where a propeller does not spin up: the
P-51D's engine is left at 34 rpm and 0 lb (3,000 rpm and 3,600 lb after 2 s of flight), the
Boeing 314's at 0 lb. Here the engines are run in flight at the condition (``spin_up``: the
aircraft put back at it every SPIN_WINDOW s; run_ic keeps the engines' state) until their thrust
settles, the flight solved as the glide is on that thrust, the throttle searched for level flight
(or, where even idle climbs, the climb at idle; where full throttle descends, the descent), and
the aileron and rudder set where they balance the rolling and yawing moments (a propeller's
torque: the P-51D's pdot -0.7 rad/s^2).
"""

from __future__ import annotations

import math

from alpha69.sim.world.jsbsim_model import engines_of, has_property, quiet, set_throttle

__all__ = ["glide", "flown", "replay", "spin_up", "GLIDE_BOUNDS", "HOLD_SECONDS", "HOLD_ACCEL",
           "LEVEL_DEG", "SPIN_MAX_SECONDS"]

_DEG = math.pi / 180
# the solver's box: alpha as the flight envelope's (ENVELOPE), a path from a dive at lift-to-drag
# 1 (45 deg: below it drag exceeds lift, no longer wing-borne flight) to level (the glide) or to
# the same climb (the flown trim: thrust carrying as much of the weight as the lift), the
# elevator's command range
GLIDE_BOUNDS = ((-20 * _DEG, 35 * _DEG), (-45 * _DEG, 0.0), (-1.0, 1.0))
CLIMB_MAX = 45 * _DEG
# at the solution: ft/s^2 on udot and wdot (0.006 g: the flight starts closer to steady than
# light turbulence keeps it; JSBSim's own rotating-Earth terms leave about 0.1), and 1/100 of it
# in rad/s^2 on qdot (and, in the flown trim, on pdot and rdot)
TOLERANCE = 0.2
# a flight found on a static state is accepted only if a flight from it stays steady: within
# HOLD_ACCEL ft/s^2 (0.03 g) on udot and wdot over its first HOLD_SECONDS (the engines spin up
# in flight: a piston engine gives no thrust at a static state, its full throttle 45 % of the
# weight once running, the P-51D)
HOLD_SECONDS = 1.0
HOLD_ACCEL = 1.0
_HALVINGS = 30               # bisection steps: 2^-30 of the elevator's and alpha's ranges
# the engines' spin-up: at least SPIN_SECONDS of flight, at most SPIN_MAX_SECONDS (the Boeing
# 314's engines take 4 s and more to reach full thrust), settled when the thrust moved less than
# SPIN_SETTLED of the weight over the last second; the aircraft back at the condition every
# SPIN_WINDOW s (it does not fly away from the airspeed the engines are run at)
SPIN_SECONDS = 2.0
SPIN_MAX_SECONDS = 20.0
SPIN_SETTLED = 0.005
SPIN_WINDOW = 0.25
# a path within this of level is level flight: the engines' thrust settles to SPIN_SETTLED of
# the weight, asin(0.005) = 0.29 deg of path (1.5 ft/s at 300 ft/s)
LEVEL_DEG = 0.3
_THROTTLE_HALVINGS = 10      # the throttle for level flight to 1/1024
_TANKS_MAX = 64
_SETTLE_MAX = 20             # run_ic passes at most, for a static state
_SETTLED_QDOT = 1e-7         # rad/s^2 between passes: settled


def _state(fdm, h: float, mach: float, alpha: float, gamma: float, elevator: float) -> None:
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = h, mach
    fdm["ic/alpha-rad"], fdm["ic/gamma-deg"] = alpha, math.degrees(gamma)
    fdm["ic/beta-rad"] = fdm["ic/p-rad_sec"] = fdm["ic/q-rad_sec"] = fdm["ic/r-rad_sec"] = 0.0
    fdm["fcs/elevator-cmd-norm"] = elevator
    fdm.set_trim_status(True)                 # actuators at their input at once
    fdm.run_ic()                              # (the callers keep JSBSim quiet: quiet())
    before = fdm["accelerations/qdot-rad_sec2"]
    # again until the pitch acceleration settles: a flight-control system that reads its own
    # output (the X-24B's elevator gain is scheduled on the elevator's position) needs a few
    for _ in range(_SETTLE_MAX):
        fdm.run_ic()
        now = fdm["accelerations/qdot-rad_sec2"]
        if not abs(now - before) > _SETTLED_QDOT:
            break
        before = now


def _bisect(fun, lo: float, hi: float) -> float | None:
    """A root of ``fun`` between ``lo`` and ``hi`` where it changes sign there, else None: the
    Illinois form of regula falsi (the bracket kept, as bisection keeps it; a few steps where
    ``fun`` is nearly linear, as the pitching moment is in the elevator), to 2^-30 of the range."""
    f_lo, f_hi = fun(lo), fun(hi)
    if not (math.isfinite(f_lo) and math.isfinite(f_hi)) or f_lo * f_hi > 0:
        return None
    eps, x, side = (hi - lo) * 2.0 ** -_HALVINGS, lo, 0
    for _ in range(2 * _HALVINGS):
        x_new = (lo * f_hi - hi * f_lo) / (f_hi - f_lo) if f_hi != f_lo else (lo + hi) / 2
        f = fun(x_new)
        if not math.isfinite(f):
            return None
        if f == 0 or abs(x_new - x) < eps or hi - lo < eps:
            return x_new
        x = x_new
        if (f > 0) == (f_hi > 0):
            hi, f_hi = x_new, f
            if side == -1:
                f_lo /= 2                  # the Illinois step: the end that stays is halved
            side = -1
        else:
            lo, f_lo = x_new, f
            if side == 1:
                f_hi /= 2
            side = 1
    return x


def _balanced(fdm, h: float, mach: float, alpha: float, gamma: float = 0.0):
    """(elevator command, Fx, Fz) with the pitching moment balanced at ``alpha`` on the path
    ``gamma`` (None where the elevator cannot balance it): the forces but gravity, body axes,
    lb."""
    def qdot(e):
        _state(fdm, h, mach, alpha, gamma, e)
        return fdm["accelerations/qdot-rad_sec2"]
    e = _bisect(qdot, *GLIDE_BOUNDS[2])
    if e is None:
        return None
    _state(fdm, h, mach, alpha, gamma, e)
    return e, fdm["forces/fbx-total-lbs"], fdm["forces/fbz-total-lbs"]


def _solve(fdm, h: float, mach: float, gamma: float = 0.0):
    """(alpha, gamma rad, elevator) where the forces but gravity carry the weight, or None;
    the states sampled on the path ``gamma`` (a steep climb's pitching moment differs: the
    Dr.I's by 0.06 rad/s^2 at 28 deg).

    In steady wings-level flight with no rotation the forces but gravity (aerodynamic and
    propulsive) carry the weight exactly: their resultant is W and points straight up. So
    alpha is the root of |F(alpha)| = W, the pitching moment balanced by the elevator at each
    alpha, and the attitude is the resultant's direction: theta = atan2(Fx, -Fz), gamma =
    theta - alpha."""
    # the weight at this altitude (inertia/weight-lbs is the mass at standard gravity)
    w = fdm["inertia/mass-slugs"] * fdm["accelerations/gravity-ft_sec2"]

    def excess(alpha):
        b = _balanced(fdm, h, mach, alpha, gamma)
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
    e, fx, fz = _balanced(fdm, h, mach, alpha, gamma)
    return alpha, math.atan2(fx, -fz) - alpha, e


def _residuals(fdm, lateral: bool) -> bool:
    r = [fdm["accelerations/udot-ft_sec2"], fdm["accelerations/wdot-ft_sec2"],
         100 * fdm["accelerations/qdot-rad_sec2"]]
    if lateral:
        r += [100 * fdm["accelerations/pdot-rad_sec2"], 100 * fdm["accelerations/rdot-rad_sec2"]]
    return all(math.isfinite(v) and abs(v) < TOLERANCE for v in r)


def glide(fdm, h: float, mach: float, dt: float) -> tuple[float, float] | None:
    """(alpha rad, gamma deg) of the steady glide of ``fdm`` (its engines started, throttles
    set; ``dt`` its time step), with the model left there; None where none lies inside
    GLIDE_BOUNDS or a flight from it does not stay steady."""
    with quiet():
        return _glide(fdm, h, mach, dt)


def _glide(fdm, h: float, mach: float, dt: float) -> tuple[float, float] | None:
    sol = _solve(fdm, h, mach)
    if sol is None or not GLIDE_BOUNDS[1][0] <= sol[1] <= GLIDE_BOUNDS[1][1]:
        return None
    alpha, gamma, e = sol
    _state(fdm, h, mach, alpha, gamma, e)
    if not _residuals(fdm, lateral=False):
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


# --- the flown trim: the engines run in flight -------------------------------------------------

def _thrust(fdm) -> float:
    return sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(engines_of(fdm)))


def spin_up(fdm, h: float, mach: float, dt: float) -> tuple[bool, float, float]:
    """(settled, lowest, highest thrust lb over the last second): the engines run in flight at
    their throttle (already set) at ``h``, ``mach``, the aircraft put back there every
    SPIN_WINDOW s, until the thrust moves less than SPIN_SETTLED of the weight in a second (at
    least SPIN_SECONDS, at most SPIN_MAX_SECONDS). The tanks are filled back to what they held
    (a rocket burns 200 lb/s)."""
    w = fdm["inertia/weight-lbs"]
    per_window = max(1, round(SPIN_WINDOW / dt))
    last = []                 # thrust at the end of each window, the last second's
    # the tanks as they were (fuel_freeze would starve an engine JSBSim has not fed yet: the
    # X-24B's rocket gives 0 lb with it)
    tanks = [f"propulsion/tank[{i}]/contents-lbs" for i in range(_TANKS_MAX)]
    tanks = {k: fdm[k] for k in tanks if has_property(fdm, k)}
    t = 0.0
    try:
        with quiet():
            while True:
                _state(fdm, h, mach, fdm["ic/alpha-rad"], 0.0, fdm["fcs/elevator-cmd-norm"])
                fdm.set_trim_status(False)
                for _ in range(per_window):
                    fdm.run()
                t += per_window * dt
                last = (last + [_thrust(fdm)])[-round(1 / SPIN_WINDOW) - 1:]
                span = max(last) - min(last) if all(map(math.isfinite, last)) else math.inf
                if t >= SPIN_SECONDS and span < SPIN_SETTLED * w:
                    return True, min(last), max(last)
                if t >= SPIN_MAX_SECONDS:
                    return False, min(last), max(last)
    finally:
        for k, v in tanks.items():
            fdm[k] = v


def _lateral(fdm, h: float, mach: float, alpha: float, gamma: float, e: float) -> None:
    """The aileron and rudder commands that balance the rolling and yawing moments (pdot, rdot)
    at the solution, where they change sign over the commands' range (two passes: each moves
    the other's moment a little); left where they were elsewhere."""
    for _ in range(2):
        for cmd, acc in (("aileron", "pdot"), ("rudder", "rdot")):
            def moment(x, cmd=cmd, acc=acc):
                fdm[f"fcs/{cmd}-cmd-norm"] = x
                _state(fdm, h, mach, alpha, gamma, e)
                return fdm[f"accelerations/{acc}-rad_sec2"]
            before = fdm[f"fcs/{cmd}-cmd-norm"]
            x = _bisect(moment, -1.0, 1.0)
            fdm[f"fcs/{cmd}-cmd-norm"] = before if x is None else x


def _solve_on_path(fdm, h: float, mach: float):
    """_solve, then again sampled on the path the first gave (where it is not level)."""
    sol = _solve(fdm, h, mach)
    if sol is not None and abs(sol[1]) >= LEVEL_DEG * _DEG:
        sol = _solve(fdm, h, mach, sol[1]) or sol
    return sol


def _at(fdm, h: float, mach: float, dt: float, throttle: float):
    """("ok", (alpha, gamma, e)) with the engines run up at ``throttle``, ("none", None) where no
    flight balances on their thrust, ("hunts", (lo, hi)) where their thrust does not settle."""
    set_throttle(fdm, throttle)
    settled, lo, hi = spin_up(fdm, h, mach, dt)
    if not settled:
        return "hunts", (lo, hi)
    sol = _solve_on_path(fdm, h, mach)
    return ("ok", sol) if sol is not None else ("none", None)


def _why_none(fdm, h: float, mach: float) -> str:
    """Why no flight balances (measured at zero alpha): the elevator cannot balance the
    pitching moment (a fly-by-wire law whose surfaces sit at their limits at a static state:
    the F-22's), or the forces carry the weight at no alpha."""
    q = []
    for e in GLIDE_BOUNDS[2]:
        _state(fdm, h, mach, 0.0, 0.0, e)
        q.append(fdm["accelerations/qdot-rad_sec2"])
    if q[0] * q[1] > 0 or not all(map(math.isfinite, q)):
        return (f"the elevator's command range moves qdot only from {q[0]:+.2f} to {q[1]:+.2f} "
                "rad/s^2 at zero alpha: it cannot balance the pitching moment")
    return (f"the forces carry the weight at no alpha from {GLIDE_BOUNDS[0][0] / _DEG:.0f} to "
            f"{GLIDE_BOUNDS[0][1] / _DEG:.0f} deg where the elevator balances it")


def _level_throttle(fdm, h: float, mach: float, dt: float):
    """(throttle, why): the throttle of level flight (bisection: a too-low one descends, a
    too-high one climbs or gives more thrust than a wing-borne flight balances; the lower side
    kept), 1 where full throttle cannot hold level, 0 where idle climbs; why: a refusal."""
    kind, hi = _at(fdm, h, mach, dt, 1.0)
    if kind == "hunts" and not math.isfinite(hi[0] + hi[1]):
        return None, "its engines' thrust in flight at full throttle is not a number (NaN)"
    if kind == "hunts":
        return None, (f"its engines' thrust does not settle at full throttle in "
                      f"{SPIN_MAX_SECONDS:g} s of flight (it moves between {hi[0]:,.0f} and "
                      f"{hi[1]:,.0f} lb)")
    if kind == "ok" and hi[1] < LEVEL_DEG * _DEG:
        return 1.0, ""
    kind, lo = _at(fdm, h, mach, dt, 0.0)
    if kind != "ok":
        return None, f"at idle and at full throttle {_why_none(fdm, h, mach)}"
    if lo[1] > -LEVEL_DEG * _DEG:
        return 0.0, ""
    idle = _thrust(fdm)
    t_lo, t_hi = 0.0, 1.0
    for _ in range(_THROTTLE_HALVINGS):
        mid = (t_lo + t_hi) / 2
        kind, s = _at(fdm, h, mach, dt, mid)
        if kind == "ok" and abs(s[1]) < LEVEL_DEG * _DEG:
            return mid, ""
        if kind == "ok" and s[1] < 0:
            t_lo, thrust = mid, _thrust(fdm)
        else:
            t_hi = mid
    # no level throttle: the thrust jumps across it (the X-24B's rocket gives nothing below
    # 40 %, 102 % of its weight at 40 %): the lower side, at idle where it gives idle's thrust
    return (0.0 if t_lo == 0.0 or abs(thrust - idle) < SPIN_SETTLED * fdm["inertia/weight-lbs"]
            else t_lo), ""


def _at_throttle(fdm, h: float, mach: float, dt: float, throttle: float):
    """(alpha, gamma deg, "") of the steady flight at ``throttle``, the model left there, or
    (None, None, why)."""
    kind, sol = _at(fdm, h, mach, dt, throttle)
    if kind != "ok":
        return None, None, f"no flight balances on its engines' thrust at throttle {throttle:.2f}"
    alpha, gamma, e = sol
    if abs(gamma) < LEVEL_DEG * _DEG:
        gamma = 0.0
    if not -CLIMB_MAX <= gamma <= CLIMB_MAX:
        return None, None, (f"the flight its engines give is {math.degrees(gamma):+.0f} deg "
                            "steep (beyond 45 deg: not wing-borne)")
    _lateral(fdm, h, mach, alpha, gamma, e)
    # the longitudinal balance again with the lateral commands set (they move it a little)
    again = _solve(fdm, h, mach, gamma)
    if again is not None and (gamma == 0.0) == (abs(again[1]) < LEVEL_DEG * _DEG):
        alpha, e = again[0], again[2]
        gamma = gamma if gamma == 0.0 else again[1]
    _state(fdm, h, mach, alpha, gamma, e)
    if not _residuals(fdm, lateral=False):
        acc = {k: fdm[f"accelerations/{k}"] for k in ("udot-ft_sec2", "wdot-ft_sec2",
                                                       "qdot-rad_sec2")}
        return None, None, ("the balance found with its engines run in flight is not steady "
                            f"(udot {acc['udot-ft_sec2']:+.2f}, wdot {acc['wdot-ft_sec2']:+.2f} "
                            f"ft/s^2, qdot {acc['qdot-rad_sec2']:+.3f} rad/s^2 at alpha "
                            f"{math.degrees(alpha):.1f} deg, elevator command {e:+.3f})")
    fdm.set_trim_status(False)
    if not _holds(fdm, dt):
        return None, None, (f"a flight from the balance found with its engines run in flight "
                            f"({math.degrees(gamma):+.1f} deg at throttle {throttle:.2f}) does "
                            f"not stay within {HOLD_ACCEL:g} ft/s^2 of steady for "
                            f"{HOLD_SECONDS:g} s")
    _state(fdm, h, mach, alpha, gamma, e)      # back to the flight's first instant
    fdm.set_trim_status(False)
    return alpha, math.degrees(gamma), ""


def flown(fdm, h: float, mach: float, dt: float):
    """(alpha rad, gamma deg, "") of a steady flight with the engines run in flight, the model
    left there, or (None, None, why) (module docstring): level where some throttle gives it,
    else the descent at full throttle or the climb at idle; where that flight does not hold,
    the flight at idle (a turboprop restarts at its idle N1 on the first step after any run_ic:
    JSBSim 1.3's FGTurboProp leaving its trim phase, so only idle holds its thrust)."""
    with quiet():
        return _flown(fdm, h, mach, dt)


def _flown(fdm, h: float, mach: float, dt: float):
    throttle, why = _level_throttle(fdm, h, mach, dt)
    if throttle is None:
        return None, None, why
    alpha, gamma, why = _at_throttle(fdm, h, mach, dt, throttle)
    if alpha is None and throttle > 0:
        alpha, gamma, why_idle = _at_throttle(fdm, h, mach, dt, 0.0)
        why = why if alpha is None else ""
    return alpha, gamma, why


def replay(fdm, h: float, mach: float, dt: float, alpha: float, gamma_deg: float,
           cmds: dict) -> None:
    """The flight ``flown`` found (``cmds``: its throttle, elevator, aileron and rudder
    commands) set up again on a model as ``_setup`` leaves it: the engines run in flight at its
    throttle, then its static state (the same steps: the same state)."""
    with quiet():
        set_throttle(fdm, cmds["throttle"])
        spin_up(fdm, h, mach, dt)
        for k in ("aileron", "rudder"):
            fdm[f"fcs/{k}-cmd-norm"] = cmds[k]
        _state(fdm, h, mach, alpha, gamma_deg * _DEG, cmds["elevator"])
        fdm.set_trim_status(False)
