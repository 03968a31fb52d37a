"""The upset campaign and the fault page (docs/faults.md):

- ``alpha69 upsets --machine wnc|dda``: single-bit upsets (``sim.studies.upset_campaign``) at
  uniformly random clocks and state bits on the gate lanes, in passes of ``--lanes`` (one
  fault-free lane, one upset each other lane) through the sweep runner, one JSON line per pass
  as it finishes (run again to resume; a larger ``--count`` extends the campaign); the DDA also
  with its corrections (``--reload-every``, ``--check-points``). ``--inject TEXT`` runs one
  upset again, as the results file writes it.
- ``alpha69 fault-report``: docs/faults.md and its figures from the campaigns' results files
  (``sim.studies.fault_page``): by default those of the default campaigns.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from alpha69.cli import options as argtypes
from alpha69.cli.gates import add_flight, add_lanes, open_campaign, run_passes
from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("upsets", help="single-bit upset campaign on the gate lanes",
                       description="Invert one bit of the machine's writable state (flip-flops, "
                                   "scratchpad, the DDA's Y/R shift registers, whole words and "
                                   "increment memory) at a random clock, many upsets at a time "
                                   "on the lane-parallel gate engine, and classify each: no "
                                   "effect, latent, recovered (and how long it took), not "
                                   "recovered. Results are appended to a JSON-lines file as "
                                   "passes finish (run again to resume).")
    argtypes.add_machine(p)
    add_flight(p, "seconds from trim the upsets land in")
    p.add_argument("--observe", type=argtypes.seconds, default=1.0,
                   help="seconds flown after the window the upsets land in (default 1.0: every "
                        "upset is watched at least this long)")
    p.add_argument("--count", type=argtypes.count, default=10_000,
                   help="upsets (default 10000); more than a results file has extends it")
    p.add_argument("--seed", type=argtypes.seed, default=1,
                   help="seed of the upsets' bits and clocks (default 1)")
    p.add_argument("--reload-every", type=argtypes.finite, metavar="SECONDS",
                   help="DDA: the periodic reset-and-slew correction (3.3) every SECONDS")
    p.add_argument("--check-points", action="store_true",
                   help="DDA: the check-point correction (3.3, D18)")
    p.add_argument("--inject", metavar="TEXT",
                   help="run this one upset on the gate lanes and print its class; nothing is "
                        "written. TEXT as the results file writes it, the RTL engines' "
                        "--inject (alpha69 run): ff:NAME:CLOCK:BIT or mem:NAME:WORD:CLOCK:BIT "
                        "(e.g. ff:arith.acc.accumulator:120000:14, mem:y_memory:alpha:247330:18;"
                        " the WNC's word: and reg: too; docs/interpretations.md R3 lists the "
                        "names)")
    add_lanes(p)
    p.set_defaults(func=cmd_upsets)

    p = sub.add_parser("fault-report", help="write docs/faults.md from the fault campaigns",
                       description="Write the one page of both machines' stuck-at and upset "
                                   "campaigns (coverage per unit, classes with intervals, "
                                   "distributions, what was flown) and its figures from the "
                                   "campaigns' results files.")
    p.add_argument("--results", nargs="+", metavar="FILE.jsonl",
                   help="the campaigns' results files (default: those of the default "
                        "campaigns of alpha69 faults and alpha69 upsets)")
    p.add_argument("-o", "--output", default="docs/faults.md", metavar="FILE.md",
                   help="the page (default docs/faults.md); its figures are written beside it")
    p.set_defaults(func=cmd_fault_report)


def _corrections(args, m) -> dict:
    """The machine's own options of the campaign: refused by name on another machine."""
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.machines import machines
    for other in machines():
        for dest, flag in other.run_options.items():
            if getattr(args, dest, None) and dest not in m.run_options:
                raise UserError(f"{flag} is an option of {other.title}, not of {m.title}")
    m.run_settings(args)                       # the ranges, one line each
    return {"reload_every": args.reload_every, "check_points": args.check_points}


