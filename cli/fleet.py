"""``alpha69 fleet``: every fixed-wing powered aircraft shipped with JSBSim flown at two
conditions of its own envelope, calm and in moderate turbulence, and measured by the alpha
program on both machines against the report's target (Section IV.4; docs/jsbsim.md, "The
fleet"), through the sweep runner (local processes or a Dask scheduler); ``--doc FILE`` writes
the fleet's table and the Appendix cross-check's (our 6-DOF against JSBSim) into FILE
(docs/jsbsim.md) between their markers.
"""

from __future__ import annotations

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import check_writable
from alpha69.progress import progress

__all__ = ["register", "cmd_fleet"]


def _names(text: str | None) -> list[str] | None:
    return [t.strip() for t in text.split(",") if t.strip()] if text else None


def register(sub) -> None:
    p = sub.add_parser(
        "fleet", help="fly every JSBSim fixed-wing aircraft on both machines (docs/jsbsim.md)",
        description="Fly every fixed-wing powered aircraft shipped with JSBSim (or --models) at "
                    "a doublet and a pull-up condition of its own envelope, calm and in "
                    "moderate turbulence; extract, fit and run the alpha program on the WNC and "
                    "the DDA; print the table, or write it into --doc.")
    p.add_argument("--models", metavar="A,B,...", help="these models only (default: the fleet)")
    p.add_argument("--dda-models", metavar="A,B,...",
                   help="the models also flown on the DDA (default: all of --models; 'none': "
                        "the WNC only)")
    options.add_engine(p, default="verilator", what="both machines' engine")
    p.add_argument("--workers", type=int, default=2, help="local processes (default: 2)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the fleet on this Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--results", metavar="FILE.jsonl", default="build/fleet/fleet.jsonl",
                   help="the sweep's results, written as aircraft finish; an interrupted fleet "
                        "resumes from it (default: build/fleet/fleet.jsonl)")
    p.add_argument("--doc", metavar="FILE.md", default=None,
                   help="write the table into FILE.md between its fleet markers (docs/jsbsim.md)")
    p.set_defaults(func=cmd_fleet)


def cmd_fleet(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies.fleet import SECONDS, fleet_models, run_fleet
    from alpha69.sim.studies.sweep import SweepError
    from alpha69.sim.studies.jsbsim_report import (crosscheck_table, fleet_markdown,
                                                   write_fleet_doc)
    from alpha69.sim.studies.sweep import check_results_file
    from alpha69.sim.world.jsbsim_model import require_jsbsim
    require_jsbsim()
    if not 1 <= args.workers <= 64:
        raise UserError(f"--workers {args.workers}: give 1 to 64")
    fleet, excluded = fleet_models()
    models = _names(args.models) or fleet
    unknown = [m for m in models if m not in fleet]
    if unknown:
        why = excluded.get(unknown[0], "not a shipped model")
        raise UserError(f"--models: '{unknown[0]}' is not in the fleet ({why})")
    dda = [] if args.dda_models == "none" else (_names(args.dda_models) or models)
    extra = [m for m in dda if m not in models]
    if extra:
        raise UserError(f"--dda-models: '{extra[0]}' is not among --models")
    if args.doc:
        check_writable(args.doc, ".md")
    check_results_file(args.results)
    pairs = [(m, "wnc") for m in models] + [(m, "dda") for m in dda]
    with progress("alpha69 fleet", total=len(pairs)) as bar:
        try:
            res = run_fleet(pairs, args.results, engine=args.engine, workers=args.workers,
                            scheduler=args.scheduler,
                            progress=lambda k: (bar.describe(f"fleet: {k.split('|')[0]}"),
                                                bar.advance()))
        except SweepError as exc:
            # a task that raised is alpha69's defect, not the user's: one line, and the
            # finished aircraft are kept in the results file (a rerun resumes from them)
            raise UserError(f"{exc} (a defect of alpha69; the aircraft finished so far are in "
                            f"{args.results}, and a rerun resumes from them)") from None
    shown = {k: v for k, v in excluded.items() if not args.models}
    table = fleet_markdown(res, shown, models, args.engine, SECONDS)
    if args.doc:
        with progress("the Appendix cross-check (our 6-DOF against JSBSim)"):
            cross = crosscheck_table()
        write_fleet_doc(args.doc, table, cross)
        print(f"wrote the fleet table ({len(models)} aircraft) and the cross-check table into "
              f"{args.doc}")
    else:
        print(table)
    return 0
