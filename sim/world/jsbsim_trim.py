"""A JSBSim model's surfaces as the report's Method III reads them, and its level-flight trim
(docs/jsbsim.md): the elevator and flap its lift reads (sim.world.jsbsim_xml) with the elevator's
sign convention measured from its pitching moment (``elevator_convention``: positive trailing
edge down = nose down, Table IV's sign; interpretations J-1), the elevator driven past the
flight-control system (``Drive``, J-5), and the trim at an altitude and Mach (``trim``, with
JSBSim's own diagnosis when it fails).
"""

from __future__ import annotations

import functools
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

from alpha69.errors import UserError
from alpha69.sim.world.channels import G
from alpha69.sim.world.jsbsim_glide import GLIDE_BOUNDS, flown, glide, replay
from alpha69.sim.world.jsbsim_model import (DT, ENVELOPE, TERRAIN_FT, engines_of, has_property,
                                             open_model, quiet, require_jsbsim, start_engines,
                                             write_held)
from alpha69.sim.world.jsbsim_xml import Travel, model_file, read_model

__all__ = ["Surfaces", "surfaces", "Drive", "elevator_convention", "CONVENTION_STATE", "JTrim",
           "trim", "TRIM_SECONDS"]

TRIM_SECONDS = 20.0          # wall-clock limit of one trim
# the steepest descent trimmed where the engines cannot hold level flight: a path at a
# lift-to-drag ratio of 1 (steeper, drag exceeds lift: a dive, not wing-borne flight; J-10)
DESCENT_MAX_DEG = -GLIDE_BOUNDS[1][0] * 180 / math.pi
_DEG = math.pi / 180


@dataclass(frozen=True)
class Surfaces:
    """Where a model keeps its surface positions and how the trace's angles are read from them
    (docs/jsbsim.md, "Which properties"): the elevator the lift reads (``elevator``, its
    ``travel`` to radians, the other forms of it driven together when the flight-control system
    is bypassed) and its sign convention ``sign`` (trace de = sign x the property's angle),
    measured from the pitching moment (``convention`` says which); the flap the lift reads."""
    elevator: str
    travel: Travel
    forms: tuple
    sign: float
    convention: str
    aileron: str | None
    rudder: str | None
    flap: str | None
    flap_travel: Travel | None

    @property
    def flap_scale(self) -> float:          # rad per unit of the flap property (above zero)
        return self.flap_travel.pos if self.flap_travel else 0.0

    def de(self, fdm) -> float:
        """The trace's elevator angle (rad, the file's convention) of the model's state."""
        return self.sign * self.travel.to_rad(fdm[self.elevator])

    def df(self, fdm) -> float:
        return self.flap_travel.to_rad(fdm[self.flap]) if self.flap else 0.0


class Drive:
    """The elevator held where we put it, whatever the flight-control system commands (a
    fly-by-wire law, an actuator's lag): its position nodes are made read-only between our own
    writes, so JSBSim's components cannot overwrite them (``release`` gives them back)."""

    def __init__(self, fdm, sf: Surfaces):
        jsbsim = require_jsbsim()
        self.W = jsbsim.Attribute.WRITE
        pm = fdm.get_property_manager()
        self.nodes = [(pm.get_node(t.prop), t) for t in sf.forms if has_property(fdm, t.prop)]
        self.sf = sf

    def set(self, de: float) -> None:
        """Put the elevator at ``de`` (rad, the trace's convention)."""
        angle = de / self.sf.sign
        for node, t in self.nodes:
            write_held(node, t.from_rad(angle))

    def release(self) -> None:
        for node, _ in self.nodes:
            node.set_attribute(self.W, True)


def _static(fdm, h: float, mach: float, alpha: float) -> tuple[float, float]:
    """(C_z, C_m) of the model's aerodynamics at a static state (run_ic, automatic surfaces at
    their schedule: JSBSim's trim status lets actuators reach their input at once)."""
    fdm["ic/h-sl-ft"], fdm["ic/mach"], fdm["ic/alpha-rad"] = h, mach, alpha
    fdm["ic/beta-rad"] = fdm["ic/p-rad_sec"] = fdm["ic/q-rad_sec"] = fdm["ic/r-rad_sec"] = 0.0
    with quiet():
        fdm.set_trim_status(True)
        fdm.run_ic()
        fdm.run_ic()
    qs = fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"]
    return (fdm["forces/fbz-aero-lbs"] / qs,
            fdm["moments/m-aero-lbsft"] / (qs * fdm["metrics/cbarw-ft"]))


# the state the elevator's sign is measured at (any attached-flow state does: the sign of a
# surface's moment does not change across the envelope)
CONVENTION_STATE = dict(h=10000.0, mach=0.3, alpha=2 * _DEG)
CONVENTION_STEP = 2 * _DEG


