"""One flight of the alpha program on the whole-number computer (report Sections IV-V, Figure 23):
the world's channels to the program's A/D words, one word set per 20 ms frame; the machine run
clock by clock from power-up on an engine; its D/A words read at every frame end and compared
with the double-precision twin fed the same words (``firmware.wnc.model``). :func:`fly_lanes`
flies the same frames (the same I/O schedule) on every lane of the lane-parallel gate engine,
each lane with its own fault: the campaigns of ``sim.studies.stuck_at`` and
``sim.studies.upset_campaign``.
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

__all__ = ["INPUT_CHANNELS", "input_words", "fly", "fly_lanes", "end_clock",
           "program_limits"]

# the program's input word -> (world channel, factor from the channel's unit to the word's)
INPUT_CHANNELS = {
    "AZ": ("az", 1 / G), "AX": ("ax", 1 / G), "VT": ("vt", 1.0), "HD": ("hdot", 1.0),
    "MA": ("mach", 1.0), "QB": ("qbar", 1.0), "DE": ("de", 1.0), "DF": ("df", 1.0),
    "TH": ("throttle", 1.0),
    "QR": ("q", 1.0),       # the pitch-rate program only (fit --pitch-rate; beyond the report)
}


def input_words(prog: AlphaProgram, record: FlightRecord) -> dict[str, np.ndarray]:
    """A/D words per frame (one record sample per frame) for every input of ``prog``."""
    values = {}
    for name in prog.inputs:            # only what the program reads: QR is optional
        ch, factor = INPUT_CHANNELS[name]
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


def _frames(prog: AlphaProgram, record: FlightRecord, frames: int | None):
    """The flight at its frames (``frames``: only the first so many) and the A/D words of each:
    what a single-lane and a lane-parallel flight are both built from."""
    rec = frame_samples(record)
    if frames is not None:
        rec = type(rec)({k: v[:frames] for k, v in rec.data.items()}, dict(rec.meta))
    return rec, input_words(prog, rec)


def _run_args(prog: AlphaProgram, words) -> dict:
    """``engine.run``'s arguments for the frames of ``words``: one frame more than there are
    samples (the D/A words of frame k are read at the boundary that ends it, so the last
    sample's results are read at the start of frame n), the I/O schedule, the readout."""
    n = len(next(iter(words.values())))
    return dict(frames=n + 1, io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)),
                readout=prog.readout, trace=False, watch_pc=prog.idle)


def _outputs(run: FlightRun, prog: AlphaProgram, res, words) -> FlightRun:
    """The run's outputs from the engine's result: D/A words decoded, busy clocks, the
    alpha word per frame; ``detail["steps"]``: (clock at which each frame's alpha is read,
    alpha), the series the campaigns compare lanes by."""
    n = len(run.record)
    if len(res.da) != n:
        raise RuntimeError(f"engine returned {len(res.da)} frame readouts for {n} frames")
    run.outputs = prog.decode_outputs(res.da)
    run.busy = list(res.busy[:n])
    run.clocks_per_second = res.clocks_per_second
    run.limits = program_limits(prog)
    alpha = list(prog.outputs).index("ALPHA")
    run.detail = {"alpha_words": [f[alpha] for f in res.da], "words": words,
                  "steps": (FRAME_CLOCKS * np.arange(1, n + 1), run.outputs["ALPHA"]),
                  "state": res.state}
    return run


def fly(prog: AlphaProgram, record: FlightRecord, engine, *, fc=None, maneuver="", upsets=(),
        vcd=None, progress=None, frames: int | None = None) -> FlightRun:
    """The program over ``record`` (at any rate: frame-sampled here) on ``engine``.
    ``frames``: only the first so many frames (the stuck-at campaign's short runs)."""
    rec, words = _frames(prog, record, frames)
    run = FlightRun(fc, maneuver, rec)
    kwargs = {}
    if vcd:
        kwargs = {"vcd": vcd["path"], "vcd_window": vcd["window"]}
    if progress is not None and engine.frame_progress:
        kwargs["progress"] = progress
    if upsets:
        kwargs["upsets"] = [u.engine_form for u in upsets]
    res = engine.run(prog.image.rom, prog.initial_scratchpad(words), **_run_args(prog, words),
                     **kwargs)
    _outputs(run, prog, res, words)
    try:
        run.float_outputs = run_float(prog, words)
    except TwinError as exc:        # an error, never a row of NaN in the summary
        raise UserError(f"{run.label}: {exc}") from None
    return run


def fly_lanes(prog: AlphaProgram, record: FlightRecord, engine, faults, *, fc=None,
              maneuver="", frames: int | None = None) -> list[FlightRun]:
    """The same flight on every lane of a lane-parallel gate engine
    (``sim.engines.lanes``), each lane with its entry of ``faults`` (lane 0: None, the
    fault-free machine): one FlightRun per entry, without the float twin (the campaigns
    compare a lane with lane 0, not with the twin); ``detail["end_clock"]``: the clock the
    flight ends at (an upset must land before it)."""
    rec, words = _frames(prog, record, frames)
    args = _run_args(prog, words)
    results = engine.run(prog.image.rom, prog.initial_scratchpad(words), **args, faults=faults)
    runs = [_outputs(FlightRun(fc, maneuver, rec), prog, res, words) for res in results]
    for run in runs:
        run.detail["end_clock"] = args["frames"] * FRAME_CLOCKS
    return runs


def end_clock(prog: AlphaProgram, record: FlightRecord, frames: int | None = None) -> int:
    """The clock a flight of ``record`` ends at (an upset must land before it)."""
    return _run_args(prog, _frames(prog, record, frames)[1])["frames"] * FRAME_CLOCKS
