"""The simulated aircraft's data (report Appendix, Table IV), loaded from one TOML file.

``load_aircraft()`` reads the packaged ``sim/world/data/appendix_aircraft.toml`` (Table IV's six flight
conditions and constants, plus the reconstructed C_z(alpha, Mach), drag, thrust and flap data the
report does not print); ``load_aircraft(path)`` reads a user's aircraft in the same format
(docs/aircraft.md, "Aircraft file format"). Angles are degrees in the file, radians here.

A file without ``[[flight_condition]]`` tables is a *firmware aircraft*: only what the alpha
program needs (``alpha69 fit`` and ``alpha69 run --input``; Section V.1.3's Method III terms):
wing area, initial weight, C_z(alpha, Mach), the elevator term ``[elevator]``, and optionally
flap, thrust and flap travel. Only ``fly`` needs the full 6-DOF data.
A bad file, an unknown key among them, raises :class:`alpha69.errors.UserError` naming the file
and the key.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from pathlib import Path

from alpha69.errors import UserError, clip
from alpha69.readers import read_toml
from alpha69.sim.world.aircraft_limits import (check_constants, check_cz, check_drag,
                                               check_elevator, check_flap, check_flight_condition,
                                               check_limits, check_thrust)

DEFAULT_PATH = Path(__file__).with_name("data") / "appendix_aircraft.toml"

_DEG = math.pi / 180.0

# Table IV derivative rows (our names; the OCR labels are in the TOML comments)
DERIVATIVES = (
    "C_y_beta", "C_y_da", "C_y_dr", "C_z_de", "C_m_de", "C_m_alpha", "C_m_q",
    "C_l_beta", "C_l_dr", "C_l_p", "C_l_da", "C_l_r",
    "C_n_beta", "C_n_dr", "C_n_da", "C_n_p", "C_n_r",
)


@dataclass(frozen=True)
class FlightCondition:
    """One column of Table IV (angles in radians) plus our reconstructed C_m_0 and flap setting."""
    id: int
    h: float              # ft
    mach: float
    rho: float            # slug/ft^3 as printed (the simulation uses the standard atmosphere)
    va: float             # ft/s, true airspeed
    q: float              # lb/ft^2 as printed
    alpha0: float         # rad
    u0: float             # ft/s
    w0: float             # ft/s
    de0: float            # rad
    df: float             # rad (ours: Table IV lists no flap setting)
    cm0: float            # reconstructed C_m at alpha = de = 0
    d: dict[str, float] = field(default_factory=dict)   # DERIVATIVES, per radian

    def __getattr__(self, name: str) -> float:
        # fc.C_m_q etc.: the derivative rows read as attributes
        d = self.__dict__.get("d", {})
        if name in d:
            return d[name]
        raise AttributeError(name)


@dataclass(frozen=True)
class CzSpec:
    """The basic C_z(alpha, Mach) at de = df = 0: reconstructed parameters or a table."""
    model: str                    # "reconstructed" or "table"
    mach: tuple[float, ...]
    # reconstructed
    cz0: tuple[float, ...] = ()
    cz_alpha: tuple[float, ...] = ()
    alpha_stall: float = 0.0
    alpha_stall_neg: float = 0.0
    # table
    alpha: tuple[float, ...] = ()
    cz: tuple[tuple[float, ...], ...] = ()


@dataclass(frozen=True)
class Aircraft:
    name: str
    path: str
    S: float
    b: float
    c: float
    W: float
    mass: float
    Ix: float
    Iy: float
    Iz: float
    Ixz: float
    cz: CzSpec
    flap: dict[str, float]        # df_ref (rad), dcz0, dcz_alpha, dcd0
    drag: dict                    # mach, cd0, k (tuples), cd_beta2
    thrust: dict[str, float]      # tmax_sl, density_exponent, mach_gain, line_angle (rad), offset_z
    limits: dict[str, tuple[float, float]]   # radians except throttle
    flight_conditions: dict[int, FlightCondition]
    # the elevator's C_z_de(Mach) of a firmware aircraft (per rad); None: from the conditions
    elevator: tuple[tuple[float, ...], tuple[float, ...]] | None = None

    @property
    def can_fly(self) -> bool:
        """Whether the file has the 6-DOF data (flight conditions) that `fly` needs."""
        return bool(self.flight_conditions)

    def require_flight(self) -> None:
        if not self.can_fly:
            raise UserError("a firmware aircraft (no [[flight_condition]]) serves alpha69 fit "
                            "and run --input only; flying it needs the full 6-DOF data "
                            "(docs/aircraft.md)", file=self.path)

    def fc(self, n: int) -> FlightCondition:
        try:
            return self.flight_conditions[n]
        except KeyError:
            raise UserError(f"no flight condition {n} (have "
                            f"{sorted(self.flight_conditions)})", file=self.path) from None


def _finite_number(v) -> bool:
    """An int or float a double holds, not inf or nan (TOML allows all three, and 10**400)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


