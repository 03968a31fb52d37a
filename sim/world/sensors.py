"""Sensor models: truth channels of a flight in, A/D samples of the on-board sensors out.

Models the sensors of the report's Section IV (sensor analysis): the three body-axis
accelerometers (IV.4.5: scale error, bias, misalignment of the sensitive axis, mounting away from
the c.g.), the vertical gyro (IV.4.1: theta, phi), the air data system (IV.4.3: true airspeed,
altitude rate, Mach, density, dynamic pressure, with the plumbing lag of eq. (58),
``V_m = V_a / (T(rho) s + 1)``, whose time constant is "principally a function of density"),
the control-position transducers (elevator, flap, throttle: IV.4.6-4.7), the side-slip vane
(IV.4.4) and the rate gyros. Each channel's error model, in this order:

1. (accelerometers only) the specific force at the sensor's mounting point, not at the c.g.:
   ``f = f_cg + w_dot x r + w x (w x r)`` with ``w = (p, q, r)``, and the projection on a sensitive
   axis tilted by two small misalignment angles;
2. first-order lag (time constant ``lag_s``; the air-data channels use ``T(rho)`` instead);
3. sampling at the A/D rate (the whole-number computer's 20 ms cycle, Section V.4.3.2, by default);
4. scale error ``(1 + scale_error)``, bias, seeded Gaussian noise;
5. quantization to a two's complement A/D word of ``bits`` bits over +-``full_scale``
   (16-bit words by default, the whole-number computer's word, Table II); the word's value in
   channel units (the LSB) is :func:`quantization_scale`, which the firmware side reads.

Everything is configured from a TOML file (``sim/world/data/sensors_default.toml``: perfect sensors
except quantization; ``sim/world/data/sensors_1pct.toml``: the report's 1-percent errors, IV.3.2); see
``docs/sensors.md`` for every key. Values in the file are in the CSV units of ``channels.py``
(g, deg, fps, ...), because those are the units people read; conversion happens here.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from alpha69.errors import UserError, describe_number
from alpha69.readers import read_toml
from alpha69.sim.world.channels import CHANNELS, FlightRecord

__all__ = [
    "SensorSpec", "SensorConfig", "DATA_DIR", "DEFAULT_CONFIG", "ONE_PERCENT_CONFIG",
    "SENSOR_CHANNELS", "ACCELEROMETERS", "AIR_DATA", "load_sensor_config", "measure",
    "quantization_scale", "to_words", "air_data_time_constant", "first_order_lag", "quantize",
    "perfect_config",
]

DATA_DIR = Path(__file__).resolve().parent / "data"
DEFAULT_CONFIG = DATA_DIR / "sensors_default.toml"
ONE_PERCENT_CONFIG = DATA_DIR / "sensors_1pct.toml"

# The sensor channels, in CHANNELS order (t is the sample clock, not a sensor).
SENSOR_CHANNELS = tuple(n for n, c in CHANNELS.items() if c.kind == "sensor" and n != "t")
ACCELEROMETERS = ("ax", "ay", "az")
AIR_DATA = ("vt", "hdot", "mach", "rho", "qbar")
RHO_SL = 0.002378  # slug/ft^3, sea-level standard density (Table IV)

_SPEC_KEYS = {"scale_error", "bias", "noise", "lag_s", "full_scale", "bits", "quantize",
              "misalignment_deg", "position_ft", "enabled"}
_TOP_KEYS = {"adc", "air_data", "defaults", "channels"}


@dataclass(frozen=True)
class SensorSpec:
    """Error model of one channel. Units: the channel's CSV unit (g, deg, fps, ...)."""
    scale_error: float = 0.0          # fraction: 0.01 = reads 1 % high
    bias: float = 0.0                 # CSV units
    noise: float = 0.0                # RMS, CSV units, white at the A/D sample rate
    lag_s: float = 0.0                # first-order lag time constant (not air data: see T(rho))
    full_scale: float = 1.0           # A/D range is +-full_scale (CSV units)
    bits: int = 16                    # A/D word length, two's complement
    quantize: bool = True
    misalignment_deg: tuple[float, float] = (0.0, 0.0)   # accelerometers: tilt toward the two
    #                                   other body axes, in x, y, z order (ax: toward y, z)
    position_ft: tuple[float, float, float] = (0.0, 0.0, 0.0)  # accelerometers: from the c.g.
    enabled: bool = True              # False: the channel is not measured (dropped)

    @property
    def lsb(self) -> float:
        """One A/D count in CSV units."""
        return self.full_scale / 2 ** (self.bits - 1)