def surfaces(fdm, model: str) -> Surfaces:
    """The model's surfaces (jsbsim_xml.read_model) on ``fdm`` (its state untouched), with the
    elevator convention measured on a copy of the model (:func:`elevator_convention`)."""
    x = read_model(model)
    for t in (x.elevator, x.flap):
        if t is not None and not has_property(fdm, t.prop):
            raise UserError(f"JSBSim '{model}': {t.prop}, which its lift reads, is not a "
                            "property of the loaded model")
    sign, conv = elevator_convention(model, _stamp(x.path))
    return Surfaces(x.elevator.prop, x.elevator, tuple(x.elevator_forms), sign, conv,
                    next((n for n in ("fcs/left-aileron-pos-rad", "fcs/aileron-pos-rad")
                          if has_property(fdm, n)), None),
                    "fcs/rudder-pos-rad" if has_property(fdm, "fcs/rudder-pos-rad") else None,
                    x.flap.prop if x.flap else None, x.flap)


def _stamp(path) -> float:
    return Path(path).stat().st_mtime


@functools.lru_cache(maxsize=64)
def elevator_convention(model: str, stamp: float = 0.0) -> tuple[float, str]:
    """(sign, text): trace de = sign x the elevator property's angle, measured from the
    model's pitching moment at CONVENTION_STATE (``stamp``: the file's time, so an edited file
    is measured again)."""
    x = read_model(model)
    fdm = open_model(model)
    if not has_property(fdm, x.elevator.prop):
        raise UserError(f"JSBSim '{model}': {x.elevator.prop}, which its lift reads, is not a "
                        "property of the loaded model")
    raw = Surfaces(x.elevator.prop, x.elevator, tuple(x.elevator_forms), 1.0, "", None, None,
                   None, None)
    drive = Drive(fdm, raw)
    res = []
    for d in (-CONVENTION_STEP, CONVENTION_STEP):
        drive.set(d)
        res.append(_static(fdm, **CONVENTION_STATE))
    (z1, m1), (z2, m2) = res
    if not all(math.isfinite(v) for v in (z1, m1, z2, m2)):
        raise UserError(f"JSBSim '{model}': its lift or pitching moment is not finite (NaN) "
                        f"with {x.elevator.prop} driven")
    cm_de, cz_de = (m2 - m1) / (2 * CONVENTION_STEP), (z2 - z1) / (2 * CONVENTION_STEP)
    if abs(cm_de) < 1e-6:
        raise UserError(f"JSBSim '{model}': {x.elevator.prop} does not change its pitching "
                        "moment: no elevator to take the sign convention from")
    sign = 1.0 if cm_de < 0 else -1.0           # + = trailing edge down = nose down
    conv = (f"de = {'+' if sign > 0 else '-'}{x.elevator.prop} ({x.elevator.source}): "
            f"positive trailing edge down, nose down (C_m_de {sign * cm_de:+.3g} per rad)")
    if sign * cz_de > 0:
        # the lift falls with a nose-down elevator (a canard, or the F-16's tail table): the
        # aircraft file's C_z_de < 0 holds it in the opposite sense; Method III reads only the
        # product C_z_de de (interpretations J-1)
        sign = -sign
        conv = (f"de = {'+' if sign > 0 else '-'}{x.elevator.prop} ({x.elevator.source}): "
                "positive nose up, because this model's lift falls with a nose-down elevator "
                f"(C_z_de {-sign * cz_de:+.3g} per rad nose down, C_m_de {sign * cm_de:+.3g} "
                "per rad nose up); the file's C_z_de < 0 in this sense")
    return sign, conv


_TRIM_WHY = re.compile(r"(\w+) doesn't appear to be trimmable")
_TRIM_FAILED = re.compile(r"^\s*([A-Z][\w ]+?)\s*:\s*\S+\s+(\w+)\s*:\s*(\S+)\s+Tolerance: "
                          r"(\S+)\s+Failed", re.M)


def _trim_why(text: str) -> str:
    """JSBSim's trim diagnosis (debug level 1): the axes it could not trim, and the residuals."""
    bad = sorted(set(_TRIM_WHY.findall(text)))
    res = [f"{acc} {val}" for _, acc, val, _ in _TRIM_FAILED.findall(text)]
    out = (f"; JSBSim: {', '.join(bad)} not trimmable" if bad else "")
    # every axis that failed (up to the six of a full trim): the F-22's wdot 24, qdot 6 were
    # hidden behind its lateral three
    return out + (f"; residuals {', '.join(res[-6:])}" if res else "")


@dataclass
class JTrim:
    model: str
    h: float
    mach: float
    alpha: float
    theta: float
    de: float
    throttle: float
    elevator_cmd: float
    aileron_cmd: float
    rudder_cmd: float
    throttle_cmd: float
    pitch_trim: float
    vt: float
    gamma: float = 0.0       # deg: 0 level, negative a steady descent (J-10)