class _Reader:
    """Typed access to a TOML table with errors naming the file and the dotted key."""

    def __init__(self, path: str, table: dict, where: str = ""):
        self.path, self.t, self.where = path, table, where

    def _err(self, key: str, msg: str) -> UserError:
        return UserError(f"key '{self.where}{key}': {msg}", file=self.path)

    def num(self, key: str, default: float | None = None) -> float:
        if key not in self.t:
            if default is not None:
                return float(default)
            raise self._err(key, "missing")
        v = self.t[key]
        if not _finite_number(v):
            raise self._err(key, f"expected a finite number, got {clip(repr(v))}")
        return float(v)

    def nums(self, key: str, n: int | None = None) -> tuple[float, ...]:
        v = self.t.get(key)
        if not isinstance(v, list) or not v or not all(_finite_number(x) for x in v):
            raise self._err(key, "expected a non-empty list of finite numbers")
        if n is not None and len(v) != n:
            raise self._err(key, f"expected {n} numbers, got {len(v)}")
        return tuple(float(x) for x in v)

    def sub(self, key: str, allowed=None) -> "_Reader":
        v = self.t.get(key)
        if not isinstance(v, dict):
            raise self._err(key, "missing table")
        r = _Reader(self.path, v, f"{self.where}{key}.")
        if allowed is not None:
            r.only(allowed)
        return r

    def only(self, allowed) -> None:
        """Unknown keys are errors (a misspelt key must not silently fall back to a default)."""
        for key, v in self.t.items():
            if key not in allowed:
                near = difflib.get_close_matches(str(key), sorted(allowed), n=1)
                hint = (f" (did you mean '{near[0]}'?)" if near
                        else f" (known: {', '.join(sorted(allowed))})")
                table = isinstance(v, dict) or (isinstance(v, list) and v
                                                and all(isinstance(x, dict) for x in v))
                raise self._err(str(key), ("unknown table" if table else "unknown key") + hint)


def _increasing(r: _Reader, key: str, xs) -> None:
    if any(b <= a for a, b in zip(xs, xs[1:])):
        raise r._err(key, "must be strictly increasing")


def _cz_spec(r: _Reader) -> CzSpec:
    model = r.t.get("model")
    mach = r.nums("mach")
    _increasing(r, "mach", mach)
    if model == "reconstructed":
        spec = CzSpec(model, mach, cz0=r.nums("cz0", len(mach)),
                      cz_alpha=r.nums("cz_alpha", len(mach)),
                      alpha_stall=r.num("alpha_stall_deg") * _DEG,
                      alpha_stall_neg=r.num("alpha_stall_neg_deg") * _DEG)
        check_cz(spec, r._err)
        return spec
    if model == "table":
        alpha = r.nums("alpha_deg")
        _increasing(r, "alpha_deg", alpha)
        rows = r.t.get("cz")
        if not isinstance(rows, list) or len(rows) != len(mach):
            raise r._err("cz", f"expected {len(mach)} rows (one per Mach)")
        table = []
        for i, row in enumerate(rows):
            if not isinstance(row, list) or len(row) != len(alpha) or not all(
                    _finite_number(x) for x in row):
                raise r._err(f"cz[{i}]", f"expected {len(alpha)} numbers (one per alpha)")
            table.append(tuple(float(x) for x in row))
        spec = CzSpec(model, mach, alpha=tuple(a * _DEG for a in alpha), cz=tuple(table))
        check_cz(spec, r._err)
        return spec
    raise r._err("model", f"expected \"reconstructed\" or \"table\", got {model!r}")


# the keys each table may hold (docs/aircraft.md, "Aircraft file format")
KEYS = {
    "": {"format", "name", "constants", "cz", "flap", "drag", "thrust", "limits",
         "flight_condition"},
    "constants": {"S_ft2", "b_ft", "c_ft", "W_lb", "mass_slug", "Ix_slugft2", "Iy_slugft2",
                  "Iz_slugft2", "Ixz_slugft2", "cg_percent_mac"},
    "cz": {"model", "mach", "cz0", "cz_alpha", "alpha_stall_deg", "alpha_stall_neg_deg",
           "alpha_deg", "cz"},
    "elevator": {"mach", "C_z_de"},
    "flap": {"df_ref_deg", "dcz0", "dcz_alpha", "dcd0"},
    "drag": {"mach", "cd0", "k", "cd_beta2"},
    "thrust": {"tmax_sl_lb", "density_exponent", "mach_gain", "line_angle_deg", "offset_z_ft"},
    "limits": {"de_deg", "da_deg", "dr_deg", "df_deg", "throttle"},
    "flight_condition": {"id", "h_ft", "mach", "rho_slugft3", "va_fps", "q_psf", "alpha0_deg",
                         "u0_fps", "w0_fps", "de0_deg", "df_deg", "C_m_0",
                         "C_m_alpha_printed", *DERIVATIVES},
}
# a firmware aircraft: what the alpha program uses, nothing of the 6-DOF
FIRMWARE_KEYS = {
    "": {"format", "name", "constants", "cz", "elevator", "flap", "thrust", "limits"},
    "constants": {"S_ft2", "W_lb"},
    "thrust": {"tmax_sl_lb", "density_exponent", "mach_gain", "line_angle_deg"},
    "limits": {"df_deg"},
}