@dataclass(frozen=True)
class SensorConfig:
    sample_rate_hz: float | None = 50.0     # None: sample at the simulation step
    air_data_lag_sl_s: float = 0.0          # T(rho) at sea-level density, eq. (58)
    air_data_lag_exponent: float = 1.0      # T(rho) = T_sl * (rho_sl / rho) ** exponent
    air_data_lagged: tuple[str, ...] = ("vt", "hdot", "mach", "qbar")
    specs: dict[str, SensorSpec] = field(default_factory=dict)
    source: str = "<built-in>"

    def spec(self, name: str) -> SensorSpec:
        return self.specs.get(name, SensorSpec())


# Built-in full scales (CSV units): the A/D range of each channel. +8 g / -5 g design range
# (Section I) plus margin for az; airspeed to Mach 2.5 at altitude (Table IV, FC-11: 2429 fps).
_FULL_SCALE = {
    "ax": 4.0, "ay": 4.0, "az": 16.0, "theta": 180.0, "phi": 180.0, "vt": 4096.0,
    "hdot": 2048.0, "mach": 4.0, "rho": 0.004, "qbar": 4096.0, "de": 32.0, "df": 64.0,
    "throttle": 2.0, "beta_vane": 32.0, "p": 512.0, "q": 256.0, "r": 256.0,
}


def perfect_config(quantize: bool = False, sample_rate_hz: float | None = None) -> SensorConfig:
    """Error-free sensors (optionally quantized), sampled at the simulation step by default."""
    return SensorConfig(sample_rate_hz=sample_rate_hz,
                        specs={n: SensorSpec(full_scale=_FULL_SCALE[n], quantize=quantize)
                               for n in SENSOR_CHANNELS},
                        source="<perfect>")


# --- configuration file ---------------------------------------------------------------------

def _num(value, file: str, key: str, *, positive=False, nonneg=False, integer=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"key '{key}': expected a number, got {value!r}", file=file)
    if integer and not isinstance(value, int):
        raise UserError(f"key '{key}': expected a whole number, got {value!r}", file=file)
    try:
        finite = math.isfinite(value) and abs(value) < 1e300
    except OverflowError:                         # an integer too large for a double
        finite = False
    if not finite:
        raise UserError(f"key '{key}': expected a finite number of sensible size, got "
                        f"{describe_number(value)}", file=file)
    if positive and value <= 0:
        raise UserError(f"key '{key}': must be > 0, got {describe_number(value)}", file=file)
    if nonneg and value < 0:
        raise UserError(f"key '{key}': must be >= 0, got {describe_number(value)}", file=file)
    return value


def _vec(value, n: int, file: str, key: str) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise UserError(f"key '{key}': expected a list of {n} numbers, got {value!r}", file=file)
    return tuple(float(_num(v, file, key)) for v in value)


def _parse_spec(table: dict, base: SensorSpec, file: str, prefix: str) -> SensorSpec:
    if not isinstance(table, dict):
        raise UserError(f"key '{prefix}': expected a table", file=file)
    kw = {}
    for key, value in table.items():
        k = f"{prefix}.{key}"
        if key not in _SPEC_KEYS:
            raise UserError(f"unknown key '{k}' (known: {', '.join(sorted(_SPEC_KEYS))})",
                            file=file)
        if key in ("quantize", "enabled"):
            if not isinstance(value, bool):
                raise UserError(f"key '{k}': expected true or false, got {value!r}", file=file)
            kw[key] = value
        elif key == "misalignment_deg":
            kw[key] = _vec(value, 2, file, k)
        elif key == "position_ft":
            kw[key] = _vec(value, 3, file, k)
        elif key == "bits":
            bits = _num(value, file, k, integer=True)
            if not 2 <= bits <= 32:
                raise UserError(f"key '{k}': must be 2..32, got {bits}", file=file)
            kw[key] = bits
        elif key == "full_scale":
            kw[key] = float(_num(value, file, k, positive=True))
        elif key in ("noise", "lag_s"):
            kw[key] = float(_num(value, file, k, nonneg=True))
        else:
            kw[key] = float(_num(value, file, k))
            if key == "scale_error" and kw[key] <= -1:
                raise UserError(f"key '{k}': must be > -1, got {value!r}", file=file)
    return replace(base, **kw)


