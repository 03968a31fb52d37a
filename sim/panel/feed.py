"""What the panel needs of a machine running a flight, written once for both machines (report
Sections V.3 and V.4): step it (by sample, and by the machine's own steps: instruction and clock
on the whole-number computer, unit and cycle on the DDA), read alpha at every 20 ms sample, show
its front panel, and flip a bit of it beside a fault-free twin to show the recovery (V.4.1).

A :class:`Feed` drives a *core*: one machine on one engine fed the flight's A/D words, as
``sim.session`` gives it; ``wnc_feed`` and ``dda_feed`` are the two machines' feeds, chosen by
the step the descriptor computes in (``machine.step``), never by the machine's name.
"""

from __future__ import annotations

import math
import random

from alpha69.errors import UserError
from alpha69.sim.loop.metrics import FAULT_THRESHOLD_DEG

__all__ = ["Feed", "Recovery"]

RECOVERY_WINDOW_S = 10.0        # how long an upset is followed before it is called "not recovered"


class Recovery:
    """One upset followed sample by sample against the fault-free twin: alpha's departure
    (deg) and whether the state is the twin's again (report V.4.1: "corrected the next
    cycle")."""

    def __init__(self, text: str, sample: int, samples_per_s: float = 50.0):
        self.text, self.sample = text, sample
        self.dev: dict[int, float] = {}
        self.max_dev = 0.0
        self.state = "pending"          # pending, departed, recovered, not recovered
        self.recovered_at: int | None = None
        self.alpha_back_at: int | None = None
        self.differs: list[str] = []
        self._limit = int(RECOVERY_WINDOW_S * samples_per_s)

    def add(self, k: int, dev_deg: float, differs: list[str]) -> None:
        """Sample ``k``: |alpha - twin's alpha| and the state words that differ from the twin's."""
        if self.state in ("recovered", "not recovered"):
            return
        self.dev[k] = dev_deg
        self.max_dev = max(self.max_dev, dev_deg)
        self.differs = differs
        if self.state == "pending" and (dev_deg > 0 or differs):
            self.state = "departed"
        if dev_deg <= FAULT_THRESHOLD_DEG:
            if self.alpha_back_at is None:
                self.alpha_back_at = k
        else:
            self.alpha_back_at = None
        if not differs and k >= self.sample:
            self.state, self.recovered_at = "recovered", k
        elif k - self.sample > self._limit:
            self.state = "not recovered"

    @property
    def finished(self) -> bool:
        return self.state in ("recovered", "not recovered")

    def view(self) -> dict:
        frames = None if self.recovered_at is None else self.recovered_at - self.sample
        if self.state == "recovered":
            summary = (f"{self.text}: recovered after {frames} sample(s), the state the "
                       f"fault-free machine's again; alpha departed {self.max_dev:.3f} deg")
        elif self.state == "not recovered":
            back = ("alpha back within 0.1 deg" if self.alpha_back_at is not None
                    else "alpha still off")
            summary = (f"{self.text}: not recovered in {RECOVERY_WINDOW_S:g} s ({back}; "
                       f"{', '.join(self.differs[:4])} differ); departed {self.max_dev:.3f} deg")
        elif self.state == "departed":
            summary = (f"{self.text}: departed {self.max_dev:.3f} deg, now "
                       f"{self.dev[max(self.dev)]:.3f}; {', '.join(self.differs[:4]) or '-'} "
                       f"differ")
        else:
            summary = f"{self.text}: waiting for it to land"
        return {"text": self.text, "sample": self.sample, "state": self.state,
                "max_dev_deg": self.max_dev, "frames_to_recover": frames,
                "differs": self.differs, "summary": summary}


