"""Aerodynamic and propulsive forces and moments of the simulated aircraft (eq. 2-9, Appendix).

One function per force the report names:

- ``cz(alpha, mach, de, df)``: the Z-force coefficient of eq. (6)/(36), Method III's
  ``Z(alpha) + Z_de de`` divided by q S / m. The 6-DOF model (sim.sixdof) uses exactly this
  function for its body-z aerodynamic force, so that in still air

      Az_cg = (qbar * S * cz(alpha, mach, de, df) + z_thrust(throttle, mach, rho)) / m

  holds to rounding on the simulated truth (Az = body-z specific force, eq. 5).
  ``dcz_dalpha`` is its derivative (for Newton iterations and Table I's sensitivities).
- ``z_thrust(throttle, mach, rho)``: Z_dT dT, the small thrust component along body z (lb).
- ``cx``: body-x aerodynamic force (drag polar, assumed: the report prints none).
- pitching, rolling, yawing moments and side force from the Table IV derivatives of the flight
  condition being flown (eq. 4, 7-9), C_m with our reconstructed C_m_0.

C_z(alpha, Mach) and the elevator and flap terms are functions of Mach (a sensor input of
Method III), smooth monotone cubic curves through Table IV's Mach numbers (``MachCurve``). The moment and
side-force derivatives are those of one flight condition (Table IV is a set of per-condition
models); docs/aircraft.md explains both choices and the reconstruction.
"""

from __future__ import annotations

import bisect
import math

from alpha69.sim.world.aircraft import Aircraft, FlightCondition, default_aircraft
from alpha69.sim.world.atmosphere import RHO0, speed_of_sound


# attached flow: the lift slope at least half its value at zero alpha (the C_z fit's band,
# firmware.fit, and the JSBSim pilot's alpha limits, sim.world.jsbsim_envelope)
ATTACHED = 0.5


def attached_run(ok, i0: int) -> tuple[int, int]:
    """(first, last) index of the run of true entries of ``ok`` (a slope test per alpha) that
    reaches out from ``i0`` (zero alpha) on both sides; ``i0`` itself is counted in."""
    i = j = i0
    while j + 1 < len(ok) and ok[j + 1]:
        j += 1
    while i - 1 >= 0 and ok[i - 1]:
        i -= 1
    return i, j

def _interp(x: float, xs, ys) -> float:
    """Piecewise-linear interpolation, held constant outside the breakpoints (drag polar)."""
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    i = bisect.bisect_right(xs, x) - 1
    f = (x - xs[i]) / (xs[i + 1] - xs[i])
    return ys[i] + f * (ys[i + 1] - ys[i])


