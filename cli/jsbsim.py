"""The JSBSim subcommands (docs/jsbsim.md): a JSBSim aircraft as the world the report's computers
measure (Sections III-V).

- ``alpha69 jsbsim-fly MODEL`` (also ``alpha69 fly --jsbsim MODEL``): trim, fly a maneuver,
  measure with the sensor models, write the sensor trace (docs/trace-format.md);
- ``alpha69 jsbsim-aircraft MODEL -o FILE``: the firmware's aircraft file extracted from a JSBSim
  model (C_z table at zero rates, wing area, weight, elevator and flap terms, Z thrust);
- ``alpha69 jsbsim-run MODEL`` (also ``alpha69 run --jsbsim MODEL``): the closed loop on a
  machine: extract the aircraft file, fit the firmware to it, fly, run
  (``alpha69 run --aircraft FILE --input TRACE``).

Without the optional extra (``pip install 'alpha69[jsbsim]'``) each says so in one line.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

from alpha69.cli import options as argtypes
from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder, check_writable
from alpha69.progress import progress

_float = argtypes.finite


def add_condition_options(p, with_fc_flag: bool = True) -> None:
    """--fc / --altitude / --mach for a JSBSim flight (shared with ``fly --jsbsim``)."""
    if with_fc_flag:
        p.add_argument("--fc", type=argtypes.flight_condition,
                       help="fly at a report flight condition's altitude and Mach (Table IV)")
    p.add_argument("--altitude", type=_float, metavar="FT",
                   help="trim altitude in feet (with --mach; default 20000)")
    p.add_argument("--mach", type=_float, help="trim Mach number")


def register(sub) -> None:
    p = sub.add_parser(
        "jsbsim-fly", help="fly a JSBSim aircraft and write the sensor trace (CSV)",
        description="Trim a JSBSim aircraft (a model shipped with jsbsim, e.g. f16, or an "
                    "aircraft XML file) in level flight, fly a maneuver by surface commands, "
                    "measure it with the sensor models and write the sensor-trace CSV.")
    p.add_argument("model", help="JSBSim model name (f16, f15, F4N, ...) or NAME.xml")
    _flight_options(p)
    p.add_argument("-o", "--output", required=True, metavar="TRACE.csv", help="trace to write")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="also plot the aircraft response (PNG)")
    p.set_defaults(func=cmd_jsbsim_fly)

    a = sub.add_parser(
        "jsbsim-aircraft", help="extract the firmware's aircraft file from a JSBSim model",
        description="Sample a JSBSim model's aerodynamics at zero rates (C_z(alpha, Mach) table, "
                    "elevator and flap terms), its wing area, weight and Z thrust, and its trim "
                    "at a few flight conditions; write an aircraft TOML that alpha69 fit and "
                    "alpha69 run --aircraft take.")
    a.add_argument("model", help="JSBSim model name or NAME.xml")
    _band_options(a)
    a.add_argument("--full", action="store_true",
                   help="also the 6-DOF data (inertias, drag polar, trims with their Table IV "
                        "derivatives): a file alpha69 fly --aircraft can fly")
    a.add_argument("-o", "--output", required=True, metavar="FILE.toml", help="file to write")
    a.set_defaults(func=cmd_jsbsim_aircraft)
    if "aircraft" not in sub.choices:           # the spelling, unless taken
        b = sub.add_parser(
            "aircraft", help="write an aircraft file (--jsbsim MODEL: extracted from JSBSim)",
            description="Write an aircraft TOML: with --jsbsim MODEL, the firmware's aircraft "
                        "file extracted from a JSBSim model (as alpha69 jsbsim-aircraft).")
        b.add_argument("--jsbsim", metavar="MODEL", required=True,
                       help="JSBSim model name or NAME.xml")
        _band_options(b)
        b.add_argument("--full", action="store_true",
                       help="also the 6-DOF data (see alpha69 jsbsim-aircraft --help)")
        b.add_argument("-o", "--output", required=True, metavar="FILE.toml",
                       help="file to write")
        b.set_defaults(func=lambda args: cmd_jsbsim_aircraft(
            argparse.Namespace(model=args.jsbsim, full=args.full, output=args.output,
                               altitude=args.altitude, mach=args.mach,
                               mach_range=args.mach_range)))

    r = sub.add_parser(
        "jsbsim-run", help="the alpha program on the whole-number computer, flying a JSBSim model",
        description="Extract the model's aircraft file, fit the firmware to it, fly the model "
                    "and run the program on the simulated machine (as alpha69 run --aircraft "
                    "FILE --input TRACE).")
    r.add_argument("model", help="JSBSim model name or NAME.xml")
    _flight_options(r)
    r.add_argument("--engine", choices=argtypes.ENGINES, default="golden",
                   help=argtypes.ENGINE_HELP + " (default: golden)")
    r.add_argument("--json", metavar="FILE.json", default=None,
                   help="also the run's summary as JSON (as alpha69 run --json)")
    r.add_argument("-o", "--output", default=None, metavar="DIR",
                   help="output folder (default: build/run/jsbsim-<model>-<maneuver>)")
    argtypes.add_machine(r, "the machine that computes alpha")
    r.set_defaults(func=cmd_jsbsim_run)


def _band_options(p) -> None:
    p.add_argument("--altitude", type=_float, metavar="FT", action="append",
                   help="an altitude to sample at (repeat for several: the table is their "
                        "mean; default: the altitudes of the model's two fleet conditions)")
    p.add_argument("--mach", type=_float, action="append",
                   help="a Mach to be flown: the band sampled is its +-20 %% (repeat for "
                        "several; default: the model's two fleet conditions)")
    p.add_argument("--mach-range", metavar="LO:HI", default=None,
                   help="the Mach band to sample instead (the fit then takes it)")


def _band(args) -> tuple[tuple[float, float], list[float], str]:
    """(Mach band, altitudes, where they came from) of ``aircraft --jsbsim``."""
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.firmware.fit import parse_range
    from alpha69.sim.world.jsbsim_envelope import conditions
    from alpha69.sim.world.jsbsim_fly import flown_band
    alts, machs, src = list(args.altitude or []), list(args.mach or []), "given"
    if not args.mach_range and not machs or not alts:
        ok = [c for c in conditions(args.model) if c.ok]
        if not ok:
            raise UserError(f"JSBSim '{args.model}': no level-flight trim at its fleet "
                            "conditions; give --altitude and --mach")
        if not args.mach_range and not machs:
            machs, src = [c.mach for c in ok], "the model's fleet conditions"
        alts = alts or sorted({c.h for c in ok})
    if args.mach_range:
        band = parse_range(args.mach_range, "--mach-range")
    else:
        bands = [flown_band(m) for m in machs]
        band = (min(b[0] for b in bands), max(b[1] for b in bands))
    return band, alts, src


def cmd_run_jsbsim(args) -> int:
    """``run --jsbsim``: the run options mapped onto :func:`cmd_jsbsim_run`."""
    clash = [o for o, given in (("--input", args.input), ("--aircraft", args.aircraft),
                                ("--vcd", args.vcd)) if given]
    if clash:
        raise UserError(f"--jsbsim flies and extracts the model itself: {', '.join(clash)} "
                        "would be ignored (leave them out)")
    ns = argparse.Namespace(
        model=args.jsbsim, fc=args.fc, altitude=args.altitude, mach=args.mach,
        maneuver=args.maneuver or "steady",
        seconds=args.seconds if args.seconds is not None else 8.0,
        turbulence=args.turbulence, seed=args.seed, sensor_errors=args.sensor_errors,
        engine=args.engine, output=args.output, json=args.json,
        machine=getattr(args, "machine", "wnc"))
    return cmd_jsbsim_run(ns)


def _flight_options(p) -> None:
    add_condition_options(p)
    p.add_argument("--maneuver", default="steady", choices=argtypes.MANEUVER_NAMES,
                   metavar="NAME", help="maneuver: %(choices)s (default: steady)")
    p.add_argument("--turbulence", default="none", choices=argtypes.TURBULENCE_NAMES,
                   metavar="LEVEL", help="JSBSim MIL-F-8785C turbulence: %(choices)s "
                                         "(default: none)")
    p.add_argument("--seconds", type=argtypes.seconds, default=10.0,
                   help="flight time, at most 3600 (default: 10)")
    p.add_argument("--seed", type=argtypes.seed, default=0,
                   help="seed of pilot, turbulence and noise (default: 0)")
    p.add_argument("--sensor-errors", metavar="FILE", default=None,
                   help="sensor error file (TOML; default: sim/world/data/sensors_default.toml)")


def fly_to_trace(args, output: str, config=None, plot: str | None = None) -> str:
    """Fly ``args.model`` (args: fc, altitude, mach, maneuver, turbulence, seconds, seed,
    sensor_errors) and write the measured trace to ``output`` (and the response to ``plot``);
    returns a summary line."""
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.world import sensors, trace
    from alpha69.sim.world.jsbsim_fly import condition, fly_jsbsim
    from alpha69.sim.world.jsbsim_model import model_errors, require_jsbsim
    require_jsbsim()
    h, mach = condition(args.fc, args.altitude, args.mach)
    outputs = OutputSet()
    csv_out = outputs.add(output)
    if plot and not plot.lower().endswith(".png"):
        raise UserError(f"--plot must name a .png file, got '{plot}'")
    png_out = outputs.add(plot, ".png") if plot else None
    if config is None:
        config = sensors.load_sensor_config(args.sensor_errors)
    with progress(f"JSBSim {args.model} {args.maneuver}") as bar, model_errors(args.model):
        rec = fly_jsbsim(args.model, h, mach, args.maneuver, seconds=args.seconds,
                         turbulence=args.turbulence, seed=args.seed)
        bar.describe("measuring")
        measured = sensors.measure(rec, config, seed=args.seed)
        measured.meta.pop("extra", None)
        with outputs:                            # the trace and the plot together, or neither
            trace.write_trace(measured, csv_out.stage(), name=output)
            if png_out is not None:
                from alpha69.sim.world.reproduce.plots import plot_response   # deferred: as above
                bar.describe("plotting")
                plot_response(rec, f"JSBSim {args.model}, {h:g} ft Mach {mach:g}, "
                                   f"{args.maneuver}, turbulence {args.turbulence}", png_out)
    wrote = f"wrote {output}" + (f" and {plot}" if plot else "")
    return (f"{wrote} ({len(measured)} samples, JSBSim {args.model} at {h:g} ft Mach {mach:g}, "
            f"{args.maneuver}, turbulence {args.turbulence})")


def fly_from_fly_command(args) -> int:
    """``alpha69 fly --jsbsim MODEL``: the same as ``alpha69 jsbsim-fly MODEL``."""
    if not args.jsbsim:
        raise UserError("--altitude and --mach are for --jsbsim MODEL")
    if getattr(args, "aircraft", None):
        raise UserError("--jsbsim flies the JSBSim model: --aircraft does not apply")
    args.model = args.jsbsim
    print(fly_to_trace(args, args.output, plot=args.plot))
    return 0


def cmd_jsbsim_fly(args) -> int:
    print(fly_to_trace(args, args.output, plot=args.plot))
    return 0


def cmd_jsbsim_aircraft(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.world.jsbsim_aircraft import extract, format_toml
    from alpha69.sim.world.jsbsim_model import model_errors, require_jsbsim
    require_jsbsim()
    out = check_writable(args.output, ".toml")
    with model_errors(args.model):
        band, alts, src = _band(args)
        data = extract(args.model, full=args.full, mach_range=band, altitudes=alts)
    out.write_text(format_toml(data))
    kind = f"{len(data['fcs'])} trim points" if args.full else "firmware aircraft"
    print(f"wrote {args.output} (JSBSim {args.model}: S {data['S']:g} ft2, W {data['W']:.0f} lb, "
          f"C_z table {len(data['alpha_deg'])} alphas x {len(data['mach'])} Mach "
          f"{band[0]:.3g}..{band[1]:.3g} at {', '.join(f'{h:g}' for h in alts)} ft ({src}), "
          f"{kind}; {data['convention'].split(':')[0]})")
    return 0


def _fit_argv(model: str, ac_file: str, trace_file: str, d: dict, machine: str) -> list[str]:
    """The fit's options for a flight of a JSBSim model, as the fleet's (interpretations J-8,
    J-9): the alpha band the flight reaches, and on the WNC the model's pitch-rate lift."""
    # deferred: the simulation is imported when a command runs
    from alpha69.sim.loop.fits import JSBSIM_FIT_NORM, flown_alpha_range, has_pitch_term
    from alpha69.sim.world.trace import read_trace
    (lo, hi), note = flown_alpha_range(ac_file, read_trace(trace_file)["alpha"])
    lo_d, hi_d = math.degrees(lo), math.degrees(hi)
    argv = [f"--alpha-range={lo_d:.4f}:{hi_d:.4f}", f"--fit-norm={JSBSIM_FIT_NORM}"]
    text = (f"fit over alpha {lo_d:.2f}..{hi_d:.2f} deg (the band flown, +-1 deg"
            + (f"; {note})" if note else ")") + ", least peak error")
    if has_pitch_term(d["C_z_q"]):
        if machine == "wnc":
            argv += [f"--pitch-rate={d['C_z_q']:.6g}", f"--chord={d['c']:.6g}"]
            text += (f", with the model's pitch-rate lift C_z_q {d['C_z_q']:.3g} per rad "
                     "(beyond the report: a rate gyro on A/D word 30)")
        else:
            text += (f"; the model's pitch-rate lift (C_z_q {d['C_z_q']:.3g} per rad) is left "
                     "out: no DDA unit is free for it")
    print(f"JSBSim '{model}': {text}")
    return argv


