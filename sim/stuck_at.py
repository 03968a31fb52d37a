"""The gate-level stuck-at fault campaign of ``alpha69 faults``: what one failed gate of the
whole-number computer (report Section V.4, Figure 29) does to the alpha it computes.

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

The memories (the MOS parts: program ROM and scratchpad) have no fault sites. ``run_fault`` is a
plain module-level function of one picklable task, so the project's sweep runner
(``sim.sweep.run_sweep``) runs the campaign in local processes or on a Dask cluster, appending
each result as it finishes (an interrupted campaign resumes where it stopped).
"""

from __future__ import annotations

import functools
import math

import numpy as np

__all__ = ["CLASSES", "ALPHA_TOLERANCE_DEG", "run_fault", "tasks", "classify", "site_table"]

CLASSES = ("no effect", "alpha wrong", "stuck", "overrun")
ALPHA_TOLERANCE_DEG = 0.1
RAILS = (0x0000, 0x7FFF, 0x8000, 0xFFFF)     # D/A words of an output at zero or a full scale


@functools.lru_cache(maxsize=4)
def _scenario(fc: int, maneuver: str, frames: int):
    """The alpha program and its inputs for ``frames`` frames of a flight (once per process)."""
    from alpha69.firmware.interface import build
    from alpha69.isa.golden import IOSchedule
    from alpha69.isa.tables import FRAME_CLOCKS
    from alpha69.sim import run as runmod
    prog, _ = build(None)
    rec = runmod.fly_segment(fc, maneuver, frames * runmod.FRAME_S + 0.1, "none", None, 1, None)
    words = {k: v[:frames] for k, v in prog.input_words(rec).items()}
    scratch = prog.initial_scratchpad(words)
    io = IOSchedule(prog.schedule(words, FRAME_CLOCKS))
    return prog, scratch, io


@functools.lru_cache(maxsize=1)
def _engine():
    from alpha69.sim.engines.gates import GatesEngine
    return GatesEngine(faults=True)


def _run(fc, maneuver, frames, site, value) -> dict:
    prog, scratch, io = _scenario(fc, maneuver, frames)
    eng = _engine()
    eng.fault_site = (site, value)
    res = eng.run(prog.image.rom, scratch, frames=frames + 1, io=io, readout=prog.readout,
                  trace=False, watch_pc=prog.idle)
    alpha = prog.decode_outputs(res.frames)["ALPHA"]
    col = list(prog.outputs).index("ALPHA")
    return {"alpha": [float(a) for a in alpha], "words": [f[col] for f in res.frames],
            "busy": list(res.busy[:frames]), "clocks_per_second": res.clocks_per_second}


@functools.lru_cache(maxsize=4)
def _reference(fc, maneuver, frames) -> dict:
    return _run(fc, maneuver, frames, 0, 0)


def classify(ref: dict, got: dict) -> tuple[str, float]:
    """The class of a faulty run against the fault-free one, and its worst alpha error (deg)."""
    a, b = np.asarray(ref["alpha"]), np.asarray(got["alpha"])
    n = min(len(a), len(b))
    err = float(np.max(np.abs(np.degrees(a[:n] - b[:n])))) if n else math.inf
    if len(b) < len(a):
        err = math.inf
    if any(r is not None and g is None for r, g in zip(ref["busy"], got["busy"])):
        return "overrun", err
    frozen = len(set(got["words"])) == 1 and got["words"] != ref["words"]
    if frozen and (len(set(ref["words"])) > 1 or got["words"][0] in RAILS):
        return "stuck", err
    if err > ALPHA_TOLERANCE_DEG:
        return "alpha wrong", err
    return "no effect", err


def run_fault(task: dict) -> dict:
    """One fault: ``task`` = {site, value, fc, maneuver, frames}; a JSON-able result."""
    args = (task["fc"], task["maneuver"], task["frames"])
    ref = _reference(*args)
    got = _run(*args, task["site"], task["value"])
    cls, err = classify(ref, got)
    return {"class": cls, "alpha_error_deg": err if math.isfinite(err) else None,
            "overrun_frames": sum(1 for r, g in zip(ref["busy"], got["busy"])
                                  if r is not None and g is None),
            "alpha_words": got["words"], "clocks_per_second": got["clocks_per_second"]}


def site_table():
    """The WNC's fault-site netlist (``sites[k - 1]`` is the cell of site ``k``)."""
    from alpha69.rtl.synth import synthesise
    from alpha69.rtl.synth.faults import fault_netlist
    return fault_netlist(synthesise("wnc").netlist_text)


def tasks(sites, fc: int, maneuver: str, frames: int) -> list[tuple[str, dict]]:
    """Sweep tasks ``site/value`` for every site in ``sites``, stuck at 0 and at 1."""
    return [(f"{s}/{v}", {"site": s, "value": v, "fc": fc, "maneuver": maneuver,
                          "frames": frames}) for s in sites for v in (0, 1)]
