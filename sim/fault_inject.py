"""Fault injection on both machines and the campaign (report Section V.3.3 and V.4.1: "If an
error is made in a DDA ... it remains in"; the whole-number computer "will be corrected the
next cycle").

A fault run flies one flight twice on the golden model of a machine, without and with one fault,
and measures how far and how long the machine's alpha departs from its fault-free alpha:

- DDA, on any engine (the RTL's upset inputs, ``isa.dda.golden`` "Upsets"): a wrong increment
  out of a unit, or a flipped bit of a unit's Y or R register as it is written back, at a clock;
  with or without the periodic reset-and-slew and the check points (D18);
- WNC, on the golden model: a flipped bit of a scratchpad word at the start of a frame (the
  interrupt has just restarted the program), through ``isa.golden.Machine``'s frame hook, or of
  the accumulator (A) or the M-Q register at the first word boundary at or after a clock (its
  word hook).

``fault_run(spec)`` is the campaign's per-run function: plain, module-level and picklable, for
``sim.sweep.run_sweep`` (results written as they come).
"""

from __future__ import annotations

import random

import numpy as np

from . import run as runmod
from . import run_dda

__all__ = ["fault_run", "campaign_specs", "summarize", "THRESHOLD_DEG", "WNC_WORDS",
           "WNC_REGISTERS"]

THRESHOLD_DEG = 0.1        # "goes wrong": more than 0.1 degree from the fault-free alpha
# scratchpad words of alpha.s that carry state from frame to frame or are this frame's inputs
WNC_WORDS = ("AZ", "AX", "VT", "HD", "MA", "QB", "DE", "ALPHA", "ALPHAI", "WT", "VP", "VD")
# the registers (the index register X is scratchpad word 31's, a word fault)
WNC_REGISTERS = {"A": "a", "MQ": "mq"}

_CACHE: dict = {}


def _flight(fc, maneuver, seconds, seed=1):
    key = (fc, maneuver, seconds, seed)
    if key not in _CACHE:
        raw = run_dda.fly_raw(fc, maneuver, seconds, "none", None, seed, None)
        _CACHE[key] = (raw, runmod.frame_samples(raw))
    return _CACHE[key]


def _dda_alpha(fc, maneuver, seconds, fault=None, reload_every_s=None, check=False,
               engine="verilator", max_cycles=None):
    from alpha69.firmware.alpha_dda import default_fit
    from alpha69.sim.engines import get_engine
    raw, rec = _flight(fc, maneuver, seconds)
    if "fit" not in _CACHE:
        _CACHE["fit"] = default_fit()
    seg = runmod.Segment(fc, maneuver, rec, {})
    run_dda.run_dda_segment(seg, raw, get_engine(engine, machine="dda"), _CACHE["fit"],
                            reload_every_s=reload_every_s, check=check,
                            faults=[fault] if fault else (), max_cycles=max_cycles)
    return seg


