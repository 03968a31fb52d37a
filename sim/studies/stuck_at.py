"""The gate-level stuck-at fault campaign of ``alpha69 faults``: what one failed gate of a machine
(the whole-number computer, report Section V.4, Figure 29; the DDA, Section V.3, Figure 28) does
to the alpha it computes, over a flight that moves the machine (by default the FC-3 pull-up from
trim through its peak, ``lane_flights.DEFAULT_FLIGHT``).

Every fault site of the TTL netlist is held at 0 and at 1: each cell's output and each cell's
input pins (``sim.engines.lanes.sites``: ``("out", k, v)``, ``("pin", k, v)``). Equivalent
faults are collapsed first (``sites.collapse``: the lane engine's rules, stated in the report);
one lane runs each class's representative, and its result is every member's. A batch of lanes
flies the flight once (``lane_flights.fly_batch``): lane 0 fault-free, each other lane one
fault, compared with lane 0 and classified:

- ``overrun``: in some frame the program did not reach its idle loop before the next 20 ms
  interrupt (a frame overrun, or a hang), where the fault-free machine did;
- ``stuck``: the alpha D/A word never changes and differs from the fault-free one, which
  changes or sits elsewhere than at zero or a full-scale word;
- ``alpha wrong``: alpha more than 0.1 deg from the fault-free alpha at some step, silently;
- ``no effect``: none of these (alpha within 0.1 deg at every step);

and the first step (WNC: frame; DDA: cycle) and time at which alpha left the fault-free value by
more than 0.1 deg. A step is the machine's own: a frame's alpha word, or the DDA's D/A word at
every cycle end. The memories (the MOS parts) have no stuck-at sites; a machine without a
deadline (the DDA) has no overrun class. ``run_batch`` is a plain module-level function of one
picklable task, so the sweep runner (``sim.studies.sweep``) runs batches in local processes or
on a Dask cluster, one JSON line per batch as it finishes.
"""

from __future__ import annotations

import functools
import math
import random
import time

import numpy as np

from alpha69.errors import UserError, clip
from alpha69.rtl.synth.netlist import unit_path
from alpha69.sim.engines.lanes import sites as lane_sites
from alpha69.sim.machines import machine as descriptor
from alpha69.sim.studies import lane_flights as lf

__all__ = ["CLASSES", "ALPHA_TOLERANCE_DEG", "KIND", "fault_key", "parse_key", "classes",
           "parse_sites", "choose", "batches", "run_batch", "classify", "describe", "unit_of",
           "meta", "expand"]

CLASSES = ("no effect", "alpha wrong", "stuck", "overrun")
ALPHA_TOLERANCE_DEG = lf.THRESHOLD_DEG
KIND = "stuck-at"


def fault_key(f) -> str:
    """``("pin", 12, 1)`` -> ``"pin:12/1"`` (the results' keys and ``--site``'s form)."""
    kind, k, v = f
    return f"{kind}:{k}/{v}"


def parse_key(text: str) -> tuple:
    kind, rest = text.split(":")
    k, v = rest.split("/")
    return (kind, int(k), int(v))


@functools.lru_cache(maxsize=2)
def _classes(machine: str):
    d = lf.design(machine)
    rep = lane_sites.collapse(d)
    members: dict = {}
    for f in lane_sites.stuck_at_faults(d):
        members.setdefault(rep[f], []).append(f)
    return rep, members


def classes(machine: str) -> tuple[dict, dict]:
    """(fault -> its class representative, representative -> its members in site order)."""
    return _classes(machine)


def parse_sites(texts, machine: str) -> list[tuple]:
    """``--site`` values: ``out:K`` or ``pin:K`` (both stuck values) or ``out:K/V``; an unknown
    site is one line naming the ranges."""
    d = lf.design(machine)
    n_out, n_pin = len(d.cells), len(lane_sites.pin_sites(d))
    ranges = (f"the {machine.upper()} netlist has output sites out:1 to out:{n_out} (its cells) "
              f"and input-pin sites pin:1 to pin:{n_pin}, each stuck at /0 or /1")
    out = []
    for text in texts:
        try:
            kind, rest = text.split(":")
            k, _, v = rest.partition("/")
            k, values = int(k), ((int(v),) if v else (0, 1))
        except ValueError:
            raise UserError(f"--site {clip(text)!r}: expected out:K, pin:K, out:K/V or "
                            f"pin:K/V ({ranges})") from None
        top = {"out": n_out, "pin": n_pin}.get(kind)
        if top is None or not 1 <= k <= top or any(x not in (0, 1) for x in values):
            raise UserError(f"--site {clip(text)!r}: no such fault site ({ranges})")
        out += [(kind, k, x) for x in values]
    return out


