"""The panel's hold on a machine: a stepping session (``sim.session``) of one machine on one engine,
fed the flight's A/D words as it goes and read at the instants the closed loop reads it
(``alpha69 run``: report Section V.4, the WNC's D/A words at every 20 ms frame end; V.3, the
DDA's D/A channel at the end of the computing cycle nearest each 20 ms sample, as
``sim.machines.dda.fly`` reads it).

A core stops at every such instant it reaches, whichever way it is stepped (by a sample, an
instruction, a DDA unit or cycle, a clock): an instruction step in the idle loop ends at the
frame boundary where the interrupt abandons it, so no readout is ever stepped over.
"""

from __future__ import annotations

import bisect
import copy
import threading

from alpha69.rtl.state import targets
from alpha69.sim.session import open_session
from alpha69.sim.session.dda import GoldenDDA
from alpha69.sim.session.wnc import GoldenWNC

__all__ = ["Core", "open_core", "PURE_SESSIONS"]

# the sessions that are plain Python objects: a deep copy is an exact twin
PURE_SESSIONS = (GoldenWNC, GoldenDDA)


class Core:
    """A session, its A/D words (``feeds``: (clock, {address or channel: word}) in clock
    order) and its readout clocks (``readouts[k]``: where sample k is read); ``read()`` is
    what a readout keeps (the session's state, or the part of it a machine needs: the feed
    changes it while it follows an upset)."""

    def __init__(self, session, feeds, readouts: list[int], read=None, reopen=None, rtl=None):
        self.s, self.feeds, self.readouts = session, feeds, readouts
        self.read = read or session.state
        self.reopen, self.rtl = reopen, rtl     # a fresh session of the same machine, its RTL
        self.offset = 0         # the session's clock 0 is this core's clock ``offset``
        self.tick, self.slice = None, session.frame_clocks // 4
        self._fed = 0
        self._taken: list[tuple[int, object]] = []
        self._next = 0          # the readout this core reaches next
        s = session
        self.steps = [(s.step_name, s.step_name)]
        if s.cycle_clocks != s.frame_clocks:
            self.steps.append((s.cycle_name, f"{s.cycle_name} ({s.cycle_clocks} clocks)"))
        self.steps.append(("clock", "clock") if s.clock_granular else
                          ("word", f"word time ({s.word_clocks} clocks)"))

    @property
    def clock(self) -> int:
        return self.s.clock + self.offset

    def _run(self, until: int, steps: int | None = None) -> None:
        self.s.run(steps=steps, until=until - self.offset)

    def _boundary(self) -> int:
        """The next readout's clock (after the last sample: the end of the last cycle run)."""
        if self._next < len(self.readouts):
            return self.readouts[self._next]
        return self.readouts[-1] if self.readouts else 0

    def _feed(self, until: int) -> None:
        """The A/D words due up to ``until`` (and the next set: it lands at that boundary)."""
        j = bisect.bisect_right(self.feeds, until, key=lambda f: f[0])
        while self._fed < min(len(self.feeds), j + 1):
            clock, words = self.feeds[self._fed]
            self.s.feed(words, max(0, clock - self.offset))
            self._fed += 1

    def _after(self) -> None:
        while self._next < len(self.readouts) and self.clock >= self.readouts[self._next]:
            if self.clock == self.readouts[self._next]:
                self._taken.append((self._next, self.read()))
            self._next += 1

    def run_to(self, clock: int) -> None:
        """To ``clock`` (the twin following the machine), stopping at each readout on the way
        and, with a ``tick``, calling it every ``slice`` clocks (the page's updates go on
        during a long sample on a slow engine)."""
        while self.clock < clock:
            b = self._boundary()
            stop = clock if b <= self.clock else min(clock, b)
            if self.tick is not None:
                stop = min(stop, self.clock + self.slice)
            self._feed(stop)
            self._run(stop)
            self._after()
            if self.tick is not None:
                self.tick()

    def run_sample(self) -> None:
        """To the next readout."""
        if self._next < len(self.readouts):
            self.run_to(self.readouts[self._next])

    def step(self, by: str) -> None:
        s, boundary = self.s, self._boundary()
        if boundary <= self.clock:
            boundary = 2 ** 62                 # after the last sample: nothing to stop at
        self._feed(min(boundary, self.clock + s.cycle_clocks))
        if by == s.step_name:
            self._run(boundary, steps=1)
        elif by == "clock":
            self._run(min(boundary, self.clock + 1))
        else:
            size = s.word_clocks if by == "word" else s.cycle_clocks
            self._run(min(boundary, (self.clock // size + 1) * size))
        self._after()

    def take(self) -> list[tuple[int, object]]:
        """(sample, what ``read`` kept) for each readout reached since the last call."""
        out, self._taken = self._taken, []
        return out

    def clone(self) -> "Core | None":
        """An independent core in exactly this state (the fault-free twin of an upset), or None
        when the session cannot be copied: a session's own ``clone()``, else a golden model's
        session (pure Python) copied whole."""
        make = getattr(self.s, "clone", None)
        twin = copy.copy(self)
        twin._taken, twin.steps, twin.tick = [], list(self.steps), None
        if make is not None:
            twin.s = opened(make())
        elif isinstance(self.s, PURE_SESSIONS):
            twin.s = opened(copy.deepcopy(self.s))
        elif self.can_copy_rtl():
            twin.s, twin.offset = self._copy_rtl(), self.clock
            # the A/D words the machine holds queued, again for the copy
            twin._fed = bisect.bisect_left(self.feeds, self.clock, key=lambda f: f[0])
        else:
            return None
        return twin

    def can_clone(self) -> bool:
        """Whether :meth:`clone` can copy this session (at a cycle boundary, for the RTL's)."""
        return (hasattr(self.s, "clone") or isinstance(self.s, PURE_SESSIONS)
                or (self.reopen is not None and self.rtl is not None
                    and hasattr(self.s, "read")))

    def can_copy_rtl(self) -> bool:
        """Whether the RTL's state can be copied into a fresh session now: every register and
        memory is read and written by name, at a cycle boundary (where the session's own
        bookkeeping between two word times is the same as at power-up)."""
        return (self.reopen is not None and self.rtl is not None and hasattr(self.s, "read")
                and self.clock % self.s.cycle_clocks == 0)

    def _copy_rtl(self):
        fresh = self.reopen()
        for t in targets(self.rtl):
            for w in range(t.words):
                fresh.write(t.name, self.s.read(t.name, w), w)
        return fresh

    def close(self) -> None:
        release(self.s)


_OPEN: list[list] = []          # [session, released?] in the order they were opened
_LOCK = threading.Lock()


def opened(session):
    """Note a session as opened (see :func:`release`)."""
    with _LOCK:
        _OPEN.append([session, False])
    return session


def release(session) -> None:
    """Close ``session`` once every session opened before it is closed: the Verilator
    sessions hang when one is closed after a later one (docs/interpretations.md P6), so they
    are closed in the order they were opened."""
    with _LOCK:
        for entry in _OPEN:
            if entry[0] is session:
                entry[1] = True
        while _OPEN and _OPEN[0][1]:
            _OPEN.pop(0)[0].close()


def open_core(machine, engine: str, program, feeds, readouts, read=None, **session_args
              ) -> Core:
    """A core of ``machine`` (a descriptor) on ``engine`` with ``program`` loaded (the session's
    program argument: the WNC's ROM words, the DDA's ``DDAProgram``)."""
    def reopen():
        return opened(open_session(machine.name, engine, program, **session_args))
    return Core(reopen(), feeds, readouts, read, reopen, machine.rtl)
