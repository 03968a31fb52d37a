"""The gate-level commands (docs/gates.md, docs/faults.md):

- ``alpha69 gates --machine wnc|dda [-o DIR]``: synthesise the machine onto 1969 TTL parts
  (``rtl.synth``, cached) and write ``<machine>_netlist.v``, ``<machine>_gates.md`` (gates,
  flip-flops, packages and power per unit of Figure 29 / Figure 28, beside the report's figures)
  and ``<machine>_gates.json``;
- ``alpha69 faults --machine wnc|dda``: the stuck-at campaign (``sim.studies.stuck_at``) through
  the sweep runner (``sim.studies.sweep``), results appended to a JSON-lines file as they finish
  (run again to resume), summary in Markdown (docs/faults.md is this command's output).
"""

from __future__ import annotations

import hashlib
import json
import random
import time
from collections import Counter
from pathlib import Path

from alpha69.cli import options as argtypes
from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder
from alpha69.progress import progress

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("gates", help="synthesise a machine onto 1969 TTL parts and count them",
                       description="Synthesise a machine's RTL with Yosys onto 7400-series TTL "
                                   "cells (memories kept as MOS parts); write the netlist and a "
                                   "report of gates, flip-flops, packages and power per unit.")
    argtypes.add_machine(p)
    p.add_argument("-o", "--output", metavar="DIR", default="build/gates",
                   help="folder for the netlist and the report (default: build/gates)")
    p.set_defaults(func=cmd_gates)

    p = sub.add_parser("faults", help="stuck-at fault campaign on the gate netlist",
                       description="Hold every gate output of the netlist at 0 and at 1 in turn "
                                   "(or a random sample), fly the alpha program and classify "
                                   "each fault: no effect, alpha wrong, stuck, overrun.")
    argtypes.add_machine(p)
    p.add_argument("--frames", type=argtypes.count, default=10,
                   help="20 ms frames flown per fault (default 10)")
    p.add_argument("--fc", type=int, choices=argtypes.FLIGHT_CONDITIONS, default=3,
                   help="flight condition (Table IV; default 3)")
    p.add_argument("--maneuver", choices=argtypes.MANEUVER_NAMES, default="pullup",
                   help="maneuver flown (default pullup)")
    p.add_argument("--sample", type=argtypes.count,
                   help="a random sample of this many fault sites (default: all)")
    p.add_argument("--seed", type=int, default=1, help="seed of --sample (default 1)")
    p.add_argument("--workers", type=argtypes.count, default=2,
                   help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask distributed cluster (tcp://host:8786)")
    p.add_argument("--results", metavar="FILE.jsonl",
                   help="results file, appended as faults finish (default: under build/faults)")
    p.add_argument("--markdown", metavar="FILE.md", default="build/faults/faults.md",
                   help="summary to write (default build/faults/faults.md)")
    p.add_argument("--summary-only", action="store_true",
                   help="run nothing: summarise the faults already in the results file")
    p.set_defaults(func=cmd_faults)


def cmd_gates(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.rtl.synth import synthesise
    from alpha69.rtl.synth.report import analyse, markdown
    from alpha69.sim.machines import machine
    rtl = machine(args.machine).rtl
    folder = check_folder(args.output)
    outs = OutputSet()
    m = args.machine
    net_out = outs.add(folder / f"{m}_netlist.v", folder=folder)
    md_out = outs.add(folder / f"{m}_gates.md", folder=folder)
    js_out = outs.add(folder / f"{m}_gates.json", folder=folder)
    t0 = time.perf_counter()
    try:
        with progress("alpha69 gates") as bar:
            syn = synthesise(rtl, progress=bar.line)
    except RuntimeError as exc:
        raise UserError(str(exc)) from None
    text = syn.netlist_text
    a = analyse(rtl, text, syn.mos_modules_text)
    with outs:
        net_out.stage().write_text(text)
        md_out.stage().write_text(markdown(a, rtl))
        js_out.stage().write_text(json.dumps(a, indent=1) + "\n")
    t = a["totals"]
    print(f"{m}: {t['gates']} gates, {t['flip_flops']} flip-flops, {t['ttl_packages']} TTL + "
          f"{t['mos_packages']} MOS packages, {t['power_w']:.1f} W (report: "
          f"{a['report']['power_w']:.0f} W); {time.perf_counter() - t0:.1f} s")
    print(f"wrote {net_out.path}, {md_out.path}, {js_out.path}")
    return 0


def cmd_faults(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies.sweep import check_results_file, connect
    if args.results:
        check_results_file(args.results)          # before the synthesis and the campaign
    client, own = (connect(args.scheduler) if args.scheduler and not args.summary_only
                   else (None, False))
    try:
        return _faults(args, client)
    finally:
        if own:
            client.close()


def _faults(args, client) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.rtl.synth import synthesise
    from alpha69.sim.machines import machine
    from alpha69.sim.studies import stuck_at
    from alpha69.sim.studies.stuck_at_report import summary_markdown
    from alpha69.sim.studies.sweep import check_results_file, load_results
    m = machine(args.machine)
    outs = OutputSet()
    md = outs.add(args.markdown, ".md", folder=Path(args.markdown).parent)
    try:
        syn = synthesise(m.rtl)
    except RuntimeError as exc:
        raise UserError(str(exc)) from None
    sites = stuck_at.site_table(args.machine)
    every = list(range(1, len(sites.sites) + 1))
    chosen = every if not args.sample or args.sample >= len(every) else \
        sorted(random.Random(args.seed).sample(every, args.sample))
    # named by the netlist's text: results stay valid while synthesis gives the same netlist
    net = hashlib.sha256(syn.netlist_text.encode()).hexdigest()[:16]
    results = Path(args.results or f"build/faults/{args.machine}-{net}-fc{args.fc}-"
                   f"{args.maneuver}-{args.frames}.jsonl")
    check_results_file(results)
    tasks = stuck_at.tasks(chosen, args.fc, args.maneuver, args.frames, args.machine)
    if args.summary_only:
        done = load_results(results)
        got = {k: done[k] for k, _ in tasks if k in done}
        if not got:
            raise UserError(f"{results}: no results of these faults yet")
        with outs:
            md.stage().write_text(summary_markdown(m, sites, got, args, len(every), 0.0))
        print(f"wrote {args.markdown} ({len(got)} of {len(tasks)} faults done)")
        return 0
    return _campaign(args, m, sites, every, tasks, results, outs, md, client)


def _campaign(args, m, sites, every, tasks, results, outs, md, scheduler) -> int:
    """The campaign proper: the faults not yet in ``results`` run, then the summary."""
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies import stuck_at
    from alpha69.sim.studies.stuck_at_report import summary_markdown
    from alpha69.sim.studies.sweep import run_sweep
    stuck_at.run_fault({**tasks[0][1], "site": 0})      # build once before the workers start
    t0, n0 = time.perf_counter(), [0]

    def tick(key):
        n0[0] += 1
        if n0[0] % 50 == 0:
            rate = n0[0] / (time.perf_counter() - t0)
            print(f"{n0[0]} faults run ({rate:.2f} faults/s)", flush=True)

    got = run_sweep(tasks, stuck_at.run_fault, results, scheduler=scheduler,
                    workers=args.workers, progress=tick)
    dt = time.perf_counter() - t0
    rate = n0[0] / dt if n0[0] else 0.0
    text = summary_markdown(m, sites, got, args, len(every), rate)
    with outs:
        md.stage().write_text(text)
    c = Counter(r["class"] for r in got.values())
    print(", ".join(f"{k}: {c[k]}" for k in stuck_at.CLASSES) + f" ({len(got)} faults; "
          f"{rate:.2f} faults/s this run)")
    print(f"wrote {args.markdown}; results in {results}")
    return 0
