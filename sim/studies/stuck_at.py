"""The gate-level stuck-at fault campaign of ``alpha69 faults``: what one failed gate of a machine
(the whole-number computer, report Section V.4, Figure 29; the DDA, Section V.3, Figure 28) does
to the alpha it computes.

Every gate and flip-flop output of the netlist (``rtl.synth.faults``: one compiled model, the
fault chosen at run time) is held at 0 and at 1 in turn while the alpha program (firmware/alpha.s)
flies a segment (default: FC-3 pull-up) for ``frames`` 20 ms frames; each faulty run is compared
with the fault-free run of the same model and classified:

- ``overrun``: in some frame the program did not reach its idle loop before the next 20 ms
  interrupt (a frame overrun, or a hang), where the fault-free machine did;
- ``stuck``: the alpha D/A word never changes and differs from the fault-free one, which
  changes or sits elsewhere than at zero or a full-scale word (the first frames of a flight
  start steady, so a frozen word that is plausible is counted as ``alpha wrong`` instead);
- ``alpha wrong``: alpha differs by more than 0.1 deg in some frame, silently;
- ``no effect``: none of these (alpha within 0.1 deg in every frame).

The memories (the MOS parts) have no fault sites. A machine without a deadline (the DDA) has
no overrun class. ``run_fault`` is a plain module-level function of one picklable task, so the
project's sweep runner (``sim.studies.sweep.run_sweep``) runs the campaign in local processes or
on a Dask cluster, appending each result as it finishes (an interrupted campaign resumes where
it stopped).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from alpha69.rtl.synth import synthesise
from alpha69.rtl.synth.faults import fault_netlist
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly
from alpha69.sim.loop.metrics import FAULT_THRESHOLD_DEG
from alpha69.sim.machines import machine as descriptor
from alpha69.sim.world.channels import G

__all__ = ["CLASSES", "ALPHA_TOLERANCE_DEG", "run_fault", "tasks", "classify", "site_table",
           "window"]

CLASSES = ("no effect", "alpha wrong", "stuck", "overrun")
ALPHA_TOLERANCE_DEG = FAULT_THRESHOLD_DEG
EXTRA_S = 0.1             # flown beyond the last frame (the record covers it with margin)


@functools.lru_cache(maxsize=4)
def _scenario(machine: str, fc: int, maneuver: str, frames: int):
    """The machine's alpha program and the flight it flies (once per process)."""
    m = descriptor(machine)
    return m, m.program(), fly(FlightSpec(fc, maneuver, frames * SAMPLE_S + EXTRA_S))


def window(machine: str, fc: int, maneuver: str, frames: int) -> dict:
    """What the campaign's flight does in the frames it measures: its length (s) and the range
    of true alpha (deg) and of Az (g) there, so a report says whether the manoeuvre is in it."""
    _, _, raw = _scenario(machine, fc, maneuver, frames)
    seconds = frames * SAMPLE_S
    inside = raw["t"] <= seconds + 1e-9
    alpha, az = np.degrees(raw["alpha"][inside]), raw["az"][inside] / G
    return {"seconds": seconds, "alpha_deg": (float(alpha.min()), float(alpha.max())),
            "az_g": (float(az.min()), float(az.max()))}


@functools.lru_cache(maxsize=2)
def _engine(machine: str):
    return descriptor(machine).engine("gates", faults=True)


def _run(machine, fc, maneuver, frames, site, value) -> dict:
    """alpha at every frame of the flight with stuck-at fault ``site``/``value`` (site 0: none)."""
    m, prog, raw = _scenario(machine, fc, maneuver, frames)
    eng = _engine(machine)
    eng.fault_site = (site, value)
    run = m.fly(prog, raw, eng, fc=fc, maneuver=maneuver, frames=frames)
    return {"alpha": [float(a) for a in run.outputs["ALPHA"]],
            "words": [int(w) for w in m.alpha_words(run)],
            "busy": list(run.busy) if m.deadline else [],
            "clocks_per_second": run.clocks_per_second}


@functools.lru_cache(maxsize=4)
def _reference(fc, maneuver, frames, machine="wnc") -> dict:
    return _run(machine, fc, maneuver, frames, 0, 0)


def classify(ref: dict, got: dict, machine: str = "wnc") -> tuple[str, float]:
    """The class of a faulty run against the fault-free one, and its worst alpha error (deg)."""
    a, b = np.asarray(ref["alpha"]), np.asarray(got["alpha"])
    n = min(len(a), len(b))
    err = float(np.max(np.abs(np.degrees(a[:n] - b[:n])))) if n else math.inf
    if len(b) < len(a):
        err = math.inf
    if any(r is not None and g is None for r, g in zip(ref["busy"], got["busy"])):
        return "overrun", err
    frozen = len(set(got["words"])) == 1 and got["words"] != ref["words"]
    if frozen and (len(set(ref["words"])) > 1 or got["words"][0] in descriptor(machine).rails):
        return "stuck", err
    if err > ALPHA_TOLERANCE_DEG:
        return "alpha wrong", err
    return "no effect", err


def run_fault(task: dict) -> dict:
    """One fault: ``task`` = {machine, site, value, fc, maneuver, frames}; a JSON-able result."""
    args = (task["fc"], task["maneuver"], task["frames"])
    machine = task["machine"]
    ref = _reference(*args, machine)
    got = _run(machine, *args, task["site"], task["value"])
    cls, err = classify(ref, got, machine)
    return {"class": cls, "alpha_error_deg": err if math.isfinite(err) else None,
            "overrun_frames": sum(1 for r, g in zip(ref["busy"], got["busy"])
                                  if r is not None and g is None),
            "alpha_words": got["words"], "clocks_per_second": got["clocks_per_second"]}


def site_table(machine: str = "wnc"):
    """The fault-site netlist of ``machine`` (``sites[k - 1]`` is the cell of site ``k``)."""
    return fault_netlist(synthesise(descriptor(machine).rtl).netlist_text)


def tasks(sites, fc: int, maneuver: str, frames: int,
          machine: str = "wnc") -> list[tuple[str, dict]]:
    """Sweep tasks ``site/value`` for every site in ``sites``, stuck at 0 and at 1."""
    return [(f"{s}/{v}", {"site": s, "value": v, "fc": fc, "maneuver": maneuver,
                          "frames": frames, "machine": machine}) for s in sites for v in (0, 1)]