def cmd_upsets(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.machines import machine
    m = machine(args.machine)
    opts = _corrections(args, m)
    client, own = open_campaign(args)
    try:
        return _inject(args, m, opts) if args.inject else _campaign(args, m, opts, client)
    finally:
        if own:
            client.close()


def _meta(args, opts):
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies import upset_campaign as uc
    return uc.meta(args.machine, args.fc, args.maneuver, args.seconds, args.observe, args.seed,
                   **opts)


def _inject(args, m, opts) -> int:
    """One upset again: its pass of two lanes, in this process."""
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies import upset_campaign as uc
    meta = _meta(args, opts)
    spec = uc.flight_spec(meta)
    target, clock = uc.parse(spec, args.inject)
    uc.check_clocks(spec, [(target, clock)], [args.inject])
    r = uc.run_batch({**spec, "upsets": [["u0", args.inject]]})["upsets"]["u0"]
    rec = (f", recovered {1000 * r['recovered_s']:.1f} ms after it" if r["recovered_s"]
           is not None else "")
    same = uc.text_of(m.name, target, clock)         # WORD by number, as the campaigns write it
    print(f"{args.inject}{'' if same == args.inject else f' ({same})'}: {r['class']} (alpha "
          f"off by up to {r['peak_deg']:.3f} deg{rec}; state at the end "
          f"{'restored' if r['state_restored'] else 'different'})")
    return 0


def _campaign(args, m, opts, client) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies import lane_flights as lf, upset_campaign as uc
    from alpha69.sim.studies.upset_report import pct, summary
    meta = _meta(args, opts)
    results = Path(args.results or lf.results_file(uc.KIND, meta))
    lf.check_meta(results, meta)
    texts = uc.draw(m.name, args.count, args.seed, uc.window_clocks(meta))
    done = lf.load_campaign(results)[1]
    tasks = uc.batches(meta, texts, set(done), args.lanes)
    bits = sum(b for _, b in uc.state_parts(m.name))
    print(f"{m.name}: {args.count} upsets over {bits} state bits, {len(tasks)} passes of up to "
          f"{args.lanes} lanes to run; results in {results}", flush=True)
    done.update(run_passes(tasks, uc.run_batch, results, args, client, "upsets"))
    s = summary(meta, {f"u{i}": done[f"u{i}"] for i in range(len(texts))})
    print("; ".join(f"{c}: {pct(v)}" for c, v in s["classes"].items())
          + f" ({s['upsets']} upsets)")
    q = s["recovery_s"]
    if q:
        print(f"time until recovered: median {1000 * q[50]:.1f} ms, 90 % {1000 * q[90]:.1f} ms, "
              f"99 % {1000 * q[99]:.1f} ms")
    print(f"results in {results}; alpha69 fault-report writes docs/faults.md from them")
    return 0


def cmd_fault_report(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies import fault_page, stuck_at_report, upset_report
    out = Path(args.output)
    folder = check_folder(out.parent if str(out.parent) else ".")
    outs = OutputSet(inputs=args.results or ())
    md = outs.add(out, ".md")
    stuck, upsets = fault_page.read(args.results)
    figs = {k: outs.add(folder / name, ".png") for k, name in fault_page.FIGURES.items()
            if (stuck if k == "stuck-at" else upsets)}
    command = "alpha69 fault-report" + (f" --results {' '.join(args.results)}" if args.results
                                        else "") + (f" -o {args.output}" if args.output !=
                                                    "docs/faults.md" else "")
    text = fault_page.page(stuck, upsets, command)
    with outs:
        md.stage().write_text(text)
        if "stuck-at" in figs:
            stuck_at_report.plot(stuck, figs["stuck-at"])
        if "upsets" in figs:
            upset_report.plot(upsets, figs["upsets"])
    c = Counter()
    for s in stuck:
        c["stuck-at faults"] += s["faults"]
    for s in upsets:
        c["upsets"] += s["upsets"]
    print(f"wrote {out} and {', '.join(str(f.path) for f in figs.values())} ("
          + ", ".join(f"{v} {k}" for k, v in c.items()) + ")")
    return 0
