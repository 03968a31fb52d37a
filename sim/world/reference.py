"""The float reference versions of Methods I-III (report Sections II-III) on one measured sensor
record, for comparison with a machine: Method I (eq. 45, side-slip ignored), Method II (eq. 46,
side-slip ignored, the airspeed rate pseudo-differentiated from the measured airspeed as the
machine forms it, IV.4.3) and Method III with the true mass (eq. 36)."""

from __future__ import annotations

import numpy as np

from alpha69.sim.world import aero, methods

__all__ = ["float_methods"]


def float_methods(rec, aircraft=None) -> dict:
    """Float Methods I, II (beta ignored, eq. 45/46) and III (true mass) on the same measured
    sensor record (sim.world.methods), for comparison with the machine."""
    am = aero.model(aircraft)
    cz = np.vectorize(am.cz)
    vdot = methods.pseudo_rate(rec["vt"], rec["t"], tau=0.25)
    m1 = methods.method1(rec["theta"], rec["phi"], rec["hdot"], rec["vt"], variant="no_beta")
    m2 = methods.method2(rec["ax"], rec["ay"], rec["az"], vdot, rec["hdot"], rec["vt"],
                         variant="no_beta")
    zt = np.vectorize(am.z_thrust)(rec["throttle"], rec["mach"], rec["rho"])
    m3 = methods.method3(rec["az"], rec["qbar"], rec["mach"], rec["de"], rec["df"], rec["mass"],
                         cz, am.ac.S, z_thrust=zt)
    return {"Method I": m1, "Method II": m2, "Method III (true mass)": m3}
