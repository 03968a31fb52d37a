"""``alpha69 timing --machine dda`` (report Section V.3.5-3.6): the cycle time, the units the alpha
patch uses, and its output slew measured on an engine beside the report's 130 deg/s ("an
increment of 0.025 degree" a cycle of 48 units x 20 clocks at 5 MHz). On a variant of the
machine (the program's ``params``, ``isa.dda.params``) its cycle: a longer word or more units
is a longer cycle and a lower slew (docs/interpretations.md W-1).
"""

from __future__ import annotations

import numpy as np

from alpha69.firmware.dda.alpha import ALPHA_FS, ALPHA_INC_DEG, ResetPoint
from alpha69.isa.dda.tables import REPORT, DDAParams
from alpha69.sim.machines.dda.fly import RESET_FIELDS

__all__ = ["predicted_slew_dps", "slew_test", "units_used", "timing", "print_timing"]

REPORT_SLEW_DPS = 130.0       # V.3.5
SLEW_TOLERANCE = 0.05         # the measured slew within 5 % of the prediction: PASS


def predicted_slew_dps(increment_deg: float = ALPHA_INC_DEG,
                       params: DDAParams = REPORT) -> float:
    """One increment per cycle (3.4): increment / (48 units x 20 clocks / 5 MHz)."""
    return increment_deg / params.cycle_seconds


def units_used(cp) -> tuple[int, int]:
    kinds = [u.kind for u in cp.units]
    return kinds.count("integrator"), kinds.count("servo")


def slew_test(program, engine, cycles: int = 1200) -> dict:
    """The alpha patch's output slew measured on ``engine``: from level flight at FC-3 the Az
    word steps to a 6 g pull-up's at once; alpha on D/A channel 0 ramps to the new value at the
    machine's slew rate. Returns the measured rate (deg/s) over the middle of the ramp."""
    rp = ResetPoint(-1.0, 300.0, 0.6, 0.0)
    p = getattr(program, "params", REPORT)
    patch, cp = program.patch(rp)
    ch, name = patch.channels["az"]
    ad = [(0, c, patch.scales.word(sn, getattr(rp, RESET_FIELDS[n])))
          for n, (c, sn) in patch.channels.items()]
    ad.append((p.cycle_clocks * 50, ch, patch.scales.word(name, -6.0)))
    res = engine.run(cp.program, cycles=cycles, ad=ad, records=False)
    lsb = ALPHA_FS / (1 << p.word_bits - 1)
    a = np.degrees(np.asarray([d[0] for d in res.da], dtype=float) * lsb)
    lo, hi = a[40], a[-1]
    # the ramp between 20 % and 80 % of the step
    k1 = int(np.argmax(a >= lo + 0.2 * (hi - lo)))
    k2 = int(np.argmax(a >= lo + 0.8 * (hi - lo)))
    rate = (a[k2] - a[k1]) / ((k2 - k1) * p.cycle_seconds)
    i, s = units_used(cp)
    predicted = predicted_slew_dps(params=p)
    return {"engine": engine.name, "from_deg": float(lo), "to_deg": float(hi),
            "ramp_cycles": k2 - k1, "measured_dps": float(rate),
            "predicted_dps": predicted, "report_dps": REPORT_SLEW_DPS,
            "ratio": float(rate / predicted), "integrators": i, "servos": s}


def timing(program, engine, flights=None, seconds=None, progress=None) -> dict:
    """The cycle, the units used and the slew (the DDA needs no flights for them)."""
    st = slew_test(program, engine)
    p = getattr(program, "params", REPORT)
    return {"clock_hz": p.clock_hz, "word_bits": p.word_bits, "units": p.units,
            "cycle_clocks": p.cycle_clocks, "cycle_us": p.cycle_seconds * 1e6,
            "units_used": {"integrators": st["integrators"], "integrators_of": p.integrators,
                           "servos": st["servos"], "servos_of": p.servos},
            "slew": st}


def print_timing(rep: dict, con) -> None:
    st = rep["slew"]
    w, u = rep["word_bits"], rep["units"]
    con.print(f"DDA: {rep['clock_hz'] / 1e6:g} MHz, {w}-bit words, {u} units x {w} "
              f"clocks = {rep['cycle_clocks']} clocks = {rep['cycle_us']:.4g} us a cycle "
              "(report: 192 us)")
    used = rep["units_used"]
    con.print(f"alpha.dda uses {st['integrators']}/{used['integrators_of']} integrators and "
              f"{st['servos']}/{used['servos_of']} servos (report, Figure 27: 30 and 13)")
    con.print(f"slew: predicted {st['predicted_dps']:.1f} deg/s ({ALPHA_INC_DEG:g} deg a cycle; "
              "report 130: 0.025 deg), "
              f"measured on {st['engine']} {st['measured_dps']:.1f} deg/s over "
              f"{st['ramp_cycles']} cycles ({100 * (st['ratio'] - 1):+.1f} %): "
              + ("PASS" if abs(st["ratio"] - 1) <= SLEW_TOLERANCE else "FAIL")
              + " (within 5 %)")
