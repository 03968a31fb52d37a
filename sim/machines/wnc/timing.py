"""The alpha program's cost against the 20 ms frame (report Section V.4.2 and Table II):
``alpha69 timing`` for the whole-number computer. The instruction times beside Table II, the
executed counts per frame beside the report's estimate, the static worst-case path through the
program (``firmware.wnc.timing``) and the worst frame observed in simulation on an engine, with
the report's requirement as a verdict: one computation every 20 ms, at least 50 frames a second.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
from rich.table import Table

from alpha69.firmware.wnc.timing import frame_counts, report
from alpha69.isa.wnc.golden import IOSchedule
from alpha69.isa.wnc.tables import CLOCK_HZ, FRAME_CLOCKS
from alpha69.sim.engines.wnc.golden import GoldenEngine
from alpha69.sim.loop.flights import FlightSpec, fly, frame_samples
from alpha69.sim.machines.wnc.fly import fly as fly_program, input_words

__all__ = ["timing", "requirement", "print_timing", "REQUIRED_FPS"]

REQUIRED_FPS = 50            # the report's frame: 20 ms, 50 computations a second (V.4)
CLASSES = ("add", "multiply", "divide", "shift", "jump")


def timing(prog, engine, flights, seconds: float, progress=None) -> dict:
    """Every figure of the report: the program's static worst case, and ``flights`` flown for
    ``seconds`` each on ``engine`` (the worst and mean clocks a frame); the most instructions of
    each class executed in one frame come from the golden model's trace of the first frames."""
    observed = {"engine": engine.name, "segments": {}}
    counts_all: list[Counter] = []
    busy_all = []
    for spec in flights:
        spec = FlightSpec(spec.fc, spec.maneuver, seconds)
        if progress:
            progress(f"timing: {spec.label}")
        raw = fly(spec)
        run = fly_program(prog, raw, engine, fc=spec.fc, maneuver=spec.maneuver)
        busy = [b for b in run.busy if b is not None]
        observed["segments"][run.label] = {
            "frames": len(run.busy), "worst_clocks": max(busy),
            "mean_clocks": float(np.mean(busy)), "missed_idle": len(run.busy) - len(busy)}
        busy_all += busy
        words = input_words(prog, frame_samples(raw))
        g = GoldenEngine().run(prog.image.rom, prog.initial_scratchpad(words),
                               frames=min(len(run), 10),
                               io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)))
        counts_all += frame_counts(g.records, prog.idle)
    observed["worst_clocks"] = max(busy_all)
    observed["mean_clocks"] = float(np.mean(busy_all))
    observed["frames_per_second"] = CLOCK_HZ / max(busy_all)
    observed["max_executed_per_frame"] = {k: max(c[k] for c in counts_all) for k in CLASSES}
    rep = report(prog.image, prog.idle, observed)
    rep["requirement"] = requirement(rep)
    return rep


def requirement(rep: dict) -> dict:
    """The report's requirement as a verdict: every frame's work inside 20 ms (40,000 clocks),
    i.e. at least 50 frames/s, on the static worst-case path and in every observed frame."""
    wc, obs = rep["static_worst_case"], rep.get("observed", {})
    worst = max([wc["clocks"]] + ([obs["worst_clocks"]] if obs else []))
    fps = CLOCK_HZ / worst if worst else float("inf")
    return {"frames_per_second_required": REQUIRED_FPS, "frame_ms": 1000 / REQUIRED_FPS,
            "worst_clocks": worst, "frames_per_second": fps, "pass": fps >= REQUIRED_FPS}


def print_timing(rep: dict, con) -> None:
    """The report as rich tables on ``con``."""
    t = Table(title="Instruction times at 2 MHz (isa/wnc/tables.py) beside Table II")
    for c in ("order", "class", "clocks", "us", "ROM operand", "report"):
        t.add_column(c, justify="right", no_wrap=True)
    rep_us = {"add": "16 us (Table II)", "multiply": "144 us (Table II)",
              "divide": "288 us (Section 4.2)"}
    for i in rep["instructions"]:
        t.add_row(i["order"], i["class"], str(i["clocks"]), f"{i['us']:g}",
                  f"{i['clocks_rom_operand']} clocks" if i["clocks_rom_operand"] else "-",
                  rep_us.get(i["class"], "-"))
    con.print(t)
    wc, est, obs = rep["static_worst_case"], rep["report_estimate"], rep.get("observed", {})
    t = Table(title="One frame of the alpha program (instructions by class)")
    for c in ("", "adds (LOAD/STORE/ADD/SUB)", "multiplies", "divides", "shifts", "jumps",
              "clocks", "us", "frames/s"):
        t.add_column(c, justify="right", no_wrap=True)
    count = lambda counts, k: str(counts[k]) if k in counts else "-"
    t.add_row("report estimate (4.2)", *[count(est["counts"], k) for k in CLASSES],
              f"{est['us'] * 2:.0f}", f"{est['us']:.0f}", f"{est['frames_per_second']:.0f}")
    t.add_row("static worst-case path", *[str(wc["counts"].get(k, 0)) for k in CLASSES],
              str(wc["clocks"]), f"{wc['us']:.0f}", f"{wc['frames_per_second']:.0f}")
    if obs:
        m = obs["max_executed_per_frame"]
        t.add_row(f"observed ({obs['engine']}), most per frame",
                  *[str(m.get(k, 0)) for k in CLASSES],
                  str(obs["worst_clocks"]), f"{obs['worst_clocks'] / 2:.0f}",
                  f"{obs['frames_per_second']:.0f}")
    t.caption = (f"static row: every one of the worst path's {wc['instructions']} instructions "
                 "counted in its class; observed row: the most of each class in any frame and the "
                 "worst frame's clocks")
    con.print(t)
    fits = "inside" if wc["fits_frame"] else "OUTSIDE"
    con.print(f"static worst case {wc['clocks']} clocks: {fits} the 40,000-clock frame, margin "
              f"{wc['margin_clocks']} clocks ({100 * wc['margin_clocks'] / 40000:.0f}%), "
              f"{wc['frames_per_second']:.0f} frames/s against the report's estimate of "
              f"{est['frames_per_second']:.0f}/s ({est['us']:.0f} us a frame).")
    req = rep.get("requirement")
    if req:
        con.print(f"requirement (report V.4: one computation every 20 ms, >= 50 frames/s): "
                  f"{'PASS' if req['pass'] else 'FAIL'}, worst {req['worst_clocks']} clocks = "
                  f"{req['worst_clocks'] / 2000:.2f} ms, {req['frames_per_second']:.0f} frames/s")
