"""The classic DDA programs of ``firmware/dda/`` run on the golden model with their known answers
(report Section V.3): the circle test's drift per revolution and its reversal error, the
reversibility effect of 3.2 measured for rectangular and trapezoidal integration. Used by the
tests (tests/test_dda_programs.py) and by ``alpha69 docs`` for the measured section of
docs/dda.md, so the figures in the doc are the ones the code gives.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path

from alpha69.asm.dda.patch import assemble_patch
from alpha69.isa.dda.golden import DDA, ADSchedule
from alpha69.isa.dda.tables import CYCLE_CLOCKS, CYCLE_SECONDS

__all__ = ["PATCHES", "compiled", "slots", "powered", "at_cycles", "circle", "reversal",
           "measured_markdown"]

PATCHES = Path(__file__).resolve().parent


def compiled(name: str, extra: str = "", **replace):
    """Compile ``firmware/dda/<name>``, with text replacements (``old=new``) and extra lines."""
    text = (PATCHES / name).read_text()
    for old, new in replace.items():
        if old not in text:
            raise ValueError(f"{name} has no {old!r}")
        text = text.replace(old, new)
    return assemble_patch(text + extra, name)


def slots(cp) -> dict[str, int]:
    return {u.name: u.slot for u in cp.units}


def powered(cp) -> DDA:
    """A DDA with the patch loaded, after its power-up load cycle."""
    d = DDA(cp.program)
    d.run(1, records=False)
    return d


def at_cycles(events) -> ADSchedule:
    """A/D words ``(cycle, channel, value)`` written at the start of that computing cycle."""
    return ADSchedule([(k * CYCLE_CLOCKS, ch, v) for k, ch, v in events])


def _rule(rule: str) -> dict:
    return {".rule trapezoidal": f".rule {rule}"}


@functools.lru_cache(maxsize=None)          # 20,000 golden cycles a rule: measured once
def circle(rule: str, revolutions: int) -> tuple[tuple[float, float], ...]:
    """circle.dda under ``rule``: per revolution, the radius (a fraction of the initial one) and
    the phase error in degrees, found from sin's upward zero crossing (interpolated)."""
    cp = compiled("circle.dda", **_rule(rule))
    s = slots(cp)
    d = powered(cp)
    a0, q = cp.program.y0[s["cos"]], cp.program.scale[s["cos"]]
    period = 2 * math.pi * (1 << 20) / q
    out = []
    for rev in range(1, revolutions + 1):
        target = rev * period
        d.run(int(target) - 3 - (d.cycle - 1), records=False)
        prev = d.y[s["sin"]]
        while True:
            n = d.cycle
            d.run(1, records=False)
            cur = d.y[s["sin"]]
            if prev < 0 <= cur or (prev == 0 < cur and n > target - 3):
                break
            prev = cur
            if d.cycle > target + 50:
                raise RuntimeError("circle.dda: no zero crossing near the expected period")
        crossing = n - 1 + (0 - prev) / (cur - prev) if cur != prev else n - 1
        radius = math.hypot(d.y[s["sin"]], d.y[s["cos"]]) / a0
        out.append((radius, 360.0 * (crossing - target) / period))
    return tuple(out)


@functools.lru_cache(maxsize=None)
def reversal(rule: str, counts: int = 1500) -> float:
    """circle.dda driven by an A/D channel that ramps ``counts`` up and back down (the
    independent variable reversed, 3.2): the distance from the start, in increments of Y."""
    cp = compiled("circle.dda", "\ninput x ad=0 w=0\n", **_rule(rule), **{"dx=dt": "dx=x!"})
    s = slots(cp)
    d = powered(cp)
    d.run(2 * counts + 4, ad=at_cycles([(1, 0, counts), (counts + 2, 0, 0)]), records=False)
    err = math.hypot(d.y[s["sin"]] - cp.program.y0[s["sin"]],
                     d.y[s["cos"]] - cp.program.y0[s["cos"]])
    return err / cp.program.scale[s["cos"]]


def measured_markdown(revolutions: int = 3) -> str:
    """The measured section of docs/dda.md."""
    cp = compiled("circle.dda")
    q = cp.program.scale[slots(cp)["cos"]]
    period = 2 * math.pi * (1 << 20) / q
    rows = ["| rule | " + " | ".join(f"radius after {k}" for k in range(1, revolutions + 1))
            + " | drift per revolution | phase after " + str(revolutions)
            + " (deg) | reversal error (increments) |",
            "|---|" + "---|" * (revolutions + 3)]
    for rule in ("rectangular", "trapezoidal"):
        revs = circle(rule, revolutions)
        drift = (revs[-1][0] - 1) / revolutions
        rows.append(f"| {rule} | " + " | ".join(f"{r:.5f}" for r, _ in revs)
                    + f" | {100 * drift:+.3f} % | {revs[-1][1]:+.3f} | {reversal(rule):.0f} |")
    return (f"circle.dda (q = {q}, one revolution = {period:.0f} cycles = "
            f"{period * CYCLE_SECONDS:.3f} s), golden model, from `alpha69 docs`. Radius: "
            "sqrt(sin^2 + cos^2) over its initial value, at the end of each revolution. Phase: "
            f"the cycle of sin's upward zero crossing (interpolated between cycles) after "
            f"{revolutions} revolutions, less {revolutions} x 2 pi 2^20 / q, in degrees of a "
            "revolution (positive: late). Reversal: dx driven by an A/D channel instead of dt, "
            "1500 counts up (one a cycle, the generator's rate) and back to 0, the integrators' "
            "independent variable reversed (3.2); the distance of (sin, cos) from where it "
            "started, in increments of Y (q).\n\n"
            + "\n".join(rows) + "\n")
