"""What both lane-parallel campaigns share (``alpha69 faults``, ``alpha69 upsets``; report
Section V.4.1, the fault comparison): one flight flown on many copies of a machine's gate
netlist at once (``sim.engines.lanes``), lane 0 fault-free and every other lane with its own
fault, each lane's alpha compared with lane 0's at every step the machine computes in (the
whole-number computer's 20 ms frames, the DDA's 192 us cycles).

- :func:`check_lanes`: the ``--lanes`` range (one line naming it and why); :func:`check_machine`:
  a machine with a lane engine (its descriptor's ``lane_engine``);
- :func:`fly_batch`: a batch of lanes flown, one ``FlightRun`` per lane (per process, the
  program, the flight and the engine are made once);
- :func:`departures`: the steps at which a lane's alpha is more than 0.1 deg from lane 0's;
- :func:`window`: what the flight does (true alpha and Az), for the reports;
- :func:`results_file`, :func:`check_meta`: the campaigns' JSON-lines files, named by what
  produced them and refused when they hold another campaign.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import os
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.rtl.synth import synthesise
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly
from alpha69.sim.loop.metrics import FAULT_THRESHOLD_DEG
from alpha69.sim.machines import machine as descriptor, machines
from alpha69.sim.studies.sweep import load_results, run_sweep
from alpha69.sim.world.channels import G

__all__ = ["LANE_WIDTHS", "MAX_LANES", "DEFAULT_FLIGHT", "THRESHOLD_DEG", "EPS_DEG", "check_lanes",
           "check_machine", "lane_engine", "scenario", "fly_batch", "departures", "window",
           "netlist_hash", "results_file", "check_meta", "flight_label", "load_campaign"]

LANE_WIDTHS = (64, 128, 256, 512)     # the lane engine's words: 64-bit, 128/256/512-bit vectors
MAX_LANES = LANE_WIDTHS[-1]
THRESHOLD_DEG = FAULT_THRESHOLD_DEG
EPS_DEG = 1e-9        # four DDA increments are 0.1 deg to rounding: not "more than 0.1 deg"
# FC-3 pull-up from trim (the stick moves at 1.0 s) through its peak (alpha 5.7 deg, Az -6.7 g
# at 1.88 s): 2.0 s, 101 frames of 20 ms (sim/world/maneuvers.py's pullup)
DEFAULT_FLIGHT = {"fc": 3, "maneuver": "pullup", "seconds": 2.0}


def check_lanes(n: int) -> int:
    """``--lanes N``: 2 to 512 (lane 0 is the fault-free copy each faulty lane is compared with,
    so one fault needs two lanes; the widest lane word is 512 bits)."""
    if not 2 <= n <= MAX_LANES:
        raise UserError(f"--lanes {n}: give 2 to {MAX_LANES} (lane 0 is the fault-free copy "
                        f"every other lane is compared with, and the lane engine's widest word "
                        f"is {MAX_LANES} bits)")
    return n


def _width(lanes: int) -> int:
    return next(w for w in LANE_WIDTHS if w >= lanes)


def lane_engine(machine: str, lanes: int):
    """The machine's lane engine of the narrowest word that holds ``lanes`` (once a process)."""
    return _lane_engine(machine, _width(lanes))


def check_machine(machine: str):
    """The descriptor of a machine the campaigns run on: one with a lane engine
    (``Machine.lane_engine``); one line naming those that have one otherwise."""
    m = descriptor(machine)
    if not m.lane_engine:
        able = [x.name for x in machines() if x.lane_engine]
        raise UserError(f"{m.title} has no lane-parallel gate engine, which the fault "
                        f"campaigns run on: --machine {' or '.join(able) or '(none has one)'}")
    return m


@functools.lru_cache(maxsize=8)
def _lane_engine(machine: str, width: int):
    module, cls = check_machine(machine).lane_engine.split(":")
    # deferred: the engine's module loads its compiled libraries (ctypes) when a batch runs
    return getattr(importlib.import_module(module), cls)(lanes=width)


def design(machine: str):
    """The parsed gate netlist of ``machine`` (fault sites, state bits)."""
    return lane_engine(machine, LANE_WIDTHS[0]).design


@functools.lru_cache(maxsize=8)
def _scenario(machine: str, fc: int, maneuver: str, seconds: float, check_points: bool):
    m = descriptor(machine)
    prog = m.program(**({"check_points": True} if check_points else {}))
    return m, prog, fly(FlightSpec(fc, maneuver, seconds))


def scenario(spec: dict):
    """(descriptor, program, flight record) of a campaign ``spec`` (``machine``, ``fc``,
    ``maneuver``, ``seconds``, optionally ``check_points``)."""
    return _scenario(spec["machine"], int(spec["fc"]), spec["maneuver"], float(spec["seconds"]),
                     bool(spec.get("check_points")))