def _elevator_sign(r: _Reader, key: str, values) -> None:
    # elevator positive trailing edge down (docs/aircraft.md): it adds lift, C_z more negative
    if any(v >= 0 for v in values):
        raise r._err(key, "C_z_de must be negative: a trailing-edge-down elevator (positive "
                          "de) adds lift, and lift is negative C_z (docs/aircraft.md, sign "
                          "conventions)")


def _flight_condition(r: _Reader) -> FlightCondition:
    r.only(KEYS["flight_condition"])
    n = r.num("id")
    if n != int(n):
        raise r._err("id", "expected an integer")
    d = {k: r.num(k) for k in DERIVATIVES}
    _elevator_sign(r, "C_z_de", [d["C_z_de"]])
    check_elevator([d["C_z_de"]], r._err)
    fc = FlightCondition(
        id=int(n), h=r.num("h_ft"), mach=r.num("mach"), rho=r.num("rho_slugft3"),
        va=r.num("va_fps"), q=r.num("q_psf"), alpha0=r.num("alpha0_deg") * _DEG,
        u0=r.num("u0_fps"), w0=r.num("w0_fps"), de0=r.num("de0_deg") * _DEG,
        df=r.num("df_deg", 0.0) * _DEG, cm0=r.num("C_m_0"), d=d)
    check_flight_condition(fc, r._err)
    return fc


def load_aircraft(path: str | Path | None = None) -> Aircraft:
    """Read an aircraft file (default: the packaged Appendix aircraft)."""
    p = Path(path) if path is not None else DEFAULT_PATH
    ps = str(p)
    top = read_toml(p, "aircraft file")     # missing, a folder, not UTF-8, not TOML: one line
    r = _Reader(ps, top)
    if top.get("format") != 1:
        raise r._err("format", "expected format = 1")
    r.only(KEYS[""] | FIRMWARE_KEYS[""])    # a misspelt table named before the kind is chosen
    if "flight_condition" not in top:
        return _firmware_aircraft(r, p)
    r.only(KEYS[""])
    k = r.sub("constants", KEYS["constants"])
    fl, dr = r.sub("flap", KEYS["flap"]), r.sub("drag", KEYS["drag"])
    th, lim = r.sub("thrust", KEYS["thrust"]), r.sub("limits", KEYS["limits"])
    dmach = dr.nums("mach")
    _increasing(dr, "mach", dmach)
    limits = {}
    for key in ("de_deg", "da_deg", "dr_deg", "df_deg", "throttle"):
        lo, hi = lim.nums(key, 2)
        if lo >= hi:
            raise lim._err(key, "expected [low, high] with low < high")
        check_limits({key: (lo, hi)}, lim._err)
        scale = 1.0 if key == "throttle" else _DEG
        limits[key.removesuffix("_deg")] = (lo * scale, hi * scale)
    fcs_raw = top.get("flight_condition")
    if not isinstance(fcs_raw, list) or not fcs_raw:
        raise r._err("flight_condition", "expected at least one [[flight_condition]]")
    fcs: dict[int, FlightCondition] = {}
    for i, t in enumerate(fcs_raw):
        fc = _flight_condition(_Reader(ps, t, f"flight_condition[{i}]."))
        if fc.id in fcs:
            raise r._err(f"flight_condition[{i}].id", f"duplicate id {fc.id}")
        fcs[fc.id] = fc
    ac = Aircraft(
        name=str(top.get("name", p.stem)), path=ps,
        S=k.num("S_ft2"), b=k.num("b_ft"), c=k.num("c_ft"), W=k.num("W_lb"),
        mass=k.num("mass_slug"), Ix=k.num("Ix_slugft2"), Iy=k.num("Iy_slugft2"),
        Iz=k.num("Iz_slugft2"), Ixz=k.num("Ixz_slugft2"),
        cz=_cz_spec(r.sub("cz", KEYS["cz"])),
        flap={"df_ref": fl.num("df_ref_deg") * _DEG, "dcz0": fl.num("dcz0"),
              "dcz_alpha": fl.num("dcz_alpha"), "dcd0": fl.num("dcd0", 0.0)},
        drag={"mach": dmach, "cd0": dr.nums("cd0", len(dmach)), "k": dr.nums("k", len(dmach)),
              "cd_beta2": dr.num("cd_beta2", 0.0)},
        thrust={"tmax_sl": th.num("tmax_sl_lb"), "density_exponent": th.num("density_exponent"),
                "mach_gain": th.num("mach_gain"), "line_angle": th.num("line_angle_deg") * _DEG,
                "offset_z": th.num("offset_z_ft")},
        limits=limits, flight_conditions=fcs)
    if ac.mass <= 0 or min(ac.Ix, ac.Iy, ac.Iz) <= 0 or ac.S <= 0:
        raise r._err("constants", "mass, inertias and S must be positive")
    check_constants(ac.mass, ac.W, k._err)
    check_flap(ac.flap, limits["df"][1], ac.cz, fl._err)
    check_drag(ac.drag, dr._err)
    check_thrust(ac.thrust, [f.mach for f in fcs.values()], th._err)
    return ac


