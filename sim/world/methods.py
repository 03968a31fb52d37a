"""Float reference implementations of the report's three angle-of-attack methods (double precision).

What the whole-number computer's program is checked against. Every function is vectorized over
numpy arrays (any broadcastable shapes) unless it integrates in time (then it takes time
histories). Sign conventions are those of ``channels.py``: body z down, accelerations are the
specific force, so Az = -g in level flight and Ax = g sin(theta). Angles in radians.

* Method I, the Euler-angle (altitude-rate) equation: exact eq. (25)-(27) (:func:`method1`), with
  the side-slip approximations (43) and (45), and the simplified eq. (61) (:func:`method1_simplified`).
* Method II, the accelerometer equation: exact eq. (33) solved for alpha with beta
  (:func:`method2`), approximations (44) and (46), the small-angle form used by Figure 23
  (V.1.3), the explicit simplified eq. (62) (:func:`method2_simplified`), the implicit gradient
  solution of eq. (63)-(72) integrated in time (:func:`method2_implicit`), and the small-|Az|
  inhibition/clamping of V.1.2 (:func:`hold_when_small`).
* Method III, the Z-force equation (36): ``Cz(alpha, Mach, de, df) = (m Az - Z_T)/(qbar S)`` solved
  for alpha given the mass (:func:`method3`); and the Figure 23 chain (:func:`figure23`):
  airspeed rate by pseudo-differentiation (lead-lag, IV.4.3 / IV.6), Method II inertial alpha,
  mass from the Z-force equation with that alpha, heavily low-pass filtered, then true alpha from
  Method III with the estimated mass, holding the variables when |Az| is small.
* The complementary combination of Methods I and II (Figure 19, IV.4.1): :func:`complementary`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from alpha69.sim.world.channels import G

__all__ = [
    "method1", "method1_simplified", "method2", "method2_small_angle", "method2_simplified",
    "method2_implicit", "hold_when_small", "method3", "pseudo_rate", "lowpass",
    "compensate_air_data_lag", "complementary", "figure23", "Figure23Result", "AZ_SMALL",
]

AZ_SMALL = 0.2 * G   # |Az| below this is "close to zero" (V.1.2, V.1.3): Method II is inhibited


def _a(x):
    return np.asarray(x, dtype=float)


# --- Method I -------------------------------------------------------------------------------

def method1(theta, phi, hdot, vt, beta=0.0, variant: str = "exact"):
    """Method I, the Euler-angle equation: alpha_i from theta, phi, hdot, V_a (and beta).

    ``variant``:
      * ``"exact"``: eq. (26) with A from eq. (27), ``A = hdot/(V cos b) + tan b cos(th) sin(ph)``;
      * ``"small_beta"``: eq. (43), sin b = b, cos b = 1: ``A = hdot/V + b cos(th) sin(ph)``;
      * ``"no_beta"``: eq. (45), side-slip ignored: ``A = hdot/V``.

    Eq. (26) is the root of ``A = cos(a) sin(th) - sin(a) cos(th) cos(ph)`` that gives a = theta
    in wings-level, constant-altitude flight (eq. 47).
    """
    theta, phi, hdot, vt, beta = map(_a, (theta, phi, hdot, vt, beta))
    st, ct = np.sin(theta), np.cos(theta)
    if variant == "exact":
        A = hdot / (vt * np.cos(beta)) + np.tan(beta) * ct * np.sin(phi)          # eq. (27)
    elif variant == "small_beta":
        A = hdot / vt + beta * ct * np.sin(phi)                                   # eq. (43)
    elif variant == "no_beta":
        A = hdot / vt + 0.0 * beta                                                # eq. (45)
    else:
        raise ValueError(f"unknown Method I variant {variant!r}")
    b = ct * np.cos(phi)
    d = b * b + st * st
    root = np.sqrt(np.maximum(d - A * A, 0.0))   # negative only through sensor error
    return np.arcsin(np.clip((-A * b + st * root) / d, -1.0, 1.0))               # eq. (26)


def method1_simplified(theta, phi, hdot, vt):
    """Eq. (61): alpha_i = (sin theta - hdot/V_a) / (cos theta cos phi); beta neglected,
    small alpha (V.1.1, Figure 20)."""
    theta, phi, hdot, vt = map(_a, (theta, phi, hdot, vt))
    return (np.sin(theta) - hdot / vt) / (np.cos(theta) * np.cos(phi))


# --- Method II ------------------------------------------------------------------------------

def _rhs(vt_dot, hdot, vt):
    """Right-hand side of eq. (33): V_a_dot + g hdot / V_a."""
    return _a(vt_dot) + G * _a(hdot) / _a(vt)


def method2(ax, ay, az, vt_dot, hdot, vt, beta=0.0, variant: str = "exact"):
    """Method II, the accelerometer equation, solved for alpha_i.

    ``variant``:
      * ``"exact"``: eq. (33), ``Ax cos a cos b + Ay sin b + Az sin a cos b = Vdot + g hdot/V``;
      * ``"small_beta"``: eq. (44), ``Ax cos a + b Ay + Az sin a = Vdot + g hdot/V``;
      * ``"no_beta"``: eq. (46), ``Ax cos a + Az sin a = Vdot + g hdot/V``.

    All three are ``Ax cos a + Az sin a = C``, solved in closed form:
    ``a = atan2(Az, Ax) +- acos(C / sqrt(Ax^2 + Az^2))``, the root giving a = theta in level
    flight (eq. 48) (+ when Az < 0, - when Az > 0). Near Az = 0 the sensitivity to C is eq. (56)'s: large (inhibit, V.1.2).
    """
    ax, ay, az, beta = map(_a, (ax, ay, az, beta))
    rhs = _rhs(vt_dot, hdot, vt)
    if variant == "exact":
        C = (rhs - ay * np.sin(beta)) / np.cos(beta)
    elif variant == "small_beta":
        C = rhs - beta * ay
    elif variant == "no_beta":
        C = rhs + 0.0 * beta
    else:
        raise ValueError(f"unknown Method II variant {variant!r}")
    R = np.hypot(ax, az)
    # of the two roots, the one continuous with level flight: + for Az < 0 (positive lift),
    # - for Az > 0 (negative-g flight); they meet at Az = 0, the singular point of eq. (54)-(56)
    sign = np.where(az <= 0, 1.0, -1.0)
    a = np.arctan2(az, ax) + sign * np.arccos(np.clip(C / np.where(R > 0, R, 1.0), -1.0, 1.0))
    return (a + np.pi) % (2 * np.pi) - np.pi


def method2_small_angle(ax, az, vt_dot, hdot, vt, iterations: int = 6):
    """Method II as Figure 23 computes it (V.1.3): beta terms dropped, cos a = 1 - a^2/2,
    sin a = a - a^3/6, i.e. the cubic ``Ax (1 - a^2/2) + Az (a - a^3/6) = Vdot + g hdot/V``,
    solved by Newton's method from the eq. (62) value."""
    ax, az = _a(ax), _a(az)
    C = _rhs(vt_dot, hdot, vt)
    safe_az = np.where(np.abs(az) > 1e-9, az, -1e-9)
    a = (C - ax) / safe_az
    a = np.clip(a, -1.0, 1.0)
    for _ in range(iterations):
        f = ax * (1 - a * a / 2) + az * (a - a ** 3 / 6) - C
        df = -ax * a + az * (1 - a * a / 2)
        df = np.where(np.abs(df) > 1e-9, df, -1e-9)
        a = np.clip(a - f / df, -1.0, 1.0)
    return a


