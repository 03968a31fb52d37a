"""The whole-number computer's descriptor (report Section V.4): a serial binary 2's-complement
machine of 16-bit words at 2 MHz that runs the alpha program of Figure 23 (``firmware/wnc``)
once every 20 ms frame, restarted by its real-time interrupt.

Its pieces in this layer: ``fly.py`` (one flight: the world's channels to A/D words per frame),
``upsets.py`` (``--inject ff:`` and ``mem:``, any bit of the RTL's registers and scratchpad at any
clock, the language both machines share; ``word:`` and ``reg:``, the program's words and
registers at word boundaries), ``timing.py`` (``alpha69 timing``),
``exec_image.py`` (``alpha69 exec``).
"""

from __future__ import annotations

import numpy as np

from alpha69.firmware.wnc import interface
from alpha69.isa.wnc.tables import CLOCK_HZ, FRAME_CLOCKS, WORD_BITS
from alpha69.isa.wnc.docgen import SECTIONS
from alpha69.rtl.wnc import MACHINE as RTL
from alpha69.sim.engines.wnc.common import first_difference
from alpha69.sim.loop.flights import SAMPLE_S
from alpha69.sim.loop.metrics import FAULT_THRESHOLD_DEG, errors
from alpha69.sim.machines.base import Machine, SummaryColumn
from alpha69.sim.machines.wnc import exec_image as exec_, fly as fly_, timing as timing_, upsets

__all__ = ["WNC", "MACHINE"]

assert FRAME_CLOCKS / CLOCK_HZ == SAMPLE_S, "the frame is the loop's 20 ms sample"


def _clocks(run) -> str:
    e = errors(run)
    return f"{e['busy_max']} / {e['busy_mean']:.0f}" if e["busy_max"] else "-"


def _margin(run) -> str:
    worst = errors(run)["busy_max"]
    return f"{100 * (1 - worst / FRAME_CLOCKS):.0f}%" if worst else "overrun"


def _limited(run) -> str:
    sat = errors(run)["saturation"]
    flags = [f"{n} {what}" for what, n in (("beyond fit", sat.get("alpha_beyond_fit", 0)),
                                           ("alpha FS", sat.get("alpha_at_full_scale", 0)),
                                           ("alpha_i FS", sat.get("alpha_i_at_full_scale", 0)),
                                           ("W clamp", sat.get("weight_at_clamp", 0))) if n]
    return ", ".join(flags) or "-"


class WNC(Machine):
    name = "wnc"
    title = "the whole-number computer"
    short = "WNC"
    section = "V.4"
    clock_hz = CLOCK_HZ
    word_bits = WORD_BITS
    step = "frame"
    step_clocks = FRAME_CLOCKS
    deadline = True
    rails = (0x0000, 0x7FFF, 0x8000, 0xFFFF)
    readout_delay_s = SAMPLE_S          # frame k's D/A word is read at the end of frame k
    program_name = "the alpha program"
    twin_name = "float twin"
    twin_digits = 4             # its fixed-point error is tenths of a thousandth of a degree
    plot_rows = ("alpha", "error", "az", "weight")
    rtl = RTL
    flight, upsets, exec_image, timing_report = fly_, upsets, exec_, timing_
    engines = {"verilator": "alpha69.sim.engines.wnc.verilator:VerilatorEngine",
               "amaranth": "alpha69.sim.engines.wnc.amaranth:AmaranthEngine",
               "golden": "alpha69.sim.engines.wnc.golden:GoldenEngine",
               "gates": "alpha69.sim.engines.wnc.gates:GatesEngine"}
    # the lane-parallel gate engine the fault campaigns run on (docs/gates.md)
    lane_engine = "alpha69.sim.engines.lanes.wnc:WNCLaneEngine"
    # why a stuck-at fault may have no effect over a flight
    quiet_faults_note = "such as the divide's rare cases"
    state_words = upsets.STATE_WORDS
    doc_sections = {"isa.md": SECTIONS}
    image_kind = "ROM file"
    vcd_option = "--vcd-frames"
    vcd_default = "0:1"
    vcd_bytes_per_step = 3_000_000      # about 3 MB of VCD a frame
    vcd_note = "500 ns a clock; phase names in the signal phase_name"

    def program(self, fit=None, source_name: str = "(Appendix aircraft)", **options):
        if options:
            raise ValueError(f"the WNC program takes no options {sorted(options)}")
        return interface.build(fit, source_name)

    def describe_program(self, program) -> str:
        return program.image.usage()

    def fingerprint(self, program) -> str:
        return f"{program.image.rom} {program.w_init!r}"      # the ROM and the power-up preset

    def recovery(self, clean, bad, upset, spec, fly_again):
        """Frames until alpha is back within the threshold for good (the readout of frame k is
        frame k's result: 0 frames = corrected by the frame the fault was made in)."""
        d = np.degrees(np.abs(bad.outputs["ALPHA"] - clean.outputs["ALPHA"]))
        later = np.flatnonzero(d[upset.clock // FRAME_CLOCKS:] > FAULT_THRESHOLD_DEG)
        return {"frames_to_recover": int(later[-1] + 1) if len(later) else 0}

    def summary_columns(self):
        return [SummaryColumn("clocks/frame\nworst / mean", _clocks, 2),
                SummaryColumn("frame\nmargin", _margin, 3),
                SummaryColumn("limited\nframes", _limited, 1)]

    def summary_caption(self, runs) -> str:
        worst = max((errors(r)["busy_max"] or 0) for r in runs) if runs else 0
        return (f"worst frame {worst} of {FRAME_CLOCKS} clocks ({worst / 2000:.2f} ms of 20 ms): "
                f"{FRAME_CLOCKS / max(worst, 1) * 50:.0f} frames/s possible")

    first_difference = staticmethod(first_difference)


MACHINE = WNC()
