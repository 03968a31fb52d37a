"""The alpha program's interface to the world: its A/D and D/A words and their scales.

Which scratchpad word carries which sensor, and at what full scale, is defined once, in
``firmware/alpha.s`` (``.input AZ, 1`` and ``.equ AZ_FS, 8.0``); this module reads it from the
assembled image's symbols and converts flight records (``sim.channels`` units) to A/D words and
D/A words back to engineering units. Only the pairing of an I/O name with a channel lives here.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.sim.world.channels import G, FlightRecord

from . import source

# I/O name -> (channel, factor from the channel's Python unit to the unit of NAME_FS)
INPUT_CHANNELS = {
    "AZ": ("az", 1 / G), "AX": ("ax", 1 / G), "VT": ("vt", 1.0), "HD": ("hdot", 1.0),
    "MA": ("mach", 1.0), "QB": ("qbar", 1.0), "DE": ("de", 1.0), "DF": ("df", 1.0),
    "TH": ("throttle", 1.0),
}
OUTPUT_UNITS = {"ALPHA": "rad", "ALPHAI": "rad", "WT": "lb"}


def to_words(values, full_scale: float) -> np.ndarray:
    """A/D conversion: round to the nearest step of a 16-bit two's-complement word, saturating
    at the ends of the range (a converter cannot exceed its full scale)."""
    n = np.rint(np.asarray(values, dtype=float) / full_scale * 32768.0)
    return (np.clip(n, -32768, 32767).astype(np.int64) & 0xFFFF)


def from_words(words, full_scale: float) -> np.ndarray:
    w = np.asarray(words, dtype=np.int64) & 0xFFFF
    return np.where(w >= 0x8000, w - 0x10000, w) * (full_scale / 32768.0)


@dataclass
class AlphaProgram:
    """An assembled alpha program with its I/O map."""
    image: object                      # alpha69.asm.image.Image
    inputs: dict[str, tuple[int, float]]    # name -> (address, full scale)
    outputs: dict[str, tuple[int, float]]
    idle: int                          # ROM address of the idle loop
    w_init: float                      # lb: the initial weight preset at power-up (IV.4.8)

    @classmethod
    def from_image(cls, image) -> "AlphaProgram":
        sym = image.symbols

        def fs(name):
            if f"{name}_FS" not in sym:
                raise UserError(f"the program has no .equ {name}_FS for its I/O word {name}")
            return float(sym[f"{name}_FS"].value)

        missing = [n for n in INPUT_CHANNELS if n not in image.inputs]
        if missing:
            raise UserError(f"the program lacks A/D input words {', '.join(missing)}")
        ins = {n: (image.inputs[n], fs(n)) for n in INPUT_CHANNELS}
        outs = {n: (image.outputs[n], fs(n)) for n in OUTPUT_UNITS}
        return cls(image, ins, outs, int(sym["idle"].value), float(sym["W_INIT_LB"].value))

    # --- frames ----------------------------------------------------------------------------
    def input_words(self, record: FlightRecord) -> dict[str, np.ndarray]:
        """A/D words per frame (one record sample per frame) for every input."""
        out = {}
        for name, (ch, factor) in INPUT_CHANNELS.items():
            if ch not in record:
                raise UserError(f"the flight record has no channel {ch!r} for input {name}")
            out[name] = to_words(record[ch] * factor, self.inputs[name][1])
        return out

    def initial_scratchpad(self, words: dict[str, np.ndarray]) -> list[int]:
        """Power-up contents: the initial weight and the first airspeed (IV.4.8), and the first
        frame's A/D words already converted."""
        scratch = [0] * 31
        for name, (addr, _) in self.inputs.items():
            scratch[addr] = int(words[name][0])
        scratch[self.outputs["WT"][0]] = int(to_words(self.w_init, self.outputs["WT"][1]))
        # VP holds the last airspeed halved (alpha.s: V/2 - Vp/2 cannot wrap)
        vt = int(words["VT"][0])
        scratch[int(self.image.symbols["VP"].value)] = ((vt - 0x10000 if vt & 0x8000 else vt)
                                                        >> 1) & 0xFFFF
        return scratch

    def schedule(self, words: dict[str, np.ndarray], frame_clocks: int) -> list[tuple]:
        """I/O events: frame k's A/D words land at the word boundary that starts frame k."""
        ev = []
        n = len(next(iter(words.values())))
        for k in range(1, n):
            for name, (addr, _) in self.inputs.items():
                ev.append((k * frame_clocks, addr, int(words[name][k])))
        return ev

    def decode_outputs(self, frames: list[list[int]]) -> dict[str, np.ndarray]:
        arr = np.asarray(frames, dtype=np.int64).reshape(len(frames), len(self.outputs))
        return {name: from_words(arr[:, i], fs)
                for i, (name, (_, fs)) in enumerate(self.outputs.items())}

    @property
    def readout(self) -> list[int]:
        return [addr for addr, _ in self.outputs.values()]


def build(aircraft_file: str | None = None, **fit_options):
    """Assemble firmware/alpha.s; with ``aircraft_file``, first regenerate its C_z include from
    that aircraft (alpha69 fit, with ``fit_options``: alpha_range, mach_range, weighting) in a
    scratch copy, so the packaged sources stay untouched. Returns (AlphaProgram, fit report or
    None)."""
    from alpha69.asm.assembler import assemble_file
    if aircraft_file is None:
        return AlphaProgram.from_image(assemble_file(source("alpha.s"))), None
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.aircraft import load_aircraft
    from .fit import fit, write_include
    ac = load_aircraft(aircraft_file)
    f = fit(AeroModel(ac), **fit_options)
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(source("alpha.s"), Path(tmp) / "alpha.s")
        (Path(tmp) / "generated").mkdir()
        write_include(f, Path(tmp) / "generated" / "appendix.inc", str(aircraft_file))
        image = assemble_file(Path(tmp) / "alpha.s")
    return AlphaProgram.from_image(image), f.report
