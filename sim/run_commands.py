"""CLI subcommands of the alpha program: `run` (the main job), `fit`, `timing`, `accuracy`."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.files import atomic_path, write_text_atomic

from . import run as runmod


def register(sub) -> None:
    p = sub.add_parser("run", help="the main job: the alpha program flying the Appendix aircraft",
                       description="Fly the aircraft, feed every 20 ms frame's sensor words to the "
                                   "simulated whole-number computer running firmware/alpha.s, and "
                                   "compare its alpha with true alpha and with the float twin.")
    p.add_argument("--engine", choices=("verilator", "amaranth", "golden"), default="verilator")
    p.add_argument("--fc", type=int, help="one flight condition (1, 3, 7, 8, 10, 11)")
    p.add_argument("--maneuver", help="with --fc: the maneuver (default: steady)")
    p.add_argument("--seconds", type=float, help="seconds per segment (default: per segment)")
    p.add_argument("--turbulence", default="none", help="none, slight, moderate, heavy, very-heavy")
    p.add_argument("--sensor-errors", help="sensor configuration TOML (default: perfect sensors)")
    p.add_argument("--input", help="a sensor-trace CSV to use instead of the built-in flight")
    p.add_argument("--aircraft", help="an aircraft TOML: refit C_z and rebuild the firmware")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--vcd", help="waveform of a frame window (RTL engines), see --vcd-frames")
    p.add_argument("--vcd-frames", default="0:1", help="frame window for --vcd, e.g. 10:12")
    p.add_argument("-o", "--output", default="build/run", help="output folder (CSV, plot)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("fit", help="fit C_z(alpha, Mach) and thrust for the firmware",
                       description="Fit the alpha program's C_z and thrust polynomials to an "
                                   "aircraft file and write the assembler include.")
    p.add_argument("aircraft", nargs="?", help="aircraft TOML (default: the Appendix aircraft)")
    p.add_argument("-o", "--output", default=None,
                   help="include file to write (default: firmware/generated/appendix.inc)")
    p.set_defaults(func=cmd_fit)
    register_timing(sub)

    p = sub.add_parser("accuracy", help="measure the alpha program against the report's targets",
                       description="Fly every flight condition (perfect sensors, still air; "
                                   "turbulence; 1 %% sensor errors) on the simulated machine and "
                                   "write docs/accuracy.md.")
    p.add_argument("--engine", choices=("verilator", "amaranth", "golden"), default="verilator")
    p.add_argument("--seconds", type=float, help="seconds per flight (default: per flight)")
    p.add_argument("-o", "--output", default="docs/accuracy.md")
    p.set_defaults(func=cmd_accuracy)


# --- run ---------------------------------------------------------------------------------------

def _segments(args):
    if args.input:
        from alpha69.sim.world.trace import read_trace
        rec = runmod.frame_samples(read_trace(args.input))
        return [(None, Path(args.input).name, rec)]
    if args.maneuver and args.fc is None:
        raise UserError("--maneuver needs --fc")
    if args.fc is not None:
        specs = [(args.fc, args.maneuver or "steady", args.seconds or 8.0)]
    else:
        specs = [(fc, m, args.seconds or s) for fc, m, s in runmod.DEFAULT_SEGMENTS]
    return specs


def _engine(name):
    from alpha69.sim.engines import get_engine
    return get_engine(name)


def _vcd_window(text):
    try:
        a, b = (int(x) for x in text.split(":"))
    except ValueError:
        raise UserError(f"--vcd-frames {text!r}: expected FIRST:LAST, e.g. 10:12")
    if not 0 <= a < b:
        raise UserError(f"--vcd-frames {text!r}: need 0 <= FIRST < LAST")
    return a * runmod.FRAME_CLOCKS, b * runmod.FRAME_CLOCKS


def cmd_run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.progress import Progress
    from alpha69.firmware.interface import build
    from alpha69.sim.world.aircraft import load_aircraft
    console = Console(width=None if sys.stdout.isatty() else 110)
    aircraft = load_aircraft(args.aircraft) if args.aircraft else None
    prog, report = build(args.aircraft)
    console.print(f"alpha program: {prog.image.usage()}")
    if report:
        console.print(f"C_z fit for {args.aircraft}: alpha error rms "
                      f"{report['alpha_error_deg_rms']:.3f} deg, max "
                      f"{report['alpha_error_deg_max']:.3f} deg")
    engine = _engine(args.engine)
    specs = _segments(args)
    window = _vcd_window(args.vcd_frames) if args.vcd else None
    segs = []
    with Progress(console=console, transient=True) as bar:
        task = bar.add_task("flying", total=len(specs) * 2)
        for spec in specs:
            if len(spec) == 3 and isinstance(spec[2], runmod.FlightRecord):
                fc, name, rec = spec
            else:
                fc, name, secs = spec
                bar.update(task, description=f"flying FC-{fc} {name}")
                rec = runmod.fly_segment(fc, name, secs, args.turbulence, args.sensor_errors,
                                         args.seed, aircraft)
            bar.advance(task)
            seg = runmod.Segment(fc, name, rec, prog.input_words(rec))
            bar.update(task, description=f"{args.engine}: {seg.label}, {len(rec)} frames")
            vcd = args.vcd if (args.vcd and not segs) else None
            runmod.run_segment(prog, seg, engine, vcd=vcd, vcd_window=window)
            bar.advance(task)
            segs.append(seg)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    _write_csv(segs, out / "frames.csv")
    _plot(segs, out / "alpha.png")
    console.print(summary_table(segs, args.engine))
    console.print(f"wrote {out / 'frames.csv'} and {out / 'alpha.png'}")
    if args.vcd:
        console.print(f"wrote {args.vcd} (frames {args.vcd_frames} of {segs[0].label}; phase "
                      f"names: GTKWave translate filter {args.vcd}.phases.txt)")
    return 0


def summary_table(segs, engine):
    from rich.table import Table
    t = Table(title=f"alpha69 run: alpha on the whole-number computer ({engine})")
    t.add_column("flight", no_wrap=True)
    for col in ("frames", "error vs true\nrms / peak", "target\n(IV.4)", "vs float twin\nrms / peak",
                "clocks/frame\nworst / mean", "frame\nmargin"):
        t.add_column(col, justify="right")
    worst_all = 0
    for seg in segs:
        e = runmod.segment_errors(seg)
        vt = e.get("vs_true", (float("nan"),) * 2)
        worst = e["busy_max"]
        worst_all = max(worst_all, worst or 0)
        margin = f"{100 * (1 - worst / runmod.FRAME_CLOCKS):.0f}%" if worst else "overrun"
        target = runmod.target_deg(float(np.min(seg.record["vt"])))
        verdict = ("-" if np.isnan(vt[1]) else
                   f"+-{target} " + ("met" if vt[1] <= target else "missed"))
        t.add_row(seg.label, str(e["frames"]), f"{vt[0]:.3f} / {vt[1]:.3f}", verdict,
                  f"{e['vs_float'][0]:.4f} / {e['vs_float'][1]:.4f}",
                  f"{worst} / {e['busy_mean']:.0f}" if worst else "-", margin)
    t.caption = (f"errors in degrees, after the first {runmod.SETTLE_S} s of each flight; worst "
                 f"frame {worst_all} of {runmod.FRAME_CLOCKS} clocks ({worst_all / 2000:.2f} ms "
                 f"of 20 ms): {runmod.FRAME_CLOCKS / max(worst_all, 1) * 50:.0f} frames/s "
                 "possible")
    return t


def _write_csv(segs, path: Path):
    cols = ["segment", "frame", "t_s", "alpha_true_deg", "alpha_deg", "alpha_float_deg",
            "alpha_i_deg", "weight_lb", "az_g", "busy_clocks"]
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for seg in segs:
            r = seg.record
            for k in range(len(r)):
                w.writerow([seg.label, k, f"{r['t'][k]:.3f}",
                            f"{np.degrees(r['alpha'][k]):.4f}" if "alpha" in r else "",
                            f"{np.degrees(seg.outputs['ALPHA'][k]):.4f}",
                            f"{np.degrees(seg.float_outputs['ALPHA'][k]):.4f}",
                            f"{np.degrees(seg.outputs['ALPHAI'][k]):.4f}",
                            f"{seg.outputs['WT'][k]:.1f}", f"{r['az'][k] / 32.174:.4f}",
                            seg.busy[k] if seg.busy[k] is not None else ""])


def _plot(segs, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(segs)
    fig, axes = plt.subplots(4, n, figsize=(3.2 * n + 1, 9), squeeze=False, sharex="col")
    for j, seg in enumerate(segs):
        r, o = seg.record, seg.outputs
        t = r["t"]
        ax = axes[0][j]
        if "alpha" in r:
            ax.plot(t, np.degrees(r["alpha"]), "k", lw=1.2, label="true")
        ax.plot(t, np.degrees(o["ALPHA"]), "C0", lw=0.9, label="WNC (Method III)")
        ax.plot(t, np.degrees(o["ALPHAI"]), "C1", lw=0.7, label="WNC alpha_i (Method II)")
        ax.set_title(seg.label, fontsize=9)
        ax = axes[1][j]
        if "alpha" in r:
            ax.plot(t, np.degrees(o["ALPHA"] - r["alpha"]), "C0", lw=0.8, label="WNC - true")
        ax.plot(t, np.degrees(o["ALPHA"] - seg.float_outputs["ALPHA"]), "C3", lw=0.8,
                label="WNC - float twin")
        ax.axhline(0.2, color="grey", ls=":", lw=0.7)
        ax.axhline(-0.2, color="grey", ls=":", lw=0.7)
        axes[2][j].plot(t, r["az"] / 32.174, "C2", lw=0.8)
        axes[3][j].plot(t, o["WT"], "C4", lw=0.8, label="estimate")
        if "mass" in r:
            axes[3][j].plot(t, r["mass"] * 32.174, "k:", lw=0.8, label="true")
        axes[3][j].set_xlabel("t (s)")
    for i, lab in enumerate(("alpha (deg)", "alpha error (deg)", "Az (g)", "weight (lb)")):
        axes[i][0].set_ylabel(lab)
    axes[0][0].legend(fontsize=7)
    axes[1][0].legend(fontsize=7)
    axes[3][0].legend(fontsize=7)
    fig.tight_layout()
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)


# --- fit ---------------------------------------------------------------------------------------

def cmd_fit(args: argparse.Namespace) -> int:
    from alpha69 import firmware
    from alpha69.firmware.fit import fit, write_include
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.aircraft import load_aircraft
    ac = load_aircraft(args.aircraft)
    f = fit(AeroModel(ac))
    out = Path(args.output) if args.output else firmware.ROOT / "generated" / "appendix.inc"
    write_include(f, out, args.aircraft or "(Appendix aircraft)")
    r = f.report
    print(f"{out}: C_z(alpha, Mach) fit over Mach {f.mach_range[0]:.3f}..{f.mach_range[1]:.3f}: "
          f"alpha error rms {r['alpha_error_deg_rms']:.3f} deg, max "
          f"{r['alpha_error_deg_max']:.3f} deg")
    for fc, (mx, rms) in sorted(r["per_fc"].items()):
        print(f"  near FC-{fc}: rms {rms:.3f} deg, max {mx:.3f} deg")
    print(f"  thrust polynomial: max Z-thrust error {r['zt_error_lb_max']:.0f} lb over the "
          "flight conditions (throttle only, V.1.3)")
    return 0


# --- timing ------------------------------------------------------------------------------------

def register_timing(sub) -> None:
    p = sub.add_parser("timing", help="the alpha program's cost against the 20 ms frame",
                       description="Instruction times beside the report's Table II, executed "
                                   "counts per frame beside the report's estimate (Section "
                                   "V.4.2), the static worst-case path and the worst frame "
                                   "observed in simulation.")
    p.add_argument("--engine", choices=("verilator", "amaranth", "golden"), default="verilator",
                   help="engine for the observed frames (default verilator)")
    p.add_argument("--seconds", type=float, default=2.0, help="seconds of each observed segment")
    p.add_argument("--json", help="also write the figures as JSON to this file")
    p.set_defaults(func=cmd_timing)


def cmd_timing(args: argparse.Namespace) -> int:
    from collections import Counter
    from alpha69.firmware.interface import build
    from alpha69.firmware.timing import frame_counts, report
    from alpha69.isa.golden import IOSchedule
    from alpha69.sim.engines import get_engine
    prog, _ = build()
    observed = {"engine": args.engine, "segments": {}}
    counts_all: list[Counter] = []
    busy_all = []
    for fc, man, _ in runmod.DEFAULT_SEGMENTS:
        rec = runmod.fly_segment(fc, man, args.seconds, "none", None, 1, None)
        seg = runmod.Segment(fc, man, rec, prog.input_words(rec))
        runmod.run_segment(prog, seg, get_engine(args.engine))
        busy = [b for b in seg.busy if b is not None]
        observed["segments"][seg.label] = {"frames": len(seg.busy), "worst_clocks": max(busy),
                                           "mean_clocks": float(np.mean(busy)),
                                           "missed_idle": len(seg.busy) - len(busy)}
        busy_all += busy
        # executed instruction classes per frame: the golden model's trace of the same frames
        g = get_engine("golden").run(prog.image.rom, prog.initial_scratchpad(seg.words),
                                     frames=min(len(rec), 10),
                                     io=IOSchedule(prog.schedule(seg.words, runmod.FRAME_CLOCKS)))
        counts_all += frame_counts(g.trace, prog.idle)
    observed["worst_clocks"] = max(busy_all)
    observed["mean_clocks"] = float(np.mean(busy_all))
    observed["frames_per_second"] = 2e6 / max(busy_all)
    per = {k: max(c[k] for c in counts_all) for k in ("add", "multiply", "divide", "shift",
                                                       "jump")}
    observed["max_executed_per_frame"] = per
    rep = report(prog.image, prog.idle, observed)
    _print_timing(rep)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(args.json, json.dumps(rep, indent=2))
        print(f"wrote {args.json}")
    return 0


def _print_timing(rep: dict) -> None:
    from rich.console import Console
    from rich.table import Table
    con = Console(width=None if sys.stdout.isatty() else 110)
    t = Table(title="Instruction times at 2 MHz (isa/tables.py) beside Table II")
    for c in ("order", "class", "clocks", "us", "ROM operand", "report"):
        t.add_column(c, justify="right")
    rep_us = {"add": "16 us (Table II)", "multiply": "144 us (Table II)",
              "divide": "288 us (Section 4.2)"}
    for i in rep["instructions"]:
        t.add_row(i["order"], i["class"], str(i["clocks"]), f"{i['us']:g}",
                  f"{i['clocks_rom_operand']} clocks" if i["clocks_rom_operand"] else "-",
                  rep_us.get(i["class"], "-"))
    con.print(t)
    wc, est, obs = rep["static_worst_case"], rep["report_estimate"], rep.get("observed", {})
    t = Table(title="One frame of the alpha program")
    for c in ("", "adds (LOAD/STORE/ADD/SUB)", "multiplies", "divides", "clocks", "us",
              "frames/s"):
        t.add_column(c, justify="right")
    t.add_row("report estimate (4.2)", *[str(est["counts"][k]) for k in ("add", "multiply",
                                                                         "divide")],
              f"{est['us'] * 2:.0f}", f"{est['us']:.0f}", f"{est['frames_per_second']:.0f}")
    t.add_row("static worst-case path", *[str(wc["counts"].get(k, 0)) for k in
                                          ("add", "multiply", "divide")],
              str(wc["clocks"]), f"{wc['us']:.0f}", f"{wc['frames_per_second']:.0f}")
    if obs:
        m = obs["max_executed_per_frame"]
        t.add_row(f"observed ({obs['engine']}), worst frame",
                  *[str(m[k]) for k in ("add", "multiply", "divide")],
                  str(obs["worst_clocks"]), f"{obs['worst_clocks'] / 2:.0f}",
                  f"{obs['frames_per_second']:.0f}")
    con.print(t)
    fits = "inside" if wc["fits_frame"] else "OUTSIDE"
    con.print(f"static worst case {wc['clocks']} clocks: {fits} the 40,000-clock frame, margin "
              f"{wc['margin_clocks']} clocks ({100 * wc['margin_clocks'] / 40000:.0f}%), "
              f"{wc['frames_per_second']:.0f} frames/s against the report's estimate of "
              f"{est['frames_per_second']:.0f}/s ({est['us']:.0f} us a frame).")


def cmd_accuracy(args: argparse.Namespace) -> int:
    from .accuracy import run
    run(args.engine, args.output, args.seconds)
    print(f"wrote {args.output}")
    return 0
