"""Speed of the lane-parallel gate engine (``alpha69.sim.engines.lanes``; docs/gates.md; issue
17 item 5): prints figures, is not a test. Run: ``.venv/bin/python bench/lanes.py`` (``--quick``
for shorter flights, ``--lanes 64,256,512`` (default 256), ``--only wnc|dda``, ``--repeat N``).

- raw ticks: clocks with ``run`` high and nothing else, fault-free library and a batch library
  of lanes-1 stuck-at faults (lane-clocks/s = lanes x clocks per second, one core);
- flight: the campaign's scenario through the whole harness, one lane fault-free and the others
  each with a stuck-at fault drawn from the collapsed classes: the alpha program (WNC) flying
  100 frames (2 s) of the FC-3 pull-up, the alpha patch (DDA) its 10,419 cycles of 960 clocks
  (2 s); ``--quick`` flies a quarter of that. Batch compile time apart;
- projected campaign over every stuck-at fault (outputs and pins, both values, collapsed):
  batches x (compile + flight) / 2 cores;
- the single-lane gate engines (``gates``: the netlist under Verilator) beside them.

Machine noise: figures of a shared 2-core machine vary by tens of percent; ``--repeat`` runs
each flight several times and prints the range.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import random
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")     # numpy's BLAS threads spin otherwise

from alpha69.isa.wnc.golden import IOSchedule  # noqa: E402
from alpha69.isa.wnc.tables import FRAME_CLOCKS  # noqa: E402
from alpha69.sim.engines.lanes import sites  # noqa: E402
from alpha69.sim.engines.lanes.dda import DDALaneEngine  # noqa: E402
from alpha69.sim.engines.lanes.wnc import WNCLaneEngine  # noqa: E402
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly, frame_samples  # noqa: E402
from alpha69.sim.machines import machine  # noqa: E402
from alpha69.sim.machines.dda.fly import ad_events, cycles_of, reset_point  # noqa: E402
from alpha69.sim.machines.wnc.fly import input_words  # noqa: E402
from run import busy_patch, firmware_like  # noqa: E402  (bench/run.py: the engines' bench)

FRAMES = 100                       # 2 s of flight: the campaign's default length
BUDGET_S = {"wnc": 300, "dda": 900}


def wnc_flight(frames: int):
    prog = machine("wnc").program()
    rec = frame_samples(fly(FlightSpec(3, "pullup", frames * SAMPLE_S + 0.1)))
    rec = type(rec)({k: v[:frames] for k, v in rec.data.items()}, dict(rec.meta))
    words = input_words(prog, rec)
    return (prog.image.rom, prog.initial_scratchpad(words)), dict(
        frames=frames + 1, io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)),
        readout=prog.readout, watch_pc=prog.idle, trace=False)


def dda_flight(frames: int):
    raw = fly(FlightSpec(3, "pullup", frames * SAMPLE_S + 0.1))
    patch, cp = machine("dda").program().patch(reset_point(raw))
    cycles = cycles_of(frames)
    return (cp.program,), dict(cycles=cycles, ad=ad_events(patch, raw, cycles), records=False)


def batch(design, lanes: int, rng) -> list:
    """Lane 0 fault-free, the others a random sample of the collapsed classes."""
    reps = sorted(set(sites.collapse(design).values()))
    return [None] + rng.sample(reps, lanes - 1)


def raw_ticks(cls, lanes: int, clocks: int, rng) -> str:
    eng = cls(lanes=lanes)
    c0 = max(eng.bench(clocks) for _ in range(2))
    faults = batch(eng.design, lanes, rng)
    with fresh_builds():
        t0 = time.perf_counter()
        eng.library(eng.plan(faults).points)
        compile_s = time.perf_counter() - t0
        c1 = max(eng.bench(clocks, faults=faults) for _ in range(2))
    return (f"{cls.machine.upper()} {lanes:3d} lanes: {c0 / 1e6:5.2f} M clocks/s = "
            f"{c0 * lanes / 1e6:5.0f} M lane-clocks/s fault-free; {c1 / 1e6:5.2f} M clocks/s = "
            f"{c1 * lanes / 1e6:5.0f} M with {lanes - 1} faults (compile {compile_s:.1f} s)")


@contextlib.contextmanager
def fresh_builds():
    """Lane libraries built into a temporary cache (a batch's compile time is real, not a
    cache hit); synthesis is read before, from the project's cache."""
    saved = os.environ.get("ALPHA69_BUILD")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["ALPHA69_BUILD"] = tmp
        try:
            yield
        finally:
            if saved is None:
                del os.environ["ALPHA69_BUILD"]
            else:
                os.environ["ALPHA69_BUILD"] = saved


