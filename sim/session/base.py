"""What every stepping session shares, on either machine of report Section V and any engine: a
machine loaded with its program, stopped at a clock, advanced by clock, by step (a WNC
instruction, a DDA unit of 20 clocks), by the machine's cycle (the WNC's 20 ms frame, the DDA's
960-clock computer cycle) or by 20 ms, with breakpoints and watches, A/D words fed as the run
goes, upsets in the ``--inject`` language (``rtl.upset_names``, the machine's descriptor) and
the state as a dict.

A subclass (one per machine and engine) gives the primitives: ``_run(stop, steps)`` (advance to
clock ``stop`` at the latest, or ``steps`` more steps; return the reason it stopped),
``_flip(target, word, bit)``, ``state()``, ``read``/``write`` by name, ``feed``. The splitting of
runs at pending upsets, the run's limits and the stop's report are here, once.
"""

from __future__ import annotations

import bisect
import dataclasses
from dataclasses import dataclass, field

from alpha69.errors import UserError, clip

__all__ = ["Stop", "Session", "REASONS", "SLICE_CLOCKS", "enqueue"]

# why a run stopped
REASONS = ("clock", "step", "break", "watch")
# clocks a long run goes in one call at most: the caller gets control back (Ctrl-C, a page
# update) about every 0.1 s on Verilator
SLICE_CLOCKS = 1 << 18


@dataclass
class Stop:
    """Where a run stopped: ``reason`` one of ``REASONS``; ``watch``: the watch that fired."""
    reason: str
    clock: int
    watch: str | None = None
    upsets: list = field(default_factory=list)      # the upsets made on the way (their texts)


