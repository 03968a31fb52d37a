"""The alpha program's interface: its A/D and D/A words and their scales (report Section V.4,
Figure 23's inputs and outputs).

Which scratchpad word carries which sensor, and at what full scale, is defined once, in
``firmware/wnc/alpha.s`` (``.input AZ, 1`` and ``.equ AZ_FS, 8.0``); this module reads it from
the assembled image's symbols and converts engineering units (g, ft/s, lb/ft^2, rad, the throttle
fraction, in the unit of each ``NAME_FS``) to A/D words and D/A words back. Which world channel
feeds which input word is the simulation's business (``sim.machines.wnc``).
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from alpha69.asm.wnc.assembler import assemble_file
from alpha69.errors import UserError
from alpha69.firmware.wnc import source
from alpha69.firmware.wnc.include import write_include
from alpha69.isa.wnc.tables import SCRATCH_WORDS

# the A/D input words the program reads: accelerations Az, Ax (g), airspeed (ft/s), altitude
# rate (ft/s), Mach, dynamic pressure (lb/ft^2), elevator and flap (rad), throttle (0..1)
INPUT_NAMES = ("AZ", "AX", "VT", "HD", "MA", "QB", "DE", "DF", "TH")
# beyond the report: the pitch rate (rad/s, a rate gyro), read by a program fitted with
# alpha69 fit --pitch-rate (generated/pitch.inc declares it)
OPTIONAL_INPUTS = ("QR",)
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
    image: object                      # alpha69.asm.wnc.image.Image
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

        missing = [n for n in INPUT_NAMES if n not in image.inputs]
        if missing:
            raise UserError(f"the program lacks A/D input words {', '.join(missing)}")
        ins = {n: (image.inputs[n], fs(n)) for n in INPUT_NAMES + OPTIONAL_INPUTS
               if n in image.inputs}
        outs = {n: (image.outputs[n], fs(n)) for n in OUTPUT_UNITS}
        return cls(image, ins, outs, int(sym["idle"].value), float(sym["W_INIT_LB"].value))

    # --- frames ----------------------------------------------------------------------------
    def input_words(self, values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """A/D words per frame for every input, from ``values[name]`` per frame in the unit of
        the input's full scale."""
        missing = [n for n in self.inputs if n not in values]
        if missing:
            raise UserError(f"the program reads A/D words {', '.join(missing)} that the flight "
                            "does not give (QR: the pitch rate, trace column q_dps)")
        return {name: to_words(values[name], fs) for name, (_, fs) in self.inputs.items()}

    def initial_scratchpad(self, words: dict[str, np.ndarray]) -> list[int]:
        """Power-up contents: the initial weight and the first airspeed (IV.4.8), and the first
        frame's A/D words already converted."""
        scratch = [0] * SCRATCH_WORDS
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


def build(fit=None, source_name: str = "(Appendix aircraft)") -> "AlphaProgram":
    """Assemble firmware/wnc/alpha.s; with ``fit`` (a :class:`alpha69.firmware.fit.Fit`), its
    C_z include regenerated from that fit in a scratch copy, so the packaged sources stay
    untouched (``source_name``: the aircraft, for the include's header)."""
    if fit is None:
        return AlphaProgram.from_image(assemble_file(source("alpha.s")))
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(source("alpha.s"), Path(tmp) / "alpha.s")
        (Path(tmp) / "generated").mkdir()
        write_include(fit, Path(tmp) / "generated" / "appendix.inc", source_name)   # + pitch.inc
        image = assemble_file(Path(tmp) / "alpha.s")
    return AlphaProgram.from_image(image)