def load_sensor_config(path: str | Path | None = None) -> SensorConfig:
    """Read a sensor error file (TOML). ``None`` = ``sim/world/data/sensors_default.toml``.

    Raises :class:`UserError` naming the file and the offending key.
    """
    path = Path(path) if path is not None else DEFAULT_CONFIG
    file = str(path)
    doc = read_toml(path, "sensor configuration")    # every unreadable file: one line
    for key in doc:
        if key not in _TOP_KEYS:
            raise UserError(f"unknown key '{key}' (known: {', '.join(sorted(_TOP_KEYS))})",
                            file=file)
    cfg = {}
    adc = doc.get("adc", {})
    if not isinstance(adc, dict):
        raise UserError("key 'adc': expected a table", file=file)
    for key, value in adc.items():
        if key != "sample_rate_hz":
            raise UserError(f"unknown key 'adc.{key}' (known: sample_rate_hz)", file=file)
        cfg["sample_rate_hz"] = (None if value == 0 else
                                 float(_num(value, file, "adc.sample_rate_hz", nonneg=True)))
    air = doc.get("air_data", {})
    if not isinstance(air, dict):
        raise UserError("key 'air_data': expected a table", file=file)
    for key, value in air.items():
        k = f"air_data.{key}"
        if key == "lag_sea_level_s":
            cfg["air_data_lag_sl_s"] = float(_num(value, file, k, nonneg=True))
        elif key == "lag_density_exponent":
            cfg["air_data_lag_exponent"] = float(_num(value, file, k))
        elif key == "lagged":
            if not isinstance(value, list) or any(v not in AIR_DATA for v in value):
                raise UserError(f"key '{k}': expected a list of air-data channels "
                                f"({', '.join(AIR_DATA)}), got {value!r}", file=file)
            cfg["air_data_lagged"] = tuple(value)
        else:
            raise UserError(f"unknown key '{k}' (known: lag_sea_level_s, "
                            "lag_density_exponent, lagged)", file=file)
    defaults = _parse_spec(doc.get("defaults", {}), SensorSpec(), file, "defaults")
    chans = doc.get("channels", {})
    if not isinstance(chans, dict):
        raise UserError("key 'channels': expected a table", file=file)
    for name in chans:
        if name not in SENSOR_CHANNELS:
            raise UserError(f"unknown sensor channel 'channels.{name}' "
                            f"(known: {', '.join(SENSOR_CHANNELS)})", file=file)
        for key in ("misalignment_deg", "position_ft"):
            if key in chans[name] and name not in ACCELEROMETERS:
                raise UserError(f"key 'channels.{name}.{key}': only accelerometers "
                                "(ax, ay, az) have it", file=file)
    specs = {}
    for name in SENSOR_CHANNELS:
        base = replace(defaults, full_scale=_FULL_SCALE[name])
        if "full_scale" in doc.get("defaults", {}):
            base = replace(base, full_scale=defaults.full_scale)
        specs[name] = _parse_spec(chans.get(name, {}), base, file, f"channels.{name}")
    return SensorConfig(specs=specs, source=file, **cfg)


# --- the error models -----------------------------------------------------------------------

def air_data_time_constant(rho, config: SensorConfig):
    """T(rho) of eq. (58): plumbing lag grows as the air thins (T = T_sl (rho_sl/rho)^n)."""
    rho = np.maximum(np.asarray(rho, dtype=float), 1e-6)
    return config.air_data_lag_sl_s * (RHO_SL / rho) ** config.air_data_lag_exponent


def first_order_lag(x, t, tau):
    """y' = (x - y)/tau, starting in steady state; ``tau`` scalar or per-sample (>= 0).

    Exact for input and tau held over each step (so it is stable at any tau/dt).
    """
    x = np.asarray(x, dtype=float)
    tau = np.broadcast_to(np.asarray(tau, dtype=float), x.shape)
    if not np.any(tau > 0):
        return x.copy()
    dt = np.diff(np.asarray(t, dtype=float))
    with np.errstate(divide="ignore", over="ignore"):
        a = np.where(tau[:-1] > 0, np.exp(-dt / np.where(tau[:-1] > 0, tau[:-1], 1.0)), 0.0)
    y = np.empty_like(x)
    y[0] = x[0]
    for k in range(len(x) - 1):   # sequential by nature; a few thousand steps
        y[k + 1] = a[k] * y[k] + (1.0 - a[k]) * x[k + 1]
    return y


def quantize(x, spec: SensorSpec):
    """Round to the nearest A/D count and saturate at the word's range; returns (value, word)."""
    lsb = spec.lsb
    top = 2 ** (spec.bits - 1)
    words = np.clip(np.rint(np.asarray(x, dtype=float) / lsb), -top, top - 1).astype(np.int64)
    return words * lsb, words


def quantization_scale(config: SensorConfig, name: str) -> float:
    """Value of one A/D count of channel ``name`` in Python units (ft/s^2, rad, ...)."""
    return config.spec(name).lsb / CHANNELS[name].csv_scale


