"""``alpha69 run``: the main job (report Sections IV-V, Figure 23). Fly the aircraft, feed the
sensors to a machine running its alpha program, and compare its alpha with true alpha and with
the program's double-precision twin; write ``frames.csv``, ``alpha.png`` and (``--json``) the
summary. The same command for every machine (``--machine``); a machine's own options are refused
on another.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder
from alpha69.progress import progress
from alpha69.sim.machines import NAMES, machine as descriptor

__all__ = ["register", "cmd_run", "add_run_options", "default_output"]


def register(sub) -> None:
    p = sub.add_parser("run", help="the main job: the alpha program flying the Appendix aircraft",
                       description="Fly the aircraft, feed every 20 ms frame's sensor words to the "
                                   "simulated whole-number computer running firmware/wnc/alpha.s "
                                   "(or the DDA running its alpha patch), and compare its alpha "
                                   "with true alpha and with the float twin.")
    add_run_options(p)
    p.set_defaults(func=cmd_run)


def add_run_options(p) -> None:
    options.add_engine(p)
    options.add_machine(p, "the machine that computes alpha: its alpha program (docs/firmware.md,"
                           " docs/dda-alpha.md)")
    p.add_argument("--reload-every", type=options.finite, metavar="SECONDS",
                   help="DDA: the periodic reset-and-slew correction (3.3): a reload cycle "
                        "every SECONDS (default: none)")
    p.add_argument("--check-points", action="store_true",
                   help="DDA: the check-point correction (3.3, D18): a unit's Y is set to its "
                        "initial value whenever its input passes its reset value")
    p.add_argument("--word", type=int, metavar="BITS",
                   help="DDA: a variant of the machine with BITS-bit words, 16 to 32 (default "
                        "20, the report's; the clock stays 5 MHz, so the cycle grows: "
                        "docs/interpretations.md W-1)")
    p.add_argument("--units", metavar="I+S",
                   help="DDA: a variant with I integrators and S servos (default 32+16, the "
                        "report's)")
    p.add_argument("--clock", type=options.finite, metavar="MHZ",
                   help="DDA: a variant with a faster (or slower) clock, 1 to 40 MHz (default 5, "
                        "the report's): the same logic, a shorter cycle (W-4)")
    inject = p.add_argument("--inject", metavar="KIND:WHERE:WHEN[:BIT]",
                            help="an upset, in the machine's forms: %(forms)s "
                                 "(docs/interpretations.md R3 lists the names)")
    inject.forms = _InjectForms()
    p.add_argument("--fc", type=options.flight_condition,
                   help="one flight condition (1, 3, 7, 8, 10, 11)")
    p.add_argument("--maneuver", choices=options.MANEUVER_NAMES, metavar="NAME",
                   help="with --fc: the maneuver, one of %(choices)s (default: steady)")
    p.add_argument("--seconds", type=options.seconds,
                   help="seconds per segment, at most 3600 (default: per segment)")
    p.add_argument("--turbulence", default="none", choices=options.TURBULENCE_NAMES,
                   metavar="LEVEL", help="turbulence: %(choices)s (default: none)")
    p.add_argument("--sensor-errors", help="sensor configuration TOML (default: perfect sensors)")
    p.add_argument("--input", help="a sensor-trace CSV to fly instead of the built-in flights "
                                   "(not with --fc, --maneuver, --seconds, --turbulence, "
                                   "--sensor-errors: the trace is the flight)")
    p.add_argument("--aircraft", help="an aircraft TOML: refit C_z and rebuild the program")
    options.add_fit_options(p)
    p.add_argument("--json", metavar="FILE.json",
                   help="also write the summary (per flight: rms, peak, target, verdict, clocks, "
                        "lag, saturation events) as JSON (docs/firmware.md, 'run --json')")
    p.add_argument("--seed", type=options.seed, default=1,
                   help="seed of pilot, turbulence and sensor noise, 0 or more (default: 1)")
    p.add_argument("--vcd", metavar="FILE.vcd",
                   help="waveform of a window of the first flight (RTL engines; real time: 500 ns "
                        "a WNC clock, 200 ns a DDA clock), see --vcd-frames / --vcd-cycles")
    p.add_argument("--vcd-frames", default=None, metavar="FIRST:LAST",
                   help="WNC: the frame window for --vcd, e.g. 10:12 (default 0:1)")
    p.add_argument("--vcd-cycles", default=None, metavar="FIRST:LAST",
                   help="DDA: the cycle window for --vcd (default 1:3, the first two computing "
                        "cycles; a cycle is 960 clocks, about 4 MB of VCD: every shift-register "
                        "bit is traced; at most 1000 cycles)")
    p.add_argument("--jsbsim", metavar="MODEL", default=None,
                   help="fly a JSBSim aircraft (docs/jsbsim.md) at --fc or --altitude/--mach, "
                        "the program fitted to its extracted aircraft file")
    p.add_argument("--altitude", type=options.finite, metavar="FT",
                   help="with --jsbsim: trim altitude in feet (with --mach; default 20000)")
    p.add_argument("--mach", type=options.finite, help="with --jsbsim: trim Mach number")
    p.add_argument("-o", "--output", default=None, metavar="DIR",
                   help="output folder for frames.csv and alpha.png (default: build/run for "
                        "the full run (build/run-dda on the DDA), build/run/fc<N>-<maneuver> for "
                        "--fc, build/run/<trace name> for --input)")


class _InjectForms:
    """``--inject``'s forms as each machine's descriptor states them (``Machine.upset_help``),
    read when the help is printed (``%(forms)s``): the descriptors' imports would slow every
    command's start-up."""

    def __str__(self) -> str:
        return "; ".join(descriptor(n).upset_help for n in NAMES)


