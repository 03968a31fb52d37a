"""Progress of long work (a flight, a reproduction, a Verilator build, a long trace): a rich
progress bar on stderr when stderr is a terminal, nothing at all when it is not (a pipe, a log,
a test), so output that goes to files or other programs stays clean.

``with progress("flying", total=7) as bar: bar.advance(); bar.describe("FC-3 pullup")``.
``bar.line(text)`` is the ``progress=`` callable the Verilator build takes (one line per step).
"""

from __future__ import annotations

import sys
from contextlib import contextmanager

__all__ = ["progress", "Bar", "on_terminal"]


def on_terminal() -> bool:
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class Bar:
    """One task of a rich progress display, or a silent stand-in with the same methods."""

    def __init__(self, rich_progress=None, task=None):
        self._p, self._task = rich_progress, task

    def advance(self, n: float = 1) -> None:
        if self._p is not None:
            self._p.advance(self._task, n)

    def describe(self, text: str) -> None:
        if self._p is not None:
            self._p.update(self._task, description=text)

    def total(self, total: float | None) -> None:
        if self._p is not None:
            self._p.update(self._task, total=total)

    def set(self, completed: float) -> None:
        if self._p is not None:
            self._p.update(self._task, completed=completed)

    def line(self, text: str) -> None:
        """A build step or a note: the bar's description (a callable for ``progress=``)."""
        self.describe(text)


@contextmanager
def progress(description: str, total: float | None = None, *, enabled: bool | None = None):
    """A progress bar for the duration of the ``with`` (transient: it disappears at the end)."""
    if not (on_terminal() if enabled is None else enabled):
        yield Bar()
        return
    # deferred: rich's live display is drawn only on a terminal; elsewhere it is never loaded
    from rich.console import Console
    from rich.progress import (BarColumn, Progress, SpinnerColumn, TextColumn,
                               TimeElapsedColumn)
    columns = [SpinnerColumn(), TextColumn("{task.description}"), BarColumn(),
               TextColumn("{task.percentage:>3.0f}%") if total else TextColumn(""),
               TimeElapsedColumn()]
    # stderr is a terminal here (or the caller said so): draw even if rich would guess otherwise
    console = Console(stderr=True, force_terminal=True)
    with Progress(*columns, console=console, transient=True) as p:
        yield Bar(p, p.add_task(description, total=total))
