"""The single-bit upset campaign of ``alpha69 upsets`` on the gate lanes (report Section V.4.1:
the DDA, "when an error goes in, it remains in" (V.3.3); the whole-number computer, "any error
caused by noise or power supply transient will be corrected the next cycle").

Each upset inverts one bit of the machine's writable state at one clock: a bit drawn uniformly
from every register bit a flip-flop of the netlist holds and every memory bit the machine
writes (``LaneTargets.parts`` of ``STATE_ROLES``: the registers, the scratchpad; the DDA's Y and
R shift registers, whole words and increment memory), so each part is hit by its share of the
state, at a clock drawn uniformly over the campaign's window (by default the stuck-at
campaign's flight, FC-3 pull-up 0-2 s); the flight then goes on for ``observe`` seconds more
(default 1 s, the DDA's reset period), so every upset is watched for at least that long. Not
state: the ROMs and the DDA's D/A map (read-only, written only through the load port), the
DDA's A/D memory (rewritten by the converter every cycle; the simulation writes it only when a
word changes) and the check port (simulation only). docs/interpretations.md G5.

One pass of lanes flies the flight once: lane 0 fault-free, each other lane one upset. A lane
is compared with lane 0 at every step (WNC frame, DDA cycle) read after its upset's clock:

- ``no effect``: alpha within 0.1 deg of the fault-free alpha at every step, and the machine's
  state at the end (scratchpad and registers; the DDA's Y, R, whole words, increments, D/A) the
  fault-free state;
- ``latent``: alpha within 0.1 deg throughout, but the state at the end differs (the error is
  in, not yet seen at the output);
- ``recovered``: alpha more than 0.1 deg off at some step, and within 0.1 deg again for good
  (the last ``RECOVERED_MARGIN_S`` of the flight included); time until recovered: from the
  upset's clock to the read of the first step after the last one off;
- ``not recovered``: off by more than 0.1 deg within the flight's last ``RECOVERED_MARGIN_S``.

Each upset is written in the one ``--inject`` language of both machines' RTL
(``rtl.upset_names``: ``ff:NAME:CLOCK:BIT``, ``mem:NAME:WORD:CLOCK:BIT``; the shift registers as
``mem:y_memory:UNIT:CLOCK:BIT``), through the lanes' map of the RTL's names
(``sim.engines.lanes.targets``), with the lane engine's run clock (the flip after the edge that
ends it, as on the RTL engines): ``alpha69 upsets --inject TEXT`` runs it again alone on the
lanes, ``alpha69 run --inject TEXT`` on the RTL engines. A results file holds texts of one
language (``INJECT`` in its description): one written before is refused, not mixed.
"""

from __future__ import annotations

import random
import time

import numpy as np

from alpha69.errors import UserError, clip
from alpha69.rtl.upset_names import text_of as upset_text
from alpha69.sim.engines.lanes.targets import lane_targets
from alpha69.sim.machines import machine as descriptor
from alpha69.sim.studies import lane_flights as lf

__all__ = ["CLASSES", "KIND", "INJECT", "RECOVERED_MARGIN_S", "STATE_ROLES", "state_parts",
           "draw", "text_of", "parse", "check_clocks", "run_batch", "classify", "meta", "batches",
           "flight_spec"]

CLASSES = ("no effect", "latent", "recovered", "not recovered")
KIND = "upsets"
RECOVERED_MARGIN_S = 0.2     # "recovered": within the threshold for at least the flight's last
# the writable state (``LaneTargets.parts`` roles): not the ROMs, the A/D words ("input") nor
# the DDA's check port ("check", a simulation-only register)
STATE_ROLES = ("flip-flops", "ram", "shift register")
OBSERVE_S = 1.0
# the language of the results' texts, in the campaign's description: a file of the netlist's
# names (dff:CELL:CLOCK, shift:NAME:CLOCK:BIT, before it) lacks it and is refused
INJECT = "ff:NAME:CLOCK:BIT, mem:NAME:WORD:CLOCK:BIT"


def state_parts(machine: str) -> list[tuple[str, int]]:
    """(part, bits) of the machine's writable state: its flip-flops together (every register
    bit a flip-flop holds), then each memory and shift register, as the reports count them."""
    parts = lane_targets(machine).parts(STATE_ROLES)
    flops = sum(p.bits for p in parts if p.role == "flip-flops")
    return [("flip-flops", flops)] + [(p.name, p.bits) for p in parts
                                      if p.role != "flip-flops"]


def draw(machine: str, count: int, seed: int, window_clocks: int) -> list[str]:
    """``count`` upsets (their ``--inject`` texts): a uniform state bit at a uniform clock of
    the window; the first ``n`` of a larger count are the same ``n`` (a campaign can be
    extended)."""
    t = lane_targets(machine)
    bits = t.state_size(STATE_ROLES)
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        i = rng.randrange(bits)
        out.append(upset_text(t.machine, t.state_bit(i, rng.randrange(window_clocks),
                                                     STATE_ROLES)))
    return out


def text_of(machine: str, target: tuple, clock: int) -> str:
    """The ``--inject`` text of a lane flip of ``target`` after run clock ``clock``."""
    return lane_targets(machine).text(("flip", target, clock))