def default_output(args, machine) -> str:
    """One folder per kind of run, so a one-flight run never replaces the full run's files."""
    root = machine.output_folder
    if args.input:
        return f"{root}/{Path(args.input).stem}"
    if args.fc is not None:
        return f"{root}/fc{args.fc}-{args.maneuver or 'steady'}"
    return root


def _check_options(args, machine) -> None:
    """Options that cannot apply together are an error, never silently ignored."""
    if args.input:
        ignored = [opt for opt, given in (("--fc", args.fc is not None),
                                          ("--maneuver", args.maneuver is not None),
                                          ("--seconds", args.seconds is not None),
                                          ("--turbulence", args.turbulence != "none"),
                                          ("--sensor-errors", args.sensor_errors is not None))
                   if given]
        if ignored:
            raise UserError(f"--input takes the flight from the trace; {', '.join(ignored)} "
                            "would be ignored (leave them out)")
    if args.maneuver and args.fc is None:
        raise UserError("--maneuver needs --fc")
    if (args.alpha_range or args.mach_range or args.weighting != "envelope"
            or args.fit_norm != "l2") and not args.aircraft:
        raise UserError("--alpha-range, --mach-range, --weighting and --fit-norm refit an "
                        "aircraft: give --aircraft (or run alpha69 fit for the Appendix "
                        "aircraft)")
    if args.altitude is not None or args.mach is not None:
        raise UserError("--altitude and --mach are for --jsbsim MODEL")
    # another machine's options
    for other in (descriptor(n) for n in NAMES if n != machine.name):
        given = [flag for dest, flag in other.run_options.items()
                 if getattr(args, dest) not in (None, False)]
        if getattr(args, other.vcd_option[2:].replace("-", "_")) is not None \
                and other.vcd_option != machine.vcd_option:
            given.append(other.vcd_option)
        if given:
            raise UserError(f"{', '.join(given)}: for --machine {other.name}, not "
                            f"{machine.name}")
    window = getattr(args, machine.vcd_option[2:].replace("-", "_"))
    if window is not None and not args.vcd:
        raise UserError(f"{machine.vcd_option} sets the window of --vcd: give --vcd FILE.vcd")


def vcd_window(args, machine):
    """The waveform's window of the first flight, in clocks, or None without ``--vcd``."""
    if not args.vcd:
        return None
    text = getattr(args, machine.vcd_option[2:].replace("-", "_")) or machine.vcd_default
    a, b = options.window(text, machine.vcd_option)
    if machine.vcd_max_steps is not None and b - a > machine.vcd_max_steps:
        raise UserError(f"{machine.vcd_option} {text!r}: at most {machine.vcd_max_steps} "
                        f"{machine.step}s (about {machine.vcd_bytes_per_step // 10**6} MB of "
                        f"VCD a {machine.step})")
    return a * machine.step_clocks, b * machine.step_clocks


def check_vcd_space(args, machine, engine, window) -> None:
    """Before the work: room for the waveform's window where it is written (the harness writes
    it raw into the temporary folder, then it is rewritten beside the output)."""
    if not args.vcd or not engine.vcd_window:
        return
    steps = (window[1] - window[0]) // machine.step_clocks
    need = steps * machine.vcd_bytes_per_step
    text = getattr(args, machine.vcd_option[2:].replace("-", "_")) or machine.vcd_default
    for where in {tempfile.gettempdir(), str(Path(args.vcd).resolve().parent)}:
        try:
            free = shutil.disk_usage(where).free
        except OSError:
            continue                    # the output's own check names a missing folder
        if need > free:
            raise UserError(f"{machine.vcd_option} {text}: {steps} {machine.step}s of VCD, about "
                            f"{need / 1e9:.3g} GB, and {where} has {free / 1e9:.3g} GB free")


