"""Why a fleet flight misses the target (docs/jsbsim.md, "The fleet"): the measured cause beside
the peak error, from the flight itself. The machine's error against true alpha is compared
with what the report's Method III cannot see or was not fitted for:

- the frames where true alpha is outside the alpha band the C_z model was fitted over (the
  polynomial is extrapolated there; where a lift table is flat, no lift-based method sees alpha);
- a steady offset (the error's mean larger than half its r.m.s.: a lift the model has at every
  instant that the fitted C_z lacks, such as a thrust or trim effect);
- the flight channel the error follows most closely (correlation coefficient at least
  FOLLOWS_R): the aileron (a lift the model makes from it, the F-16's flaperons), the pitch rate
  or alpha rate (C_L_q, C_L_alpha-dot: eq. 36 has neither), the elevator, the throttle, the
  side-slip, or alpha itself (the C_z fit's shape).
"""

from __future__ import annotations

import numpy as np

from alpha69.sim.loop.metrics import settle_index

__all__ = ["cause", "FOLLOWS_R"]

FOLLOWS_R = 0.6        # |r| from which the error is said to follow a channel (r^2 = 0.36)


def _channels(run, rec) -> dict[str, np.ndarray]:
    """The candidate channels at the run's frames (the record at its 20 ms samples; the aileron
    from the JSBSim flight's extra channels, interpolated to them)."""
    r = run.record
    t = np.asarray(r["t"], dtype=float)
    alpha = np.asarray(r["alpha"], dtype=float)
    out = {"alpha": alpha, "alpha rate": np.gradient(alpha, t), "pitch rate": r["q"],
           "elevator": r["de"], "throttle": r["throttle"], "side-slip": r["beta"]}
    extra = rec.meta.get("extra") or {}
    if "da" in extra and rec.meta.get("dt"):          # at JSBSim's own step, from t = 0
        da = np.asarray(extra["da"], dtype=float)
        out["aileron"] = np.interp(t, np.arange(len(da)) * float(rec.meta["dt"]), da)
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def cause(run, rec) -> str:
    """The measured cause of one flight's error (module docstring), or "" where none shows."""
    k0 = settle_index()
    err = np.degrees(np.asarray(run.outputs["ALPHA"], dtype=float)
                     - np.asarray(run.record["alpha"], dtype=float))[k0:]
    if len(err) < 3 or not np.all(np.isfinite(err)):
        return ""
    parts = []
    band = (run.limits or {}).get("alpha_fit")
    if band is not None:
        a = np.asarray(run.record["alpha"], dtype=float)[k0:]
        lo, hi = band
        out = (a < lo) | (a > hi)
        if out.any():
            parts.append(f"true alpha outside the fitted {np.degrees(lo):.1f}.."
                         f"{np.degrees(hi):.1f} deg in {int(out.sum())} frames (from "
                         f"{np.degrees(a.min()):.1f} to {np.degrees(a.max()):.1f} deg)")
    rms = float(np.sqrt(np.mean(err ** 2)))
    mean = float(np.mean(err))
    if rms > 0 and abs(mean) > 0.5 * rms:
        parts.append(f"a steady offset of {mean:+.2f} deg")
    best, best_r = None, 0.0
    e = err - mean
    for name, s in _channels(run, rec).items():
        s = s[k0:] - np.mean(s[k0:])
        den = float(np.sqrt(np.sum(e ** 2) * np.sum(s ** 2)))
        if den > 0:
            r = float(np.sum(e * s) / den)
            if abs(r) > abs(best_r):
                best, best_r = name, r
    if best is not None and abs(best_r) >= FOLLOWS_R:
        parts.append(f"the error follows the {best} (r {best_r:+.2f})")
    return "; ".join(parts)
