"""A JSBSim model opened as the world's aircraft (docs/jsbsim.md): the optional ``jsbsim`` module
(``require_jsbsim``), its own messages kept quiet and turned into one-line errors
(``model_errors``), a model opened by name or file (FlightGear's properties made, J-4), its
engines counted and started as JSBSim's scripts start them (``start_engines``, ``full_thrust``,
``throttle_full``). sim.world.jsbsim_trim finds its surfaces and trims it; ``jsbsim_fly``
flies it; the report's Method III reads the C_z it gives (Section V.1.3, eq. 36).
"""

from __future__ import annotations

import atexit
import contextlib
import io
import functools
import math
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

from alpha69.errors import UserError
from alpha69.sim.world.jsbsim_xml import HINT, read_model, require_jsbsim

__all__ = ["require_jsbsim", "quiet", "model_errors", "model_names", "open_model",
           "has_property", "engines_of", "throttle_full", "HINT", "DT", "TERRAIN_FT", "ENVELOPE",
           "start_engines", "full_thrust", "set_throttle", "held", "write_held",
           "flight_configuration"]

DT = 1 / 200                 # divides the 20 ms A/D period; faster than most FCS rates (120 Hz)
_DEG = math.pi / 180
# the terrain is put this far below sea level, so that the report's sea-level conditions (FC-1,
# 3, 10: h = 0, as our 6-DOF flies them) are flown clear of the ground
TERRAIN_FT = -3000.0
# the envelope a maneuver must stay in (Section I's study envelope, with margin)
ENVELOPE = dict(alpha=(-20 * _DEG, 35 * _DEG), nz_g=(-6.0, 10.0), vt_min=100.0,
                h_min=TERRAIN_FT + 50.0)


@contextlib.contextmanager
def quiet():
    """Silence JSBSim's C++ console output (banner, warnings) at the file-descriptor level; the
    captured text is in the yielded list (for error messages)."""
    out: list[str] = []
    text = io.StringIO()      # the jsbsim module writes its C++ output through sys.stdout
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        saved = [os.dup(1), os.dup(2)]
        py = sys.stdout, sys.stderr
        try:
            sys.stdout = sys.stderr = text
            for fd in (1, 2):
                os.dup2(tmp.fileno(), fd)
            yield out
        finally:
            sys.stdout, sys.stderr = py
            for fd, s in zip((1, 2), saved):
                os.dup2(s, fd)
                os.close(s)
            tmp.seek(0)
            out.append(text.getvalue() + tmp.read().decode("utf-8", "replace"))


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


@functools.cache
def _output_scratch() -> str:
    """Where the <output> files some models name (JSBout*.csv, pogo.csv ...) go instead of the
    user's folder: a private folder, removed when the process ends (output is also disabled)."""
    d = tempfile.mkdtemp(prefix="alpha69-jsbsim-out.")
    atexit.register(shutil.rmtree, d, ignore_errors=True)
    return d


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
            fdm.set_output_path(_output_scratch())
            d = str(p.parent.resolve())
            ok = fdm.load_model_with_paths(p.stem, d, _engine_dir(p, jsbsim), d, False)
        else:
            root = Path(jsbsim.get_default_root_dir()) / "aircraft"
            if not (root / model / f"{model}.xml").is_file():
                raise UserError(f"unknown JSBSim model '{model}' (shipped models: "
                                f"{', '.join(model_names()[:12])}, ...; or give NAME.xml)")
            fdm = jsbsim.FGFDMExec(None)
            fdm.set_debug_level(0)
            fdm.set_output_path(_output_scratch())
            ok = fdm.load_model(model)
    if not ok:
        read_model(model)                    # a cause it can name (a table, a property) first
        raise UserError(f"JSBSim could not load '{model}': {_last_error(log[0])}")
    fdm.disable_output()
    _host_inputs(fdm, model, jsbsim)
    # the time step after the host inputs: a run_ic that raises (a property nothing defines yet)
    # leaves JSBSim's integration suspended (RunIC saves dt and zeroes it; the exception skips
    # the restore, and the next RunIC saves the zero): the Dr.I, Fokker 50 and Fokker 100 flew
    # with dt = 0, frozen at their trim
    fdm.set_dt(dt)
    return fdm


_MISSING = re.compile(r"property (\S+) does not exist")
HOST_INPUTS_MAX = 12


def _host_inputs(fdm, model: str, jsbsim) -> None:
    """Properties FlightGear gives a model (absolute paths: ``/sim/...``, ``/controls/...``,
    ``/gear/...``) that standalone JSBSim lacks are made, at 0 (the pushback tug detached, no
    FlightGear lever); any other property a model reads and nothing defines is its own error,
    one line naming it (interpretations J-4)."""
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = 10000.0, 0.3
    for _ in range(HOST_INPUTS_MAX):
        try:
            with quiet():
                fdm.run_ic()
            return
        except jsbsim.BaseError as exc:
            m = _MISSING.search(str(exc))
            if m is None:
                raise
            name = m.group(1)
            fdm[name] = 0.0        # made even when refused: JSBSim reads it again when freed
            if not name.startswith("/"):
                raise UserError(f"JSBSim '{model}': it reads the property {name}, which "
                                "nothing in the model defines") from None