def fly_batch(spec: dict, faults: list) -> list:
    """The flight of ``spec`` on one pass of lanes: lane 0 fault-free, lane i + 1 with
    ``faults[i]`` (a lane engine fault spec); one ``FlightRun`` per lane, lane 0 first."""
    m, prog, raw = scenario(spec)
    eng = lane_engine(m.name, len(faults) + 1)
    fopts = {"reload_every_s": spec["reload_every_s"]} if spec.get("reload_every_s") else {}
    return m.flight.fly_lanes(prog, raw, eng, [None] + list(faults), fc=spec["fc"],
                              maneuver=spec["maneuver"], **fopts)


def departures(ref, run, after_clock: int = -1) -> np.ndarray:
    """Indices of the steps (frames, cycles) read after ``after_clock`` at which ``run``'s alpha
    is more than the threshold from lane 0's (``ref``); a missing step counts as departed."""
    clocks, a = ref.detail["steps"]
    b = run.detail["steps"][1]
    n = min(len(a), len(b))
    d = np.full(len(a), np.inf)
    d[:n] = np.degrees(np.abs(np.asarray(b[:n]) - np.asarray(a[:n])))
    return np.flatnonzero((d > THRESHOLD_DEG + EPS_DEG) & (np.asarray(clocks) > after_clock))


def window(spec: dict) -> dict:
    """What the campaign's flight does: its length (s), the range of true alpha (deg) and of Az
    (g), and when alpha peaks, so a report says whether the manoeuvre is in it."""
    _, _, raw = scenario(spec)
    alpha, az = np.degrees(raw["alpha"]), raw["az"] / G
    k = int(np.argmax(np.abs(alpha - alpha[0])))
    return {"seconds": float(spec["seconds"]), "frames": int(spec["seconds"] / SAMPLE_S) + 1,
            "alpha_deg": (float(alpha.min()), float(alpha.max())),
            "az_g": (float(az.min()), float(az.max())), "peak_s": float(raw["t"][k])}


def flight_label(spec: dict) -> str:
    return f"FC-{spec['fc']} {spec['maneuver']}, {float(spec['seconds']):g} s"


@functools.lru_cache(maxsize=4)
def netlist_hash(machine: str) -> str:
    """The netlist's text, hashed: results stay valid while synthesis gives the same netlist."""
    try:
        text = synthesise(descriptor(machine).rtl).netlist_text
    except RuntimeError as exc:                 # Yosys missing or failing
        raise UserError(str(exc)) from None
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def program_hash(machine: str, check_points: bool = False) -> str:
    """The campaign's program (the alpha program or patch it flies), hashed: results of an
    older firmware are not results of this one."""
    m = descriptor(machine)
    prog = m.program(**({"check_points": True} if check_points else {}))
    return hashlib.sha256(m.fingerprint(prog).encode()).hexdigest()[:16]


def results_file(kind: str, meta: dict, folder="build/campaigns") -> Path:
    """The default results file of a campaign: named by its kind, machine, corrections,
    netlist, program and flight."""
    extra = "".join(f"-{k.replace('_', '')}" + ("" if isinstance(v, bool) else f"{v:g}")
                    for k, v in sorted(meta.get("options", {}).items()) if v)
    return Path(folder) / (f"{kind}-{meta['machine']}{extra}-{meta['netlist']}-"
                           f"{meta.get('program', 'p')}-fc{meta['fc']}-"
                           f"{meta['maneuver']}-{float(meta['seconds']):g}s.jsonl")


def _same(x):
    return x


def check_meta(path, meta: dict) -> dict:
    """The campaign's description as the first entry of its results file: written if the file
    has none, compared if it has one (a file of another campaign is refused, one line)."""
    have = load_results(path).get("meta")
    if have is None:
        run_sweep([("meta", meta)], _same, path, workers=1)
        return meta
    diff = [k for k in meta if have.get(k) != meta[k]]
    if diff:
        k = diff[0]
        if k not in have:       # the same kind, by an alpha69 that did not record k
            raise UserError(f"holds a campaign of an older alpha69 (its description has no "
                            f"{k!r}): give another --results, or remove it and run again",
                            file=os.fspath(path))
        raise UserError(f"holds another campaign ({k} {have.get(k)!r}, not {meta[k]!r}): give "
                        "another --results, or remove it", file=os.fspath(path))
    return have


def load_campaign(path) -> tuple[dict, dict, list]:
    """A campaign's results file: (its description, every result by key (the batches'
    ``faults`` or ``upsets`` merged), the batches' own figures (lanes, wall time, speed)); a
    file without a description is refused, one line."""
    done = load_results(path)
    meta = done.pop("meta", None)
    if meta is None:
        raise UserError("not a campaign's results file (no description entry): written by "
                        "alpha69 faults or alpha69 upsets", file=os.fspath(path))
    merged, passes = {}, []
    for r in done.values():
        if not isinstance(r, dict):
            continue
        merged.update(r.get("faults") or r.get("upsets") or {})
        passes.append({k: r.get(k) for k in ("lanes", "wall_s", "lane_clocks_per_second")})
    return meta, merged, passes
