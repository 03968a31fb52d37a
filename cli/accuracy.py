"""``alpha69 accuracy``: the alpha program measured against the report's targets (Section
IV.4) on every flight condition, in still air, in turbulence and with 1 % sensor errors, and the
sensor-error sweep of Section IV.3.2 through the firmware; writes docs/accuracy.md."""

from __future__ import annotations

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import check_writable

__all__ = ["register", "cmd_accuracy"]

MIN_SECONDS = 1.0      # the first 0.5 s of a flight are not counted (sim.loop.metrics.SETTLE_S)


def register(sub) -> None:
    # a description is %-formatted only for %(prog)s: a literal percent sign is "%%" here; the
    # help text of an argument is formatted the same way
    p = sub.add_parser("accuracy", help="measure the alpha program against the report's targets",
                       description="Fly every flight condition (perfect sensors, still air; "
                                   "turbulence; 1 percent sensor errors) on the simulated machine "
                                   "and write docs/accuracy.md.")
    options.add_engine(p)
    p.add_argument("--seconds", type=options.seconds,
                   help="seconds per flight, at least 1 (default: per flight)")
    p.add_argument("-o", "--output", default="docs/accuracy.md", metavar="FILE.md",
                   help="the Markdown report to write (default: docs/accuracy.md)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the sensor-error sweep on this Dask scheduler, e.g. "
                        "tcp://host:8786 (default: two local processes)")
    p.add_argument("--sweep-file", metavar="FILE.jsonl",
                   default="build/accuracy/sensor_sweep.jsonl",
                   help="the sweep's results, written as runs finish; an interrupted sweep "
                        "resumes from it (default: build/accuracy/sensor_sweep.jsonl)")
    p.set_defaults(func=cmd_accuracy)


def cmd_accuracy(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies.accuracy import run
    from alpha69.sim.studies.sweep import check_results_file, connect
    if args.seconds is not None and args.seconds < MIN_SECONDS:
        raise UserError(f"--seconds {args.seconds:g}: a flight must last at least "
                        f"{MIN_SECONDS:g} s (its first 0.5 s are not counted)")
    out = check_writable(args.output)             # before the minute of work
    check_results_file(args.sweep_file)
    client, own = connect(args.scheduler) if args.scheduler else (None, False)
    try:
        run(args.engine, out, args.seconds, scheduler=client, sweep_file=args.sweep_file)
    finally:
        if own:
            client.close()
    print(f"wrote {args.output}")
    return 0
