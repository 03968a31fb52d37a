"""Fly the simulated aircraft: trim at a Table IV flight condition, run a maneuver (optionally in
turbulence) through the 6-DOF model, return the truth time histories (report Sections III-IV).

``fly(fc, maneuver, seconds, turbulence, seed, dt)`` -> :class:`alpha69.sim.world.channels.FlightRecord`
with the channels of sim.channels (Python units) sampled every ``dt`` from t = 0, and in
``meta["extra"]`` the surfaces and states that are not channels (da, dr, psi, u, v, w).
"""

from __future__ import annotations

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world import turbulence as turb
from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import Aircraft, default_aircraft
from alpha69.sim.world.channels import CHANNELS, FlightRecord
from alpha69.sim.world.maneuvers import MANEUVERS
from alpha69.sim.world.sixdof import SixDOF
from alpha69.sim.world.trim import trim

EXTRA = ("da", "dr", "psi", "u", "v", "w")


def fly(fc: int, maneuver: str = "steady", seconds: float = 10.0, turbulence: str | float = "none",
        seed: int = 0, dt: float = 1 / 400, aircraft: Aircraft | None = None) -> FlightRecord:
    """Simulate ``seconds`` of flight at flight condition ``fc``; reproducible from ``seed``.

    ``turbulence`` is a category of sim.turbulence.INTENSITY_FPS or an r.m.s. gust velocity in
    ft/s; ``aircraft`` defaults to the packaged Appendix aircraft (sim.aircraft.load_aircraft).
    """
    ac = aircraft if aircraft is not None else default_aircraft()
    if maneuver not in MANEUVERS:
        raise UserError(f"unknown maneuver '{maneuver}' (choose from {', '.join(MANEUVERS)})")
    if not (seconds > 0 and dt > 0):
        raise UserError("seconds and dt must be positive")
    tp = trim(fc, ac)
    aero = AeroModel(ac, fc)
    model = SixDOF(aero)
    # independent streams for the pilot and the air, both from the one seed
    ss = np.random.SeedSequence(seed)
    s_pilot, s_air = ss.spawn(2)
    controls = MANEUVERS[maneuver](tp, aero, np.random.default_rng(s_pilot))
    gusts = turb.make(turbulence, seed=int(s_air.generate_state(1)[0]))

    n = int(round(seconds / dt))
    x = [tp.u, 0.0, tp.w, 0.0, 0.0, 0.0, 0.0, tp.alpha, 0.0, tp.h]
    g0 = gusts.value()
    names = [k for k in CHANNELS if k != "beta_vane"]
    rec = {k: np.empty(n + 1) for k in names + list(EXTRA)}
    for k in range(n + 1):
        t = k * dt
        vt = model.air(x, g0)[3]
        g1 = gusts.advance(vt * dt)                 # frozen field: distance flown through the air
        gd = tuple((b - a) / dt for a, b in zip(g0, g1))
        ctrl = model.clip(controls(t, model.observe(t, x, g0)))
        _, out = model.derivatives(x, ctrl, g0, gd, full=True)
        out["t"] = t
        for key in rec:
            rec[key][k] = out[key]
        if k < n:
            x = model.rk4_step(t, x, dt, controls, g0, g1)
            g0 = g1
            if not all(np.isfinite(x)) or x[0] <= 0:
                raise UserError(f"FC-{fc} '{maneuver}': the simulated aircraft left the flight "
                                f"envelope at t = {t:.3f} s", file=ac.path)
    extra = {k: rec.pop(k) for k in EXTRA}
    meta = dict(fc=fc, maneuver=maneuver, seed=seed, dt=dt, seconds=seconds,
                turbulence=turbulence, aircraft=ac.name, aircraft_file=ac.path,
                trim=dict(alpha=tp.alpha, de=tp.de, throttle=tp.throttle, df=tp.df,
                          va=tp.va, h=tp.h),
                extra=extra)
    return FlightRecord(rec, meta)