def method2_simplified(ax, az, vt_dot, hdot, vt):
    """Eq. (62): alpha_i = (Vdot + g hdot/V - Ax) / Az (sin a = a, cos a = 1, beta = 0).
    Divides by Az: combine with :func:`hold_when_small` (V.1.2)."""
    ax, az = _a(ax), _a(az)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (_rhs(vt_dot, hdot, vt) - ax) / az


def hold_when_small(values, az, threshold: float = AZ_SMALL, initial=None):
    """V.1.2: where |Az| < threshold, clamp the output to the last value computed with |Az|
    large enough (or ``initial``, e.g. the known zero-lift alpha, before the first one)."""
    values, az = _a(values), _a(az)
    ok = np.abs(az) >= threshold
    idx = np.where(ok, np.arange(len(values)), -1)
    idx = np.maximum.accumulate(idx)
    out = np.where(idx >= 0, values[np.maximum(idx, 0)], np.nan if initial is None else initial)
    return out


def method2_implicit(t, ax, az, vt_dot, hdot, vt, alpha0: float = 0.0,
                     k: float | None = None, tau: float = 0.02):
    """The implicit (gradient) solution of Method II, eq. (63)-(72), integrated in time:

        d alpha/dt = K (Az cos a - Ax sin a)(g hdot/V + Vdot - Az sin a - Ax cos a)    (72)

    K defaults to 1/(g^2 tau): a loop time constant ``tau`` at 1 g. Between samples the inputs
    are held and the ODE is integrated with enough Euler sub-steps to stay stable at any load
    factor. When Az ~ 0 the gradient (71) vanishes and alpha holds: the computation is stable
    through Az = 0 and a polarity reversal, as V.1.2 says.
    """
    t, ax, az = _a(t), _a(ax), _a(az)
    c = np.broadcast_to(_rhs(vt_dot, hdot, vt), t.shape)
    ax, az = np.broadcast_to(ax, t.shape), np.broadcast_to(az, t.shape)
    K = 1.0 / (G * G * tau) if k is None else k
    out = np.empty_like(t)
    a = float(alpha0)
    out[0] = a
    for i in range(1, len(t)):
        dt = t[i] - t[i - 1]
        x, z, cc = ax[i - 1], az[i - 1], c[i - 1]
        gain = K * (x * x + z * z)                 # local loop gain bound, 1/s
        n = max(1, int(np.ceil(gain * dt / 0.5)))
        h = dt / n
        for _ in range(n):
            sa, ca = np.sin(a), np.cos(a)
            a += h * K * (z * ca - x * sa) * (cc - z * sa - x * ca)
        out[i] = a
    return out


