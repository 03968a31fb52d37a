"""The gate-level commands (docs/gates.md, docs/faults.md):

- ``alpha69 gates --machine wnc|dda [-o DIR]``: synthesise the machine onto 1969 TTL parts
  (``rtl.synth``, cached) and write ``<machine>_netlist.v``, ``<machine>_gates.md`` (gates,
  flip-flops, packages and power per unit of Figure 29 / Figure 28, beside the report's figures)
  and ``<machine>_gates.json``;
- ``alpha69 faults --machine wnc|dda``: the stuck-at campaign (``sim.studies.stuck_at``) on the
  lane-parallel gate engine, in passes of ``--lanes`` through the sweep runner
  (``sim.studies.sweep``: local processes or a Dask cluster), one JSON line per pass as it
  finishes (run again to resume); ``alpha69 fault-report`` (cli/upsets.py) writes docs/faults.md
  from the results files. ``open_campaign``, ``add_flight``, ``add_lanes`` and ``run_passes``
  are shared with ``alpha69 upsets``.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from pathlib import Path

from alpha69.cli import options as argtypes
from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder
from alpha69.progress import progress

__all__ = ["register", "add_flight", "add_lanes", "open_campaign", "run_passes"]


def register(sub) -> None:
    p = sub.add_parser("gates", help="synthesise a machine onto 1969 TTL parts and count them",
                       description="Synthesise a machine's RTL with Yosys onto 7400-series TTL "
                                   "cells (memories kept as MOS parts); write the netlist and a "
                                   "report of gates, flip-flops, packages and power per unit.")
    argtypes.add_machine(p)
    p.add_argument("-o", "--output", metavar="DIR", default="build/gates",
                   help="folder for the netlist and the report (default: build/gates)")
    p.add_argument("--word", type=int, metavar="BITS",
                   help="DDA: a variant of the machine with BITS-bit words (default 20)")
    p.add_argument("--units", metavar="I+S",
                   help="DDA: a variant with I integrators and S servos (default 32+16)")
    p.set_defaults(func=cmd_gates)

    p = sub.add_parser("faults", help="stuck-at fault campaign on the gate lanes",
                       description="Hold every fault site of the netlist (each cell's output "
                                   "and input pins) at 0 and at 1, equivalent faults collapsed, "
                                   "on the lane-parallel gate engine; fly the alpha program and "
                                   "classify each fault: no effect, alpha wrong, stuck, overrun, "
                                   "and when alpha first went wrong. Results are appended to a "
                                   "JSON-lines file as batches finish (run again to resume); "
                                   "alpha69 fault-report writes docs/faults.md from them.")
    argtypes.add_machine(p)
    add_flight(p)
    p.add_argument("--site", action="append", metavar="out:K|pin:K[/V]",
                   help="run only this fault site (output K or input pin K, both stuck values "
                        "or /V); repeat for more (e.g. to reproduce one fault)")
    p.add_argument("--sample", type=argtypes.count,
                   help="a random sample of this many faults, each run through its class "
                        "(default: all)")
    p.add_argument("--seed", type=argtypes.seed, default=1, help="seed of --sample (default 1)")
    add_lanes(p)
    p.set_defaults(func=cmd_faults)


def add_flight(p, what: str = "seconds flown from trim") -> None:
    """The campaigns' flight: the FC-3 pull-up from trim through its peak by default."""
    p.add_argument("--fc", type=int, choices=argtypes.FLIGHT_CONDITIONS, default=3,
                   help="flight condition (Table IV; default 3)")
    p.add_argument("--maneuver", choices=argtypes.MANEUVER_NAMES, default="pullup",
                   help="maneuver flown (default pullup)")
    p.add_argument("--seconds", type=argtypes.seconds, default=2.0,
                   help=f"{what} (default 2.0: the pull-up starts at 1.0 s and peaks at "
                        "1.9 s; 101 frames)")