class Session:
    """A machine stopped at a clock; see the module docstring. Class attributes: ``machine``
    ("wnc"/"dda"), ``engine`` (its name), ``word_clocks`` (clocks of a word time),
    ``step_name`` ("instruction"/"unit"), ``cycle_clocks`` (the WNC frame, the DDA cycle),
    ``frame_clocks`` (20 ms), ``clock_granular`` (it stops inside a word time)."""
    machine = ""
    engine = ""
    word_clocks = 1
    step_name = "step"
    cycle_name = "cycle"
    cycle_clocks = 1
    frame_clocks = 1
    clock_hz = 1
    clock_granular = True

    def __init__(self):
        self.breaks: set[int] = set()
        self.watches: list[str] = []
        self.pending: list[tuple] = []          # upsets to come: (engine form, text)
        self.upsets_done: list[str] = []

    # --- the primitives a subclass gives ---------------------------------------------------
    @property
    def clock(self) -> int:
        raise NotImplementedError

    @property
    def steps_done(self) -> int:
        """Steps since reset: instructions retired (WNC), word times run (DDA)."""
        raise NotImplementedError

    def _run(self, stop: int, steps: int | None) -> tuple[str, str | None]:
        """Advance to clock ``stop`` at the latest or ``steps`` more steps: (the reason, the
        watch that fired)."""
        raise NotImplementedError

    def _flip(self, target: str, word: int, bit: int) -> None:
        raise NotImplementedError

    def _refuse_flip(self, form) -> str | None:
        """Why this engine cannot take the flip ``form`` (an engine form), or None."""
        return None

    def _parse_upset(self, text: str):
        """The machine descriptor's ``Upset`` of ``text``."""
        raise NotImplementedError

    def _sync_watches(self) -> None:
        """The watches (``self.watches``) given to the engine."""

    def _sync_breaks(self) -> None:
        """The breakpoints given to the engine."""

    def state(self) -> dict:
        raise NotImplementedError

    def close(self) -> None:
        """Free what the engine holds (a Verilator model); the session is unusable after."""

    def clone(self) -> "Session":
        """A new session of the same engine in this one's state: the machine, its clock, the
        A/D words and upsets to come, the breakpoints and watches (a fault-free twin from the
        moment of an upset)."""
        raise NotImplementedError

    def _copy_common(self, other: "Session") -> None:
        """The session-level settings of ``other`` (after the engine's own state is copied)."""
        self.pending = list(other.pending)
        self.upsets_done = list(other.upsets_done)
        self.set_breaks(other.breaks)
        self.set_watches(other.watches)

    # --- running -----------------------------------------------------------------------------
    def run(self, clocks: int | None = None, *, steps: int | None = None,
            until: int | None = None, breaks: bool = True) -> Stop:
        """Advance ``clocks`` clocks, to clock ``until``, or ``steps`` steps, whichever comes
        first (a breakpoint or watch may stop it before; ``breaks=False``: the breakpoints do
        not); upsets due on the way are made."""
        if not breaks and self.breaks:
            kept, self.breaks = self.breaks, set()
            self._sync_breaks()
            try:
                return self.run(clocks, steps=steps, until=until)
            finally:
                self.breaks = kept
                self._sync_breaks()
        stops = [c for c in (None if clocks is None else self.clock + clocks, until)
                 if c is not None]
        if not stops and steps is None:
            raise ValueError("give clocks, until or steps")
        stop = min(stops) if stops else None
        if stop is not None and stop < self.clock:
            raise UserError(f"clock {stop} is before the session's clock {self.clock}")
        if stop is not None and not self.clock_granular and stop % self.word_clocks:
            raise UserError(f"the {self.engine} engine stops only at word boundaries (every "
                            f"{self.word_clocks} clocks): clock {stop} is inside a word time; "
                            "--engine verilator or amaranth stop at any clock")
        made, first = [], self.steps_done
        reason = "clock"
        while True:
            left = None if steps is None else steps - (self.steps_done - first)
            if left is not None and left <= 0:
                reason = "step"
                break
            target = self.clock + SLICE_CLOCKS        # in slices: Ctrl-C acts between
            if stop is not None:
                target = min(target, stop)
            if self.pending:
                target = min(target, self.pending[0][0][0] + 1)   # right after its edge
            reason, watch = self._run(target, left)
            if reason == "step":
                continue                  # counted above (a flip may have split the steps)
            if reason in ("break", "watch"):
                return Stop(reason, self.clock, watch, made)
            if self.pending and self.clock == self.pending[0][0][0] + 1:
                (_, target_, word, bit), text = self.pending.pop(0)
                self._flip(target_, word, bit)
                self.upsets_done.append(text)
                made.append(text)
                continue
            if stop is not None and self.clock >= stop:
                break
        return Stop(reason, self.clock, None, made)

    def step(self, n: int = 1) -> Stop:
        """``n`` steps: instructions retired (WNC), units (word times, DDA)."""
        return self.run(steps=self._count(n))

    def clocks(self, n: int = 1) -> Stop:
        return self.run(self._count(n))

    def cycle(self, n: int = 1) -> Stop:
        """To the ``n``-th next cycle boundary (the WNC's frame, the DDA's 960 clocks), past the
        breakpoints (a watch stops it)."""
        c = self.cycle_clocks
        return self.run(until=(self.clock // c + self._count(n)) * c, breaks=False)

    def frame(self, n: int = 1) -> Stop:
        """To the ``n``-th next 20 ms boundary (the WNC's frame; 100,000 DDA clocks), past the
        breakpoints (a watch stops it)."""
        c = self.frame_clocks
        return self.run(until=(self.clock // c + self._count(n)) * c, breaks=False)

    def cont(self, limit: int | None = None) -> Stop:
        """Until a breakpoint or watch (or ``limit`` clocks, to a word boundary on an engine
        that stops only there)."""
        limit = 2**62 if limit is None else limit
        if not self.clock_granular:
            limit = -(-(self.clock + limit) // self.word_clocks) * self.word_clocks - self.clock
        return self.run(limit)

    @staticmethod
    def _count(n) -> int:
        if not isinstance(n, int) or n < 1:
            raise UserError(f"a count is a whole number >= 1, not {clip(n)!r}")
        return n

    # --- breakpoints, watches, upsets --------------------------------------------------------
    def set_breaks(self, addresses) -> None:
        self.breaks = set(addresses)
        self._sync_breaks()

    def set_watches(self, names) -> None:
        """Watch names (``self.watch_names()``): stop when one changes (WNC) or crosses."""
        self.watches = list(names)
        self._sync_watches()

    def upset(self, text: str):
        """An upset in the ``--inject`` language, made when the run reaches its clock (now, if
        its clock is the one just ended). ``now`` for CLOCK: the clock just ended."""
        parts = text.split(":")
        if parts[0] in ("ff", "reg", "mem"):
            k = 3 if parts[0] == "mem" else 2
            if len(parts) > k and parts[k] == "now":
                parts[k] = str(self.clock - 1)
        text = ":".join(parts)
        u = self._parse_upset(text)
        forms = [u.engine_form] if u.engine_form else []
        if not forms:                # an upset input (the DDA's y:, r:, inc:): at its clock
            u = dataclasses.replace(u, clock=self._input_upset(u))
        for form in forms:
            if len(form) == 4:
                if form[0] + 1 < self.clock:
                    raise UserError(f"upset {clip(text)!r}: clock {form[0]} has passed (the "
                                    f"session is at clock {self.clock})")
                why = self._refuse_flip(form)
                if why:
                    raise UserError(f"upset {clip(text)!r}: {why}")
        for form in forms:
            if len(form) == 4:
                self.pending.append((form, text))
        self.pending.sort(key=lambda p: p[0][0])
        if self.pending and self.pending[0][0][0] + 1 == self.clock:
            self.run(0)                          # due now: made before anything reads it
        return u

    def _input_upset(self, u) -> int:
        """Schedule an upset that is not a flip (the DDA's upset inputs); its clock."""
        raise UserError(f"upset {clip(u.text)!r}: not a flip of the RTL's state")

    def describe(self, stop: Stop) -> str:
        """One line: where ``stop`` left the machine."""
        why = {"clock": "stopped", "step": "stepped", "break": "breakpoint",
               "watch": f"watch {stop.watch} changed"}[stop.reason]
        made = f"; upset {', '.join(stop.upsets)}" if stop.upsets else ""
        return f"{why} at clock {stop.clock}{made}"


def enqueue(queue: list, clock: int, key: int, value: int) -> None:
    """A fed A/D word into a session's queue of (clock, address or channel, word), kept in
    clock order; a word fed for the same clock as a queued one lands after it."""
    queue.insert(bisect.bisect_right(queue, clock, key=lambda q: q[0]), (clock, key, value))