DESCENT_MARGIN_DEG = 1.0     # the descent's path below the one the level trim's udot gives
# (model, file time, h, mach, dt) -> what the fallbacks found: ("ok", alpha, gamma, commands)
# with the engines run in flight, ("jsbsim",) JSBSim's descent or the glide, ("no", refusal)
_FLOWN: dict = {}


def _setup(model: str, h: float, mach: float, gamma_deg: float, dt: float, fdm=None):
    """The model at ``h``, ``mach`` and path ``gamma_deg``, clean, its engines started."""
    fdm = fdm if fdm is not None else open_model(model, dt)
    fdm["ic/terrain-elevation-ft"] = TERRAIN_FT
    fdm["ic/h-sl-ft"] = h
    fdm["ic/mach"] = mach
    fdm["ic/gamma-deg"] = gamma_deg
    fdm["ic/psi-true-deg"] = 0.0
    for k in ("gear-cmd-norm", "speedbrake-cmd-norm"):     # clean configuration
        if has_property(fdm, f"fcs/{k}"):
            fdm[f"fcs/{k}"] = 0.0
    for k in ("gear/gear-cmd-norm", "gear/gear-pos-norm"):       # retracted, not retracting
        if has_property(fdm, k):
            fdm[k] = 0.0
    with quiet():
        fdm["propulsion/set-running"] = -1
        start_engines(fdm)
        fdm.run_ic()
    return fdm


def _attempt(model: str, h: float, mach: float, gamma_deg: float, dt: float, fdm=None):
    """(fdm, failure text or None, JSBSim's log): one JSBSim full trim at path angle gamma."""
    jsbsim = require_jsbsim()
    fdm = _setup(model, h, mach, gamma_deg, dt, fdm)
    with quiet() as log:
        try:
            fdm.set_debug_level(1)            # the trim's own diagnosis, captured by quiet()
            fdm["simulation/do_simple_trim"] = 1          # full trim: longitudinal and lateral
        except (jsbsim.TrimFailureError, RuntimeError, jsbsim.BaseError) as exc:
            failure = str(exc) or type(exc).__name__
        else:
            failure = None
        finally:
            fdm.set_debug_level(0)
    return fdm, failure, log[0]


def _descent(text: str) -> float | None:
    """The path angle (deg) of a steady descent where a level trim failed on udot alone at full
    throttle: sin(gamma) = udot / g of its residual, DESCENT_MARGIN_DEG steeper (the throttle
    then has room to trim); None where udot was trimmable or not short of thrust."""
    if "udot" not in _TRIM_WHY.findall(text):
        return None
    res = [float(v) for _, acc, v, _ in _TRIM_FAILED.findall(text) if acc == "udot"]
    if not res or not math.isfinite(res[-1]) or res[-1] >= 0:
        return None
    return -math.degrees(math.asin(min(1.0, -res[-1] / G))) - DESCENT_MARGIN_DEG


def _commands(fdm) -> dict:
    return {k: fdm[f"fcs/{k}-cmd-norm"] for k in ("throttle", "elevator", "aileron", "rudder")}


def _fallback(model: str, h: float, mach: float, dt: float, key, level: str, text: str,
              not_level: bool):
    """(fdm, gamma deg) where JSBSim's level trim failed (its log ``text``), in this order:
    level flight with the engines run in flight (J-11; ``not_level``: known to have none),
    JSBSim's steady descent where udot was short (J-10), the glide on JSBSim's forces at full
    throttle, the flight with the engines run in flight at any path; none: UserError. What was
    found is kept in _FLOWN."""
    ran = alpha = None
    if not not_level:
        # the engines run in flight (JSBSim's trim runs them at a standstill, where a
        # propeller does not spin up), the throttle searched for level flight (J-11)
        ran = _setup(model, h, mach, 0.0, dt)
        alpha, path, why = flown(ran, h, mach, dt)
        if alpha is not None and path == 0.0:
            _FLOWN[key] = ("ok", alpha, path, _commands(ran))
            return ran, 0.0
    est, tried = _descent(text), []
    if alpha is not None and path < 0 and est is not None and path > est:
        # full throttle with the engines running holds a shallower path than JSBSim's descent,
        # whose udot came from engines at a standstill (the Cessna 310's 0.4 deg, not 19.5)
        _FLOWN[key] = ("ok", alpha, path, _commands(ran))
        return ran, path
    if est is not None:
        # the residual's path, at most DESCENT_MAX_DEG; then half of it (a trim that
        # stopped short on another axis overstates udot's)
        for gamma in (max(est, -DESCENT_MAX_DEG), max(est, -DESCENT_MAX_DEG) / 2):
            fdm, failure, _ = _attempt(model, h, mach, gamma, dt)
            if failure is None:
                _FLOWN[key] = ("jsbsim",)
                return fdm, gamma
            tried.append(f"{-gamma:.1f}")
    # the glide at full throttle, solved on JSBSim's accelerations (where the throttle moves
    # nothing JSBSim's trim gives up at once; J-10)
    fdm = _setup(model, h, mach, 0.0, dt)
    for i in range(engines_of(fdm)):
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = 1.0
    found = glide(fdm, h, mach, dt)
    if found is not None:
        _FLOWN[key] = ("jsbsim",)
        return fdm, found[1]
    if ran is None:
        ran = _setup(model, h, mach, 0.0, dt)
        alpha, path, why = flown(ran, h, mach, dt)
    if alpha is None:
        steady = f", nor in a steady descent of {' or '.join(tried)} deg" if tried else ""
        _FLOWN[key] = ("no", f"{level}{steady}, nor in a glide, nor with its engines run in "
                             f"flight: {why}")
        raise UserError(_FLOWN[key][1])
    _FLOWN[key] = ("ok", alpha, path, _commands(ran))
    return ran, path