# --- Method III -----------------------------------------------------------------------------

CzFunc = Callable[..., np.ndarray]   # cz(alpha, mach, de, df) -> Cz (body z force coefficient)


def method3(az, qbar, mach, de, df, mass, cz: CzFunc, s_ref: float, z_thrust=0.0,
            lo: float = np.radians(-15.0), hi: float = np.radians(40.0), tol: float = 1e-12):
    """Method III, the Z-force equation (36), solved for alpha given the mass:

        Cz(alpha, Mach, de, df) = (m Az - Z_T) / (qbar S)

    ``cz`` is the aircraft's coefficient model (monotone decreasing in alpha on [lo, hi]);
    ``z_thrust`` the thrust's body-z force (lb). Vectorized bisection (robust), finished by a
    secant/Newton step; returns the bracket end where the target is outside the model's range.
    """
    az, qbar, mach, de, df, mass, z_thrust = np.broadcast_arrays(
        *map(_a, (az, qbar, mach, de, df, mass, z_thrust)))
    target = (mass * az - z_thrust) / (qbar * s_ref)
    a_lo = np.full(target.shape, lo)
    a_hi = np.full(target.shape, hi)
    f_lo = cz(a_lo, mach, de, df) - target
    f_hi = cz(a_hi, mach, de, df) - target
    decreasing = f_lo >= f_hi
    for _ in range(60):
        mid = 0.5 * (a_lo + a_hi)
        f_mid = cz(mid, mach, de, df) - target
        # keep the root between a_lo and a_hi (works for either monotonic direction)
        go_hi = np.where(decreasing, f_mid > 0, f_mid < 0)
        a_lo = np.where(go_hi, mid, a_lo)
        a_hi = np.where(go_hi, a_hi, mid)
        if np.all(a_hi - a_lo < tol):
            break
    a = 0.5 * (a_lo + a_hi)
    # one Newton step on the converged bracket (removes the last bisection bit)
    h = 1e-7
    f = cz(a, mach, de, df) - target
    dfa = (cz(a + h, mach, de, df) - cz(a - h, mach, de, df)) / (2 * h)
    step = np.where(np.abs(dfa) > 1e-12, f / np.where(np.abs(dfa) > 1e-12, dfa, 1.0), 0.0)
    return np.clip(a - np.clip(step, -1e-6, 1e-6), lo, hi)


