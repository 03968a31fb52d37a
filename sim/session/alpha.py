"""A session flown live (report Section IV-V, Figure 23: the computer in the loop): the alpha
program of either machine fed one flight sample every 20 ms and read back, for the front panel.
A *sample* is a dict of the flight record's channels in their units (``sim.world.channels``:
``az``, ``ax`` in ft/s^2, ``vt``, ``hdot`` in ft/s, ``mach``, ``qbar`` in lb/ft^2, ``de``,
``df`` in rad, ``throttle`` 0..1), as ``sim.loop.flights.frame_samples`` gives them.

``AlphaLink(machine, engine, first_sample)``: the program built (the WNC's ``alpha.s``; the
DDA's patch at the reset point of the first sample, 3.3) and loaded into a session at clock 0
(``link.session``). ``link.advance(next_sample)`` runs to the end of the current 20 ms (the WNC's
frame boundary; 100,000 DDA clocks), reads the outputs there and feeds the next sample's A/D
words: ``{"alpha": rad, "alpha_i": rad, "weight": lb, "clock": ..., "frame": k}`` (the WNC's
alpha of frame k is its result from sample k, read as frame k ends, as ``alpha69 run`` reads it).
"""

from __future__ import annotations

import numpy as np

from alpha69.firmware.wnc import interface
from alpha69.sim.machines.wnc.fly import INPUT_CHANNELS
from alpha69.sim.session import open_session

__all__ = ["AlphaLink", "wnc_words"]


def wnc_words(prog, sample: dict) -> dict[int, int]:
    """The WNC program's A/D words (address -> word) for one sample."""
    values = {name: np.array([float(sample[INPUT_CHANNELS[name][0]]) * INPUT_CHANNELS[name][1]])
              for name in prog.inputs}                 # QR only where the program reads it
    words = prog.input_words(values)
    return {prog.inputs[name][0]: int(w[0]) for name, w in words.items()}


class AlphaLink:
    """One machine flying a flight sample by sample (see the module docstring)."""

    def __init__(self, machine: str, engine: str, first_sample: dict, fit=None, progress=None):
        self.machine = machine
        if machine == "wnc":
            self.program = interface.build(fit)
            words = wnc_words(self.program, first_sample)
            named = {name: np.array([words[a]]) for name, (a, _) in self.program.inputs.items()}
            scratch = self.program.initial_scratchpad(named)
            self.session = open_session("wnc", engine, self.program.image.rom, scratch,
                                        self.program.image, progress=progress)
        else:
            # deferred: the DDA's patch builder and its flight module (only for a DDA link)
            from alpha69.sim.session.dda_alpha import DDAAlpha
            self._dda = DDAAlpha(engine, first_sample, fit, progress)
            self.program = self._dda.program
            self.session = self._dda.session
        self.frame = 0

    def advance(self, next_sample: dict) -> dict:
        """Run to the end of the current 20 ms, read the outputs, feed ``next_sample``."""
        s = self.session
        s.frame()
        self.frame = s.clock // s.frame_clocks
        if self.machine == "wnc":
            prog = self.program
            out = {name.lower(): float(interface.from_words(s.read_word(a), fs))
                   for name, (a, fs) in prog.outputs.items()}
            out = {"alpha": out["alpha"], "alpha_i": out["alphai"], "weight": out["wt"]}
            s.feed(wnc_words(prog, next_sample), clock=s.clock)
        else:
            out = self._dda.outputs()
            self._dda.feed(next_sample)
        out.update(clock=s.clock, frame=self.frame)
        return out

    def outputs_now(self) -> dict:
        """The outputs as the machine holds them now (mid-frame too)."""
        if self.machine == "wnc":
            a, fs = self.program.outputs["ALPHA"]
            return {"alpha": float(interface.from_words(self.session.read_word(a), fs))}
        return self._dda.outputs()

