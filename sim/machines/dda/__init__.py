"""The DDA's descriptor (report Section V.3): a sequential digital differential analyzer of 32
integrators and 16 servos, 20-bit words at 5 MHz, one 192 us cycle of 48 units after another,
running the alpha patch of Figure 23 (``firmware/dda``) without frames or a deadline.

Its pieces in this layer: ``fly.py`` (one flight: the A/D channels per word time, the patch built
at the flight's reset point), ``twin.py`` (the patch's double-precision twin), ``upsets.py``
(``--inject ff:`` and ``mem:``, as on the WNC; ``inc:``, ``y:``, ``r:``, the upset inputs),
``timing.py`` (``alpha69 timing --machine dda``: the slew),
``exec_image.py`` (``alpha69 exec --machine dda``).

A variant of the machine (``alpha69 run --machine dda --word 24 --units 40+16``;
``isa.dda.params``) is the program's: ``run_settings`` puts it in the program's options
(``AlphaProgram.params``), and every engine runs the machine its program is for.
"""

from __future__ import annotations

import numpy as np

from alpha69.errors import UserError
from alpha69.firmware.dda.alpha import ALPHA_FS, ALPHA_INC_DEG
from alpha69.firmware.dda.classic import measured_markdown
from alpha69.isa.dda.docgen import SECTIONS
from alpha69.isa.dda.params import REPORT, parse_params
from alpha69.isa.dda.tables import CLOCK_HZ, CYCLE_CLOCKS, CYCLE_SECONDS, WORD_BITS
from alpha69.rtl.dda import MACHINE as RTL, machine_for
from alpha69.sim.engines.dda.common import first_difference
from alpha69.sim.loop.fits import appendix_fit
from alpha69.sim.loop.metrics import alpha_rate_dps
from alpha69.sim.machines.base import Machine, SummaryColumn
from alpha69.sim.machines.dda import exec_image as exec_, fly as fly_, timing as timing_, upsets
from alpha69.sim.machines.dda.fly import AlphaProgram, cycles_of

__all__ = ["DDA", "MACHINE", "AlphaProgram"]


def _rate(run) -> str:
    rate = alpha_rate_dps(run).max()
    return "-" if np.isnan(rate) else f"{rate:.1f} deg/s"


def _scales(run) -> str:
    sc = run.detail["patch"].scales
    return f"{sc.q_fs:g} / {sc.dc:.4f}"