def trim(model: str, h: float, mach: float, dt: float = DT, fdm=None, descend: bool = True):
    """(fdm, JTrim): the model trimmed at ``h`` ft and ``mach``: by JSBSim in level flight, or,
    where that fails, in level flight with its engines run in flight (J-11), or, where its
    engines cannot hold the speed (JSBSim: udot not trimmable, short of thrust at full
    throttle), by JSBSim in the steady descent its residual gives, or in the glide at full
    throttle, or with its engines run in flight at any path (sim.world.jsbsim_glide;
    ``_fallback``); ``JTrim.gamma`` is the path (interpretations J-10, J-11; positive: a climb).
    No steady flight (or one that takes longer than TRIM_SECONDS to
    find) is a UserError naming JSBSim's diagnosis of the level trim; ``descend=False``: level
    flight only."""
    if not (0 < mach < 5) or not (-1000 <= h <= 80000):
        raise UserError(f"JSBSim trim: altitude {h:g} ft / Mach {mach:g} outside -1000..80000 ft, "
                        "0..5")
    t0 = time.monotonic()
    where = f"JSBSim '{model}' at {h:g} ft, Mach {mach:g}"
    # what the fallbacks found is found again the same way: kept (the pilot's probes and the
    # flight trim five times at one condition)
    key = (model, _stamp(model_file(model)), h, mach, dt)
    known = _FLOWN.get(key) if fdm is None and descend else None
    if known is not None and known[0] == "no":
        raise UserError(known[1])
    if known is not None and known[0] == "ok":
        fdm, gamma = _setup(model, h, mach, 0.0, dt), known[2]
        replay(fdm, h, mach, dt, *known[1:])
    else:
        fdm, failure, text = _attempt(model, h, mach, 0.0, dt, fdm)
        gamma = 0.0
        if failure is not None:
            level = f"{where}: no level-flight trim ({failure.strip()}{_trim_why(text)})"
            if not descend:
                raise UserError(level)
            fdm, gamma = _fallback(model, h, mach, dt, key, level, text, known is not None)
    if time.monotonic() - t0 > TRIM_SECONDS:
        _FLOWN.pop(key, None)                 # not kept: found again, and timed again
        raise UserError(f"{where}: trim took longer than {TRIM_SECONDS:g} s")
    alpha = fdm["aero/alpha-rad"]
    nz = -fdm["forces/fbz-total-lbs"] / fdm["inertia/mass-slugs"] / G
    hdot = fdm["velocities/vt-fps"] * math.sin(math.radians(gamma))
    if not (ENVELOPE["alpha"][0] < alpha < ENVELOPE["alpha"][1]) \
            or abs(nz - math.cos(math.radians(gamma))) > 0.05 \
            or abs(fdm["velocities/h-dot-fps"] - hdot) > 5.0:
        raise UserError(f"{where}: the trim found alpha {math.degrees(alpha):.1f} deg, "
                        f"{nz:.2f} g: not {'level' if gamma == 0 else 'steady'} flight")
    tp = JTrim(model, h, mach, alpha, fdm["attitude/theta-rad"], surfaces(fdm, model).de(fdm),
               fdm["fcs/throttle-pos-norm"], fdm["fcs/elevator-cmd-norm"],
               fdm["fcs/aileron-cmd-norm"], fdm["fcs/rudder-cmd-norm"],
               fdm["fcs/throttle-cmd-norm"],
               fdm["fcs/pitch-trim-cmd-norm"] if has_property(fdm, "fcs/pitch-trim-cmd-norm") else 0.0,
               fdm["velocities/vt-fps"], gamma)
    return fdm, tp