def cmd_jsbsim_run(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built;
    # the command line's parser is this module's caller
    from alpha69.cli import build_parser
    from alpha69.sim.loop.flights import sensor_config
    from alpha69.sim.world.jsbsim_aircraft import extract, format_toml
    from alpha69.sim.world.jsbsim_fly import condition, flown_band
    from alpha69.sim.world.jsbsim_model import model_errors, require_jsbsim
    require_jsbsim()
    h, mach = condition(args.fc, args.altitude, args.mach)
    name = Path(args.model).stem
    folder = args.output or f"build/run/jsbsim-{name}-{args.maneuver}"
    check_folder(folder)                       # an unusable folder fails before the work
    with tempfile.TemporaryDirectory() as tmp:
        ac_file = str(Path(tmp) / f"{name}.toml")
        with model_errors(args.model):                   # fails before the flight
            # sampled over the band flown, at the altitude flown; the fit takes that band
            d = extract(args.model, mach_range=flown_band(mach), altitudes=[h])
            Path(ac_file).write_text(format_toml(d))
        trace_file = str(Path(tmp) / f"{name}-{args.maneuver}.csv")
        cfg = sensor_config(args.sensor_errors)          # the run's own sensor conversion
        print(fly_to_trace(args, trace_file, config=cfg))
        argv = ["run", "--input", trace_file, "--aircraft", ac_file, "--engine", args.engine,
                "-o", folder] + _fit_argv(args.model, ac_file, trace_file, d, args.machine)
        if args.json:
            argv += ["--json", args.json]
        argv += ["--machine", args.machine]
        run_args = build_parser().parse_args(argv)
        try:
            return run_args.func(run_args)
        except UserError as exc:          # name the model, not the scratch file
            raise UserError(f"JSBSim '{args.model}' (extracted aircraft file): "
                            f"{exc.message}") from None