def parse(spec: dict, text: str) -> tuple[tuple, int]:
    """``--inject TEXT`` on the gate lanes of the campaign ``spec`` (its machine and program:
    WORD may name a word or unit of it) -> (lane flip target, clock): the machine's own
    ``--inject``, as ``alpha69 run`` reads it, of a bit the lanes hold; one line otherwise."""
    m, prog, _ = lf.scenario(spec)
    u = m.parse_upset(text, prog)
    if len(u.engine_form) != 4:       # the DDA's inc:, y:, r: (the RTL's upset inputs)
        raise UserError(f"--inject {clip(text)!r}: the gate lanes flip bits of the state: "
                        f"give ff:NAME:CLOCK:BIT or mem:NAME:WORD:CLOCK:BIT (as the results "
                        f"file writes them; {text.split(':')[0]}: is an upset input of the RTL "
                        "engines)")
    _, target, clock = lane_targets(m.name).flip_of(u.engine_form)
    return target, clock


def classify(ref, run, clock: int, clock_hz: float) -> dict:
    """An upset lane ``run`` (upset at ``clock``) against the fault-free lane ``ref``."""
    clocks = np.asarray(ref.detail["steps"][0])
    a, b = np.asarray(ref.detail["steps"][1]), np.asarray(run.detail["steps"][1])
    after = clocks > clock
    s0 = int(np.argmax(after)) if after.any() else len(clocks)
    d = np.degrees(np.abs(b - a))
    bad = lf.departures(ref, run, clock)
    restored = run.detail["state"] == ref.detail["state"]
    out = {"peak_deg": float(d[after].max()) if after.any() else 0.0,
           "state_restored": bool(restored), "recovered_s": None, "recovered_steps": None,
           "first_wrong_s": None,
           "overran": sum(1 for k, (r, g) in enumerate(zip(ref.busy, run.busy))
                          if r is not None and g is None and k >= s0)}
    if not len(bad):
        out["class"] = "no effect" if restored else "latent"
        return out
    last = int(bad[-1])
    out["first_wrong_s"] = float((clocks[bad[0]] - clock) / clock_hz)
    margin = RECOVERED_MARGIN_S * clock_hz
    if last + 1 < len(clocks) and clocks[last] < clocks[-1] - margin:
        out.update({"class": "recovered",
                    "recovered_s": float((clocks[last + 1] - clock) / clock_hz),
                    "recovered_steps": last - s0 + 1})
    else:
        out["class"] = "not recovered"
    return out


def flight_spec(meta_: dict) -> dict:
    """The flight a campaign flies: its window and the observation after it."""
    opts = meta_.get("options", {})
    spec = {"machine": meta_["machine"], "fc": meta_["fc"], "maneuver": meta_["maneuver"],
            "seconds": round(float(meta_["seconds"]) + float(meta_["observe"]), 6)}
    if opts.get("reload_every"):
        spec["reload_every_s"] = float(opts["reload_every"])
    if opts.get("check_points"):
        spec["check_points"] = True
    return spec


def check_clocks(spec: dict, parsed, texts) -> None:
    """Refuse an upset at or after the flight's end (one line, before any work)."""
    m, prog, raw = lf.scenario(spec)
    end = m.flight.end_clock(prog, raw)
    for (_, clock), text in zip(parsed, texts):
        if clock >= end:
            raise UserError(f"--inject {clip(text)!r}: clock {clock} is after the flight's end "
                            f"({lf.flight_label(spec)}: {end} clocks, 0 to {end - 1})")


def run_batch(task: dict) -> dict:
    """One pass: ``task`` = the flight (``flight_spec``) and ``upsets`` (``[key, text]``
    each); each upset's class and recovery, and the pass's speed."""
    t0 = time.perf_counter()
    machine = task["machine"]
    parsed = [parse(task, text) for _, text in task["upsets"]]
    check_clocks(task, parsed, [text for _, text in task["upsets"]])
    runs = lf.fly_batch(task, [("flip", target, clock) for target, clock in parsed])
    m = descriptor(machine)
    ref = runs[0]
    out = {key: {"text": text, "clock": clock, **classify(ref, run, clock, m.clock_hz)}
           for (key, text), (_, clock), run in zip(task["upsets"], parsed, runs[1:])}
    eng = lf.lane_engine(machine, len(parsed) + 1)
    return {"upsets": out, "lanes": len(parsed) + 1, "wall_s": time.perf_counter() - t0,
            "lane_clocks_per_second": getattr(eng, "lane_clocks_per_second", 0.0)}


def meta(machine: str, fc: int, maneuver: str, seconds: float, observe: float, seed: int,
         reload_every=None, check_points: bool = False) -> dict:
    """What an upset campaign's results depend on (the first entry of its results file)."""
    opts = {}
    if reload_every:
        opts["reload_every"] = float(reload_every)
    if check_points:
        opts["check_points"] = True
    return {"kind": KIND, "inject": INJECT, "machine": machine, "fc": fc, "maneuver": maneuver,
            "seconds": float(seconds), "observe": float(observe), "seed": seed,
            "options": opts, "netlist": lf.netlist_hash(machine),
            "program": lf.program_hash(machine, check_points),
            "state": [list(p) for p in state_parts(machine)]}


def window_clocks(meta_: dict) -> int:
    return int(round(float(meta_["seconds"]) * descriptor(meta_["machine"]).clock_hz))


def batches(meta_: dict, texts: list[str], done: set, lanes: int) -> list[tuple[str, dict]]:
    """The upsets not yet in ``done`` (keys ``u<index>``) in passes of ``lanes - 1``."""
    todo = [(f"u{i}", t) for i, t in enumerate(texts) if f"u{i}" not in done]
    spec = flight_spec(meta_)
    per = lanes - 1
    return [(f"pass:{todo[i][0]}+{len(todo[i:i + per])}",
             {**spec, "upsets": [list(u) for u in todo[i:i + per]]})
            for i in range(0, len(todo), per)]