def flight(cls, lanes: int, frames: int, repeat: int, rng) -> str:
    eng = cls(lanes=lanes)
    args, kw = wnc_flight(frames) if cls.machine == "wnc" else dda_flight(frames)
    faults = batch(eng.design, lanes, rng)
    wall, cpu = [], []
    with fresh_builds():
        t0 = time.perf_counter()
        eng.library(eng.plan(faults).points)
        compile_s = time.perf_counter() - t0
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            res = eng.run(*args, faults=faults, **kw)
            wall.append(res[0].state["clock"] / (time.perf_counter() - t0))
            cpu.append(res[0].state["clock"] / (time.process_time() - c0))
    clocks = res[0].state["clock"]
    full = clocks * FRAMES / frames               # the 2-s flight
    outs = 2 * len(eng.design.cells)
    pins = 2 * len(sites.pin_sites(eng.design))
    classes = len(set(sites.collapse(eng.design).values()))
    per_batch = [compile_s + full / s for s in (max(wall), min(wall))]
    proj = lambda n: " - ".join(f"{math.ceil(n / (lanes - 1)) * p / 2 / 60:.1f}" for p in per_batch)
    rng_of = lambda xs: f"{min(xs) * lanes / 1e6:.0f}-{max(xs) * lanes / 1e6:.0f}"
    return (f"{cls.machine.upper()} {lanes:3d} lanes: {rng_of(wall)} M lane-clocks/s "
            f"({min(wall) / 1e6:.3f}-{max(wall) / 1e6:.3f} M clocks/s; by CPU time {rng_of(cpu)}) "
            f"over {clocks:,} clocks; batch compile {compile_s:.1f} s\n"
            f"    campaign, {full / 1e6:.1f} M clocks a batch: all {outs + pins} faults "
            f"{proj(outs + pins)} min; collapsed to {classes}: {proj(classes)} min on 2 cores "
            f"(target {BUDGET_S[cls.machine] / 60:.0f} min)")


def single_lane(name: str) -> str:
    eng = machine(name).engine("gates")
    eng.prepare()
    if name == "wnc":
        rom, scratch = firmware_like()
        eng.run(rom, scratch, clocks=FRAME_CLOCKS, trace=False)
        cps = max(eng.run(rom, scratch, clocks=50 * FRAME_CLOCKS, trace=False).clocks_per_second
                  for _ in range(3))
    else:
        program = busy_patch()
        eng.run(program, cycles=1)
        cps = max(eng.run(program, cycles=2000, records=False).clocks_per_second
                  for _ in range(3))
    return f"{name.upper()} gates (Verilator, one lane), no trace: {cps / 1e6:.2f} M clocks/s"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a quarter of the flight")
    ap.add_argument("--lanes", default="256")
    ap.add_argument("--only", choices=("wnc", "dda"))
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--no-raw", action="store_true", help="skip the raw tick figures")
    args = ap.parse_args(argv)
    rng = random.Random(1)
    widths = [int(x) for x in args.lanes.split(",")]
    classes = [c for c in (WNCLaneEngine, DDALaneEngine)
               if args.only in (None, c.machine)]
    for name in [c.machine for c in classes]:
        print(single_lane(name), flush=True)
    if not args.no_raw:
        print("raw ticks (no harness), one core")
        for cls in classes:
            for lanes in widths:
                print("  " + raw_ticks(cls, lanes, 200_000, rng), flush=True)
    frames = FRAMES // 4 if args.quick else FRAMES
    print(f"flight with faults ({frames} frames of FC-3 pull-up), one core")
    for cls in classes:
        for lanes in widths:
            print("  " + flight(cls, lanes, frames, args.repeat, rng), flush=True)
    print(f"({os.cpu_count()} cores on this machine; g++ "
          + ", ".join(f"{c.opt} ({c.machine.upper()})" for c in classes) + "; "
          f"load average {os.getloadavg()[0]:.1f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
