"""Speed of ``alpha69 panel`` (issue 22): prints figures, is not a test. Run:
``.venv/bin/python bench/panel.py`` (``--seconds S`` per figure, default 10; ``--machines
wnc,dda``; ``--engine verilator``; ``--no-browser``).

Per machine, with the page open in a headless Chromium (Debian's ``chromium`` and
``chromium-driver`` through Selenium; ``--no-browser`` or none installed: the page's figures
are left out):

- as fast as it goes: samples (20 ms of flight) a wall second, the real-time factor (1.0 = 50
  samples/s: 50 WNC frames/s, 5,208 DDA cycles/s), and the same per CPU second of the panel's
  process (what an unloaded core gives; the machine is shared);
- at real time: the factor achieved, whether the panel says it falls behind, and the page's
  updates a second (the page counts the server-sent events of the last second);
- the load average while measured (other work on this 2-core machine lowers the wall figures).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import threading
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")     # numpy's BLAS threads spin otherwise

from alpha69.sim.loop.flights import SAMPLE_S  # noqa: E402
from alpha69.sim.machines.dda.fly import FRAME_CYCLES  # noqa: E402
from alpha69.sim.panel import serve  # noqa: E402
from alpha69.sim.panel.flight import Choice  # noqa: E402

REAL_TIME = 1 / SAMPLE_S                 # samples a second


def browser():
    """A headless Chromium page driver, or None (with a note) when there is none."""
    if not (shutil.which("chromium") and shutil.which("chromedriver")):
        print("no browser: chromium / chromium-driver not installed; page figures left out")
        return None
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.options import Options
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        print("no browser: selenium not installed; page figures left out")
        return None
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1400,1000"):
        opts.add_argument(a)
    opts.binary_location = shutil.which("chromium")
    return webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)


def measure(runner, seconds: float) -> tuple[float, float]:
    """(samples a wall second, samples a CPU second of this process) over ``seconds``."""
    k0, t0, c0 = runner.samples_total, time.perf_counter(), time.process_time()
    time.sleep(seconds)
    k, dt, dc = runner.samples_total - k0, time.perf_counter() - t0, time.process_time() - c0
    return k / dt, k / max(dc, 1e-9)


def bench(machine: str, engine: str, seconds: float, page) -> dict:
    runner, server = serve(Choice(machine, engine, 3, "pullup", "none", 12.0), "127.0.0.1", 0,
                           speed=None, running=True, log=lambda text: None)
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.1},
                              daemon=True)
    thread.start()
    try:
        end = time.monotonic() + 300                 # a first Verilator build: half a minute
        while runner.samples_total < 20 and time.monotonic() < end:
            time.sleep(0.2)
        if page is not None:
            page.get(server.url)
        time.sleep(2.0)
        fast, fast_cpu = measure(runner, seconds)
        runner.submit({"action": "speed", "speed": 1.0})
        time.sleep(2.0)
        real, _ = measure(runner, seconds)
        behind = runner.wait_change(-1, 0)[1]
        ups = None
        if page is not None:
            ups = int(page.find_element("id", "ups").text or 0)
        return {"machine": machine, "engine": engine, "fast": fast, "fast_cpu": fast_cpu,
                "real": real, "behind": '"behind":true' in behind, "ups": ups,
                "load": os.getloadavg()[0]}
    finally:
        runner.stop()
        server.close()
        runner.join(timeout=10)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--machines", default="wnc,dda")
    ap.add_argument("--engine", default="verilator")
    ap.add_argument("--no-browser", action="store_true")
    args = ap.parse_args(argv)
    page = None if args.no_browser else browser()
    rows = []
    try:
        for m in args.machines.split(","):
            rows.append(bench(m, args.engine, args.seconds, page))
    finally:
        if page is not None:
            page.quit()
    print(f"{'machine':8} {'engine':10} {'max samples/s':>13} {'x real':>7} {'per CPU s':>9} "
          f"{'x real':>7} {'at x1':>6} {'behind':>6} {'page upd/s':>10} {'load':>5}")
    for r in rows:
        extra = (f"  ({r['fast'] * FRAME_CYCLES:,.0f} DDA cycles/s)" if r["machine"] == "dda"
                 else f"  ({r['fast']:.0f} WNC frames/s)")
        print(f"{r['machine']:8} {r['engine']:10} {r['fast']:13.1f} {r['fast'] / REAL_TIME:7.2f} "
              f"{r['fast_cpu']:9.1f} {r['fast_cpu'] / REAL_TIME:7.2f} "
              f"{r['real'] / REAL_TIME:6.2f} {'yes' if r['behind'] else 'no':>6} "
              f"{'-' if r['ups'] is None else r['ups']:>10} {r['load']:5.1f}{extra}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
