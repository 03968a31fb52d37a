"""Upsets and recovery on any machine (report Section V.3.3 and V.4.1: "If an error is made in a
DDA ... it remains in"; the whole-number computer "will be corrected the next cycle").

A fault run flies one flight twice on one machine, without and with one upset (the machine's
``--inject`` language, ``Machine.parse_upset``), and measures how far and how long its alpha
departs from its own fault-free alpha; the machine adds what only it can say
(``Machine.recovery``: the DDA's registers restored, its check points; the WNC's frames).

``fault_run(spec)`` runs one chosen fault (``alpha69 compare``'s "Faults and recovery"; the
random campaigns run on the gate lanes, ``sim.studies.upset_campaign``): plain, module-level and
picklable. A spec: ``machine``, ``fc``,
``maneuver``, ``seconds``, ``t_fault`` (s), the machine's upset fields (WNC: ``word``, ``bit``;
DDA: ``kind``, ``unit``, ``bit``), and optionally ``engine``, ``check_points``,
``reload_every_s``.
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly
from alpha69.sim.loop.metrics import FAULT_THRESHOLD_DEG
from alpha69.sim.machines import machine as descriptor

__all__ = ["fault_run", "departure", "THRESHOLD_DEG"]

THRESHOLD_DEG = FAULT_THRESHOLD_DEG
RECOVERED_MARGIN_S = 0.2     # "recovered": within the threshold for at least the flight's last
_CACHE: dict = {}            # per process: flights, programs and fault-free runs


def _cached(key, make):
    if key not in _CACHE:
        _CACHE[key] = make()
    return _CACHE[key]


def departure(t, clean, faulty, t_fault) -> dict:
    """How far (peak), how long (wrong_s) and whether for good (recovered) alpha ``faulty``
    departs from ``clean`` after ``t_fault`` by more than the threshold."""
    d = np.degrees(np.abs(np.asarray(faulty) - np.asarray(clean)))
    after = t >= t_fault
    bad = after & (d > THRESHOLD_DEG)
    if not bad.any():
        return {"peak_deg": float(d[after].max()) if after.any() else 0.0, "wrong_s": 0.0,
                "recovered": True, "recovered_after_s": 0.0, "final_deg": float(d[-1])}
    last_bad = t[np.flatnonzero(bad)[-1]]
    recovered = bool(d[-1] <= THRESHOLD_DEG and last_bad < t[-1] - RECOVERED_MARGIN_S)
    return {"peak_deg": float(d[after].max()), "wrong_s": float(bad.sum() * SAMPLE_S),
            "recovered": recovered,
            "recovered_after_s": float(last_bad - t_fault) if recovered else None,
            "final_deg": float(d[-1])}


def _setup(spec):
    m = descriptor(spec["machine"])
    popts = {"check_points": True} if spec.get("check_points") else {}
    fopts = {"reload_every_s": spec["reload_every_s"]} if spec.get("reload_every_s") else {}
    engine_name = spec.get("engine") or m.engines_that("upsets")[0]
    prog = _cached(("program", m.name, tuple(sorted(popts))), lambda: m.program(**popts))
    raw = _cached(("flight", spec["fc"], spec["maneuver"], spec["seconds"]),
                  lambda: fly(FlightSpec(spec["fc"], spec["maneuver"], spec["seconds"])))
    engine = _cached(("engine", m.name, engine_name), lambda: m.engine(engine_name))
    return m, prog, raw, engine, fopts


def fault_run(spec: dict) -> dict:
    """One fault experiment (see the module docstring); the spec and its results, JSON-able."""
    m, prog, raw, engine, fopts = _setup(spec)
    label = dict(fc=spec["fc"], maneuver=spec["maneuver"])
    fly_again = lambda **kw: m.fly(prog, raw, engine, **label, **fopts, **kw)
    clean = _cached(("clean", m.name, spec["fc"], spec["maneuver"], spec["seconds"],
                     engine.name, tuple(sorted(fopts.items())), id(prog)), fly_again)
    upset = m.parse_upset(m.upset_text(spec), prog)
    bad = fly_again(upsets=[upset])
    # from the 20 ms sample in which the upset lands
    sample_clocks = SAMPLE_S * m.clock_hz
    t_fault = math.floor(upset.clock / sample_clocks + 1e-9) * SAMPLE_S
    out = departure(clean.record["t"], clean.outputs["ALPHA"], bad.outputs["ALPHA"], t_fault)
    out.update(m.recovery(clean, bad, upset, spec, fly_again))
    return {**spec, **out}
