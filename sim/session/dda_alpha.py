"""The DDA's alpha patch flown live in a session (report Section V.3, Figure 23), for
``alpha.AlphaLink``: the patch built at the reset point of the flight's first sample (3.3), its
A/D channels fed each sample's words and its D/A words read back as alpha, alpha_i and the
weight, as ``sim/machines/dda/fly.py`` reads them.

A live flight knows only the samples so far: each sample's A/D words are written at once, at
the next word boundary, and held for 20 ms (``alpha69 run`` interpolates between samples to
each channel's conversion time); the increment generator then slews each whole word to them
one count a cycle either way (docs/interpretations.md D-S3).
"""

from __future__ import annotations

import numpy as np

from alpha69.firmware.dda.alpha import ALPHA_FS
from alpha69.sim.machines import machine
from alpha69.sim.machines.dda.fly import RECORD_CHANNELS, RESET_FIELDS, reset_point
from alpha69.sim.session import open_session

__all__ = ["DDAAlpha", "reset_words"]


def reset_words(patch) -> dict[int, int]:
    """The A/D words of the patch's reset point (channel -> count): what the converters read
    as the flight starts (``fly.ad_events`` writes them at clock 0)."""
    return {ch: patch.scales.word(scale, getattr(patch.reset, RESET_FIELDS[name]))
            for name, (ch, scale) in patch.channels.items()}


class DDAAlpha:
    """The patch of ``first_sample``'s reset point in a session of ``engine``."""

    def __init__(self, engine: str, first_sample: dict, fit=None, progress=None):
        desc = machine("dda")
        self.program = desc.program(fit) if fit is not None else desc.program()
        rec = {k: np.array([float(v)]) for k, v in first_sample.items()}
        self.patch, self.compiled = self.program.patch(reset_point(rec))
        self.session = open_session("dda", engine, self.compiled.program, progress=progress)
        p = self.session.params
        self._lsb = 1 << (p.word_bits - 1)
        self._limit = self._lsb - 1
        self.session.feed(reset_words(self.patch), clock=0)

    def words(self, sample: dict) -> dict[int, int]:
        """The patch's A/D words (channel -> signed count) for one sample."""
        out = {}
        for name, (ch, scale) in self.patch.channels.items():
            src, factor = RECORD_CHANNELS[name]
            w = int(np.rint(float(sample[src]) * factor / getattr(self.patch.scales, scale)))
            out[ch] = max(-self._lsb, min(self._limit, w))
        return out

    def feed(self, sample: dict) -> None:
        self.session.feed(self.words(sample))

    def outputs(self) -> dict:
        s, m2 = self.session, self.patch.method2
        out = {"alpha": s.read_da(0) * (ALPHA_FS / self._lsb), "alpha_i": float("nan"),
               "weight": float(self.program.fit.weight)}
        if m2 is not None:          # D/A 1: alpha_i (Method II), D/A 2: the weight estimate
            out["alpha_i"] = s.read_da(1) * m2.alpha_i_lsb
            out["weight"] = s.read_da(2) * m2.weight_lsb
        return out