def _firmware_aircraft(r: _Reader, p: Path) -> Aircraft:
    """A file without flight conditions: the alpha program's subset (docs/aircraft.md)."""
    r.only(FIRMWARE_KEYS[""])
    ps = str(p)
    k = r.sub("constants", FIRMWARE_KEYS["constants"])
    S, W = k.num("S_ft2"), k.num("W_lb")
    if S <= 0 or W <= 0:
        raise r._err("constants", "S_ft2 and W_lb must be positive")
    if "elevator" not in r.t:
        raise r._err("elevator", "missing table: the elevator term C_z_de (per rad), a number "
                                 "or one per [elevator] mach")
    el = r.sub("elevator", KEYS["elevator"])
    if isinstance(el.t.get("C_z_de"), list):
        mach = el.nums("mach")
        _increasing(el, "mach", mach)
        czde = el.nums("C_z_de", len(mach))
    else:
        mach, czde = (1.0,), (el.num("C_z_de"),)
    _elevator_sign(el, "C_z_de", czde)
    check_elevator(czde, el._err)
    flap = {"df_ref": math.radians(30.0), "dcz0": 0.0, "dcz_alpha": 0.0, "dcd0": 0.0}
    if "flap" in r.t:
        fl = r.sub("flap", KEYS["flap"])
        flap = {"df_ref": fl.num("df_ref_deg") * _DEG, "dcz0": fl.num("dcz0"),
                "dcz_alpha": fl.num("dcz_alpha"), "dcd0": fl.num("dcd0", 0.0)}
        if flap["df_ref"] <= 0:
            raise fl._err("df_ref_deg", "must be positive")
    thrust = {"tmax_sl": 0.0, "density_exponent": 0.0, "mach_gain": 0.0, "line_angle": 0.0,
              "offset_z": 0.0}
    if "thrust" in r.t:
        th = r.sub("thrust", FIRMWARE_KEYS["thrust"])
        thrust.update(tmax_sl=th.num("tmax_sl_lb"),
                      density_exponent=th.num("density_exponent", 0.0),
                      mach_gain=th.num("mach_gain", 0.0),
                      line_angle=th.num("line_angle_deg") * _DEG)
        check_thrust(thrust, (), th._err)
    limits = {}
    if "limits" in r.t:
        lim = r.sub("limits", FIRMWARE_KEYS["limits"])
        lo, hi = lim.nums("df_deg", 2)
        if lo >= hi:
            raise lim._err("df_deg", "expected [low, high] with low < high")
        check_limits({"df_deg": (lo, hi)}, lim._err)
        limits["df"] = (lo * _DEG, hi * _DEG)
    cz = _cz_spec(r.sub("cz", KEYS["cz"]))
    if "flap" in r.t:
        check_flap(flap, limits.get("df", (0.0, flap["df_ref"]))[1], cz, fl._err)
    nan = float("nan")
    return Aircraft(
        name=str(r.t.get("name", p.stem)), path=ps, S=S, b=nan, c=nan, W=W, mass=W / 32.174,
        Ix=nan, Iy=nan, Iz=nan, Ixz=nan, cz=cz, flap=flap,
        drag={"mach": (1.0,), "cd0": (0.0,), "k": (0.0,), "cd_beta2": 0.0}, thrust=thrust,
        limits=limits, flight_conditions={}, elevator=(tuple(mach), tuple(czde)))


_default: Aircraft | None = None


def default_aircraft() -> Aircraft:
    """The packaged Appendix aircraft, loaded once."""
    global _default
    if _default is None:
        _default = load_aircraft()
    return _default
