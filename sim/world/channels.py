"""Names, units and meanings of every flight quantity alpha69 passes around (one table).

The flight simulation (``sim.flight``) produces a :class:`FlightRecord` whose arrays are keyed by
these names; the sensor models turn truth channels into measured ones; the sensor-trace CSV
(``sim.trace``) uses the same names, with the unit appended, as column headers; the float methods
and the computers' runs read them. Units follow the report (feet, slugs, pounds, seconds), angles
in radians inside Python and in degrees in the CSV.

Sign conventions are those of the report's equations (1)-(18): body axes x forward, y right,
z down; accelerations are the specific force along each body axis, as in eq. (1)-(6), so that in
level flight Ax_cg = g sin(theta) and Az_cg = -g cos(theta). (Section IV.2 prints the static
readings with the opposite sign for both; eq. (48) is unchanged by that, see docs/aircraft.md.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

G = 32.174  # ft/s^2


@dataclass(frozen=True)
class Channel:
    name: str
    unit: str          # unit in Python (SI-like report units; radians for angles)
    csv_unit: str      # unit in the CSV column header
    description: str
    kind: str          # "sensor" (an A/D input of the computers) or "truth" (reference only)
    csv_scale: float = 1.0   # CSV value = Python value * csv_scale

    @property
    def column(self) -> str:
        return f"{self.name}_{self.csv_unit}"


_DEG = 180.0 / np.pi

CHANNELS: dict[str, Channel] = {c.name: c for c in [
    Channel("t", "s", "s", "time since start of the record", "sensor"),
    # Sensors the report's methods use (Sections III-V)
    Channel("ax", "ft/s2", "g", "longitudinal specific force at c.g., Ax_cg", "sensor", 1 / G),
    Channel("ay", "ft/s2", "g", "lateral specific force at c.g., Ay_cg", "sensor", 1 / G),
    Channel("az", "ft/s2", "g", "normal specific force at c.g., Az_cg (-1 g in level flight)",
            "sensor", 1 / G),
    Channel("theta", "rad", "deg", "pitch attitude from the vertical gyro", "sensor", _DEG),
    Channel("phi", "rad", "deg", "roll attitude from the vertical gyro", "sensor", _DEG),
    Channel("vt", "ft/s", "fps", "true airspeed V_a from the air data computer", "sensor"),
    Channel("hdot", "ft/s", "fps", "altitude rate from the air data computer", "sensor"),
    Channel("mach", "1", "1", "Mach number", "sensor"),
    Channel("rho", "slug/ft3", "slugft3", "air density", "sensor"),
    Channel("qbar", "lb/ft2", "psf", "dynamic pressure", "sensor"),
    Channel("de", "rad", "deg", "elevator position", "sensor", _DEG),
    Channel("df", "rad", "deg", "flap position", "sensor", _DEG),
    Channel("throttle", "1", "1", "throttle position, 0..1", "sensor"),
    Channel("beta_vane", "rad", "deg", "side-slip vane (only where a method needs it)", "sensor",
            _DEG),
    Channel("p", "rad/s", "dps", "roll rate", "sensor", _DEG),
    Channel("q", "rad/s", "dps", "pitch rate", "sensor", _DEG),
    Channel("r", "rad/s", "dps", "yaw rate", "sensor", _DEG),
    # Truth, for comparison only
    Channel("alpha", "rad", "deg", "true (air-mass) angle of attack, eq. (14)", "truth", _DEG),
    Channel("beta", "rad", "deg", "true side-slip, eq. (15)", "truth", _DEG),
    Channel("alpha_i", "rad", "deg", "inertial angle of attack, eq. (19)", "truth", _DEG),
    Channel("beta_i", "rad", "deg", "inertial side-slip, eq. (20)", "truth", _DEG),
    Channel("vt_dot", "ft/s2", "fps2", "true rate of change of V_a", "truth"),
    Channel("mass", "slug", "slug", "aircraft mass", "truth"),
    Channel("thrust", "lb", "lb", "engine thrust", "truth"),
    Channel("h", "ft", "ft", "altitude", "truth"),
    Channel("ug", "ft/s", "fps", "gust velocity, body x", "truth"),
    Channel("vg", "ft/s", "fps", "gust velocity, body y", "truth"),
    Channel("wg", "ft/s", "fps", "gust velocity, body z", "truth"),
]}


@dataclass
class FlightRecord:
    """Time histories keyed by channel name (numpy arrays of equal length), plus metadata."""
    data: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __contains__(self, name: str) -> bool:
        return name in self.data

    def __len__(self) -> int:
        return len(self.data["t"])
