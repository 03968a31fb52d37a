"""The summary table of ``alpha69 run`` (and ``jsbsim-run``): one row per flight, the error
against true alpha, the report's target and verdict (IV.4), the error against the machine's
double-precision twin, then the machine's own columns (``Machine.summary_columns``).

On a narrow terminal the machine's columns are dropped, least important first, until the table
fits; the flight, the errors and the verdict are never dropped or cut (a number never wraps).
"""

from __future__ import annotations

import sys

import numpy as np
from rich.console import Console
from rich.table import Table

from alpha69.sim.loop.metrics import SETTLE_S, errors, target_of

__all__ = ["console", "summary_table", "verdict"]

WIDE = 160       # a log or a pipe: wide enough that no number is wrapped across lines


def console() -> Console:
    """The summary's console: the terminal's width on a terminal; elsewhere ``WIDE``."""
    return Console(width=None if sys.stdout.isatty() else WIDE)


def verdict(run) -> str:
    """``+-0.2 met`` or ``+-0.2 missed`` (IV.4); ``-`` for a trace without true alpha."""
    vt = errors(run).get("vs_true", (float("nan"),) * 2)
    if np.isnan(vt[1]):
        return "-"
    target = target_of(run)
    return f"+-{target} " + ("met" if vt[1] <= target else "missed")


def _base_columns(machine):
    digits = machine.twin_digits

    def true(run):
        vt = errors(run).get("vs_true", (float("nan"),) * 2)
        return f"{vt[0]:.3f} / {vt[1]:.3f}"

    def twin(run):
        e = errors(run)["vs_float"]
        return f"{e[0]:.{digits}f} / {e[1]:.{digits}f}"

    return [("frames", lambda r: str(len(r))), ("error vs true\nrms / peak", true),
            ("target\n(IV.4)", verdict), (f"vs {machine.twin_name}\nrms / peak", twin)]


def _width(headers, rows) -> int:
    """The width rich needs for ``rows`` with no wrapping: each column's widest line, its
    padding (one each side) and the borders between and around the columns."""
    cols = [[h] + [row[i] for row in rows] for i, h in enumerate(headers)]
    widths = [max(len(line) for cell in col for line in str(cell).split("\n")) for col in cols]
    return sum(widths) + 3 * len(widths) + 1


def summary_table(runs, machine, engine_name: str, width: int | None = None) -> Table:
    """The table for ``runs`` of ``machine``; ``width``: the console's (None: unlimited)."""
    base = _base_columns(machine)
    extra = list(machine.summary_columns())
    while True:
        headers = ["flight"] + [h for h, _ in base] + [c.header for c in extra]
        rows = [[r.label] + [f(r) for _, f in base] + [c.cell(r) for c in extra] for r in runs]
        droppable = [c for c in extra if c.keep]
        if width is None or _width(headers, rows) <= width or not droppable:
            break
        extra.remove(max(droppable, key=lambda c: c.keep))
    t = Table(title=f"alpha69 run: alpha on {machine.title} ({engine_name})")
    for i, h in enumerate(headers):
        t.add_column(h, justify="left" if i == 0 else "right", no_wrap=True)
    for row in rows:
        t.add_row(*row)
    dropped = len(machine.summary_columns()) - len(extra)
    caption = (f"errors in degrees, after the first {SETTLE_S} s of each flight; "
               + machine.summary_caption(runs))
    if dropped:
        caption += f" ({dropped} column(s) left out to fit the terminal: widen it to see them)"
    t.caption = caption
    return t