# --- filters: pseudo-differentiation, low pass, lag compensation ------------------------------

def lowpass(x, t, tau, initial=None, hold=None):
    """First-order low pass y' = (x - y)/tau, discretized exactly for an input that is linear
    between samples (ramp-invariant), so a ramp comes out delayed by exactly tau. ``hold`` (bool
    array): where True, y keeps its value (the small-|Az| logic of V.1.3)."""
    x, t = _a(x), _a(t)
    y = np.empty_like(x)
    y[0] = x[0] if initial is None else initial
    if len(x) < 2:
        return y
    dt = np.diff(t)
    if tau > 0:
        a = np.exp(-dt / tau)
        b = 1.0 - tau * (1.0 - a) / dt       # weight of the input's change over the step
    else:
        a, b = np.zeros_like(dt), np.ones_like(dt)
    for k in range(len(x) - 1):           # sequential by nature
        if hold is not None and hold[k + 1]:
            y[k + 1] = y[k]
        else:
            y[k + 1] = a[k] * y[k] + (1 - a[k]) * x[k] + b[k] * (x[k + 1] - x[k])
    return y


def pseudo_rate(x, t, tau: float = 0.1):
    """Airspeed rate by pseudo-differentiation (IV.4.3, IV.6): the lead-lag s/(tau s + 1).

    Computed as (x - lowpass(x)) / tau, i.e. the derivative of the low-passed signal, exact for
    a signal linear between samples. Starts at rest (the output rises with time constant tau).
    """
    x, t = _a(x), _a(t)
    return (x - lowpass(x, t, tau)) / tau


def compensate_air_data_lag(vm, ax, theta, t, tau_rho, t1: float = 0.05):
    """Eq. (59): V_a ~ V_m (T(rho) s + 1)/(T1 s + 1) + T1 (Ax - g sin theta)/(T1 s + 1).

    ``tau_rho`` is T(rho) (scalar or per sample). Realized as lowpass_T1(V_m + T1 (Ax - g sin
    theta)) + T(rho) * pseudo_rate_T1(V_m), the same transfer function (Ax - g sin theta ~ Vdot,
    so with no lag it returns V_a).
    """
    vm, ax, theta, t = map(_a, (vm, ax, theta, t))
    return (lowpass(vm + t1 * (ax - G * np.sin(theta)), t, t1)
            + _a(tau_rho) * pseudo_rate(vm, t, t1))


def complementary(t, alpha_1, alpha_2, tau: float = 5.0):
    """Figure 19 (IV.4.1): Method I through a high pass plus Method II through a low pass,
    ``tau s/(tau s+1) a_I + 1/(tau s+1) a_II``: Method I's short-term accuracy (vertical gyro)
    with Method II's long-term accuracy, and Vdot's noise filtered. Written as
    a_I + lowpass(a_II - a_I), which is the same transfer function."""
    alpha_1, alpha_2 = _a(alpha_1), _a(alpha_2)
    return alpha_1 + lowpass(alpha_2 - alpha_1, t, tau)


# --- the Figure 23 chain ----------------------------------------------------------------------