class _FaultyWNC:
    """The WNC golden model with one bit flipped: scratchpad word ``addr`` at the start of
    ``frame``, or (``register`` "a" or "mq") a register at the first word boundary at or after
    clock ``clock``."""

    def __init__(self, addr, bit, frame, register=None, clock=None):
        self.addr, self.bit, self.frame = addr, bit, frame
        self.register, self.clock = register, clock

    def run(self, rom, scratch=None, *, frames, io=None, readout=None, watch_pc=None, **_):
        from alpha69.isa.golden import Machine
        from alpha69.isa.tables import FRAME_CLOCKS
        from .engines.common import RunResult
        m = Machine(rom, scratch)
        got = []
        seen = {}

        def watch(r):                    # the frame's busy time: the idle loop's first fetch
            if r.kind == "retire" and r.pc == watch_pc:
                seen.setdefault(r.clock // FRAME_CLOCKS, r.clock % FRAME_CLOCKS)

        def hook(k, mach):
            if k >= 1 and readout:
                got.append([mach.read(a) for a in readout])
            if k == self.frame and self.register is None:
                mach.mem[self.addr] ^= 1 << self.bit

        pending = [self.register is not None]

        def word(mach):
            if pending[0] and mach.clock >= self.clock:
                setattr(mach, self.register, getattr(mach, self.register) ^ (1 << self.bit))
                pending[0] = False

        m.run(frames=frames, io=io, frame_hook=hook, trace=watch,
              word_hook=word if self.register is not None else None)
        if pending[0] or (self.register is None and not 0 <= self.frame < frames):
            from alpha69.errors import UserError
            when = (f"clock {self.clock}" if self.register is not None
                    else f"frame {self.frame}")
            raise UserError(f"--inject: the fault at {when} is after the flight's end "
                            f"({frames} frames, {frames * 40_000} clocks)")
        return RunResult([], m.state(), got, 0.0, "golden+fault",
                         [seen.get(k) for k in range(len(got))])


def _wnc_alpha(fc, maneuver, seconds, fault=None):
    from alpha69.firmware.interface import build
    from alpha69.sim.engines import get_engine
    if "wnc" not in _CACHE:
        _CACHE["wnc"] = build()[0]
    prog = _CACHE["wnc"]
    _, rec = _flight(fc, maneuver, seconds)
    seg = runmod.Segment(fc, maneuver, rec, prog.input_words(rec))
    if fault and fault[0] in WNC_REGISTERS:
        reg, bit, clock = fault
        engine = _FaultyWNC(None, bit, None, WNC_REGISTERS[reg], clock)
    elif fault:
        name, bit, frame = fault
        engine = _FaultyWNC(prog.image.symbols[name].value if name not in prog.inputs
                            else prog.inputs[name][0], bit, frame)
        engine.addr = int(engine.addr)
    else:
        engine = get_engine("golden")
    runmod.run_segment(prog, seg, engine)
    return seg


def _departure(t, clean, faulty, t_fault):
    d = np.degrees(np.abs(np.asarray(faulty) - np.asarray(clean)))
    after = t >= t_fault
    bad = after & (d > THRESHOLD_DEG)
    if not bad.any():
        return {"peak_deg": float(d[after].max()) if after.any() else 0.0, "wrong_s": 0.0,
                "recovered": True, "recovered_after_s": 0.0, "final_deg": float(d[-1])}
    last_bad = t[np.flatnonzero(bad)[-1]]
    recovered = bool(d[-1] <= THRESHOLD_DEG and last_bad < t[-1] - 0.2)
    return {"peak_deg": float(d[after].max()), "wrong_s": float(bad.sum() * runmod.FRAME_S),
            "recovered": recovered,
            "recovered_after_s": float(last_bad - t_fault) if recovered else None,
            "final_deg": float(d[-1])}


def fault_run(spec: dict) -> dict:
    """One fault experiment. ``spec``: machine ("dda"/"wnc"), fc, maneuver, seconds, t_fault
    (s); DDA: kind (inc/y/r), unit (name), bit, reload_every_s; WNC: word, bit."""
    fc, man, secs, tf = spec["fc"], spec["maneuver"], spec["seconds"], spec["t_fault"]
    if spec["machine"] == "dda":
        rel, chk = spec.get("reload_every_s"), bool(spec.get("check_points"))
        eng = spec.get("engine", "verilator")
        key = ("clean-dda", fc, man, secs, rel, chk, eng)
        if key not in _CACHE:
            _CACHE[key] = _dda_alpha(fc, man, secs, reload_every_s=rel, check=chk, engine=eng)
        clean = _CACHE[key]
        cycle = int(round(tf / 192e-6)) + 1
        fault = (spec["kind"], spec["unit"], cycle, spec.get("bit", 0))
        bad = _dda_alpha(fc, man, secs, fault, rel, chk, eng)
    else:
        key = ("clean-wnc", fc, man, secs)
        if key not in _CACHE:
            _CACHE[key] = _wnc_alpha(fc, man, secs)
        clean = _CACHE[key]
        frame = int(round(tf / runmod.FRAME_S))
        if spec["word"] in WNC_REGISTERS:           # at a clock (tf need not be a frame start)
            clock = int(round(tf * 2e6))
            bad = _wnc_alpha(fc, man, secs, (spec["word"], spec["bit"], clock))
            frame = clock // 40_000
        else:
            bad = _wnc_alpha(fc, man, secs, (spec["word"], spec["bit"], frame))
        tf = frame * runmod.FRAME_S
    out = _departure(clean.record["t"], clean.outputs["ALPHA"], bad.outputs["ALPHA"], tf)
    if spec["machine"] == "dda":
        # the machine's own state: every unit's Y back to the fault-free run's at the end?
        out["y_restored"] = bad.dda["final_y"] == clean.dda["final_y"]
        out["units_differing"] = sorted(k for k, v in bad.dda["final_y"].items()
                                        if clean.dda["final_y"][k] != v)
        # the s(alpha) chain's check point: the first cycle after the fault at which the
        # faulty machine's alpha is at its reset value again (D18)
        from alpha69.firmware.alpha_dda import ALPHA_FS
        words = np.rint(bad.dda["da"] / (ALPHA_FS / (1 << 19))).astype(np.int64)
        k_f = cycle
        hits = np.flatnonzero(words[k_f:] == bad.dda["alpha_y0"])
        out["alpha_check_point_s"] = float(hits[0] * 192e-6) if len(hits) else None
        if chk and len(hits):
            # both runs again, stopped two cycles after that check point: is every Y register
            # the fault-free run's there already (removed "within its period")?
            stop = k_f + int(hits[0]) + 2
            a = _dda_alpha(fc, man, secs, None, rel, chk, eng, max_cycles=stop)
            b = _dda_alpha(fc, man, secs, fault, rel, chk, eng, max_cycles=stop)
            out["y_restored_at_check_point"] = a.dda["final_y"] == b.dda["final_y"]
    if spec["machine"] == "wnc":
        d = np.degrees(np.abs(bad.outputs["ALPHA"] - clean.outputs["ALPHA"]))
        k0 = int(round(tf / runmod.FRAME_S))
        # frames until alpha is back within 0.1 deg for good (the readout of frame k is frame
        # k's result: 0 frames = corrected by the frame the fault was made in)
        later = np.flatnonzero(d[k0:] > THRESHOLD_DEG)
        out["frames_to_recover"] = int(later[-1] + 1) if len(later) else 0
    return {**spec, **out}


def campaign_specs(machine: str, n: int, seed: int = 1, fc: int = 3, maneuver: str = "doublet",
                   seconds: float = 6.0, reload_every_s=None, units=None,
                   check_points: bool = False) -> list[dict]:
    """``n`` random single-bit upsets (a register/scratchpad bit at a random time)."""
    rng = random.Random(seed)
    out = []
    for i in range(n):
        tf = round(rng.uniform(1.0, seconds - 2.0), 3)
        if machine == "dda":
            out.append({"machine": "dda", "fc": fc, "maneuver": maneuver, "seconds": seconds,
                        "t_fault": tf, "kind": rng.choice(("y", "r")),
                        "unit": rng.choice(units), "bit": rng.randrange(20),
                        "reload_every_s": reload_every_s, "check_points": check_points})
        else:
            out.append({"machine": "wnc", "fc": fc, "maneuver": maneuver, "seconds": seconds,
                        "t_fault": tf, "word": rng.choice(WNC_WORDS + tuple(WNC_REGISTERS)),
                        "bit": rng.randrange(16)})
    return out


def summarize(results) -> dict:
    rs = list(results)
    wrong = [r for r in rs if r["wrong_s"] > 0]
    return {"runs": len(rs), "went_wrong": len(wrong),
            "went_wrong_pct": 100.0 * len(wrong) / max(1, len(rs)),
            "recovered": sum(r["recovered"] for r in wrong),
            "mean_wrong_s": float(np.mean([r["wrong_s"] for r in wrong])) if wrong else 0.0,
            "max_wrong_s": float(max((r["wrong_s"] for r in wrong), default=0.0))}

