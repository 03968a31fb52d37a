"""A JSBSim model opened as the world's aircraft (docs/jsbsim.md): the optional ``jsbsim`` module
(``require_jsbsim``), its own messages kept quiet and turned into one-line errors
(``model_errors``), a model opened by name or file, its control surfaces and engines found
(``surfaces``: the elevator in ``fcs/elevator-pos-rad`` or normalised, flaps, throttles), and
its level-flight trim at an altitude and Mach (``trim``). ``jsbsim_fly`` flies it.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from alpha69.errors import UserError
from alpha69.sim.world.channels import G

__all__ = ["require_jsbsim", "quiet", "model_errors", "model_names", "open_model",
           "has_property", "engines_of", "Surfaces", "surfaces", "throttle_full", "JTrim", "trim", "HINT",
           "DT", "TERRAIN_FT", "ENVELOPE", "MODEL_FLAPS"]

HINT = "JSBSim is not installed: pip install 'alpha69[jsbsim]' (or: pip install jsbsim)"
DT = 1 / 200                 # divides the 20 ms A/D period; faster than most FCS rates (120 Hz)
TRIM_SECONDS = 20.0          # wall-clock limit of one trim
_DEG = math.pi / 180
# flap travel (rad) of models whose flap is only a normalised position
MODEL_FLAPS = {"F4N": ("fcs/flap-pos-norm", 45 * _DEG)}
# the terrain is put this far below sea level, so that the report's sea-level conditions (FC-1,
# 3, 10: h = 0, as our 6-DOF flies them) are flown clear of the ground
TERRAIN_FT = -3000.0
# the envelope a maneuver must stay in (Section I's study envelope, with margin)
ENVELOPE = dict(alpha=(-20 * _DEG, 35 * _DEG), nz_g=(-6.0, 10.0), vt_min=100.0,
                h_min=TERRAIN_FT + 50.0)


def require_jsbsim():
    """The jsbsim module, or a one-line UserError saying how to get it."""
    try:
        import jsbsim          # deferred: the optional extra (pip install 'alpha69[jsbsim]')
    except ImportError:
        raise UserError(HINT) from None
    return jsbsim


@contextlib.contextmanager
def quiet():
    """Silence JSBSim's C++ console output (banner, warnings) at the file-descriptor level; the
    captured text is in the yielded list (for error messages)."""
    out: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = [os.dup(1), os.dup(2)]
        try:
            for fd in (1, 2):
                os.dup2(tmp.fileno(), fd)
            yield out
        finally:
            for fd, s in zip((1, 2), saved):
                os.dup2(s, fd)
                os.close(s)
            tmp.seek(0)
            out.append(tmp.read().decode("utf-8", "replace"))


@contextlib.contextmanager
def model_errors(model: str):
    """JSBSim's own exceptions (an XML it cannot parse, a property the model lacks) as one-line
    UserErrors naming the model. UserErrors pass through unchanged."""
    jsbsim = require_jsbsim()
    try:
        yield
    except UserError:
        raise
    except (jsbsim.BaseError, KeyError) as exc:
        text = str(exc.args[0] if exc.args else exc).strip().splitlines()
        why = " ".join(t.strip() for t in text[:2])[:200] or type(exc).__name__
        if why.startswith("No property named"):
            why = "it has no property " + why.removeprefix("No property named").strip() + \
                  " (docs/jsbsim.md lists what a model needs)"
        raise UserError(f"JSBSim '{model}': {why}") from None


def _last_error(text: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    for ln in reversed(lines):
        if "rror" in ln or "not" in ln or "failed" in ln.lower():
            return ln[:160]
    return lines[-1][:160] if lines else ""


def model_names() -> list[str]:
    """The aircraft models shipped with the jsbsim package."""
    jsbsim = require_jsbsim()
    root = Path(jsbsim.get_default_root_dir()) / "aircraft"
    return sorted(p.name for p in root.iterdir() if (p / f"{p.name}.xml").is_file())


def open_model(model: str, dt: float = DT):
    """A loaded FGFDMExec for ``model``: a name shipped with jsbsim (``f16``) or the path of an
    aircraft XML file ``DIR/NAME/NAME.xml`` (or ``DIR/NAME.xml``). Unknown model: UserError."""
    jsbsim = require_jsbsim()
    p = Path(model)
    with quiet() as log:
        if p.suffix.lower() == ".xml":
            if not p.is_file():
                raise UserError(f"JSBSim aircraft file '{model}' not found")
            fdm = jsbsim.FGFDMExec(None)
            fdm.set_debug_level(0)
            d = str(p.parent.resolve())
            ok = fdm.load_model_with_paths(p.stem, d, d, d, False)
        else:
            root = Path(jsbsim.get_default_root_dir()) / "aircraft"
            if not (root / model / f"{model}.xml").is_file():
                raise UserError(f"unknown JSBSim model '{model}' (shipped models: "
                                f"{', '.join(model_names()[:12])}, ...; or give NAME.xml)")
            fdm = jsbsim.FGFDMExec(None)
            fdm.set_debug_level(0)
            ok = fdm.load_model(model)
    if not ok:
        raise UserError(f"JSBSim could not load '{model}': {_last_error(log[0])}")
    fdm.set_dt(dt)
    return fdm


def has_property(fdm, name: str) -> bool:
    return fdm.get_property_manager().hasNode(name)


@dataclass(frozen=True)
class Surfaces:
    """Where a model keeps its surface positions (radians) and how its flap is read."""
    elevator: str
    aileron: str | None
    rudder: str | None
    flap: str | None
    flap_scale: float          # flap property value -> radians


def surfaces(fdm, model: str) -> Surfaces:
    def first(*names):
        return next((n for n in names if has_property(fdm, n)), None)
    elev = first("fcs/elevator-pos-rad")
    if elev is None:
        raise UserError(f"JSBSim model '{model}' has no fcs/elevator-pos-rad")
    name = Path(model).stem
    if name in MODEL_FLAPS:
        prop, travel = MODEL_FLAPS[name]
        flap, scale = (prop, travel) if has_property(fdm, prop) else (None, 0.0)
    elif has_property(fdm, "fcs/flap-pos-rad"):
        flap, scale = "fcs/flap-pos-rad", 1.0
    elif has_property(fdm, "fcs/flap-pos-deg"):
        flap, scale = "fcs/flap-pos-deg", _DEG
    else:
        flap, scale = None, 0.0
    return Surfaces(elev, first("fcs/left-aileron-pos-rad", "fcs/aileron-pos-rad"),
                    first("fcs/rudder-pos-rad"), flap, scale)


def engines_of(fdm) -> int:
    n = 0
    while has_property(fdm, f"propulsion/engine[{n}]/thrust-lbs"):
        n += 1
    return n


def throttle_full(model: str, dt: float = DT) -> float:
    """Throttle position at full command (2 for models whose afterburner range is 1..2), read
    from a separate copy of the model after one second at full command."""
    fdm = open_model(model, dt)
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 20000.0, 0.8
    with quiet():
        fdm.run_ic()
        fdm["fcs/throttle-cmd-norm"] = 1.0
        for _ in range(int(1 / dt)):
            fdm.run()
    if not has_property(fdm, "fcs/throttle-pos-norm"):
        return 1.0                         # no engine: the trace's throttle stays 0
    full = fdm["fcs/throttle-pos-norm"]
    return full if full > 0 else 1.0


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


def trim(model: str, h: float, mach: float, dt: float = DT, fdm=None):
    """(fdm, JTrim): the model trimmed in level flight at ``h`` ft and ``mach``. A trim that does
    not converge (or takes longer than TRIM_SECONDS) is a UserError."""
    jsbsim = require_jsbsim()
    if not (0 < mach < 5) or not (-1000 <= h <= 80000):
        raise UserError(f"JSBSim trim: altitude {h:g} ft / Mach {mach:g} outside -1000..80000 ft, "
                        "0..5")
    fdm = fdm if fdm is not None else open_model(model, dt)
    fdm["ic/terrain-elevation-ft"] = TERRAIN_FT
    fdm["ic/h-sl-ft"] = h
    fdm["ic/mach"] = mach
    fdm["ic/gamma-deg"] = 0.0
    fdm["ic/psi-true-deg"] = 0.0
    for k in ("gear-cmd-norm", "speedbrake-cmd-norm"):     # clean configuration
        if has_property(fdm, f"fcs/{k}"):
            fdm[f"fcs/{k}"] = 0.0
    if has_property(fdm, "gear/gear-cmd-norm"):
        fdm["gear/gear-cmd-norm"] = 0.0
    t0 = time.monotonic()
    with quiet():
        try:
            fdm["propulsion/set-running"] = -1
            fdm.run_ic()
            fdm["simulation/do_simple_trim"] = 1          # full trim: longitudinal and lateral
        except (jsbsim.TrimFailureError, RuntimeError, jsbsim.BaseError) as exc:
            failure = str(exc) or type(exc).__name__
        else:
            failure = None
    where = f"JSBSim '{model}' at {h:g} ft, Mach {mach:g}"
    if failure is not None:
        raise UserError(f"{where}: no level-flight trim ({failure.strip()})")
    if time.monotonic() - t0 > TRIM_SECONDS:
        raise UserError(f"{where}: trim took longer than {TRIM_SECONDS:g} s")
    alpha = fdm["aero/alpha-rad"]
    nz = -fdm["forces/fbz-total-lbs"] / fdm["inertia/mass-slugs"] / G
    if not (ENVELOPE["alpha"][0] < alpha < ENVELOPE["alpha"][1]) or abs(nz - 1) > 0.05 \
            or abs(fdm["velocities/h-dot-fps"]) > 5.0:
        raise UserError(f"{where}: the trim found alpha {math.degrees(alpha):.1f} deg, "
                        f"{nz:.2f} g: not level flight")
    tp = JTrim(model, h, mach, alpha, fdm["attitude/theta-rad"], fdm["fcs/elevator-pos-rad"],
               fdm["fcs/throttle-pos-norm"], fdm["fcs/elevator-cmd-norm"],
               fdm["fcs/aileron-cmd-norm"], fdm["fcs/rudder-cmd-norm"],
               fdm["fcs/throttle-cmd-norm"],
               fdm["fcs/pitch-trim-cmd-norm"] if has_property(fdm, "fcs/pitch-trim-cmd-norm") else 0.0,
               fdm["velocities/vt-fps"])
    return fdm, tp
