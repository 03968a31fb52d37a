"""One flight of the alpha program on the whole-number computer (report Sections IV-V, Figure 23):
the world's channels to the program's A/D words, one word set per 20 ms frame; the machine run
clock by clock from power-up on an engine; its D/A words read at every frame end and compared
with the double-precision twin fed the same words (``firmware.wnc.model``).
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.errors import UserError
from alpha69.firmware.wnc.interface import AlphaProgram
from alpha69.firmware.wnc.model import TwinError, run_float
from alpha69.isa.wnc.golden import IOSchedule
from alpha69.isa.wnc.tables import FRAME_CLOCKS
from alpha69.sim.loop.flights import frame_samples
from alpha69.sim.loop.result import FlightRun
from alpha69.sim.world.channels import G, FlightRecord

__all__ = ["INPUT_CHANNELS", "input_words", "fly", "program_limits"]

# the program's input word -> (world channel, factor from the channel's unit to the word's)
INPUT_CHANNELS = {
    "AZ": ("az", 1 / G), "AX": ("ax", 1 / G), "VT": ("vt", 1.0), "HD": ("hdot", 1.0),
    "MA": ("mach", 1.0), "QB": ("qbar", 1.0), "DE": ("de", 1.0), "DF": ("df", 1.0),
    "TH": ("throttle", 1.0),
}


def input_words(prog: AlphaProgram, record: FlightRecord) -> dict[str, np.ndarray]:
    """A/D words per frame (one record sample per frame) for every input of ``prog``."""
    values = {}
    for name, (ch, factor) in INPUT_CHANNELS.items():
        if ch not in record:
            raise UserError(f"the flight record has no channel {ch!r} for input {name}")
        values[name] = record[ch] * factor
    return prog.input_words(values)


def program_limits(prog: AlphaProgram) -> dict:
    """Where the program's outputs saturate, and the alpha range its C_z was fitted over (rad,
    lb): outside it the program's alpha is limited (at the word's full scale) or unreliable."""
    sym = prog.image.symbols
    fit_range = (float(sym["ALPHA_FIT_LO"].value), float(sym["ALPHA_FIT_HI"].value)) \
        if "ALPHA_FIT_LO" in sym else (-math.inf, math.inf)
    return {"alpha_fs": prog.outputs["ALPHA"][1], "alpha_i_fs": prog.outputs["ALPHAI"][1],
            "weight_max": prog.outputs["WT"][1] * (0.5 - 1 / 32768), "alpha_fit": fit_range}


def fly(prog: AlphaProgram, record: FlightRecord, engine, *, fc=None, maneuver="", upsets=(),
        vcd=None, progress=None, frames: int | None = None) -> FlightRun:
    """The program over ``record`` (at any rate: frame-sampled here) on ``engine``.
    ``frames``: only the first so many frames (the stuck-at campaign's short runs)."""
    rec = frame_samples(record)
    if frames is not None:
        rec = type(rec)({k: v[:frames] for k, v in rec.data.items()}, dict(rec.meta))
    run = FlightRun(fc, maneuver, rec)
    words = input_words(prog, rec)
    n = len(rec)
    kwargs = {}
    if vcd:
        kwargs = {"vcd": vcd["path"], "vcd_window": vcd["window"]}
    if progress is not None and engine.frame_progress:
        kwargs["progress"] = progress
    if upsets:
        kwargs["upsets"] = [u.engine_form for u in upsets]
    # one frame more than there are samples: the D/A words of frame k are read at the boundary
    # that ends it, so the last sample's results are read at the start of frame n
    res = engine.run(prog.image.rom, prog.initial_scratchpad(words), frames=n + 1,
                     io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)), readout=prog.readout,
                     trace=False, watch_pc=prog.idle, **kwargs)
    if len(res.da) != n:
        raise RuntimeError(f"engine returned {len(res.da)} frame readouts for {n} frames")
    run.outputs = prog.decode_outputs(res.da)
    run.busy = list(res.busy[:n])
    run.clocks_per_second = res.clocks_per_second
    try:
        run.float_outputs = run_float(prog, words)
    except TwinError as exc:        # an error, never a row of NaN in the summary
        raise UserError(f"{run.label}: {exc}") from None
    run.limits = program_limits(prog)
    alpha = list(prog.outputs).index("ALPHA")
    run.detail = {"alpha_words": [f[alpha] for f in res.da], "words": words}
    return run
