"""A user's sensor trace as a flight (``alpha69 run --input``, docs/trace-format.md): read, then
refused before any machine is built if the closed loop cannot fly it. What can be read is the
trace reader's business (``sim.world.trace``); what can be flown is this module's: long enough
for the statistics, sampled as its own header says, without a gap the loop would fill with
invented data, and small enough for this computer's memory.
"""

from __future__ import annotations

import numpy as np

from alpha69.errors import UserError, describe_number, memory_bytes
from alpha69.sim.loop.flights import SAMPLE_S
from alpha69.sim.loop.metrics import SETTLE_S
from alpha69.sim.world.channels import FlightRecord
from alpha69.sim.world.trace import declared_spacing, print_warning, read_trace

__all__ = ["read_flyable", "MIN_SECONDS", "MAX_GAP_SAMPLES", "MAX_GAP_S", "BYTES_PER_FRAME"]

# the statistics start after the settling time, and need a frame after it
MIN_SECONDS = SETTLE_S + SAMPLE_S
# a gap longer than both of these is data missing, which interpolation would invent
MAX_GAP_SAMPLES = 10          # times the trace's median spacing
MAX_GAP_S = 1.0
# what a 20 ms frame of a flight costs in memory: the channels at the frame rate, the machine's
# outputs, the twin's and the summary's working copies (measured: about 1.6 kB; twice that)
BYTES_PER_FRAME = 4096


def _memory() -> int:
    return memory_bytes()


def _size(n: float) -> str:
    return f"{n / 1e9:.3g} GB" if n >= 1e9 else f"{n / 1e6:.3g} MB"


def read_flyable(path: str, progress=None, warn=None) -> FlightRecord:
    """The trace at ``path``, or a one-line UserError saying why the loop cannot fly it; the
    reader's warnings (``warn``; default: to stderr) only for a trace that is flown."""
    warnings: list[str] = []
    rec = read_trace(path, progress=progress, warn=warnings.append)
    t = rec["t"]
    span = float(t[-1] - t[0])
    if span < MIN_SECONDS:
        rows = f"{len(t)} row" + ("s" if len(t) != 1 else "")
        raise UserError(f"the trace spans {describe_number(span)} s ({rows}): too short "
                        f"to fly, since the summary counts from {SETTLE_S:g} s (the settling "
                        f"time) and needs a 20 ms frame after it: at least {MIN_SECONDS:g} s",
                        file=path)
    spacing = declared_spacing(rec)
    if spacing is not None and not 0.5 <= spacing["ratio"] <= 2.0:
        raise UserError(f"samples are {describe_number(spacing['dt'] * 1000)} ms apart, but the "
                        f"trace declares {describe_number(spacing['rate'])} Hz: is the time "
                        "column in milliseconds? (t_s is in seconds)", file=path)
    gaps = np.diff(t)
    median = float(np.median(gaps))
    k = int(np.argmax(gaps))
    if gaps[k] > max(MAX_GAP_SAMPLES * median, MAX_GAP_S):
        raise UserError(f"a gap of {describe_number(float(gaps[k]))} s after t = "
                        f"{describe_number(float(t[k]))} s (row {k + 1}; the samples are "
                        f"{describe_number(median * 1000)} ms apart): the loop would fly "
                        "invented, interpolated data through it", file=path)
    frames = span / SAMPLE_S
    need, have = frames * BYTES_PER_FRAME, _memory()
    if need > have / 2:
        raise UserError(f"the trace spans {describe_number(span)} s: "
                        f"{describe_number(round(frames))} frames of 20 ms, about {_size(need)} "
                        f"to fly, more than half this computer's memory ({_size(have)})",
                        file=path)
    for message in warnings:
        (warn or print_warning)(message)
    return rec