def add_lanes(p) -> None:
    """How a campaign runs: lanes per pass, processes or a Dask cluster, its results file."""
    p.add_argument("--lanes", type=int, default=256,
                   help="machine copies per pass, 2 to 512: lane 0 fault-free, one fault each "
                        "other lane (default 256)")
    p.add_argument("--workers", type=argtypes.count, default=2,
                   help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on a Dask distributed cluster (tcp://host:8786)")
    p.add_argument("--results", metavar="FILE.jsonl",
                   help="results file, appended as passes finish (default: under "
                        "build/campaigns, named by the campaign)")


def cmd_gates(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.rtl.synth import synthesise
    from alpha69.rtl.synth.report import analyse, markdown
    from alpha69.sim.machines import machine
    desc = machine(args.machine)
    rtl, m = desc.rtl, args.machine
    if args.word is not None or args.units is not None:
        if "word" not in desc.run_options:
            raise UserError(f"--word, --units: for --machine dda, not {args.machine}")
        rtl = desc.variant_rtl(args.word, args.units)
        m = f"{m}-{rtl.extra['params'].tag}" if rtl.extra["params"].tag else m
    folder = check_folder(args.output)
    outs = OutputSet()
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
    if a.get("variant"):
        print(f"{m}: {a['variant']}")
    print(f"wrote {net_out.path}, {md_out.path}, {js_out.path}")
    return 0


def open_campaign(args):
    """What both campaigns check before any work: the machine (it has a lane engine), the lane
    count, the results file, the scheduler (one line each); (client, whether this call opened
    it)."""
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies.lane_flights import check_lanes, check_machine
    from alpha69.sim.studies.sweep import check_results_file, connect
    check_machine(args.machine)
    check_lanes(args.lanes)
    if args.results:
        check_results_file(args.results)          # before the synthesis and the campaign
    return connect(args.scheduler) if args.scheduler else (None, False)


def cmd_faults(args) -> int:
    client, own = open_campaign(args)
    try:
        return _faults(args, client)
    finally:
        if own:
            client.close()


def _faults(args, client) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies import lane_flights as lf, stuck_at
    m = args.machine
    chosen = stuck_at.parse_sites(args.site, m) if args.site else None
    meta = stuck_at.meta(m, args.fc, args.maneuver, args.seconds)
    faults = stuck_at.choose(m, chosen, args.sample, args.seed)
    results = Path(args.results or lf.results_file(stuck_at.KIND, meta))
    lf.check_meta(results, meta)
    done = lf.load_campaign(results)[1]
    tasks = stuck_at.batches(meta, faults, set(done), args.lanes)
    rep, members = stuck_at.classes(m)
    print(f"{m}: {meta['faults']} faults in {meta['classes']} classes; {len(faults)} chosen, "
          f"{len({rep[f] for f in faults})} classes, {len(tasks)} passes of up to "
          f"{args.lanes} lanes to run; results in {results}", flush=True)
    got = run_passes(tasks, stuck_at.run_batch, results, args, client, "faults")
    done.update(got)
    out = {stuck_at.fault_key(f): done.get(stuck_at.fault_key(rep[f])) for f in faults}
    c = Counter(r["class"] for r in out.values() if r)
    print(", ".join(f"{k}: {c[k]}" for k in stuck_at.CLASSES) + f" ({len(out)} faults)")
    if chosen:
        for f in faults:
            r = out[stuck_at.fault_key(f)]
            first = ("" if r["first_wrong_s"] is None else
                     f", first off at step {r['first_wrong_step']} ({r['first_wrong_s']:.4f} s)")
            print(f"{stuck_at.fault_key(f)} ({stuck_at.describe(m, f)}): {r['class']}, worst "
                  f"{_deg(r['alpha_error_deg'])}{first}")
    print(f"results in {results}; alpha69 fault-report writes docs/faults.md from them")
    return 0


def _deg(v) -> str:
    return "no output" if v is None else f"{v:.3f} deg"


def run_passes(tasks, fn, results, args, client, what: str) -> dict:
    """The passes through the sweep runner, one JSON line each as it finishes, with progress;
    the results of the passes run now (key -> result)."""
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies.sweep import run_sweep
    t0, n = time.perf_counter(), [0]
    got: dict = {}
    with progress(f"alpha69 {what}", total=len(tasks)) as bar:
        def tick(key):
            n[0] += 1
            bar.advance()
            print(f"{n[0]}/{len(tasks)} passes done ({time.perf_counter() - t0:.0f} s)",
                  flush=True)
        res = run_sweep(tasks, fn, results, scheduler=client, workers=args.workers,
                        progress=tick)
    for r in res.values():
        got.update(r.get("faults") or r.get("upsets") or {})
    return got