def choose(machine: str, sites=None, sample=None, seed: int = 1) -> list[tuple]:
    """The faults a campaign runs: ``sites`` (``parse_sites``), a random ``sample`` of that many
    faults, or every fault."""
    rep, members = classes(machine)
    every = [f for ms in members.values() for f in ms]
    every.sort(key=lambda f: (f[0] != "out", f[1], f[2]))
    if sites:
        return list(dict.fromkeys(sites))
    if sample and sample < len(every):
        return sorted(random.Random(seed).sample(every, sample),
                      key=lambda f: (f[0] != "out", f[1], f[2]))
    return every


def batches(meta_: dict, faults, done: set, lanes: int) -> list[tuple[str, dict]]:
    """The representatives of ``faults``' classes not yet in ``done`` (keys), in batches of
    ``lanes - 1`` (lane 0 is fault-free): sweep tasks named by their first fault, each the
    campaign's flight and its faults."""
    rep, _ = classes(meta_["machine"])
    todo = [r for r in dict.fromkeys(rep[f] for f in faults) if fault_key(r) not in done]
    spec = {k: meta_[k] for k in ("machine", "fc", "maneuver", "seconds")}
    per = lanes - 1
    return [(f"batch:{fault_key(todo[i])}+{len(todo[i:i + per])}",
             {**spec, "faults": [list(f) for f in todo[i:i + per]]})
            for i in range(0, len(todo), per)]


def classify(ref, run, rails, clock_hz: float) -> dict:
    """A faulty lane's ``run`` against the fault-free lane ``ref``: its class, worst alpha error
    (deg), the first step and time (s) at which alpha left the fault-free value by more than the
    threshold, and the frames it overran."""
    a, b = ref.detail["steps"][1], run.detail["steps"][1]
    n = min(len(a), len(b))
    err = float(np.max(np.degrees(np.abs(np.asarray(b[:n]) - np.asarray(a[:n]))))) if n \
        else math.inf
    if len(b) < len(a):
        err = math.inf
    bad = lf.departures(ref, run)
    first = int(bad[0]) if len(bad) else None
    overruns = sum(1 for r, g in zip(ref.busy, run.busy) if r is not None and g is None)
    words, ref_words = run.detail["alpha_words"], ref.detail["alpha_words"]
    frozen = len(set(words)) == 1 and words != ref_words
    if overruns:
        cls = "overrun"
    elif frozen and (len(set(ref_words)) > 1 or words[0] in rails):
        cls = "stuck"
    elif err > ALPHA_TOLERANCE_DEG + lf.EPS_DEG:
        cls = "alpha wrong"
    else:
        cls = "no effect"
    return {"class": cls, "alpha_error_deg": err if math.isfinite(err) else None,
            "first_wrong_step": first,
            "first_wrong_s": (float(ref.detail["steps"][0][first] / clock_hz)
                              if first is not None else None),
            "overrun_frames": overruns}


def run_batch(task: dict) -> dict:
    """One batch: ``task`` = the flight (``machine``, ``fc``, ``maneuver``, ``seconds``) and
    ``faults`` (``[kind, site, value]`` each); the class of each fault, and the pass's speed."""
    t0 = time.perf_counter()
    faults = [tuple(f) for f in task["faults"]]
    runs = lf.fly_batch(task, faults)
    m = lf.scenario(task)[0]
    ref = runs[0]
    out = {fault_key(f): classify(ref, run, m.rails, m.clock_hz)
           for f, run in zip(faults, runs[1:])}
    eng = lf.lane_engine(m.name, len(faults) + 1)
    return {"faults": out, "lanes": len(faults) + 1, "wall_s": time.perf_counter() - t0,
            "lane_clocks_per_second": getattr(eng, "lane_clocks_per_second", 0.0)}


def describe(machine: str, fault) -> str:
    """One line naming a fault: its cell, pin and net (``sites.describe``)."""
    return lane_sites.describe(lf.design(machine), fault)


def unit_of(machine: str, fault) -> str:
    """The unit of the machine's block diagram a fault is in (the cell of its output or pin)."""
    d = lf.design(machine)
    kind, k, _ = fault
    site = k if kind == "out" else lane_sites.pin_sites(d)[k - 1][0]
    return descriptor(machine).rtl.unit_of(unit_path(d.cells[site - 1].name))


def meta(machine: str, fc: int, maneuver: str, seconds: float) -> dict:
    """What a stuck-at campaign's results depend on (the first entry of its results file)."""
    rep, members = classes(machine)
    return {"kind": KIND, "machine": machine, "fc": fc, "maneuver": maneuver,
            "seconds": float(seconds), "netlist": lf.netlist_hash(machine),
            "program": lf.program_hash(machine), "faults": len(rep), "classes": len(members)}


def expand(machine: str, done: dict) -> dict:
    """Every fault's result (key -> result) from the representatives' results ``done`` (the
    batches' ``faults``): each class's result applies to all its members."""
    _, members = classes(machine)
    out = {}
    for r, ms in members.items():
        res = done.get(fault_key(r))
        if res is not None:
            for f in ms:
                out[fault_key(f)] = res
    return out