def _engine_dir(p: Path, jsbsim) -> str:
    """Where an aircraft file's engines are: beside it (or in its engine/ folder), else the
    engines shipped with jsbsim (a user's aircraft may use a stock engine)."""
    # deferred: only an aircraft file given by path needs its engines looked up
    import xml.etree.ElementTree as ET
    try:
        names = [e.get("file", "") for e in ET.parse(p).getroot().iter("engine")]
    except (ET.ParseError, OSError):
        names = []
    for d in (p.parent, p.parent / "engine", p.parent / "Engines"):
        if names and all((d / f"{n}.xml").is_file() for n in names):
            return str(d.resolve())
    if names:
        return str(Path(jsbsim.get_default_root_dir()) / "engine")
    return str(p.parent.resolve())


def has_property(fdm, name: str) -> bool:
    return fdm.get_property_manager().hasNode(name)


# the engine controls JSBSim's own scripts set before flight (scripts/b171.xml): magnetos both,
# starter, fuel on, mixture rich, propellers fine, turboprop condition levers up
ENGINE_START = (("propulsion/magneto_cmd", 3.0), ("propulsion/starter_cmd", 1.0),
                ("propulsion/cutoff_cmd", 0.0))
ENGINE_LEVERS = ("mixture-cmd-norm", "advance-cmd-norm", "condition-cmd-norm")


def start_engines(fdm) -> None:
    """Set the engine controls of ENGINE_START and ENGINE_LEVERS the model has."""
    for k, v in ENGINE_START:
        if has_property(fdm, k):
            fdm[k] = v
    for i in range(engines_of(fdm)):
        for k in ENGINE_LEVERS:
            if has_property(fdm, f"fcs/{k}[{i}]"):
                fdm[f"fcs/{k}[{i}]"] = 1.0


def set_throttle(fdm, value: float) -> None:
    """Every engine's throttle command at ``value``, and FlightGear's lever
    ``/controls/engines/engine[i]/throttle`` where the model reads it: FlightGear moves both
    from one lever, and a model may take its throttle from the lever alone (the P-51D's
    manifold-pressure hold, Systems/propulsion.xml, reads no fcs/throttle-cmd-norm)."""
    fdm["fcs/throttle-cmd-norm"] = value
    for i in range(engines_of(fdm)):
        fdm[f"fcs/throttle-cmd-norm[{i}]"] = value
        if has_property(fdm, f"/controls/engines/engine[{i}]/throttle"):
            fdm[f"/controls/engines/engine[{i}]/throttle"] = value


def full_thrust(model: str, h: float, mach: float, seconds: float = 5.0,
                dt: float = DT) -> float:
    """The engines' total thrust (lb) after ``seconds`` at full throttle from ``h``, ``mach``
    (the measured cause when a trim fails: an engine that does not run, or too little)."""
    fdm = open_model(model, dt)
    fdm["ic/terrain-elevation-ft"] = TERRAIN_FT
    fdm["ic/h-sl-ft"], fdm["ic/mach"] = h, mach
    with quiet():
        fdm["propulsion/set-running"] = -1
        fdm.run_ic()
        start_engines(fdm)
        set_throttle(fdm, 1.0)
        for _ in range(int(seconds / dt)):
            fdm.run()
    n = engines_of(fdm)
    t = sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n))
    return t if math.isfinite(t) else float("nan")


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
        start_engines(fdm)
        set_throttle(fdm, 1.0)
        for _ in range(int(1 / dt)):
            fdm.run()
    if not has_property(fdm, "fcs/throttle-pos-norm"):
        return 1.0                         # no engine: the trace's throttle stays 0
    full = fdm["fcs/throttle-pos-norm"]
    return full if full > 0 else 1.0


def write_held(node, value: float) -> None:
    """A property node set to ``value`` and left read-only, so that the model's own components
    (a flight-control system) cannot overwrite it until our next write."""
    w = require_jsbsim().Attribute.WRITE
    node.set_attribute(w, True)
    node.set_double_value(value)
    node.set_attribute(w, False)


@contextlib.contextmanager
def held(fdm, prop: str, value: float):
    """``prop`` held at ``value`` (``write_held``, as jsbsim_trim.Drive holds the elevator),
    given back writable at 0 after."""
    node = fdm.get_property_manager().get_node(prop)
    write_held(node, value)
    try:
        yield
    finally:
        node.set_attribute(require_jsbsim().Attribute.WRITE, True)
        node.set_double_value(0.0)


def flight_configuration(fdm, engines: int) -> None:
    """As the flights fly (jsbsim_trim's set-up): gear up, speed brake in, engines running at
    full throttle (the OV-10's gear and idle-propeller drag moved its C_z 0.019 at 9 deg), in
    JSBSim's steady state, once: run_ic does not run the engines, so a propeller's thrust
    coefficient (the Fokker 50's propwash lift reads it) stays that of this state."""
    for k in ("fcs/gear-cmd-norm", "fcs/speedbrake-cmd-norm", "gear/gear-cmd-norm",
              "gear/gear-pos-norm"):
        if has_property(fdm, k):
            fdm[k] = 0.0
    if engines:
        set_throttle(fdm, 1.0)   # FlightGear's lever too: the Fokker 50's EEC reads it
        with quiet():
            start_engines(fdm)
            fdm["propulsion/set-running"] = -1
