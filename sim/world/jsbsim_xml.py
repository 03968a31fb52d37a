"""What a JSBSim model's own XML says about the quantities the report's Method III reads
(Section V.1.3, eq. 36: C_z(alpha, Mach, de, df)), so that the extraction and the JSBSim
flights read the surfaces the model's aerodynamics use instead of guessing their names
(docs/jsbsim.md, "Which properties"):

- the elevator position the lift uses (``fcs/elevator-pos-rad``, ``-deg`` or ``-norm``; a
  normalised one converted to radians by the deflection limits of the flight-control component
  that maps it to an angle, ``aerosurface_scale`` range/domain), and every other form of it the
  aerodynamics read or JSBSim keeps as one value with it (-rad and -deg), driven together when
  the flight-control system is bypassed;
- the flap position the lift uses, with its travel;
- the engines' kinds (piston, turboprop, turbine, rocket, electric) from their files;
- that there is a lift (or Z) axis, and that its tables' breakpoints increase;
- whether the aerodynamics read alpha-dot (``aero/alphadot-rad_sec``: the C_L_adot and C_m_adot
  terms, which a static sample must hold at zero, sim.world.jsbsim_aircraft).

A model that lacks what Method III needs is a one-line UserError naming the model and the
property or table (``read_model``).
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from alpha69.errors import UserError

__all__ = ["ModelXML", "read_model", "model_file", "require_jsbsim", "HINT", "Travel", "NORM_TRAVEL_DEG",
           "FLAP_NORM_TRAVEL_DEG", "ENGINE_KINDS"]

HINT = "JSBSim is not installed: pip install 'alpha69[jsbsim]' (or: pip install jsbsim)"
_DEG = math.pi / 180
# deg per unit of a normalised elevator whose angle no flight-control component gives (the
# T-38's): Method III needs only the product C_z_de * de, so any scale the file and the trace
# share is exact; 20 deg is a typical tail travel (interpretations J-2)
NORM_TRAVEL_DEG = 20.0
# the same for a normalised flap (the flights are flown flaps up; the flap word's full scale)
FLAP_NORM_TRAVEL_DEG = 30.0
ENGINE_KINDS = {"piston_engine": "piston", "turboprop_engine": "turboprop",
                "turbine_engine": "turbine", "rocket_engine": "rocket",
                "electric_engine": "electric"}
_ELEV = re.compile(r"^fcs/(elevator|stabilator)-pos-(rad|deg|norm)$")
_FLAP = re.compile(r"^fcs/flaps?-pos-(rad|deg|norm)$")
# else any position named for a flap that the lift reads (not a command: the Boeing 314's and
# Concorde's lift read fcs/flap-cmd-norm, which the flights hold at 0): the F-16's
# fcs/flaperon-mix-rad, which its flight-control system makes from its TEF and aileron commands
_FLAP_ANY = re.compile(r"^fcs/(?![a-z0-9_-]*-cmd-)[a-z0-9_-]*flap[a-z0-9_-]*-(rad|deg|norm)$")
_PREF = {"rad": 0, "deg": 1, "norm": 2}
_TIED = ("fcs/elevator-pos-rad", "fcs/elevator-pos-deg")
_ADOT = re.compile(r"^aero/alphadot-(rad|deg)_sec$")


@dataclass(frozen=True)
class Travel:
    """A surface property's value -> radians: ``pos`` rad per unit above zero, ``neg`` below
    (a zero-centred aerosurface_scale may be asymmetric); ``source`` says where it came from."""
    prop: str
    pos: float
    neg: float
    source: str

    def to_rad(self, v: float) -> float:
        return v * (self.pos if v >= 0 else self.neg)

    def from_rad(self, r: float) -> float:
        return r / (self.pos if r >= 0 else self.neg)


@dataclass
class ModelXML:
    name: str
    path: Path
    axes: dict[str, set[str]]                  # axis name -> the properties its functions read
    elevator: Travel                           # the one the lift reads
    elevator_forms: list[Travel]               # every elevator form present (driven together)
    flap: Travel | None
    engines: list[str] = field(default_factory=list)
    # every property the aerodynamics read, in their axes or in the functions they define
    # (aero/function/kCLge ...): the extraction holds alpha-dot at zero where one is read
    aero_reads: frozenset = frozenset()

    @property
    def reads_alphadot(self) -> bool:
        return any(_ADOT.match(p) for p in self.aero_reads)

    @property
    def powered(self) -> bool:
        return bool(self.engines)


def require_jsbsim():
    """The jsbsim module, or a one-line UserError saying how to get it."""
    try:
        import jsbsim          # deferred: the optional extra (pip install 'alpha69[jsbsim]')
    except ImportError:
        raise UserError(HINT) from None
    return jsbsim


def model_file(model: str) -> Path:
    """The XML file of a shipped model name or of an aircraft file path (UserError if none)."""
    p = Path(model)
    if p.suffix.lower() == ".xml":
        if not p.is_file():
            raise UserError(f"JSBSim aircraft file '{model}' not found")
        return p
    root = Path(require_jsbsim().get_default_root_dir())
    f = root / "aircraft" / model / f"{model}.xml"
    if not f.is_file():
        raise UserError(f"unknown JSBSim model '{model}' (or give NAME.xml)")
    return f


def _parse(path: Path, model: str):
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise UserError(f"JSBSim '{model}': {path.name} is not readable XML ({exc})") from None


def _include(root, tag: str, base: Path, model: str, dirs):
    """``<tag file="X"/>`` resolved in ``dirs`` (the model's folders, then jsbsim's)."""
    el = root.find(tag)
    if el is None or not el.get("file"):
        return el
    for d in dirs:
        for name in (el.get("file"), el.get("file") + ".xml"):
            if (d / name).is_file():
                return _parse(d / name, model)
    raise UserError(f"JSBSim '{model}': its <{tag} file=\"{el.get('file')}\"> is not found")


def _reads(el) -> set[str]:
    return {(e.text or "").strip().lstrip("-") for e in el.iter()
            if e.tag in ("property", "independentVar")}


def _check_tables(axis, model: str) -> None:
    """Breakpoints of every table of the lift axis must increase (JSBSim would interpolate a
    non-monotonic table silently; Method III inverts C_z)."""
    for fn in axis.iter("function"):
        for tab in fn.iter("table"):
            for data in tab.iter("tableData"):
                rows = [r.split() for r in (data.text or "").strip().splitlines() if r.split()]
                try:
                    nums = [[float(x) for x in r] for r in rows]
                except ValueError:
                    raise UserError(f"JSBSim '{model}': table of {fn.get('name')} has a "
                                    "number that does not parse") from None
                if any(not math.isfinite(x) for r in nums for x in r):
                    raise UserError(f"JSBSim '{model}': table of {fn.get('name')} has a NaN "
                                    "or infinite entry")
                two_d = len(nums) > 1 and len(nums[0]) == len(nums[1]) - 1
                cols = nums[0] if two_d else None
                keys = [r[0] for r in (nums[1:] if two_d else nums)]
                for what, seq in (("rows", keys), ("columns", cols or [])):
                    if any(b <= a for a, b in zip(seq, seq[1:])):
                        var = [v.text.strip() for v in tab.iter("independentVar")]
                        raise UserError(f"JSBSim '{model}': table of {fn.get('name')} "
                                        f"({', '.join(var)}): breakpoints of its {what} do not "
                                        "increase")


def _scale_links(roots) -> dict[tuple[str, str], tuple[float, float]]:
    """(input, output) -> (range min, range max) of every aerosurface_scale (domain -1..1)
    and (output, input) of the inverse ones (domain an angle, range -1..1)."""
    out = {}
    for r in roots:
        for c in r.iter("aerosurface_scale"):
            inp = (c.findtext("input") or "").strip()
            o = (c.findtext("output") or "").strip()
            rng, dom = c.find("range"), c.find("domain")
            if not inp or not o or rng is None:
                continue
            rmin, rmax = float(rng.findtext("min")), float(rng.findtext("max"))
            if dom is None:
                out[(inp.lstrip("-"), o)] = (rmin, rmax)
            else:
                dmin, dmax = float(dom.findtext("min")), float(dom.findtext("max"))
                if (rmin, rmax) == (-1.0, 1.0):        # angle -> norm: the angle's travel
                    out[(o, inp.lstrip("-"))] = (dmin, dmax)
    return out


def _travel(prop: str, kind: str, links, default_deg: float, model_dir_name: str) -> Travel:
    if kind == "rad":
        return Travel(prop, 1.0, 1.0, "radians")
    if kind == "deg":
        return Travel(prop, _DEG, _DEG, "degrees")
    stem = prop.rsplit("-", 1)[0]
    for unit, k in (("rad", 1.0), ("deg", _DEG)):
        lim = links.get((prop, f"{stem}-{unit}"))
        if lim and lim[0] < 0 < lim[1]:
            return Travel(prop, lim[1] * k, -lim[0] * k,
                          f"normalised; {math.degrees(lim[0] * k):.4g}..{math.degrees(lim[1] * k):.4g} "
                          f"deg from the aerosurface_scale to {stem}-{unit}")
    t = default_deg * _DEG
    return Travel(prop, t, t, f"normalised; no deflection limits in the XML: {default_deg:g} deg "
                              "per unit (docs/jsbsim.md)")


def read_model(model: str) -> ModelXML:
    """The model's XML read as the module docstring says (UserError naming what is missing)."""
    path = model_file(model)
    root = _parse(path, model)
    if root.tag != "fdm_config":
        raise UserError(f"JSBSim '{model}': {path.name} is not an aircraft (<{root.tag}>)")
    jroot = Path(require_jsbsim().get_default_root_dir())
    d = path.parent
    dirs = [d, d / "Systems", d / "systems", jroot / "systems"]
    aero = _include(root, "aerodynamics", d, model, [d])
    if aero is None:
        raise UserError(f"JSBSim '{model}': no <aerodynamics>: Method III needs a lift table")
    axes = {(a.get("name") or "").upper(): _reads(a) for a in aero.iter("axis")}
    lift_axis = next((a for a in aero.iter("axis") if (a.get("name") or "").upper()
                      in ("LIFT", "Z")), None)
    if lift_axis is None or not list(lift_axis.iter("function")):
        raise UserError(f"JSBSim '{model}': its aerodynamics have no LIFT (or Z) axis: Method "
                        "III needs the lift as a function of alpha")
    _check_tables(lift_axis, model)
    roots = [root]
    for s in list(root.iter("system")) + list(root.iter("flight_control")) + \
            list(root.iter("autopilot")):
        f = s.get("file")
        for dd in (dirs if f else []):
            for name in (f, f + ".xml"):
                if (dd / name).is_file():
                    roots.append(_parse(dd / name, model))
                    break
            else:
                continue
            break
    links = _scale_links(roots)
    lift = axes.get("LIFT", axes.get("Z", set()))
    every = set().union(*axes.values())

    def forms(rx, props):
        return sorted((p for p in props if rx.match(p)), key=lambda p: _PREF[p.rsplit("-")[-1]])
    lift_e = forms(_ELEV, lift) or forms(_ELEV, axes.get("PITCH", set()))
    if not lift_e:
        raise UserError(f"JSBSim '{model}': its lift and pitching moment read no elevator "
                        "position (fcs/elevator-pos-rad, -deg or -norm): Method III needs the "
                        "elevator's lift (docs/jsbsim.md)")
    name = d.name
    elev = _travel(lift_e[0], lift_e[0].rsplit("-")[-1], links, NORM_TRAVEL_DEG, name)
    # JSBSim's FGFCS keeps elevator-pos-rad and -deg as one value (SetDePos): a flight-control
    # component writing the -deg form moves the -rad one the lift reads (the Short S.23's)
    tied = set(_TIED) if elev.prop in _TIED else set()
    all_e = [elev] + [_travel(p, p.rsplit("-")[-1], links, NORM_TRAVEL_DEG, name)
                      for p in forms(_ELEV, every | tied) if p != elev.prop]
    fl = forms(_FLAP, lift) or forms(_FLAP_ANY, lift)
    flap = _travel(fl[0], fl[0].rsplit("-")[-1], links, FLAP_NORM_TRAVEL_DEG, name) if fl else None
    engines = []
    prop_el = root.find("propulsion")
    for e in (prop_el.findall("engine") if prop_el is not None else []):
        f = e.get("file", "")
        for dd in (d / "Engines", d / "engine", d, jroot / "engine"):
            if (dd / f"{f}.xml").is_file():
                kind = _parse(dd / f"{f}.xml", model).tag
                engines.append(ENGINE_KINDS.get(kind, kind))
                break
        else:
            engines.append("unknown")
    return ModelXML(name=path.stem, path=path, axes=axes, elevator=elev, elevator_forms=all_e,
                    flap=flap, engines=engines, aero_reads=frozenset(_reads(aero)))
