"""The world's commands: ``alpha69 fly`` (a flight to a sensor-trace CSV) and ``alpha69
reproduce`` (the report's tables side by side with ours, docs/reproduction.md).

``fly`` runs, in this order: sim.world.flight.fly (6-DOF truth, report Appendix and Section
IV.3.1 maneuvers, Section III.3 turbulence) -> sim.world.sensors.measure (Section IV sensor
errors, A/D words) -> sim.world.trace.write_trace (docs/trace-format.md). Bad options are a
:class:`UserError` (one line, exit status 1), never a traceback.
"""

from __future__ import annotations

import time

from alpha69.cli import options as argtypes
from alpha69.cli.jsbsim import add_condition_options, fly_from_fly_command
from alpha69.errors import UserError
from alpha69.files import OutputSet
from alpha69.progress import progress


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "fly", help="fly a maneuver and write the sensor trace (CSV)",
        description="Simulate a flight of the Appendix aircraft at a Table IV flight condition, "
                    "measure it with the sensor models and write the A/D samples as a "
                    "sensor-trace CSV (docs/trace-format.md).")
    p.add_argument("--fc", type=argtypes.flight_condition,
                   help="flight condition (1, 3, 7, 8, 10, 11); required unless --jsbsim")
    p.add_argument("--jsbsim", metavar="MODEL", default=None,
                   help="fly a JSBSim aircraft instead (docs/jsbsim.md): at --fc, or at "
                        "--altitude/--mach")
    add_condition_options(p, with_fc_flag=False)
    p.add_argument("--maneuver", default="steady", choices=argtypes.MANEUVER_NAMES,
                   help="maneuver: %(choices)s (default: steady)", metavar="NAME")
    p.add_argument("--turbulence", default="none", choices=argtypes.TURBULENCE_NAMES,
                   help="turbulence level: %(choices)s (default: none)", metavar="LEVEL")
    p.add_argument("--seconds", type=argtypes.seconds, default=10.0,
                   help="flight time, at most 3600 (default: 10)")
    p.add_argument("--seed", type=argtypes.seed, default=0,
                   help="seed of pilot, turbulence and noise, 0 or more (default: 0)")
    p.add_argument("--sensor-errors", metavar="FILE", default=None,
                   help="sensor error file (TOML; default: sim/world/data/sensors_default.toml)")
    p.add_argument("--aircraft", metavar="FILE",
                   help="aircraft TOML with the full 6-DOF data (default: the Appendix "
                        "aircraft; docs/aircraft.md)")
    p.add_argument("-o", "--output", required=True, metavar="TRACE.csv", help="trace to write")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="also plot the aircraft response (PNG)")
    p.set_defaults(func=_fly)

    r = subparsers.add_parser(
        "reproduce", help="reproduce the report's tables and write docs/reproduction.md",
        description="Run Table I, eq. (57), the turbulence table, the side-slip approximation "
                    "errors and the Method III checks; write the side-by-side Markdown.")
    r.add_argument("--plots", metavar="DIR", default=None,
                   help="write Figures 11-18-style PNG plots to DIR")
    r.add_argument("--output", metavar="FILE", default="docs/reproduction.md",
                   help="Markdown to write (default: docs/reproduction.md)")
    r.set_defaults(func=_reproduce)


def _check_choices(args):
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.world.aircraft import default_aircraft, load_aircraft
    from alpha69.sim.world.maneuvers import MANEUVERS
    from alpha69.sim.world.turbulence import INTENSITY_FPS
    ac = load_aircraft(args.aircraft) if getattr(args, "aircraft", None) else default_aircraft()
    ac.require_flight()
    fcs = sorted(ac.flight_conditions)
    if args.fc not in fcs:
        raise UserError(f"unknown flight condition {args.fc} (choose from "
                        f"{', '.join(map(str, fcs))})")
    if args.maneuver not in MANEUVERS:
        raise UserError(f"unknown maneuver '{args.maneuver}' (choose from "
                        f"{', '.join(MANEUVERS)})")
    if args.turbulence not in INTENSITY_FPS:
        raise UserError(f"unknown turbulence '{args.turbulence}' (choose from "
                        f"{', '.join(INTENSITY_FPS)})")
    if args.plot and not args.plot.lower().endswith(".png"):
        raise UserError(f"--plot must name a .png file, got '{args.plot}'")
    return ac


def _fly(args) -> int:
    if args.jsbsim or args.altitude is not None or args.mach is not None:
        return fly_from_fly_command(args)            # docs/jsbsim.md
    if args.fc is None:
        raise UserError("fly needs --fc N (or --jsbsim MODEL)")
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.world import sensors, trace
    from alpha69.sim.world.flight import fly
    from alpha69.sim.world.reproduce import plot_response
    aircraft = _check_choices(args)
    outputs = OutputSet()                        # every output checked before the flight
    csv_out = outputs.add(args.output)
    png_out = outputs.add(args.plot, ".png") if args.plot else None
    config = sensors.load_sensor_config(args.sensor_errors)   # before the flight: fail fast
    with progress(f"flying FC-{args.fc} {args.maneuver}") as bar:
        try:
            rec = fly(args.fc, maneuver=args.maneuver, seconds=args.seconds,
                      turbulence=args.turbulence, seed=args.seed, aircraft=aircraft)
        except RuntimeError as exc:   # the maneuver left the envelope: the user's choice of inputs
            raise UserError(str(exc)) from None
        bar.describe("measuring")
        measured = sensors.measure(rec, config, seed=args.seed)
        measured.meta.pop("extra", None)
        with outputs:                            # the trace and the plot together, or neither
            trace.write_trace(measured, csv_out.stage(), name=args.output)
            if png_out is not None:
                bar.describe("plotting")
                plot_response(rec, f"FC-{args.fc} {args.maneuver}, turbulence {args.turbulence}",
                              png_out)
    print(f"wrote {args.output} ({len(measured)} samples, FC-{args.fc} {args.maneuver}, "
          f"turbulence {args.turbulence}, sensors {config.source})")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0


def _reproduce(args) -> int:
    from alpha69.sim.world.reproduce import run   # deferred: as in _fly
    t0 = time.perf_counter()
    run(output=args.output, plots=args.plots, progress=True)
    print(f"wrote {args.output}" + (f" and plots in {args.plots}" if args.plots else "")
          + f" ({time.perf_counter() - t0:.0f} s)")
    return 0
