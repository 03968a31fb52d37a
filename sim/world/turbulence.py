"""Atmospheric turbulence: Dryden gust velocities u_g, v_g, w_g along the body axes (Section III.3).

The report's turbulence runs use intensities "slight" ... "very heavy" of its Reference 2 (RAE
Farnborough symposium, 1961) without printing numbers; we chose the r.m.s. gust velocities so
that the simulated aircraft reproduces the report's two r.m.s. normal accelerations:
FC-1 (Mach 0.25, sea level) in "slight" turbulence about 0.1 g, and Mach 0.9 at sea level (FC-3)
in "very heavy" turbulence about 0.35 g (docs/aircraft.md, "Turbulence", has the measurements).

Frozen field (Taylor): the gusts are a function of the distance flown through the air, so the
time scale is L / V_a. Dryden forms (MIL-F-8785C), isotropic intensity sigma and one scale L:
  u: sigma sqrt(2L/pi) / (1 + L s)       v, w: sigma sqrt(L/pi) (1 + sqrt(3) L s) / (1 + L s)^2
with s the spatial Laplace variable. Integrated over distance by Euler-Maruyama (steps of
V_a dt, a few thousandths of L), started from the stationary distribution; seedable (numpy PCG64).
Gusts are applied along the body axes as eq. (10)-(12) state; rotational gusts are not modelled.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from alpha69.errors import UserError

SCALE_FT = 1750.0       # Dryden scale length (MIL-F-8785C, above 2000 ft; used at all heights)

# r.m.s. gust velocity (ft/s) per category: slight and very-heavy calibrated on the report's two
# runs (FC-1: 0.01520 g r.m.s. per ft/s, FC-3: 0.04453 g per ft/s, 16 x 120 s each), moderate
# and heavy geometrically between them. The two report runs imply nearly the same gust velocity:
# the aircraft's gust response at Mach 0.9 is ~3 times that at Mach 0.25 (docs/aircraft.md).
INTENSITY_FPS: dict[str, float] = {
    "none": 0.0,
    "slight": 6.6,
    "moderate": 7.0,
    "heavy": 7.45,
    "very-heavy": 7.9,
}


def intensity(category: str | float) -> float:
    """r.m.s. gust velocity (ft/s) of a category name, or a number taken as that velocity."""
    if isinstance(category, (int, float)) and not isinstance(category, bool):
        if not (category >= 0 and math.isfinite(category)):
            raise UserError(f"turbulence intensity must be >= 0 ft/s, got {category}")
        return float(category)
    try:
        return INTENSITY_FPS[category]
    except KeyError:
        raise UserError(f"unknown turbulence '{category}' (choose from "
                        f"{', '.join(INTENSITY_FPS)})") from None


class Dryden:
    """Seeded Dryden gust generator; ``advance(ds)`` moves ``ds`` feet through the air."""

    def __init__(self, sigma: float, seed: int = 0, scale: float = SCALE_FT):
        self.sigma, self.L = float(sigma), float(scale)
        self.rng = np.random.default_rng(seed)
        L = self.L
        # second-order (v, w) filter in controllable form: x' = A x + B eta, y = k C x
        self.A = np.array([[0.0, 1.0], [-1.0 / L ** 2, -2.0 / L]])
        self.B = np.array([0.0, 1.0 / L ** 2])
        self.C = np.array([1.0, math.sqrt(3.0) * L])
        P = solve_continuous_lyapunov(self.A, -np.outer(self.B, self.B))
        self.k = 1.0 / math.sqrt(float(self.C @ P @ self.C))
        chol = np.linalg.cholesky(P)
        if self.sigma > 0:
            self.xu = self.rng.standard_normal()                # first-order u: unit variance
            self.xv = chol @ self.rng.standard_normal(2)
            self.xw = chol @ self.rng.standard_normal(2)
        else:
            self.xu, self.xv, self.xw = 0.0, np.zeros(2), np.zeros(2)

    def value(self) -> tuple[float, float, float]:
        if self.sigma == 0:
            return 0.0, 0.0, 0.0
        s, k = self.sigma, self.k
        return s * self.xu, s * k * float(self.C @ self.xv), s * k * float(self.C @ self.xw)

    def advance(self, ds: float) -> tuple[float, float, float]:
        """Move ds feet along the flight path; return the new (u_g, v_g, w_g) in ft/s."""
        if self.sigma == 0:
            return 0.0, 0.0, 0.0
        L, A, B = self.L, self.A, self.B
        n = self.rng.standard_normal(3)
        sq = math.sqrt(ds)
        self.xu += -self.xu * ds / L + math.sqrt(2.0 / L) * sq * n[0]
        self.xv = self.xv + ds * (A @ self.xv) + B * (sq * n[1])
        self.xw = self.xw + ds * (A @ self.xw) + B * (sq * n[2])
        return self.value()


def make(category: str | float, seed: int = 0, scale: float = SCALE_FT) -> Dryden:
    """A generator for a named category ("none", "slight", "moderate", "heavy", "very-heavy")."""
    return Dryden(intensity(category), seed, scale)