class DDA(Machine):
    name = "dda"
    title = "the DDA"
    short = "DDA"
    section = "V.3"
    clock_hz = CLOCK_HZ
    word_bits = WORD_BITS
    step = "cycle"
    step_clocks = CYCLE_CLOCKS
    deadline = False
    rails = (0, 0x7FFFF, 0x80000, 0xFFFFF)
    readout_delay_s = 0.0               # D/A 0 is read at the sample's own instant
    program_name = "the alpha patch"
    twin_name = "float model"
    plot_rows = ("alpha", "error", "alpha_rate")
    rtl = RTL
    flight, upsets, exec_image, timing_report = fly_, upsets, exec_, timing_
    engines = {"verilator": "alpha69.sim.engines.dda.verilator:DDAVerilatorEngine",
               "amaranth": "alpha69.sim.engines.dda.amaranth:DDAAmaranthEngine",
               "golden": "alpha69.sim.engines.dda.golden:DDAGoldenEngine",
               "gates": "alpha69.sim.engines.dda.gates:DDAGatesEngine"}
    # the lane-parallel gate engine the fault campaigns run on (docs/gates.md)
    lane_engine = "alpha69.sim.engines.lanes.dda:DDALaneEngine"
    # why a stuck-at fault may have no effect over a flight
    quiet_faults_note = "such as the units and D/A channels the alpha patch does not use"
    doc_sections = {"dda.md": {**SECTIONS, "dda_measured": measured_markdown}}
    image_kind = "DDA image"
    run_options = {"reload_every": "--reload-every", "check_points": "--check-points",
                   "word": "--word", "units": "--units", "clock": "--clock"}
    vcd_option = "--vcd-cycles"
    vcd_default = "1:3"
    vcd_max_steps = 1000                # every shift-register bit is traced: about 4 MB a cycle
    vcd_bytes_per_step = 4_000_000
    vcd_note = "200 ns a clock; word_count / bit_count give the unit and bit"
    output_folder = "build/run-dda"
    json_engine = "dda-{engine}"
    slew_dps = timing_.predicted_slew_dps()

    def run_settings(self, args) -> tuple[dict, dict]:
        if args.reload_every is not None and not 0.001 <= args.reload_every <= 3600:
            raise UserError(f"--reload-every {args.reload_every:g}: give 0.001 to 3600 seconds")
        program = {"check_points": True} if args.check_points else {}
        params = parse_params(getattr(args, "word", None), getattr(args, "units", None),
                              getattr(args, "clock", None))
        if not params.is_report:
            for flag in ("inject", "vcd"):      # their clocks are the report's machine's
                if getattr(args, flag, None) is not None:
                    raise UserError(f"--{flag}: on the report's machine only (leave out --word "
                                    "and --units)")
            program["params"] = params
        return program, {"reload_every_s": args.reload_every} if args.reload_every else {}

    def program(self, fit=None, source_name: str = "", **options):
        if fit is not None and fit.kq is not None:
            # the patch uses all 48 units (docs/dda-alpha.md): the term C_z_q q c/(2V) needs a
            # servo for q c/(2V) and an integrator for its product, and none is free
            raise UserError("the DDA's patch has no unit free for the pitch-rate term "
                            "(--pitch-rate needs at least 2 more units: 48 of 48 are used); "
                            "fly it without")
        return AlphaProgram(appendix_fit() if fit is None else fit, dict(options))

    def variant_rtl(self, word=None, units=None):
        """The RTL of the variant ``--word BITS --units I+S`` (UserError naming a bad one)."""
        return machine_for(parse_params(word, units))

    def fingerprint(self, program) -> str:
        """The patch at its nominal reset point, and the machine it runs on."""
        return f"{program.nominal()[0].text}\n{program.params!r}"

    def describe_program(self, program) -> str:
        usage = program.nominal()[1].usage()
        p = program.params
        if p.is_report:
            return usage
        lift = f", the report's patch lifted {program.lift_bits} bits" if program.lift_bits else ""
        return f"{usage}; on {p.describe()}{lift}"

    def flight_steps(self, samples: int) -> int:
        return cycles_of(samples) + 1            # the power-up load cycle and the computing ones

    def check_upsets(self, upsets_, samples: int) -> None:
        for u in upsets_:
            if u.detail["cycle"] >= cycles_of(samples) + 1:
                raise UserError(f"--inject {u.text!r}: cycle {u.detail['cycle']} is after the "
                                f"flight's end ({cycles_of(samples)} cycles after the "
                                "power-up cycle)")

    def recovery(self, clean, bad, upset, spec, fly_again):
        """The machine's own state after a fault: every unit's Y back to the fault-free run's at
        the end? And the s(alpha) chain's check point (D18): the first cycle after the fault at
        which alpha is at its reset value again; with check points, are the registers the
        fault-free run's two cycles after it (the error removed "within its period")?"""
        out = {"y_restored": bad.detail["final_y"] == clean.detail["final_y"],
               "units_differing": sorted(k for k, v in bad.detail["final_y"].items()
                                         if clean.detail["final_y"][k] != v)}
        words = np.rint(bad.detail["da"] / (ALPHA_FS / (1 << 19))).astype(np.int64)
        cycle = upset.detail["cycle"]
        hits = np.flatnonzero(words[cycle:] == bad.detail["alpha_y0"])
        out["alpha_check_point_s"] = float(hits[0] * CYCLE_SECONDS) if len(hits) else None
        if spec.get("check_points") and len(hits):
            stop = cycle + int(hits[0]) + 2
            a, b = fly_again(max_cycles=stop), fly_again(max_cycles=stop, upsets=[upset])
            out["y_restored_at_check_point"] = a.detail["final_y"] == b.detail["final_y"]
        return out

    def summary_columns(self):
        return [SummaryColumn("max true\nalpha rate", _rate, 2),
                SummaryColumn("scales\nq_fs / dC_z", _scales, 1)]

    def summary_caption(self, runs) -> str:
        p = runs[0].detail.get("params", REPORT) if runs else REPORT
        machine = "" if p.is_report else f"; {p.describe()}"
        return (f"slew capability {timing_.predicted_slew_dps(params=p):.0f} deg/s (one "
                f"{ALPHA_INC_DEG:g} deg increment a cycle of {p.cycle_seconds * 1e6:.4g} us)"
                f"{machine}")

    first_difference = staticmethod(first_difference)


MACHINE = DDA()
