"""Benchmark of the whole-number computer's engines (report Section V.4): prints figures, is not a
test. Run: ``.venv/bin/python bench/run.py`` (``--quick`` for shorter runs, ``--cold`` to also time
a Verilator build from nothing in a temporary folder).

- simulated clocks per second and multiple of real time (2 MHz) for the golden model, Verilator
  (trace records on and off) and Amaranth's simulator, on a firmware-like loop of multiplies, adds,
  loads and stores with a divide now and then (the alpha program's mix, report 4.3);
- Verilog export time and Verilator build time, cold and cached;
- the DDA (report Section V.3): Verilator clocks per second and multiple of real time (5 MHz) on
  a busy patch (all 48 units wired), unit records on and off and with a VCD trace; the golden
  model and Amaranth's simulator (``--only dda`` or ``--only wnc`` for one machine);
- gate level (``--only gates``; docs/gates.md): the TTL netlists of both machines under Verilator
  beside their RTL, and the stuck-at campaign's faults per second (one process).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

from alpha69.isa.wnc.tables import CLOCK_HZ, EXTENDED, FRAME_CLOCKS, Order, encode

O = Order


def firmware_like() -> tuple[list[int], list[int]]:
    """A polynomial-like loop: 8 x (LOAD, MUL, ADD, STORE), a SUB, a DIV, back to 0."""
    rom = []
    for k in range(8):
        rom += [encode(O.LOAD, 1 + k), encode(O.MUL, 10 + k), encode(O.ADD, 20),
                encode(O.STORE, 20)]
    rom += [encode(O.SUB, 2), encode(O.DIV, 3), encode(O.STORE, 21), encode(O.JMP, EXTENDED), 0]
    scratch = [0] + [(0x1357 * (i + 1)) & 0xFFFF for i in range(30)]
    return rom, scratch


def speed(engine, clocks: int, trace: bool, repeat: int = 3) -> float:
    """Best of ``repeat`` runs (the machine may be shared: the best run is the least disturbed)."""
    rom, scratch = firmware_like()
    return max(engine.run(rom, scratch, clocks=clocks, trace=trace).clocks_per_second
               for _ in range(repeat))


def timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--cold", action="store_true", help="also time a Verilator build from nothing")
    ap.add_argument("--only", choices=("wnc", "dda", "gates"),
                    help="one machine's figures only, or the gate level's")
    args = ap.parse_args(argv)
    from alpha69.sim.engines.wnc import verilator
    from alpha69.sim.machines import get_engine

    rows = []

    def row(name, value, unit=""):
        rows.append((name, value, unit))
        print(f"{name:48s} {value:>14} {unit}", flush=True)

    if args.only == "gates":
        gates_section(row, args.quick)
        print(f"(one core; {os.cpu_count()} cores on this machine)")
        return 0
    if args.only == "dda":
        dda_section(row, args.quick)
        print(f"(one core; {os.cpu_count()} cores on this machine)")
        return 0

    # Verilog export: a fresh interpreter (cold) and a second call in the same process
    code = ("import time; t=time.perf_counter(); from alpha69.rtl.export import verilog_text; "
            "from alpha69.rtl.wnc import MACHINE; verilog_text(MACHINE); "
            "print(time.perf_counter()-t)")
    cold = float(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                text=True).stdout.split()[-1])
    row("Verilog export, fresh process (s)", f"{cold:.2f}")
    from alpha69.rtl.export import verilog_text
    from alpha69.rtl.wnc import MACHINE as WNC_RTL
    verilog_text.cache_clear()
    verilog_text(WNC_RTL)
    verilog_text.cache_clear()
    row("Verilog export, warm process (s)", f"{timed(lambda: verilog_text(WNC_RTL)):.2f}")

    if args.cold:
        with tempfile.TemporaryDirectory() as tmp:
            saved = os.environ.get("ALPHA69_BUILD")
            os.environ["ALPHA69_BUILD"] = tmp
            try:
                row("Verilator build, cold (s)", f"{timed(verilator.build):.1f}")
                row("Verilator build, cached (s)", f"{timed(verilator.build):.2f}")
            finally:
                if saved is None:
                    del os.environ["ALPHA69_BUILD"]
                else:
                    os.environ["ALPHA69_BUILD"] = saved
    row("Verilator build or cache lookup (s)", f"{timed(verilator.build):.2f}")

    frames = 25 if args.quick else 250
    vl = get_engine("verilator")
    speed(vl, FRAME_CLOCKS, False)            # load the library
    for trace in (False, True):
        cps = speed(vl, frames * FRAME_CLOCKS, trace)
        label = "with trace records" if trace else "no trace"
        row(f"Verilator, {label} (M clocks/s)", f"{cps / 1e6:.1f}",
            f"= {cps / CLOCK_HZ:.1f} x real time")
    cps = speed(get_engine("golden"), (frames // 5 or 1) * FRAME_CLOCKS, True)
    row("golden model (M clocks/s)", f"{cps / 1e6:.2f}", f"= {cps / CLOCK_HZ:.2f} x real time")
    cps = speed(get_engine("amaranth"), 4000 if args.quick else 20000, False, repeat=1)
    row("Amaranth simulator (k clocks/s)", f"{cps / 1e3:.1f}",
        f"= 1/{CLOCK_HZ / cps:.0f} of real time")
    if args.only is None:
        dda_section(row, args.quick)
        gates_section(row, args.quick)
    print(f"(one core; {os.cpu_count()} cores on this machine)")
    return 0


def busy_patch():
    """A DDA program with all 48 units wired (integrators on dt, on each other and on A/D
    channels, half of them trapezoidal; servos summing three inputs, some gated by dx)."""
    from alpha69.isa.dda.tables import (DT_ADDR, INTEGRATORS, UNITS, DDAProgram,
                                        encode_program_word)
    p = DDAProgram()
    for u in range(UNITS):
        prev, ahead, ad = (u - 1) % UNITS, (u + 7) % UNITS, 48 + u % 15
        if u < INTEGRATORS:
            p.program[u] = encode_program_word((DT_ADDR, u % 3 == 0),
                                               [(prev, False), (ad, u % 2 == 1)], u % 2 == 0)
            p.r0[u] = (u * 104729) % 200001 - 100000
        else:
            p.program[u] = encode_program_word((ahead, False) if u % 2 else None,
                                               [(prev, True), (ad, False), (DT_ADDR, False)])
        p.scale[u] = (u * 997 + 13) % 4001 - 2000
        p.y0[u] = (u * 7919) % 20001 - 10000
    p.w0 = [c * 11 - 70 for c in range(15)]
    p.da_map = [0, 5, 17, 31, 32, 40, 47, 3]
    return p


def dda_section(row, quick: bool) -> None:
    """The DDA's figures (report Section V.3: 5 MHz, 960 clocks a cycle)."""
    from alpha69.isa.dda.tables import CLOCK_HZ as DDA_HZ, CYCLE_CLOCKS
    from alpha69.sim.engines.dda import verilator as dda_verilator
    from alpha69.sim.machines import get_engine
    program = busy_patch()
    ramp = [(k * CYCLE_CLOCKS, k % 15, (k // 15) % 200 - 100) for k in range(2000)]
    row("DDA Verilator build or cache lookup (s)", f"{timed(dda_verilator.build):.2f}")
    cycles = 2000 if quick else 20000
    vl = get_engine("verilator", machine="dda")
    vl.run(program, cycles=1)                       # load the library
    for records in (False, True):
        best_wall = best_cpu = 0.0
        for _ in range(3):
            t0 = time.process_time()
            r = vl.run(program, cycles=cycles, ad=ramp, records=records)
            cpu = time.process_time() - t0         # a shared machine: CPU time says more
            best_wall = max(best_wall, r.clocks_per_second)
            best_cpu = max(best_cpu, (cycles + 1) * CYCLE_CLOCKS / cpu if cpu > 0 else 0.0)
        label = "with unit records" if records else "no records"
        row(f"DDA Verilator, {label} (M clocks/s)", f"{best_wall / 1e6:.1f}",
            f"= {best_wall / DDA_HZ:.1f} x real time; {best_cpu / 1e6:.1f} M per CPU second")
    traced = get_engine("verilator", machine="dda", trace_build=True)
    with tempfile.TemporaryDirectory() as tmp:
        n = 20                                   # about 4 GB of VCD per million clocks
        vcd = os.path.join(tmp, "dda.vcd")
        cps = traced.run(program, cycles=n, records=False, vcd=vcd).clocks_per_second
        size = os.path.getsize(vcd) / 1e6
    row("DDA Verilator, writing VCD (M clocks/s)", f"{cps / 1e6:.2f}",
        f"= {cps / DDA_HZ:.2f} x real time, {size / ((n + 1) * CYCLE_CLOCKS) * 1e6:.0f} MB "
        "per M clocks")
    cps = get_engine("golden", machine="dda").run(program, cycles=cycles // 20,
                                                   ad=ramp).clocks_per_second
    row("DDA golden model (M clocks/s)", f"{cps / 1e6:.3f}",
        f"= 1/{DDA_HZ / cps:.0f} of real time, {cps / CYCLE_CLOCKS:.0f} cycles/s")
    from alpha69.isa.dda.vector import DDAVector
    for n in (1, 64, 1024):
        vec = DDAVector([program] * n)
        k = 10 if quick else 40
        t0 = time.perf_counter()
        vec.run(k)
        per_s = k * n / (time.perf_counter() - t0)
        row(f"DDA vectorised golden, {n} DDAs (DDA-cycles/s)", f"{per_s:.0f}",
            f"= {per_s / n:.0f} cycles/s per DDA, {per_s * CYCLE_CLOCKS / DDA_HZ:.2f} x one "
            "DDA's real time in all")
    cps = get_engine("amaranth", machine="dda").run(program, cycles=2 if quick else 5,
                                                     records=False).clocks_per_second
    row("DDA Amaranth simulator (k clocks/s)", f"{cps / 1e3:.1f}",
        f"= 1/{DDA_HZ / cps:.0f} of real time")


def gates_section(row, quick: bool) -> None:
    """Gate level: the netlists of ``alpha69 gates`` (floor: 1 M clocks/s for the WNC)."""
    from alpha69.sim.machines import get_engine
    from alpha69.sim.studies.stuck_at import run_fault
    row("gate-level builds or cache lookup (s)",
        f"{timed(lambda: [get_engine('gates', m).prepare() for m in ('wnc', 'dda')]):.2f}")
    frames = 25 if quick else 100
    for name in ("verilator", "gates"):
        eng = get_engine(name)
        speed(eng, FRAME_CLOCKS, False, repeat=1)           # load the library
        cps = speed(eng, frames * FRAME_CLOCKS, False)
        row(f"WNC {name}, no trace (M clocks/s)", f"{cps / 1e6:.2f}")
    program, cycles = busy_patch(), 500 if quick else 4000
    for name in ("verilator", "gates"):
        eng = get_engine(name, machine="dda")
        eng.run(program, cycles=1)
        cps = max(eng.run(program, cycles=cycles, records=False).clocks_per_second
                  for _ in range(3))
        row(f"DDA {name}, no records (M clocks/s)", f"{cps / 1e6:.2f}")
    task = {"machine": "wnc", "site": 0, "value": 0, "fc": 3, "maneuver": "pullup",
            "frames": 10}
    run_fault(task)                                        # flight, build, fault-free run
    n = 4 if quick else 12
    dt = timed(lambda: [run_fault({**task, "site": 1 + 97 * k % 1193, "value": k % 2})
                        for k in range(n)])
    row("stuck-at campaign, 10 frames a fault (faults/s)", f"{n / dt:.2f}",
        f"one process; {11 * FRAME_CLOCKS} clocks a fault")


if __name__ == "__main__":
    sys.exit(main())
