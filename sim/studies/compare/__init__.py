"""``alpha69 compare``: the report's DDA-versus-whole-number comparison (Section V.4.1, Table II)
measured instead of repeated, written to docs/dda-vs-wnc.md from runs of both machines.

Each claim of V.4.1 is stated, then confirmed or refuted by a number: accuracy over the same
flights, the DDA's output slew (measured on the RTL) against the report's 130 deg/s, step
response and lag, drift over a long oscillating flight with rectangular and trapezoidal
integration, recovery after injected faults (with and without the DDA's reset-and-slew), the
upset and stuck-at campaigns of both machines (their results files, docs/faults.md's), and the
hardware used beside the report's estimates (``measure.py``; the page: ``page.py``).

Every section is cached in the work folder under a key of its options and of everything it was
measured from (the programs, the patch generator, both machines' RTL, the fault experiments), so
an interrupted compare resumes and a changed input is never mixed with old results. A cache
entry is written atomically; one that does not read back (a damaged file) is measured again.
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

from alpha69.files import write_text_atomic
from alpha69.firmware.dda import alpha as alpha_dda, method2 as alpha_dda_m2
from alpha69.progress import progress
from alpha69.rtl.export import verilog_text
from alpha69.sim.machines import machine
from alpha69.sim.machines.dda import fly as dda_fly
from alpha69.sim.machines.dda.timing import predicted_slew_dps, slew_test
from alpha69.sim.studies import upsets
from alpha69.sim.studies.compare import measure
from alpha69.sim.studies.compare.page import HEADINGS, page

__all__ = ["HEADINGS", "build_doc"]


def programs_hash(wnc_program, dda_program) -> str:
    """What the cached sections depend on: the WNC's ROM, the fit (which gives the DDA patch's
    constants), the DDA patch generator, both machines' RTL (their Verilog) and the fault
    experiments; a changed input is never mixed with old results."""
    h = hashlib.sha256()
    for part in (repr(list(wnc_program.image.rom)), repr(dda_program.fit),
                 Path(alpha_dda.__file__).read_text(), Path(alpha_dda_m2.__file__).read_text(),
                 Path(dda_fly.__file__).read_text(), verilog_text(machine("wnc").rtl),
                 verilog_text(machine("dda").rtl), repr(measure.FAULTS),
                 repr(measure.FAULT_FLIGHT), Path(upsets.__file__).read_text()):
        h.update(part.encode())
    return h.hexdigest()[:12]


def _cached(work: Path, name: str, tag: str, fn):
    """``fn()``'s value, from ``work/<name>-<tag>.json`` when it is there and reads back."""
    path = work / f"{name}-{tag}.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):         # missing, or damaged (an interrupted old write)
        pass
    value = fn()
    write_text_atomic(path, json.dumps(value, default=float))
    return value


def build_doc(seconds, drift_seconds, work: Path) -> str:
    """Measure every section (or read it from the cache in ``work``) and return the page; the
    campaigns' results files are read first (a missing one: one line, before any work)."""
    t0 = time.time()
    camp = measure.campaign()
    wnc, dda = machine("wnc"), machine("dda")
    machines = ((wnc, wnc.program(), wnc.engine("verilator")),
                (dda, dda.program(), dda.engine("verilator")))
    tag = f"{seconds}-{drift_seconds}-{programs_hash(machines[0][1], machines[1][1])}"
    with progress("alpha69 compare") as bar:
        log = bar.describe
        cached = lambda name, fn: _cached(work, name, tag, fn)
        acc = cached("accuracy", lambda: measure.accuracy(seconds, machines, log))
        log("slew test")
        slew = cached("slew", lambda: slew_test(machines[1][1], machines[1][2]))
        step = cached("step", lambda: measure.step_response(machines, log))
        dr = cached("drift", lambda: measure.drift(drift_seconds, machines, log))
        flt = cached("faults", lambda: measure.faults(log))
        hw = measure.hardware(machines)
    write_text_atomic(work / "compare.json", json.dumps(
        {"accuracy": acc, "slew": slew, "step": step, "drift": dr,
         "faults": [dict(r, label=label) for label, r in flt],
         "campaign": camp, "hardware": hw},
        indent=1, default=float))
    return page(acc, slew, step, dr, flt, camp, hw, predicted_slew_dps(), time.time() - t0,
                seconds, drift_seconds)