class MachCurve:
    """A smooth curve through (Mach, value) breakpoints: the monotone piecewise-cubic Hermite
    interpolant (Fritsch-Carlson slopes, no overshoot between the flight conditions), continued
    linearly beyond the ends. A real aircraft's coefficients are smooth in Mach; Table IV gives
    them only at the flight conditions. Scalar evaluation in pure Python (the 6-DOF calls it at
    every integration stage)."""

    def __init__(self, xs, ys):
        self.xs, self.ys = [float(x) for x in xs], [float(y) for y in ys]
        n = len(self.xs)
        if n == 1:
            self.d = [0.0]
            return
        h = [self.xs[i + 1] - self.xs[i] for i in range(n - 1)]
        dl = [(self.ys[i + 1] - self.ys[i]) / h[i] for i in range(n - 1)]
        d = [0.0] * n
        for i in range(1, n - 1):                 # weighted harmonic mean of the secants
            if dl[i - 1] * dl[i] > 0:
                w1, w2 = 2 * h[i] + h[i - 1], h[i] + 2 * h[i - 1]
                d[i] = (w1 + w2) / (w1 / dl[i - 1] + w2 / dl[i])
        d[0], d[-1] = self._end(h[0], h[1] if n > 2 else h[0], dl[0], dl[1] if n > 2 else dl[0]), \
            self._end(h[-1], h[-2] if n > 2 else h[-1], dl[-1], dl[-2] if n > 2 else dl[-1])
        self.d = d

    @staticmethod
    def _end(h0, h1, m0, m1):
        d = ((2 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
        if d * m0 <= 0:
            return 0.0
        if m0 * m1 <= 0 and abs(d) > abs(3 * m0):
            return 3 * m0
        return d

    def __call__(self, x: float) -> float:
        xs, ys, d = self.xs, self.ys, self.d
        if len(xs) == 1:
            return ys[0]
        if x <= xs[0]:
            return ys[0] + d[0] * (x - xs[0])
        if x >= xs[-1]:
            return ys[-1] + d[-1] * (x - xs[-1])
        i = min(bisect.bisect_right(xs, x) - 1, len(xs) - 2)
        h = xs[i + 1] - xs[i]
        t = (x - xs[i]) / h
        t2, t3 = t * t, t * t * t
        return ((2 * t3 - 3 * t2 + 1) * ys[i] + (t3 - 2 * t2 + t) * h * d[i]
                + (-2 * t3 + 3 * t2) * ys[i + 1] + (t3 - t2) * h * d[i + 1])


def _shaped_alpha(alpha: float, a_s: float, a_sn: float):
    """(s, ds/dalpha): the lift curve's shape. s = a_c sin(alpha/a_c) with a_c = 2 a_s/pi, so
    the slope falls smoothly as cos(alpha/a_c) from 1 at zero alpha to 0 at the stall angle a_s
    (a_sn below zero), flat beyond: a smooth stall model (Figure 30 is illegible)."""
    a_c = 2.0 * (a_s if alpha >= 0 else -a_sn) / math.pi
    x = alpha / a_c
    if abs(x) >= math.pi / 2:
        return math.copysign(a_c, alpha), 0.0
    return a_c * math.sin(x), math.cos(x)


class AeroModel:
    """Forces and moments for one aircraft; moments and side force of flight condition ``fc``."""

    def __init__(self, aircraft: Aircraft | None = None, fc: int | FlightCondition | None = None):
        ac = aircraft if aircraft is not None else default_aircraft()
        self.ac = ac
        if fc is None and ac.flight_conditions:
            fc = min(ac.flight_conditions)
        # a firmware aircraft (no flight conditions) has the Z force only: no moments
        self.fc = fc if (fc is None or isinstance(fc, FlightCondition)) else ac.fc(fc)
        spec = ac.cz
        self._spec = spec
        self._cz_mach = list(spec.mach)
        # C_z_de(M) over all flight conditions, in Mach order
        # (at each condition's simulated Mach V_a / a(h), so that trims are exact)
        fcs = sorted(ac.flight_conditions.values(), key=lambda f: f.mach)
        self._de_mach = [f.va / speed_of_sound(f.h) for f in fcs]
        self._de_cz = [f.d["C_z_de"] for f in fcs]
        if ac.elevator is not None:
            self._de_mach, self._de_cz = list(ac.elevator[0]), list(ac.elevator[1])
        if len(set(self._de_mach)) != len(self._de_mach):
            # two conditions at one Mach: average them (keeps the interpolant a function)
            acc: dict[float, list[float]] = {}
            for m, v in zip(self._de_mach, self._de_cz):
                acc.setdefault(m, []).append(v)
            self._de_mach = sorted(acc)
            self._de_cz = [sum(acc[m]) / len(acc[m]) for m in self._de_mach]
        self._de_curve = MachCurve(self._de_mach, self._de_cz)
        if spec.model == "reconstructed":
            self._breaks = (spec.alpha_stall, spec.alpha_stall_neg)
            self._cz0_curve = MachCurve(self._cz_mach, spec.cz0)
            self._cza_curve = MachCurve(self._cz_mach, spec.cz_alpha)
        else:
            self._breaks = None

    # -- Z force (Method III's relation) ------------------------------------------------------

    def _shape(self, alpha: float):
        if self._breaks is None:
            return alpha, 1.0
        return _shaped_alpha(alpha, *self._breaks)

    def cz_basic(self, alpha: float, mach: float) -> tuple[float, float]:
        """(C_z, dC_z/dalpha) at de = df = 0 (Figure 30's curve, reconstructed or tabulated)."""
        spec = self._spec
        if spec.model == "reconstructed":
            s, ds = self._shape(alpha)
            cz0 = self._cz0_curve(mach)
            cza = self._cza_curve(mach)
            return cz0 + cza * s, cza * ds
        # bilinear table, clamped
        al, ms = spec.alpha, spec.mach
        a = min(max(alpha, al[0]), al[-1])
        j = min(max(bisect.bisect_right(al, a) - 1, 0), len(al) - 2) if len(al) > 1 else 0

        def row(i):
            r = spec.cz[i]
            if len(al) == 1:
                return r[0], 0.0
            slope = (r[j + 1] - r[j]) / (al[j + 1] - al[j])
            inside = al[0] <= alpha <= al[-1]
            return r[j] + slope * (a - al[j]), (slope if inside else 0.0)

        if mach <= ms[0] or len(ms) == 1:
            return row(0)
        if mach >= ms[-1]:
            return row(len(ms) - 1)
        i = bisect.bisect_right(ms, mach) - 1
        f = (mach - ms[i]) / (ms[i + 1] - ms[i])
        (c0, d0), (c1, d1) = row(i), row(i + 1)
        return c0 + f * (c1 - c0), d0 + f * (d1 - d0)

    def cz_de(self, mach: float) -> float:
        """C_z_de (per rad) at this Mach (Table IV row "C_xβe", interpolated)."""
        return self._de_curve(mach)

    def cz_flap(self, alpha: float, df: float) -> tuple[float, float]:
        """(dC_z, d(dC_z)/dalpha) of the flaps (high-lift increment, linear in df)."""
        fl = self.ac.flap
        if df == 0.0:
            return 0.0, 0.0
        s, ds = self._shape(alpha)
        f = df / fl["df_ref"]
        return f * (fl["dcz0"] + fl["dcz_alpha"] * s), f * fl["dcz_alpha"] * ds

    def cz(self, alpha: float, mach: float, de: float, df: float = 0.0) -> float:
        """Total Z-force coefficient C_z(alpha, M) + C_z_de de + flap increment (angles in rad)."""
        c, _ = self.cz_basic(alpha, mach)
        f, _ = self.cz_flap(alpha, df)
        return c + self.cz_de(mach) * de + f

    def dcz_dalpha(self, alpha: float, mach: float, de: float = 0.0, df: float = 0.0) -> float:
        """d cz / d alpha (per rad) of :meth:`cz` (de does not enter)."""
        _, d = self.cz_basic(alpha, mach)
        _, fd = self.cz_flap(alpha, df)
        return d + fd

    # -- thrust -----------------------------------------------------------------------------

    def thrust_max(self, mach: float, rho: float) -> float:
        th = self.ac.thrust
        return (th["tmax_sl"] * (rho / RHO0) ** th["density_exponent"]
                * (1.0 + th["mach_gain"] * mach))

    def thrust(self, throttle: float, mach: float, rho: float) -> float:
        """Engine thrust (lb) along the thrust line: throttle * T_max(M, rho), no engine lag."""
        return throttle * self.thrust_max(mach, rho)

    def z_thrust(self, throttle: float, mach: float, rho: float) -> float:
        """Body-z thrust component Z_dT dT (lb): negative (upward) for a nose-up thrust line."""
        return -self.thrust(throttle, mach, rho) * math.sin(self.ac.thrust["line_angle"])

    # -- X force ----------------------------------------------------------------------------

    def cx(self, alpha: float, beta: float, mach: float, de: float, df: float = 0.0) -> float:
        """Body-x aerodynamic force coefficient from an assumed polar
        C_D = cd0(M) + k(M) C_L^2 + cd_beta2 beta^2 + flap drag, with C_L ~ C_N cos(alpha)."""
        return self.cx_from_cz(alpha, beta, mach, self.cz(alpha, mach, de, df), df)

    def cx_from_cz(self, alpha: float, beta: float, mach: float, cz: float, df: float) -> float:
        """:meth:`cx` for a given total C_z (the trim reconstruction needs this form)."""
        dr = self.ac.drag
        cn = -cz
        cl = cn * math.cos(alpha)
        cd = (_interp(mach, dr["mach"], dr["cd0"]) + _interp(mach, dr["mach"], dr["k"]) * cl * cl
              + dr["cd_beta2"] * beta * beta + self.ac.flap["dcd0"] * df / self.ac.flap["df_ref"])
        # C_D = C_N sin(a) + C_A cos(a)  ->  axial force C_A; C_x = -C_A
        return -(cd - cn * math.sin(alpha)) / math.cos(alpha)

    # -- moments and side force (Table IV derivatives of this flight condition) ---------------

    def moments(self, alpha: float, beta: float, va: float, p: float, q: float, r: float,
                de: float, da: float, dr: float) -> tuple[float, float, float, float]:
        """(C_y, C_l, C_m, C_n), thrust moment excluded."""
        d = self.fc.d
        ac = self.ac
        ph, rh = p * ac.b / (2.0 * va), r * ac.b / (2.0 * va)
        qh = q * ac.c / (2.0 * va)
        cy = d["C_y_beta"] * beta + d["C_y_da"] * da + d["C_y_dr"] * dr
        cl = (d["C_l_beta"] * beta + d["C_l_p"] * ph + d["C_l_r"] * rh
              + d["C_l_da"] * da + d["C_l_dr"] * dr)
        cm = self.fc.cm0 + d["C_m_alpha"] * alpha + d["C_m_de"] * de + d["C_m_q"] * qh
        cn = (d["C_n_beta"] * beta + d["C_n_p"] * ph + d["C_n_r"] * rh
              + d["C_n_da"] * da + d["C_n_dr"] * dr)
        return cy, cl, cm, cn

    def forces_and_moments(self, alpha, beta, va, mach, rho, p, q, r, de, da, dr, df, throttle):
        """Body-axis (X, Y, Z) in lb and (L, M, N) in ft lb, plus thrust (lb)."""
        ac = self.ac
        qbar = 0.5 * rho * va * va
        qs = qbar * ac.S
        t = self.thrust(throttle, mach, rho)
        eps = ac.thrust["line_angle"]
        cy, cl, cm, cn = self.moments(alpha, beta, va, p, q, r, de, da, dr)
        cz = self.cz(alpha, mach, de, df)          # once: the X force's polar needs it too
        X = qs * self.cx_from_cz(alpha, beta, mach, cz, df) + t * math.cos(eps)
        Y = qs * cy
        Z = qs * cz - t * math.sin(eps)            # z_thrust(throttle, mach, rho)
        L = qs * ac.b * cl
        M = qs * ac.c * cm + t * ac.thrust["offset_z"]
        N = qs * ac.b * cn
        return X, Y, Z, L, M, N, t


_models: dict[tuple[int, int], AeroModel] = {}


def model(aircraft: Aircraft | None = None, fc: int | None = None) -> AeroModel:
    """A cached :class:`AeroModel` (default aircraft, its first flight condition)."""
    ac = aircraft if aircraft is not None else default_aircraft()
    key = (id(ac), fc if fc is not None else -1)
    m = _models.get(key)
    if m is None or m.ac is not ac:
        m = _models[key] = AeroModel(ac, fc)
    return m


def cz(alpha: float, mach: float, de: float, df: float = 0.0,
       aircraft: Aircraft | None = None) -> float:
    """Z-force coefficient the 6-DOF model flies with (radians). See module docstring."""
    return model(aircraft).cz(alpha, mach, de, df)


def dcz_dalpha(alpha: float, mach: float, de: float = 0.0, df: float = 0.0,
               aircraft: Aircraft | None = None) -> float:
    """d cz / d alpha (per rad)."""
    return model(aircraft).dcz_dalpha(alpha, mach, de, df)


def z_thrust(throttle: float, mach: float, rho: float, aircraft: Aircraft | None = None) -> float:
    """Body-z thrust force (lb) at this throttle, Mach and density."""
    return model(aircraft).z_thrust(throttle, mach, rho)


def thrust(throttle: float, mach: float, rho: float, aircraft: Aircraft | None = None) -> float:
    """Engine thrust (lb)."""
    return model(aircraft).thrust(throttle, mach, rho)


def az_model(alpha: float, mach: float, qbar: float, rho: float, de: float, df: float,
             throttle: float, mass: float | None = None, aircraft: Aircraft | None = None) -> float:
    """Method III's normal-force relation: body-z specific force (ft/s^2) for these inputs,
    exactly the 6-DOF's Z force divided by the mass."""
    m = model(aircraft)
    mass = m.ac.mass if mass is None else mass
    return (qbar * m.ac.S * m.cz(alpha, mach, de, df) + m.z_thrust(throttle, mach, rho)) / mass