def to_words(record: FlightRecord, config: SensorConfig) -> dict[str, np.ndarray]:
    """The A/D words (int) of every measured channel of ``record``: what the computers read."""
    out = {}
    for name in SENSOR_CHANNELS:
        if name in record:
            spec = config.spec(name)
            _, out[name] = quantize(record[name] * CHANNELS[name].csv_scale, spec)
    return out


def _accel_at_sensor(data: dict[str, np.ndarray], config: SensorConfig) -> dict[str, np.ndarray]:
    """Specific force sensed by each accelerometer: lever arm from the c.g., then misalignment."""
    t = data["t"]
    f_cg = np.stack([data.get(n, np.zeros_like(t)) for n in ACCELEROMETERS])   # ft/s^2
    w = np.stack([data.get(n, np.zeros_like(t)) for n in ("p", "q", "r")])
    need_w = any(any(config.spec(n).position_ft) for n in ACCELEROMETERS)
    if need_w and len(t) > 1:
        wdot = np.gradient(w, t, axis=1)
    else:
        wdot = np.zeros_like(w)
    out = {}
    for i, name in enumerate(ACCELEROMETERS):
        if name not in data:
            continue
        spec = config.spec(name)
        r = np.array(spec.position_ft, dtype=float)[:, None]
        if np.any(r):
            # rigid body: a_P = a_cg + w_dot x r + w x (w x r)
            f = f_cg + np.cross(wdot, r, axis=0) + np.cross(w, np.cross(w, r, axis=0), axis=0)
        else:
            f = f_cg
        # sensitive axis: unit vector along body axis i, tilted toward the two other axes
        u = np.zeros(3)
        u[i] = 1.0
        others = [j for j in range(3) if j != i]
        for j, ang in zip(others, spec.misalignment_deg):
            u[j] = np.tan(np.radians(ang))
        u /= np.linalg.norm(u)
        out[name] = u @ f
    return out


def _rng(seed: int, name: str) -> np.random.Generator:
    # one stream per channel, so enabling noise on one channel leaves the others' noise unchanged
    return np.random.default_rng([int(seed) & 0xFFFFFFFF, zlib.crc32(name.encode())])


def measure(record: FlightRecord, config: SensorConfig | None = None, seed: int = 0
            ) -> FlightRecord:
    """Measured sensor channels (at the A/D sample times) + the truth channels passed through.

    Sensor channels keep their names (``az`` is now what the accelerometer's A/D word says);
    truth channels (``alpha``, ``mass``, ...) are sampled at the same instants, unchanged.
    ``meta["sensors"]`` records the configuration file, seed, sample rate and each channel's LSB.
    """
    if config is None:
        config = load_sensor_config()
    data = {k: np.asarray(v, dtype=float) for k, v in record.data.items()}
    t = data["t"]
    sensed = dict(data)
    if "beta_vane" not in data and "beta" in data:
        data["beta_vane"] = data["beta"]       # the vane senses the air-mass side-slip
        sensed["beta_vane"] = data["beta"]
    sensed.update(_accel_at_sensor(data, config))
    # continuous-time dynamics at the simulation step, before sampling
    for name in SENSOR_CHANNELS:
        if name not in sensed:
            continue
        if name in config.air_data_lagged and "rho" in data:
            tau = air_data_time_constant(data["rho"], config)
        else:
            tau = config.spec(name).lag_s
        sensed[name] = first_order_lag(sensed[name], t, tau)
    # A/D sampling instants
    if config.sample_rate_hz and len(t) > 1:
        period = 1.0 / config.sample_rate_hz
        ticks = t[0] + period * np.arange(int(np.floor((t[-1] - t[0]) / period + 1e-9)) + 1)
        idx = np.unique(np.clip(np.searchsorted(t, ticks - 1e-9), 0, len(t) - 1))
    else:
        idx = np.arange(len(t))
    out = {"t": t[idx]}
    lsbs = {}
    for name, ch in CHANNELS.items():
        if name == "t" or name not in data:
            continue
        if ch.kind != "sensor":
            out[name] = data[name][idx]
            continue
        spec = config.spec(name)
        if not spec.enabled:
            continue
        v = sensed[name][idx] * ch.csv_scale          # to CSV units, where the spec lives
        v = v * (1.0 + spec.scale_error) + spec.bias
        if spec.noise > 0:
            v = v + spec.noise * _rng(seed, name).standard_normal(v.shape)
        if spec.quantize:
            v, _ = quantize(v, spec)
        out[name] = v / ch.csv_scale
        lsbs[name] = quantization_scale(config, name) if spec.quantize else 0.0
    meta = dict(record.meta)
    meta["sensors"] = {"config": config.source, "seed": int(seed),
                       "sample_rate_hz": config.sample_rate_hz or 0.0, "lsb": lsbs}
    return FlightRecord(out, meta)