@dataclass
class Figure23Result:
    alpha: np.ndarray        # true alpha from Method III with the estimated mass
    alpha_i: np.ndarray      # Method II inertial alpha used for the mass
    vt_dot: np.ndarray       # pseudo-differentiated airspeed rate
    mass: np.ndarray         # filtered mass estimate
    held: np.ndarray         # True where |Az| was small and the variables were held


def figure23(rec, cz: CzFunc, s_ref: float, z_thrust: Callable | None = None,
             mass0: float | None = None, tau_rate: float = 0.1, tau_mass: float = 120.0,
             az_small: float = AZ_SMALL, trig: str = "series", mass_az_min: float = 0.5 * G,
             mass_clip: float = 0.1) -> Figure23Result:
    """The high-accuracy angle-of-attack computer of Figure 23 (V.1.3), in float.

    1. Vdot from V_a by pseudo-differentiation (:func:`pseudo_rate`);
    2. inertial alpha_i from Method II with the beta terms dropped (``trig="series"``: cos a =
       1 - a^2/2, sin a = a - a^3/6 as V.1.3 says; ``"exact"``: eq. (46) exactly);
    3. mass from the Z-force equation with alpha_i, ``m = (qbar S Cz(alpha_i) + Z_T)/Az``, heavily
       low-pass filtered (``tau_mass``), starting from ``mass0`` (the take-off mass put in
       manually, IV.4.8); held while |Az| < ``az_small``. Ours, where the report is silent:
       the mass update is also held below ``mass_az_min`` (m = .../Az amplifies alpha_i's errors
       by 1/|Az|), and each raw mass is limited to +-``mass_clip`` (fraction) of the estimate, so
       a maneuver that breaks Method II's assumptions (large beta with Ay, dropped here) cannot
       drag the slowly varying mass;
    4. true alpha from Method III (eq. 36) with the estimated mass.

    ``rec`` is a FlightRecord (or dict) with t, ax, az, vt, hdot, qbar, mach, de, df, throttle.
    ``z_thrust(throttle, mach)`` gives Z_T in lb (None: no thrust term).
    """
    t = _a(rec["t"])
    ax, az, vt, hdot = (_a(rec[k]) for k in ("ax", "az", "vt", "hdot"))
    qbar, mach, de, df = (_a(rec[k]) for k in ("qbar", "mach", "de", "df"))
    zt = (np.zeros_like(t) if z_thrust is None
          else np.broadcast_to(_a(z_thrust(_a(rec["throttle"]), mach)), t.shape))
    vdot = pseudo_rate(vt, t, tau_rate)
    if trig == "series":
        a_i = method2_small_angle(ax, az, vdot, hdot, vt)
    elif trig == "exact":
        a_i = method2(ax, 0.0, az, vdot, hdot, vt, variant="no_beta")
    else:
        raise ValueError(f"unknown trig {trig!r}")
    held = np.abs(az) < az_small
    hold_mass = np.abs(az) < max(az_small, mass_az_min)
    with np.errstate(divide="ignore", invalid="ignore"):
        m_raw = (qbar * s_ref * cz(a_i, mach, de, df) + zt) / az
    if mass0 is None:
        first = np.nonzero(~hold_mass)[0]
        mass0 = float(m_raw[first[0]]) if first.size else float("nan")
    # sequential: the clip is relative to the running estimate
    mass = np.empty_like(t)
    mass[0] = mass0
    dt = np.diff(t)
    for k in range(len(t) - 1):
        if hold_mass[k + 1] or not np.isfinite(m_raw[k + 1]):
            mass[k + 1] = mass[k]
            continue
        raw = min(max(m_raw[k + 1], mass[k] * (1 - mass_clip)), mass[k] * (1 + mass_clip))
        a = np.exp(-dt[k] / tau_mass)
        mass[k + 1] = a * mass[k] + (1 - a) * raw
    alpha = method3(az, qbar, mach, de, df, mass, cz, s_ref, zt)
    return Figure23Result(alpha=alpha, alpha_i=a_i, vt_dot=vdot, mass=mass, held=held)
