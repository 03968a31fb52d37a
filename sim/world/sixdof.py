"""Nonlinear six-degree-of-freedom rigid-body model of the simulated aircraft (report eq. 1-24).

State (body axes, x forward, y right, z down): inertial velocities U, V, W; body rates P, Q, R;
Euler angles phi, theta, psi (those of the vertical gyro, Section II.1); altitude h.

- Translational equations (1), (3), (5): Udot = Ax - QW + RV - g sin(theta), etc., where the
  specific forces Ax, Ay, Az are the aerodynamic and thrust forces over the mass (eq. 2, 4, 6).
  So the accelerometer outputs are exactly Ax = Udot + QW - RV + g sin(theta), ... and in level
  flight Az = -g cos(theta). (Section IV.2 prints Ax = -g sin(theta), Az = g cos(theta), the
  opposite sign for both; eq. (48), Ax cos(alpha) + Az sin(alpha) = 0, is the same either way.
  We follow eq. (1)-(6).)
- Rotational equations (7)-(9) with the product of inertia Ixz.
- Air-mass-relative velocities (10)-(12) U_a = U - u_g, ...; V_a, alpha, beta by (13)-(15);
  inertial alpha_i, beta_i by (19), (20).
- Altitude rate (24): hdot = U sin(theta) - V cos(theta) sin(phi) - W cos(theta) cos(phi).

Forces use the local standard-atmosphere density and speed of sound (sim.atmosphere). Fixed-step
fourth-order Runge-Kutta; the gusts are piecewise linear in time within a step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.atmosphere import density_and_sound
from alpha69.sim.world.channels import G

N_STATE = 10   # U V W P Q R phi theta psi h


@dataclass
class Obs:
    """What a pilot (sim.maneuvers) may look at: state-derived quantities, no accelerations."""
    t: float
    phi: float
    theta: float
    psi: float
    p: float
    q: float
    r: float
    alpha: float
    beta: float
    vt: float
    h: float


class SixDOF:
    """Equations of motion for one aircraft and flight condition (moment derivatives)."""

    def __init__(self, aero: AeroModel, mass: float | None = None):
        self.aero = aero
        ac = aero.ac
        self.m = ac.mass if mass is None else mass
        self.Ix, self.Iy, self.Iz, self.Ixz = ac.Ix, ac.Iy, ac.Iz, ac.Ixz
        self._det = self.Ix * self.Iz - self.Ixz ** 2
        lim = ac.limits
        self._lim = (lim["de"], lim["da"], lim["dr"], lim["df"], lim["throttle"])

    def clip(self, ctrl):
        return tuple(min(max(c, lo), hi) for c, (lo, hi) in zip(ctrl, self._lim))

    @staticmethod
    def air(x, gust):
        """(Ua, Va_y, Wa, vt, alpha, beta) from the state and the gust (eq. 10-15)."""
        ua, va, wa = x[0] - gust[0], x[1] - gust[1], x[2] - gust[2]
        vt = math.sqrt(ua * ua + va * va + wa * wa)
        return ua, va, wa, vt, math.atan2(wa, ua), math.asin(va / vt)

    def observe(self, t, x, gust) -> Obs:
        _, _, _, vt, alpha, beta = self.air(x, gust)
        return Obs(t, x[6], x[7], x[8], x[3], x[4], x[5], alpha, beta, vt, x[9])

    def derivatives(self, x, ctrl, gust, gust_dot, full: bool = False):
        """State derivative; with ``full`` also the outputs (dict) at this point."""
        U, V, W, P, Q, R, phi, theta, psi, h = x
        de, da, dr, df, thr = ctrl
        ua, va, wa, vt, alpha, beta = self.air(x, gust)
        rho, a = density_and_sound(h)
        mach = vt / a
        X, Y, Z, L, M, N, thrust = self.aero.forces_and_moments(
            alpha, beta, vt, mach, rho, P, Q, R, de, da, dr, df, thr)
        m = self.m
        ax, ay, az = X / m, Y / m, Z / m                        # specific forces, eq. (2) (4) (6)
        st, ct = math.sin(theta), math.cos(theta)
        sp, cp = math.sin(phi), math.cos(phi)
        udot = ax - Q * W + R * V - G * st                      # eq. (21)
        vdot = ay - R * U + P * W + G * ct * sp                 # eq. (22)
        wdot = az - P * V + Q * U + G * ct * cp                 # eq. (23)
        Ix, Iy, Iz, Ixz = self.Ix, self.Iy, self.Iz, self.Ixz
        # eq. (7) and (9) times Ix, Iz:  Ix Pdot - Ixz Rdot = L1,  Iz Rdot - Ixz Pdot = N1
        l1 = L - (Iz - Iy) * Q * R + Ixz * P * Q
        n1 = N - (Iy - Ix) * P * Q - Ixz * Q * R
        pdot = (Iz * l1 + Ixz * n1) / self._det
        rdot = (Ix * n1 + Ixz * l1) / self._det
        qdot = (M - (Ix - Iz) * P * R - Ixz * (P * P - R * R)) / Iy     # eq. (8)
        tt = st / ct
        phidot = P + (Q * sp + R * cp) * tt
        thetadot = Q * cp - R * sp
        psidot = (Q * sp + R * cp) / ct
        hdot = U * st - V * ct * sp - W * ct * cp               # eq. (24)
        xdot = (udot, vdot, wdot, pdot, qdot, rdot, phidot, thetadot, psidot, hdot)
        if not full:
            return xdot, None
        vt_dot = (ua * (udot - gust_dot[0]) + va * (vdot - gust_dot[1])
                  + wa * (wdot - gust_dot[2])) / vt
        vi = math.sqrt(U * U + V * V + W * W)
        out = dict(ax=ax, ay=ay, az=az, theta=theta, phi=phi, psi=psi, vt=vt, vt_dot=vt_dot,
                   hdot=hdot, mach=mach, rho=rho, qbar=0.5 * rho * vt * vt, de=de, da=da, dr=dr,
                   df=df, throttle=thr, p=P, q=Q, r=R, alpha=alpha, beta=beta,
                   alpha_i=math.atan2(W, U), beta_i=math.asin(V / vi), mass=m, thrust=thrust,
                   h=h, ug=gust[0], vg=gust[1], wg=gust[2], u=U, v=V, w=W)
        return xdot, out

    def rk4_step(self, t, x, dt, controls, g0, g1):
        """One RK4 step from t; ``controls(t, obs)`` -> (de, da, dr, df, throttle); gusts g0 at t
        and g1 at t + dt (linear in between)."""
        gd = tuple((b - a) / dt for a, b in zip(g0, g1))

        def f(tau, xs):
            c = tau / dt
            g = tuple(a + c * (b - a) for a, b in zip(g0, g1))
            ctrl = self.clip(controls(t + tau, self.observe(t + tau, xs, g)))
            return self.derivatives(xs, ctrl, g, gd)[0]

        k1 = f(0.0, x)
        k2 = f(0.5 * dt, [xi + 0.5 * dt * ki for xi, ki in zip(x, k1)])
        k3 = f(0.5 * dt, [xi + 0.5 * dt * ki for xi, ki in zip(x, k2)])
        k4 = f(dt, [xi + dt * ki for xi, ki in zip(x, k3)])
        return [xi + dt / 6.0 * (a + 2.0 * b + 2.0 * c + d)
                for xi, a, b, c, d in zip(x, k1, k2, k3, k4)]
