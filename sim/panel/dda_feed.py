"""The DDA on the panel (report Section V.3, Figure 28): the alpha patch built at the flight's
reset point (3.3), its A/D channels fed at their own word times as ``sim.machines.dda.fly``
feeds them (the same events as ``alpha69 run``), alpha read from D/A channel 0 at the end of
the computing cycle nearest each 20 ms sample, and the patch as a board of units: each unit's
name, Y register and output increment, and the D/A units' Y at their scale.
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.firmware.dda.alpha import ALPHA_FS
from alpha69.sim.panel.cores import Core, open_core
from alpha69.sim.panel.feed import Feed

__all__ = ["DDAFeed"]


class DDAFeed(Feed):
    layout = "board"

    def prepare(self) -> None:
        fly = self.machine.flight
        self.patch, self.compiled = self.program.patch(fly.reset_point(self.flight.record))
        dda = self.compiled.program
        params = getattr(dda, "params", None)
        self.bits = params.word_bits if params is not None else self.machine.word_bits
        self._lsb = 1 << (self.bits - 1)
        cycles = fly.cycles_of(self.n)
        grouped: dict[int, dict[int, int]] = {}
        for clock, ch, word in fly.ad_events(self.patch, self.flight.record, cycles):
            grouped.setdefault(clock, {})[ch] = word
        self._feeds = sorted(grouped.items())
        cycle_clocks = self.machine.step_clocks
        # sample k: the D/A word at the end of cycle rint(k x 20 ms / cycle) + 1 (cycle 0 is
        # the power-up load cycle), as fly.py reads it
        ends = np.rint(np.arange(self.n) * fly.FRAME_CYCLES).astype(int) + 1
        self._readouts = [int(e + 1) * cycle_clocks for e in ends]
        self._units = {u.slot: u for u in self.compiled.units}
        self._da_units = {u: j for j, u in enumerate(dda.da_map) if u in self._units}

    def open_core(self) -> Core:
        return open_core(self.machine, self.engine, self.compiled.program, self._feeds,
                         self._readouts)

    def read_alpha(self, session) -> float:
        return session.read_da(0) * (ALPHA_FS / self._lsb)

    def read_state(self, session) -> dict:
        st = session.state()
        out = {}
        for slot, u in self._units.items():
            out[f"Y {u.name}"] = st["y"][slot]
            out[f"R {u.name}"] = st["r"][slot]
        return out

    # --- upsets ------------------------------------------------------------------------------
    def upset_words(self) -> list[str]:
        return [u.name for u in self.compiled.units]

    def upset_text(self, word: str, bit: int) -> str:
        cycle = -(-self.core.clock // self.machine.step_clocks)      # the next whole cycle
        return f"y:{word}:{max(cycle, 1)}:{bit}"

    # --- the page ----------------------------------------------------------------------------
    def program_view(self) -> dict:
        units = [{"slot": u.slot, "name": u.name, "used": True,
                  "text": f"{u.kind} {u.name}: " + ", ".join(
                      f"{k} <- {c.src}" for k, c in u.conns.items())}
                 for u in self.compiled.units]
        return {"layout": self.layout, "title": f"{self.machine.title} ({self.engine})",
                "units": units, "steps": [["sample", "20 ms"], *self.steps],
                "upset_words": self.upset_words(), "bits": self.bits}

    def _value(self, slot: int, y: int) -> tuple[float | None, str]:
        j = self._da_units.get(slot)
        if j == 0:
            return math.degrees(y * ALPHA_FS / self._lsb), "deg"
        return y / self._lsb, "FS"

    def panel(self) -> dict:
        st = self.core.s.state()
        rec = self.recovery
        hit = set(rec.differs) if rec is not None and not rec.finished else set()
        units = []
        for slot, u in self._units.items():
            value, unit = self._value(slot, st["y"][slot])
            units.append({"slot": slot, "name": u.name, "y": st["y"][slot],
                          "dz": st["inc"][slot], "value": value, "unit": unit,
                          "hit": f"Y {u.name}" in hit or f"R {u.name}" in hit})
        return {"layout": self.layout, "clock": st["clock"], "cycle": st["cycle"],
                "unit": st["unit"], "units": units, "da": st["da"]}
