"""Speed of the stepping sessions (``alpha69.sim.session``, issue 22): prints figures, is not a
test. Run: ``.venv/bin/python bench/session.py`` (``--seconds S`` per figure, default 2;
``--only wnc|dda``; ``--engines golden,verilator,amaranth``).

Per machine and engine:

- frames/s: 20 ms of machine time a call, a wall second and a CPU second of the process (on a
  loaded machine the second says what an unloaded core gives) (the WNC's frame, 40,000 clocks; 100,000 DDA clocks),
  through ``AlphaLink.advance`` (the front panel's loop: the outputs read, the next sample's A/D
  words fed), and the real-time factor (1.0: 50 frames/s; the DDA's 5,208 cycles/s);
- steps/s: ``step()`` one at a time (a WNC instruction, a DDA unit), as the debugger's ``step``;
- state()/s: the whole state read (what a page shows ten times a second);
- beside the Verilator session, the plain engine (``sim/engines/<machine>/verilator.py``) on
  the same program at the same moment: a shared 2-core machine varies by tens of percent, and
  the two side by side say whether the session costs anything.

The DDA's alpha patch needs the Appendix aircraft's fit (half a minute, once).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")     # numpy's BLAS threads spin otherwise

from alpha69.sim.machines import machine  # noqa: E402
from alpha69.sim.session.alpha import AlphaLink  # noqa: E402

LEVEL = dict(az=-32.174, ax=0.5, vt=600.0, hdot=0.0, mach=0.6, qbar=300.0, de=-0.03, df=0.0,
             throttle=0.6)
REAL_TIME = 50.0                       # 20 ms frames a second


def rate(fn, seconds: float, cpu: bool = False) -> float | tuple[float, float]:
    """Calls a wall second (and, ``cpu``, a CPU second of this process: what an unloaded core
    would give)."""
    n, t0, c0 = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - t0 < seconds or n < 2:
        fn()
        n += 1
    wall = n / (time.perf_counter() - t0)
    return (wall, n / max(1e-9, time.process_time() - c0)) if cpu else wall


def plain_engine(name: str, link, seconds: float) -> float:
    """Frames/s of the plain Verilator engine, 20 ms = a frame, on the session's program."""
    eng = machine(name).engine("verilator")
    eng.prepare()
    if name == "wnc":
        prog = link.program
        frames = 50
        t0 = time.perf_counter()
        eng.run(prog.image.rom, None, frames=frames, trace=False)
        return frames / (time.perf_counter() - t0)
    cycles = 2604                      # 0.5 s of the machine
    t0 = time.perf_counter()
    eng.run(link.session.program, cycles=cycles, records=False)
    return cycles * 960 / 100_000 / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--only", choices=("wnc", "dda"))
    ap.add_argument("--engines", default="golden,verilator,amaranth")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for name in ("wnc", "dda") if args.only is None else (args.only,):
        for engine in args.engines.split(","):
            link = AlphaLink(name, engine, LEVEL)
            s = link.session
            secs = args.seconds if engine != "amaranth" else min(args.seconds, 1.0)
            if engine != "amaranth":
                fps, fps_cpu = rate(lambda: link.advance(LEVEL), secs, cpu=True)
            else:
                fps = fps_cpu = 1 / max(1e-9, _once(lambda: link.advance(LEVEL)))
            sps = rate(s.step, secs / 2)
            st = rate(s.state, secs / 2)
            extra = ""
            if name == "dda":
                extra = f" = {fps * 100_000 / 960:,.0f} cycles/s"
            line = (f"{name} {engine:9s} {fps:8.2f} frames/s{extra} ({fps / REAL_TIME:.2f} x "
                    f"real time; a CPU second: {fps_cpu:.1f} frames, "
                    f"{fps_cpu / REAL_TIME:.2f} x), {sps:,.0f} {s.step_name}s/s by step(), "
                    f"{st:,.0f} state()/s")
            if engine == "verilator":
                plain = plain_engine(name, link, secs)
                line += f"; the plain engine now: {plain:.1f} frames/s"
            print(line, flush=True)
            s.close()


def _once(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


if __name__ == "__main__":
    main()
