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

The memories (the MOS parts: program ROM and scratchpad) have no fault sites. The DDA (report
Section V.3, Figure 28) runs the same way with its alpha patch (``machine="dda"``): it has no
frame deadline, so a DDA fault is never an overrun. ``run_fault`` is a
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
# D/A words of an output at zero or a full scale (16-bit WNC words, 20-bit DDA words)
RAILS = {"wnc": (0x0000, 0x7FFF, 0x8000, 0xFFFF), "dda": (0, 0x7FFFF, 0x80000, 0xFFFFF)}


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
def _dda_scenario(fc: int, maneuver: str, frames: int):
    """The DDA's alpha patch and its A/D events for ``frames`` frames of a flight."""
    from alpha69.asm.patch import assemble_patch
    from alpha69.firmware.alpha_dda import build_patch, default_fit
    from alpha69.sim import run_dda
    from alpha69.sim.run import FRAME_S
    raw = run_dda.fly_raw(fc, maneuver, frames * FRAME_S + 0.1, "none", None, 1, None)
    f = default_fit()
    patch = build_patch(f, run_dda.reset_point(raw))
    cp = assemble_patch(patch.text, "alpha.dda")
    frame_cycles = FRAME_S / run_dda.CYCLE_SECONDS
    cycles = int(math.ceil(frames * frame_cycles)) + 2
    return cp, cycles, run_dda.ad_events(patch, raw, cycles), frame_cycles


@functools.lru_cache(maxsize=1)
def _dda_engine():
    from alpha69.sim.engines.gates import DDAGatesEngine
    return DDAGatesEngine(faults=True)


def _run_dda(fc, maneuver, frames, site, value) -> dict:
    """The DDA's alpha D/A word at every frame end (as sim.run_dda samples it); no deadline:
    the DDA has no frames, so ``busy`` is empty and a DDA fault is never an overrun."""
    from alpha69.firmware.alpha_dda import ALPHA_FS
    cp, cycles, ad, frame_cycles = _dda_scenario(fc, maneuver, frames)
    eng = _dda_engine()
    eng.fault_site = (site, value)
    res = eng.run(cp.program, cycles=cycles, ad=ad, records=False)
    words = [int(d[0]) for d in res.da]
    idx = [min(len(words) - 1, int(round(k * frame_cycles)) + 1) for k in range(frames)]
    words = [words[i] & 0xFFFFF for i in idx]
    alpha = [((w ^ 0x80000) - 0x80000) * ALPHA_FS / (1 << 19) for w in words]
    return {"alpha": alpha, "words": words, "busy": [],
            "clocks_per_second": res.clocks_per_second}


@functools.lru_cache(maxsize=4)
def _reference(fc, maneuver, frames, machine="wnc") -> dict:
    return (_run if machine == "wnc" else _run_dda)(fc, maneuver, frames, 0, 0)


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
    if frozen and (len(set(ref["words"])) > 1 or got["words"][0] in RAILS[machine]):
        return "stuck", err
    if err > ALPHA_TOLERANCE_DEG:
        return "alpha wrong", err
    return "no effect", err


def run_fault(task: dict) -> dict:
    """One fault: ``task`` = {site, value, fc, maneuver, frames[, machine]}; a JSON-able
    result."""
    args = (task["fc"], task["maneuver"], task["frames"])
    machine = task.get("machine", "wnc")
    ref = _reference(*args, machine)
    got = (_run if machine == "wnc" else _run_dda)(*args, task["site"], task["value"])
    cls, err = classify(ref, got, machine)
    return {"class": cls, "alpha_error_deg": err if math.isfinite(err) else None,
            "overrun_frames": sum(1 for r, g in zip(ref["busy"], got["busy"])
                                  if r is not None and g is None),
            "alpha_words": got["words"], "clocks_per_second": got["clocks_per_second"]}


def site_table(machine: str = "wnc"):
    """The fault-site netlist of ``machine`` (``sites[k - 1]`` is the cell of site ``k``)."""
    from alpha69.rtl.synth import synthesise
    from alpha69.rtl.synth.faults import fault_netlist
    return fault_netlist(synthesise(machine).netlist_text)


def tasks(sites, fc: int, maneuver: str, frames: int,
          machine: str = "wnc") -> list[tuple[str, dict]]:
    """Sweep tasks ``site/value`` for every site in ``sites``, stuck at 0 and at 1."""
    extra = {} if machine == "wnc" else {"machine": machine}
    return [(f"{s}/{v}", {"site": s, "value": v, "fc": fc, "maneuver": maneuver,
                          "frames": frames, **extra}) for s in sites for v in (0, 1)]