def cmd_run(args) -> int:
    if args.jsbsim:
        from alpha69.cli.jsbsim import cmd_run_jsbsim   # deferred: the JSBSim extra, optional
        return cmd_run_jsbsim(args)
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.cli.summary import console as make_console, summary_table
    from alpha69.sim.loop.flights import FlightSpec, sensor_config
    from alpha69.sim.loop.fits import fit_aircraft, fit_options
    from alpha69.sim.loop.metrics import summary_json
    from alpha69.sim.loop.outputs import plot, write_csv
    from alpha69.sim.loop.run import builtin_flights, fly_all, trace_flight
    from alpha69.sim.world.aircraft import load_aircraft
    machine = descriptor(args.machine)
    con = make_console()
    _check_options(args, machine)
    engine = machine.engine(args.engine)
    window = vcd_window(args, machine)
    if args.vcd:
        machine.require(engine, "vcd", "--vcd")
    check_vcd_space(args, machine, engine, window)
    program_options, fly_options = machine.run_settings(args)
    folder = check_folder(args.output or default_output(args, machine))   # before the work
    outputs = OutputSet(inputs=[args.input, args.aircraft, args.sensor_errors])
    csv_out = outputs.add(folder / "frames.csv", folder=folder)
    png_out = outputs.add(folder / "alpha.png", ".png", folder=folder)
    vcd_out = outputs.add(args.vcd, ".vcd") if args.vcd else None
    json_out = outputs.add(args.json, ".json") if args.json else None
    aircraft = load_aircraft(args.aircraft) if args.aircraft else None
    if aircraft is not None and not args.input:
        aircraft.require_flight()            # the built-in flights fly it: 6-DOF data needed
    if args.sensor_errors:
        sensor_config(args.sensor_errors)    # a bad file fails now, not after a build
    flights = None
    if args.input:                           # a trace the loop cannot fly fails now, too
        with progress(f"reading {args.input}") as bar:
            flights = [trace_flight(args.input, progress=bar)]
    if args.chord is not None and args.pitch_rate is None:
        raise UserError("--chord is the chord of the pitch-rate term: give --pitch-rate too")
    if args.pitch_rate is not None and aircraft is None:
        raise UserError("--pitch-rate refits the C_z model: give --aircraft FILE too")
    fit = None
    if aircraft is not None:
        fit = fit_aircraft(args.aircraft, aircraft,
                           **fit_options(args.alpha_range, args.mach_range, args.weighting,
                                       args.pitch_rate, args.chord, args.fit_norm))
    program = machine.program(fit, args.aircraft or "(Appendix aircraft)", **program_options)
    upsets = [machine.parse_upset(args.inject, program)] if args.inject is not None else []
    if upsets:
        machine.require(engine, "upsets", "--inject")
    con.print(f"{machine.program_name.removeprefix('the ')}: {machine.describe_program(program)}")
    if fit is not None:
        r = fit.report
        con.print(f"C_z fit for {args.aircraft}: alpha error rms "
                  f"{r['alpha_error_deg_rms']:.3f} deg, max {r['alpha_error_deg_max']:.3f} deg")
    with outputs.pending(), \
            progress(f"alpha69 run --machine {machine.name}") as bar:
        try:
            engine.prepare(progress=bar.line, trace=bool(args.vcd))   # the first build: seconds
        except RuntimeError as exc:                  # Verilator or Yosys missing or failing
            raise UserError(str(exc)) from None
        if flights is None:
            specs = ([FlightSpec(args.fc, args.maneuver or "steady", args.seconds or 8.0)]
                     if args.fc is not None else
                     [FlightSpec(s.fc, s.maneuver, args.seconds or s.seconds)
                      for s in machine.default_flights])
            flights = builtin_flights(specs, args.turbulence, args.sensor_errors, args.seed,
                                      aircraft)
        vcd = None
        if vcd_out is not None:
            vcd = {"path": str(vcd_out.stage()), "window": window,
                   "text": getattr(args, machine.vcd_option[2:].replace("-", "_"))
                   or machine.vcd_default}
        runs = fly_all(machine, program, engine, flights, upsets=upsets, vcd=vcd, bar=bar,
                       **fly_options)
        bar.describe("writing frames.csv and alpha.png")
        with outputs:                               # the run's files together, or none
            write_csv(runs, csv_out.stage())
            plot(runs, png_out, machine.plot_rows, machine.short, machine.twin_name,
                 machine.slew_dps)
            if json_out is not None:
                summary = summary_json(runs, machine.json_engine.format(engine=engine.name),
                                       machine.describe_program(program),
                                       machine.step_clocks if machine.deadline else None,
                                       machine.readout_delay_s)
                json_out.stage().write_text(json.dumps(summary, indent=2) + "\n")
    con.print(summary_table(runs, machine, engine.name, con.width if con.is_terminal else None))
    con.print(f"wrote {folder / 'frames.csv'} and {folder / 'alpha.png'}"
              + (f", {args.json}" if args.json else ""))
    if args.vcd:
        text = getattr(args, machine.vcd_option[2:].replace("-", "_")) or machine.vcd_default
        what = (f"{machine.step}s {text}" if engine.vcd_window else
                f"every {machine.step} (the {engine.name} engine writes the whole run)")
        con.print(f"wrote {args.vcd} ({what} of {runs[0].label}, {machine.vcd_note})")
    return 0
