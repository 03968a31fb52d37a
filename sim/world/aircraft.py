"""The simulated aircraft's data (report Appendix, Table IV), loaded from one TOML file.

``load_aircraft()`` reads the packaged ``sim/world/data/appendix_aircraft.toml`` (Table IV's six flight
conditions and constants, plus the reconstructed C_z(alpha, Mach), drag, thrust and flap data the
report does not print); ``load_aircraft(path)`` reads a user's aircraft in the same format
(docs/aircraft.md, "Aircraft file format"). Angles are degrees in the file, radians here.
A bad file raises :class:`alpha69.errors.UserError` naming the file and the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from alpha69.errors import UserError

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
            from alpha69.files import clip
            raise self._err(key, f"expected a finite number, got {clip(repr(v))}")
        return float(v)

    def nums(self, key: str, n: int | None = None) -> tuple[float, ...]:
        v = self.t.get(key)
        if not isinstance(v, list) or not v or not all(_finite_number(x) for x in v):
            raise self._err(key, "expected a non-empty list of finite numbers")
        if n is not None and len(v) != n:
            raise self._err(key, f"expected {n} numbers, got {len(v)}")
        return tuple(float(x) for x in v)

    def sub(self, key: str) -> "_Reader":
        v = self.t.get(key)
        if not isinstance(v, dict):
            raise self._err(key, "missing table")
        return _Reader(self.path, v, f"{self.where}{key}.")


def _increasing(r: _Reader, key: str, xs) -> None:
    if any(b <= a for a, b in zip(xs, xs[1:])):
        raise r._err(key, "must be strictly increasing")


def _cz_spec(r: _Reader) -> CzSpec:
    model = r.t.get("model")
    mach = r.nums("mach")
    _increasing(r, "mach", mach)
    if model == "reconstructed":
        return CzSpec(model, mach, cz0=r.nums("cz0", len(mach)),
                      cz_alpha=r.nums("cz_alpha", len(mach)),
                      alpha_stall=r.num("alpha_stall_deg") * _DEG,
                      alpha_stall_neg=r.num("alpha_stall_neg_deg") * _DEG)
    if model == "table":
        alpha = r.nums("alpha_deg")
        _increasing(r, "alpha_deg", alpha)
        rows = r.t.get("cz")
        if not isinstance(rows, list) or len(rows) != len(mach):
            raise r._err("cz", f"expected {len(mach)} rows (one per Mach)")
        table = []
        for i, row in enumerate(rows):
            if not isinstance(row, list) or len(row) != len(alpha) or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in row):
                raise r._err(f"cz[{i}]", f"expected {len(alpha)} numbers (one per alpha)")
            table.append(tuple(float(x) for x in row))
        return CzSpec(model, mach, alpha=tuple(a * _DEG for a in alpha), cz=tuple(table))
    raise r._err("model", f"expected \"reconstructed\" or \"table\", got {model!r}")


def _flight_condition(r: _Reader) -> FlightCondition:
    n = r.num("id")
    if n != int(n):
        raise r._err("id", "expected an integer")
    d = {k: r.num(k) for k in DERIVATIVES}
    return FlightCondition(
        id=int(n), h=r.num("h_ft"), mach=r.num("mach"), rho=r.num("rho_slugft3"),
        va=r.num("va_fps"), q=r.num("q_psf"), alpha0=r.num("alpha0_deg") * _DEG,
        u0=r.num("u0_fps"), w0=r.num("w0_fps"), de0=r.num("de0_deg") * _DEG,
        df=r.num("df_deg", 0.0) * _DEG, cm0=r.num("C_m_0"), d=d)


def load_aircraft(path: str | Path | None = None) -> Aircraft:
    """Read an aircraft file (default: the packaged Appendix aircraft)."""
    p = Path(path) if path is not None else DEFAULT_PATH
    ps = str(p)
    from alpha69.files import read_toml
    top = read_toml(p, "aircraft file")     # missing, a folder, not UTF-8, not TOML: one line
    r = _Reader(ps, top)
    if top.get("format") != 1:
        raise r._err("format", "expected format = 1")
    k = r.sub("constants")
    fl, dr, th, lim = r.sub("flap"), r.sub("drag"), r.sub("thrust"), r.sub("limits")
    dmach = dr.nums("mach")
    _increasing(dr, "mach", dmach)
    limits = {}
    for key in ("de_deg", "da_deg", "dr_deg", "df_deg", "throttle"):
        lo, hi = lim.nums(key, 2)
        if lo >= hi:
            raise lim._err(key, "expected [low, high] with low < high")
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
        cz=_cz_spec(r.sub("cz")),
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
    return ac


_default: Aircraft | None = None


def default_aircraft() -> Aircraft:
    """The packaged Appendix aircraft, loaded once."""
    global _default
    if _default is None:
        _default = load_aircraft()
    return _default