class Feed:
    """A machine flying a :class:`sim.panel.flight.LiveFlight` on an engine, with its fault-free
    twin beside it. Subclasses set ``layout`` ("registers": lamps, listing and scratchpad;
    "board": the DDA's units) and ``bits`` (of a word), and implement the methods that raise
    NotImplementedError; ``steps`` ((key, label) of the page's step buttons besides "sample")
    come from the session."""
    layout = ""
    bits = 16

    def __init__(self, machine, engine: str, program, flight):
        self.machine, self.engine, self.program, self.flight = machine, engine, program, flight
        self.n = flight.n
        self.next_sample = 0            # the sample whose alpha is read next
        self.readouts: list[tuple[int, float, float | None]] = []   # (k, alpha, twin's)
        self.recovery: Recovery | None = None
        self.upsets_made = 0
        self.prepare()
        self.core = self.open_core()
        # the fault-free twin the recovery is judged against (docs/interpretations.md P4): a
        # copy made at the upset where the session can be copied, else a second machine run
        # beside this one all along
        self.lockstep = not self.core.can_clone()
        self.twin = self.open_core() if self.lockstep else None
        self.steps = tuple(self.core.steps)
        self._follow_state(False)

    # --- what a subclass does ---------------------------------------------------------------
    def prepare(self) -> None:
        """What the cores are built from (the A/D words, the readout clocks)."""

    def open_core(self):
        """A ``sim.panel.cores.Core`` of the machine at power-up."""
        raise NotImplementedError

    def read_alpha(self, session) -> float:
        """alpha (rad) as the session's D/A word holds it now."""
        raise NotImplementedError

    def read_state(self, session) -> dict:
        """The state the twin is compared in: name -> value."""
        raise NotImplementedError

    def upset_text(self, word: str, bit: int) -> str:
        """The ``--inject`` text of a flip of ``bit`` of ``word`` as soon as it can be made."""
        raise NotImplementedError

    def upset_words(self) -> list[str]:
        raise NotImplementedError

    def panel(self) -> dict:
        raise NotImplementedError

    def program_view(self) -> dict:
        raise NotImplementedError

    # --- written once -----------------------------------------------------------------------
    def _follow_state(self, on: bool) -> None:
        """Readouts keep the whole state only while an upset is followed (cheaper otherwise)."""
        for core in (self.core, self.twin):
            if core is None:
                continue
            s = core.s
            core.read = ((lambda s=s: (self.read_alpha(s), self.read_state(s))) if on
                         else (lambda s=s: (self.read_alpha(s), None)))

    def _collect(self) -> None:
        twin = dict(self.twin.take()) if self.twin is not None else {}
        for k, (alpha, state) in self.core.take():
            t_alpha, t_state = twin.get(k, (None, None))
            rec = self.recovery
            if rec is not None and not rec.finished and state is not None and t_state is not None:
                differs = sorted(n for n, v in state.items() if t_state.get(n) != v)
                rec.add(k, math.degrees(abs(alpha - t_alpha)), differs)
                if rec.finished:
                    self._follow_state(False)
                    if not self.lockstep:
                        self.twin.close()
                        self.twin = None
            self.readouts.append((k, alpha, t_alpha))
            self.next_sample = k + 1

    def run_sample(self) -> None:
        """Run to the readout of ``next_sample`` and read it (``readouts``)."""
        self.core.run_sample()
        self._follow()

    def _follow(self) -> None:
        if self.twin is not None:
            self.twin.run_to(self.core.clock)
        self._collect()

    @property
    def done(self) -> bool:
        return self.next_sample >= self.n

    def take_readouts(self) -> list[tuple[int, float, float | None]]:
        out, self.readouts = self.readouts, []
        return out

    def do_step(self, by: str) -> None:
        if by == "sample":
            self.run_sample()
            return
        if by not in dict(self.steps):
            raise UserError(f"step by {by!r}: this machine steps by "
                            f"{', '.join(['sample', *dict(self.steps)])}")
        self.core.step(by)
        self._follow()

    def upset(self, word: str | None = None, bit: int | None = None, rng=None) -> str:
        """A bit flip (``word``/``bit``: None for a random one) and the recovery followed."""
        rng = rng or random.Random()
        words = self.upset_words()
        if word is None:
            word = rng.choice(words)
        if word not in words:
            raise UserError(f"upset word {word!r}: choose one of {', '.join(words)}")
        if bit is None:
            bit = rng.randrange(self.bits)
        if not (isinstance(bit, int) and 0 <= bit < self.bits):
            raise UserError(f"upset bit {bit!r}: give 0 to {self.bits - 1}")
        if self.recovery is not None and not self.recovery.finished:
            raise UserError("an upset is still being followed; wait for its recovery")
        text = self.upset_text(word, bit)
        if not self.lockstep:
            if self.twin is not None:
                self.twin.close()
            self.twin = self.core.clone()           # before the flip is queued
            if self.twin is None:
                raise UserError(f"on the {self.engine} engine an upset is made at a "
                                f"{self.core.s.cycle_name} boundary: step to it first")
        try:
            self.core.s.upset(text)
        except UserError:
            if not self.lockstep:
                self.twin.close()
                self.twin = None
            raise
        self.upsets_made += 1
        self.recovery = Recovery(text, self.next_sample)
        self._follow_state(True)
        return text

    def close(self) -> None:
        self.core.close()
        if self.twin is not None:
            self.twin.close()
