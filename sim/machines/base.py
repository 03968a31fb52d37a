"""The machine interface: what the closed loop, the studies and the command line need of a machine,
one descriptor per machine (``sim.machines.wnc``, ``sim.machines.dda``; report Section V.4 and
V.3). Everything above this layer is written once against it; a machine's particulars live in
its descriptor and in its own folder of each layer below (``isa/``, ``rtl/``, ``asm/``,
``firmware/``, ``sim/engines/``).

A descriptor says what the machine is (clock, word, the step it computes in and whether it has a
deadline, the D/A words at its rails, its upset targets, the MOS parts of its gate netlist), which
engines run it (``engines``: name -> "module:Class"; each engine declares its capabilities,
``sim.engines.base``; ``lane_engine``: the lane-parallel gate engine of the fault campaigns), and
does the few things only it knows how to do: build its program for an aircraft (``program``),
fly one flight (``fly``), read a fault specification (``parse_upset``), measure its timing
(``timing``), load and show a program image (``exec``). docs/machines.md says how to add a
third.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable

from alpha69.errors import UserError, describe_number, memory_bytes
from alpha69.sim.engines.base import CAPABILITIES, Engine
from alpha69.sim.loop.flights import DEFAULT_FLIGHTS, SAMPLE_S, FlightSpec

__all__ = ["Machine", "SummaryColumn", "Upset"]


@dataclass(frozen=True)
class SummaryColumn:
    """A column the machine adds to ``alpha69 run``'s summary table: its header and its cell of
    a flight (a FlightRun) as text; ``keep``: how much it matters on a narrow terminal (the
    table drops the lowest first; 0 is never dropped)."""
    header: str
    cell: Callable
    keep: int = 1


@dataclass(frozen=True)
class Upset:
    """One upset as a machine's engines take it (``engine.run(upsets=[u.engine_form ...])``),
    with what a user wrote and the clock it lands at (for messages and checks)."""
    text: str
    clock: int
    engine_form: tuple
    detail: dict = field(default_factory=dict)


class Machine:
    """The descriptor of one machine. Subclasses set the attributes and implement the methods
    that raise NotImplementedError."""
    name = ""                   # "wnc": the --machine choice
    title = ""                  # "the whole-number computer"
    short = ""                  # "WNC": in tables and legends
    section = ""                # where the report describes it ("V.4")
    clock_hz = 0.0
    word_bits = 0
    step = ""                   # what it computes in: "frame" (WNC) or "cycle" (DDA)
    step_clocks = 0             # clocks of one step
    deadline = False            # a step must finish in time (the WNC's 20 ms frame)
    rails: tuple[int, ...] = ()    # D/A words of an output at zero or a full scale
    readout_delay_s = 0.0       # how long after a sample its alpha is read
    program_name = ""           # "the alpha program"
    twin_name = "float twin"    # its double-precision model, in tables and legends
    twin_digits = 3             # decimals of the error against it in the summary
    plot_rows: tuple[str, ...] = ("alpha", "error", "az", "weight")
    default_flights: tuple[FlightSpec, ...] = DEFAULT_FLIGHTS
    engines: dict[str, str] = {}        # engine name -> "module:Class"
    # "module:Class" of its lane-parallel gate engine (``sim.engines.lanes``), which the fault
    # campaigns (``alpha69 faults``, ``alpha69 upsets``) run on with ``flight.fly_lanes``;
    # "" for none (the campaigns refuse the machine)
    lane_engine = ""
    rtl = None                  # its alpha69.rtl.Machine
    run_options: dict[str, str] = {}    # ``run``'s options that are this machine's: dest -> flag
    vcd_option = "--vcd-frames"         # the option of a waveform's window, in steps
    vcd_default = "0:1"
    vcd_max_steps: int | None = None    # the longest window (None: checked by its size only)
    vcd_bytes_per_step = 0              # about this much VCD a step (the size check)
    image_kind = ""                     # what ``exec`` runs: "ROM file", "DDA image"
    doc_sections: dict = {}             # docs/<file> -> {section: function} (``alpha69 docs``)
    vcd_note = ""                       # what a waveform shows, after "wrote FILE.vcd"
    output_folder = "build/run"         # ``run``'s default output folder
    json_engine = "{engine}"            # the run summary's "engine" field
    slew_dps: float | None = None       # the output's slew capability (the DDA's; None: none)
    quiet_faults_note = ""              # why a stuck-at fault may have no effect over a flight

    # --- engines ---------------------------------------------------------------------------
    def engine_class(self, name: str) -> type[Engine]:
        if name not in self.engines:
            raise UserError(f"{self.title} has no {name!r} engine (choose "
                            f"{', '.join(self.engines)})")
        module, cls = self.engines[name].split(":")
        # deferred: an engine's module imports its simulator (Amaranth, a compiled library)
        return getattr(importlib.import_module(module), cls)

    def engine(self, name: str, **options) -> Engine:
        """An engine of this machine; ``options`` for the RTL engines (``fault=``: tests only;
        ``trace_build=True``: a Verilator build that can write VCD)."""
        return self.engine_class(name)(**options)

    def engines_that(self, capability: str) -> list[str]:
        """The names of this machine's engines that have ``capability``."""
        return [n for n in self.engines if self.engine_class(n).can(capability)]

    def require(self, engine: Engine | str, capability: str, option: str) -> None:
        """Refuse ``option`` on an engine without ``capability``, naming those that have it."""
        cls = self.engine_class(engine) if isinstance(engine, str) else type(engine)
        if not cls.can(capability):
            able = self.engines_that(capability)
            which = (f"on {self.title}, {' or '.join(f'--engine {n}' for n in able)}" if able
                     else f"{self.title} has none")
            raise UserError(f"{option} needs an engine that {CAPABILITIES[capability]}: {which} "
                            f"(not {cls.name})")

    # --- the machine's own work: each in a module of the machine's folder -------------------
    # ``flight``: fly(program, record, engine, **options) -> FlightRun and, for the campaigns,
    # fly_lanes(program, record, lane_engine, faults, fc=, maneuver=, ...) -> [FlightRun per
    # lane], end_clock(program, record) -> the flight's last clock + 1; ``upsets``:
    # parse_upset(text, program), random_upset(rng, program), upset_text(spec), HELP;
    # ``exec_image``: OPTIONS, load_image(path), run_arguments(args, image),
    # format_records(records, image), format_state(state, image, records)
    # ``timing_report``: timing(program, engine, flights, seconds, progress) -> dict,
    # print_timing(report, console)
    flight = upsets = exec_image = timing_report = None

    def run_settings(self, args) -> tuple[dict, dict]:
        """The machine's own ``run`` options as (program options, fly options)."""
        return {}, {}

    def program(self, fit=None, source_name: str = "", **options):
        """The machine's alpha program for ``fit`` (an ``alpha69.firmware.fit.Fit``; None: the
        Appendix aircraft's, as shipped). ``options``: the machine's own (the DDA's check points,
        its integration rule)."""
        raise NotImplementedError

    def describe_program(self, program) -> str:
        """One line of what the program uses (the ROM words, the units)."""
        raise NotImplementedError

    def fingerprint(self, program) -> str:
        """A text that changes whenever what ``program`` loads into the machine changes: a
        campaign's results are kept under its hash, so a new program is never read as old."""
        raise NotImplementedError

    def fly(self, program, record, engine, **options):
        """Run ``program`` on ``engine`` over one flight: ``record`` at the flight model's rate
        (``sim.loop.flights.fly``, or a trace as read). Returns a ``sim.loop.result.FlightRun``
        at the 20 ms samples of the record. Options: ``fc``, ``maneuver`` (the label),
        ``upsets`` (:class:`Upset` objects of ``parse_upset``), ``vcd`` (``{"path": ...,
        "window": (first, last)}`` in clocks), ``progress``, ``frames`` (only the first so
        many samples) and the machine's own."""
        return self.flight.fly(program, record, engine, **options)

    def flight_steps(self, samples: int) -> int:
        """The steps (frames, cycles) a flight of ``samples`` 20 ms samples has."""
        return samples

    def samples_clocks(self, samples: int) -> int:
        """The clocks a flight of ``samples`` 20 ms samples runs the machine for."""
        return int(round(samples * SAMPLE_S * self.clock_hz))

    def parse_upset(self, text: str, program) -> Upset:
        """``--inject TEXT``: an upset of this machine (one line and exit 1 if it is not one)."""
        return self.upsets.parse_upset(text, program)

    def check_upsets(self, upsets, samples: int) -> None:
        """Refuse an upset that lands after the flight's end (before any work is done)."""
        end = self.samples_clocks(samples + 1)
        for u in upsets:
            if u.clock >= end:
                raise UserError(f"--inject {u.text!r}: clock {u.clock} is after the flight's "
                                f"end ({samples} samples of 20 ms, {end} clocks)")

    def random_upset(self, rng, program) -> dict:
        """A random single-bit upset (the campaigns' draw): the JSON-able fields of a campaign
        spec, which ``upset_text`` turns into ``--inject`` text at the spec's ``t_fault``."""
        return self.upsets.random_upset(rng, program)

    def upset_text(self, spec: dict) -> str:
        """The ``--inject`` text of a campaign spec's upset at its ``t_fault`` (seconds)."""
        return self.upsets.upset_text(spec)

    def recovery(self, clean, bad, upset, spec: dict, fly_again) -> dict:
        """What only this machine can say of a fault run beyond alpha's departure (its state
        restored, check points ...); ``fly_again(**options)`` flies the flight once more."""
        return {}

    def timing(self, engine, seconds: float, progress=None) -> dict:
        """The machine's timing report (``alpha69 timing``), every figure as JSON: its shipped
        program on ``engine``, the default flights flown ``seconds`` each where it needs them."""
        return self.timing_report.timing(self.program(), engine, self.default_flights, seconds,
                                         progress)

    def print_timing(self, report: dict, console) -> None:
        self.timing_report.print_timing(report, console)

    @staticmethod
    def first_difference(expected, got) -> str | None:
        """None when two runs of this machine agree in every record, the final state and the
        D/A words; else the first difference (the lockstep checks)."""
        raise NotImplementedError

    def alpha_words(self, run):
        """alpha's D/A word at every sample of a flight (the stuck-at campaign's frozen-word
        test)."""
        return list(run.detail["alpha_words"])

    # --- alpha69 exec ------------------------------------------------------------------------
    @property
    def exec_options(self) -> dict[str, str]:
        return self.exec_image.OPTIONS

    @property
    def upset_help(self) -> str:
        return self.upsets.HELP

    def load_image(self, path):
        return self.exec_image.load_image(path)

    def recognises(self, path) -> bool:
        """Whether ``path`` begins as this machine's image files do (the hint for an image
        given to the wrong machine); never an error."""
        try:
            with open(path, "rb") as f:
                head = f.read(200).decode("utf-8", errors="replace")
        except OSError:
            return False
        return head.startswith(self.exec_image.MAGIC)

    def run_arguments(self, args, image) -> dict:
        """``engine.run``'s arguments for ``alpha69 exec``'s options; a run that would not fit
        in half this computer's memory is refused with the longest that would."""
        run_args = self.exec_image.run_arguments(args, image)
        need, what = self.exec_image.footprint(run_args)
        have = memory_bytes()
        if need > have / 2:
            limit = {k: v for k, v in run_args.items()
                     if k in ("clocks", "frames", "instructions", "cycles")}
            (key, n), = limit.items()
            most = max(1, int(n * have / 2 / need))
            raise UserError(f"--{key} {describe_number(n)}: the run would keep {what}, about "
                            f"{describe_number(need / 1e9)} GB, more than half this computer's "
                            f"memory ({have / 1e9:.3g} GB): at most --{key} {most}")
        return run_args

    def format_records(self, records, image) -> str:
        return self.exec_image.format_records(records, image)

    def format_state(self, state, image, records=None) -> str:
        return self.exec_image.format_state(state, image, records)

    def summary_columns(self) -> list[SummaryColumn]:
        """The machine's own columns of the run summary (after the error columns)."""
        return []

    def summary_caption(self, runs) -> str:
        return ""
