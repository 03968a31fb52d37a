"""``alpha69 timing``: a machine's timing against the report. The whole-number computer: the
alpha program's cost against its 20 ms frame (Section V.4.2, Table II); the DDA: its cycle time,
the units the alpha patch uses and its output slew (Section V.3.5). Every figure it prints is in
``--json``."""

from __future__ import annotations

import json

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import check_writable
from alpha69.progress import progress

__all__ = ["register", "cmd_timing"]


def register(sub) -> None:
    p = sub.add_parser("timing", help="the alpha program's cost against the 20 ms frame",
                       description="Instruction times beside the report's Table II, executed "
                                   "counts per frame beside the report's estimate (Section "
                                   "V.4.2), the static worst-case path and the worst frame "
                                   "observed in simulation; on the DDA (--machine dda) its cycle "
                                   "time, the units the alpha patch uses and its slew rate "
                                   "measured on an engine.")
    options.add_engine(p, what="engine for the observed frames (the DDA's slew)")
    p.add_argument("--seconds", type=options.seconds, default=2.0,
                   help="seconds of each observed segment (default: 2)")
    options.add_machine(p)
    p.add_argument("--json", metavar="FILE.json",
                   help="also write every figure as JSON: instructions (order, class, clocks, "
                        "us), report_estimate, static_worst_case (counts, clocks, us, "
                        "frames_per_second, fits_frame, margin_clocks), observed (per segment "
                        "worst/mean clocks, max_executed_per_frame), requirement (pass/fail); "
                        "on the DDA the cycle, the units used and the slew")
    p.set_defaults(func=cmd_timing)


def cmd_timing(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.cli.summary import console
    from alpha69.sim.machines import machine as descriptor
    machine = descriptor(args.machine)
    out = check_writable(args.json) if args.json else None      # before the work
    engine = machine.engine(args.engine)
    with progress("timing") as bar:
        try:
            engine.prepare(progress=bar.line)
        except RuntimeError as exc:
            raise UserError(str(exc)) from None
        rep = machine.timing(engine, args.seconds, progress=bar.describe)
    machine.print_timing(rep, console())
    if out is not None:
        out.write_text(json.dumps(rep, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0
