"""CLI subcommands of the alpha program: `run` (the main job), `fit`, `timing`, `accuracy`."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from alpha69 import argtypes
from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder, check_writable
from alpha69.progress import progress

from . import run as runmod


def register(sub) -> None:
    p = sub.add_parser("run", help="the main job: the alpha program flying the Appendix aircraft",
                       description="Fly the aircraft, feed every 20 ms frame's sensor words to the "
                                   "simulated whole-number computer running firmware/alpha.s, and "
                                   "compare its alpha with true alpha and with the float twin.")
    p.add_argument("--engine", choices=argtypes.ENGINES, default="verilator",
                   help=argtypes.ENGINE_HELP + " (default: verilator)")
    p.add_argument("--machine", choices=("wnc", "dda"), default="wnc",
                   help="wnc: firmware/alpha.s on the whole-number computer; dda: the alpha "
                        "patch on the DDA (sim/run_dda_commands.py) (default: wnc)")
    from .run_dda_commands import add_options as _dda_options
    _dda_options(p)
    p.add_argument("--fc", type=argtypes.flight_condition,
                   help="one flight condition (1, 3, 7, 8, 10, 11)")
    p.add_argument("--maneuver", choices=argtypes.MANEUVER_NAMES, metavar="NAME",
                   help="with --fc: the maneuver, one of %(choices)s (default: steady)")
    p.add_argument("--seconds", type=argtypes.seconds,
                   help="seconds per segment, at most 3600 (default: per segment)")
    p.add_argument("--turbulence", default="none", choices=argtypes.TURBULENCE_NAMES,
                   metavar="LEVEL", help="turbulence: %(choices)s (default: none)")
    p.add_argument("--sensor-errors", help="sensor configuration TOML (default: perfect sensors)")
    p.add_argument("--input", help="a sensor-trace CSV to fly instead of the built-in flights "
                                   "(not with --fc, --maneuver, --seconds, --turbulence, "
                                   "--sensor-errors: the trace is the flight)")
    p.add_argument("--aircraft", help="an aircraft TOML: refit C_z and rebuild the firmware")
    _fit_options(p)
    p.add_argument("--json", metavar="FILE.json",
                   help="also write the summary (per flight: rms, peak, target, verdict, clocks, "
                        "lag, saturation events) as JSON (docs/firmware.md, 'run --json')")
    p.add_argument("--seed", type=argtypes.seed, default=1,
                   help="seed of pilot, turbulence and sensor noise, 0 or more (default: 1)")
    p.add_argument("--vcd", metavar="FILE.vcd",
                   help="waveform of a frame window (RTL engines; 500 ns a clock), see "
                        "--vcd-frames")
    p.add_argument("--vcd-frames", default="0:1", help="frame window for --vcd, e.g. 10:12")
    p.add_argument("-o", "--output", default=None, metavar="DIR",
                   help="output folder for frames.csv and alpha.png (default: build/run for "
                        "the full run, build/run/fc<N>-<maneuver> for --fc, "
                        "build/run/<trace name> for --input)")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("fit", help="fit C_z(alpha, Mach) and thrust for the firmware",
                       description="Fit the alpha program's C_z and thrust polynomials to an "
                                   "aircraft file and write the assembler include.")
    p.add_argument("aircraft", nargs="?", help="aircraft TOML (default: the Appendix aircraft)")
    _fit_options(p)
    p.add_argument("-o", "--output", default=None,
                   help="include file to write (default: firmware/generated/appendix.inc for "
                        "the Appendix aircraft, build/fit/<name>.inc for an aircraft file)")
    p.set_defaults(func=cmd_fit)
    register_timing(sub)

    # a description is %-formatted only for %(prog)s: a literal percent sign is "%%" here; the
    # help text of an argument is formatted the same way
    p = sub.add_parser("accuracy", help="measure the alpha program against the report's targets",
                       description="Fly every flight condition (perfect sensors, still air; "
                                   "turbulence; 1 percent sensor errors) on the simulated machine "
                                   "and write docs/accuracy.md.")
    p.add_argument("--engine", choices=argtypes.ENGINES, default="verilator",
                   help=argtypes.ENGINE_HELP + " (default: verilator)")
    p.add_argument("--seconds", type=argtypes.seconds,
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


def _fit_options(p) -> None:
    p.add_argument("--alpha-range", metavar="LO:HI",
                   help="alpha range of the C_z fit in degrees, e.g. -6:18 (default: the "
                        "attached-flow range detected in the aircraft's C_z)")
    p.add_argument("--mach-range", metavar="LO:HI",
                   help="Mach range of the C_z fit, e.g. 0.2:0.95 (default: the flight "
                        "conditions' +-10 %%, or the C_z table's Mach range)")
    p.add_argument("--weighting", choices=("envelope", "uniform"), default="envelope",
                   help="fit points: where the flight conditions fly (-5..+8 g, Mach +-10 %%), "
                        "or a uniform alpha-Mach grid (default: envelope)")


def fit_options(args) -> dict:
    """The fit's keyword arguments from the options (ranges checked, degrees to radians)."""
    from alpha69.firmware.fit import parse_range
    out = {"weighting": args.weighting}
    if args.alpha_range:
        lo, hi = parse_range(args.alpha_range, "--alpha-range")
        out["alpha_range"] = (np.radians(lo), np.radians(hi))
    if args.mach_range:
        out["mach_range"] = parse_range(args.mach_range, "--mach-range")
    return out


# --- run ---------------------------------------------------------------------------------------

def _check_run_options(args) -> None:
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
    if args.vcd and args.engine == "golden":
        raise UserError("--vcd needs an RTL engine (--engine amaranth or verilator)")


def _default_output(args) -> str:
    """One folder per kind of run, so a one-flight run never replaces the full run's files."""
    if args.input:
        return f"build/run/{Path(args.input).stem}"
    if args.fc is not None:
        return f"build/run/fc{args.fc}-{args.maneuver or 'steady'}"
    return "build/run"


def _segments(args, bar=None):
    if args.input:
        from alpha69.sim.world.trace import read_trace
        bar.describe(f"reading {args.input}")
        rec = runmod.frame_samples(read_trace(args.input, progress=bar))
        return [(None, Path(args.input).name, rec)]
    if args.fc is not None:
        specs = [(args.fc, args.maneuver or "steady",
                  args.seconds if args.seconds is not None else 8.0)]
    else:
        specs = [(fc, m, args.seconds if args.seconds is not None else s)
                 for fc, m, s in runmod.DEFAULT_SEGMENTS]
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


def _console():
    """The summary's console: the terminal's width on a terminal; elsewhere wide enough that
    no number is wrapped across lines (a log, a pipe)."""
    from rich.console import Console
    return Console(width=None if sys.stdout.isatty() else 160)


def cmd_run(args: argparse.Namespace) -> int:
    from alpha69.firmware.interface import build
    from alpha69.sim.world.aircraft import load_aircraft
    console = _console()
    if args.machine == "dda":
        from .run_dda_commands import cmd_run_dda
        return cmd_run_dda(args, console, _fly_raw)
    if args.reload_every or args.check_points or args.vcd_cycles != "1:3":
        raise UserError("--reload-every, --check-points and --vcd-cycles are for --machine dda")
    _check_run_options(args)
    window = _vcd_window(args.vcd_frames) if args.vcd else None
    folder = check_folder(args.output or _default_output(args))    # all outputs before the work
    outputs = OutputSet()
    csv_out = outputs.add(folder / "frames.csv", folder=folder)
    png_out = outputs.add(folder / "alpha.png", ".png", folder=folder)
    vcd_out = outputs.add(args.vcd, ".vcd") if args.vcd else None
    json_out = outputs.add(args.json, ".json") if args.json else None
    opts = fit_options(args)
    if (args.alpha_range or args.mach_range or args.weighting != "envelope") and \
            not args.aircraft:
        raise UserError("--alpha-range, --mach-range and --weighting refit an aircraft: give "
                        "--aircraft (or run alpha69 fit for the Appendix aircraft)")
    aircraft = load_aircraft(args.aircraft) if args.aircraft else None
    if aircraft is not None and not args.input:
        aircraft.require_flight()            # the built-in flights fly it: 6-DOF data needed
    if args.sensor_errors:
        runmod.sensor_config(args.sensor_errors)      # a bad file fails now, not after a build
    prog, report = build(args.aircraft, **(opts if args.aircraft else {}))
    console.print(f"alpha program: {prog.image.usage()}")
    if report:
        console.print(f"C_z fit for {args.aircraft}: alpha error rms "
                      f"{report['alpha_error_deg_rms']:.3f} deg, max "
                      f"{report['alpha_error_deg_max']:.3f} deg")
    engine = _engine(args.engine)
    if args.inject is not None:                      # a scratchpad bit flip (issue 9)
        from .run_dda_commands import wnc_fault_engine
        engine = wnc_fault_engine(args.inject, prog, args.engine)
    segs = []
    with progress("alpha69 run") as bar:
        if args.engine == "verilator":             # the first build takes a while: say so
            from alpha69.sim.engines.wnc_verilator import build as verilator_build
            _build_engine(lambda: verilator_build(trace=bool(args.vcd), progress=bar.line))
        if args.engine == "gates":                 # synthesis and build (each cached)
            from alpha69.sim.engines.gates import gates_library
            _build_engine(lambda: gates_library("wnc", trace=bool(args.vcd), progress=bar.line))
        specs = _segments(args, bar)
        bar.set(0)
        bar.total(len(specs) * 2)
        for spec in specs:
            if len(spec) == 3 and isinstance(spec[2], runmod.FlightRecord):
                fc, name, rec = spec
            else:
                fc, name, secs = spec
                bar.describe(f"flying FC-{fc} {name}")
                rec = _fly(fc, name, secs, args, aircraft)
            bar.advance()
            seg = runmod.Segment(fc, name, rec, prog.input_words(rec))
            label = f"{args.engine}: {seg.label}, {len(rec)} frames"
            bar.describe(label)
            if vcd_out is not None and not segs and window[0] >= len(rec) * runmod.FRAME_CLOCKS:
                raise UserError(f"--vcd-frames {args.vcd_frames}: {seg.label} has only "
                                f"{len(rec)} frames (0:{len(rec)})")
            vcd = str(vcd_out.stage()) if (vcd_out is not None and not segs) else None
            runmod.run_segment(prog, seg, engine, vcd=vcd, vcd_window=window,
                               progress=lambda k, label=label: bar.describe(f"{label}: {k}"))
            bar.advance()
            segs.append(seg)
        bar.describe("writing frames.csv and alpha.png")
        with outputs:                               # the run's files together, or none
            _write_csv(segs, csv_out.stage())
            _plot(segs, png_out)
            if json_out is not None:
                summary = runmod.summary_json(segs, args.engine, prog.image.usage())
                json_out.stage().write_text(json.dumps(_finite(summary), indent=2) + "\n")
    console.print(summary_table(segs, args.engine))
    console.print(f"wrote {folder / 'frames.csv'} and {folder / 'alpha.png'}"
                  + (f", {args.json}" if args.json else ""))
    if args.vcd:
        frames = (f"frames {args.vcd_frames}" if args.engine == "verilator" else
                  "every frame (the Amaranth engine writes the whole run)")
        console.print(f"wrote {args.vcd} ({frames} of {segs[0].label}, 500 ns a clock; phase "
                      "names in the signal phase_name)")
    return 0


def _build_engine(make) -> None:
    try:
        make()
    except RuntimeError as exc:                      # Verilator missing or failing
        raise UserError(str(exc)) from None


def _fly(fc, name, secs, args, aircraft):
    try:
        return runmod.fly_segment(fc, name, secs, args.turbulence, args.sensor_errors,
                                  args.seed, aircraft)
    except RuntimeError as exc:    # the flight left the envelope, the trim failed: the inputs
        raise UserError(f"FC-{fc} {name}: {exc}") from None


def _fly_raw(fc, name, secs, args, aircraft):
    from .run_dda import fly_raw
    try:
        return fly_raw(fc, name, secs, args.turbulence, args.sensor_errors, args.seed, aircraft)
    except RuntimeError as exc:
        raise UserError(f"FC-{fc} {name}: {exc}") from None


def _finite(obj):
    """JSON has no NaN: a figure that does not exist is null."""
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def summary_table(segs, engine):
    from rich.table import Table
    t = Table(title=f"alpha69 run: alpha on the whole-number computer ({engine})")
    t.add_column("flight", no_wrap=True)
    for col in ("frames", "error vs true\nrms / peak", "target\n(IV.4)", "vs float twin\nrms / peak",
                "clocks/frame\nworst / mean", "frame\nmargin", "limited\nframes"):
        t.add_column(col, justify="right", no_wrap=True)       # a number never splits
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
        sat = e["saturation"]
        flags = [f"{n} {what}" for what, n in (("beyond fit", sat.get("alpha_beyond_fit", 0)),
                                               ("alpha FS", sat.get("alpha_at_full_scale", 0)),
                                               ("alpha_i FS", sat.get("alpha_i_at_full_scale", 0)),
                                               ("W clamp", sat.get("weight_at_clamp", 0))) if n]
        t.add_row(seg.label, str(e["frames"]), f"{vt[0]:.3f} / {vt[1]:.3f}", verdict,
                  f"{e['vs_float'][0]:.4f} / {e['vs_float'][1]:.4f}",
                  f"{worst} / {e['busy_mean']:.0f}" if worst else "-", margin,
                  ", ".join(flags) or "-")
    t.caption = (f"errors in degrees, after the first {runmod.SETTLE_S} s of each flight; worst "
                 f"frame {worst_all} of {runmod.FRAME_CLOCKS} clocks ({worst_all / 2000:.2f} ms "
                 f"of 20 ms): {runmod.FRAME_CLOCKS / max(worst_all, 1) * 50:.0f} frames/s "
                 "possible")
    return t


def _write_csv(segs, path: Path):
    cols = ["segment", "frame", "t_s", "alpha_true_deg", "alpha_deg", "alpha_float_deg",
            "alpha_i_deg", "weight_lb", "az_g", "busy_clocks"]
    with open(path, "w", newline="") as f:           # a staged file of the run's OutputSet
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
        target = runmod.target_deg(float(np.min(r["vt"])))     # this flight's, IV.4
        ax.axhline(target, color="grey", ls=":", lw=0.7, label=f"target +-{target} deg (IV.4)")
        ax.axhline(-target, color="grey", ls=":", lw=0.7)
        axes[2][j].plot(t, r["az"] / 32.174, "C2", lw=0.8)
        axes[3][j].plot(t, o["WT"], "C4", lw=0.8, label="estimate")
        if "mass" in r:
            axes[3][j].plot(t, r["mass"] * 32.174, "k:", lw=0.8, label="true")
        axes[3][j].set_xlabel("t (s)")
    for i, lab in enumerate(("alpha (deg)", "alpha error (deg)", "Az (g)", "weight (lb)")):
        axes[i][0].set_ylabel(lab)
    axes[0][0].legend(fontsize=7)
    for ax in axes[1]:                 # each flight's own target (+-0.5 deg at FC-10)
        ax.legend(fontsize=6)
    axes[3][0].legend(fontsize=7)
    fig.tight_layout()
    from alpha69.sim.world.reproduce import save_figure
    save_figure(fig, path, dpi=90)
    plt.close(fig)


# --- fit ---------------------------------------------------------------------------------------

def cmd_fit(args: argparse.Namespace) -> int:
    from alpha69 import firmware
    from alpha69.firmware.fit import fit, write_include
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.aircraft import load_aircraft
    ac = load_aircraft(args.aircraft)
    f = fit(AeroModel(ac), **fit_options(args))
    if args.output:
        out = Path(args.output)
    elif args.aircraft:             # never over the packaged include: a folder of its own
        out = Path("build/fit") / f"{Path(args.aircraft).stem}.inc"
    else:
        out = firmware.ROOT / "generated" / "appendix.inc"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_include(f, out, args.aircraft or "(Appendix aircraft)")
    r = f.report
    print(f"{out}: C_z(alpha, Mach) fit over Mach {f.mach_range[0]:.3f}..{f.mach_range[1]:.3f}: "
          f"alpha error rms {r['alpha_error_deg_rms']:.3f} deg, max "
          f"{r['alpha_error_deg_max']:.3f} deg")
    for fc, (mx, rms) in sorted(r["per_fc"].items()):
        print(f"  near FC-{fc}: rms {rms:.3f} deg, max {mx:.3f} deg")
    print(f"  thrust polynomial: max Z-thrust error {r['zt_error_lb_max']:.0f} lb over the "
          "flight conditions (throttle only, V.1.3)")
    sc = f.scales
    print(f"  scales: weight/{sc.wt_fs:g} lb, C_z/{sc.cz_fs:g}, numerator shift {sc.q_shift}, "
          f"flap/{np.degrees(sc.df_fs):.1f} deg; alpha fitted over "
          f"{np.degrees(f.alpha_range[0]):.1f}..{np.degrees(f.alpha_range[1]):.1f} deg")
    return 0


# --- timing ------------------------------------------------------------------------------------

def register_timing(sub) -> None:
    p = sub.add_parser("timing", help="the alpha program's cost against the 20 ms frame",
                       description="Instruction times beside the report's Table II, executed "
                                   "counts per frame beside the report's estimate (Section "
                                   "V.4.2), the static worst-case path and the worst frame "
                                   "observed in simulation.")
    p.add_argument("--engine", choices=argtypes.ENGINES, default="verilator",
                   help="engine for the observed frames: " + argtypes.ENGINE_HELP
                        + " (default: verilator)")
    p.add_argument("--seconds", type=argtypes.seconds, default=2.0,
                   help="seconds of each observed segment (default: 2)")
    p.add_argument("--machine", choices=("wnc", "dda"), default="wnc",
                   help="dda: cycle time, units used and the alpha slew measured on the DDA "
                        "(default: wnc)")
    p.add_argument("--json", metavar="FILE.json",
                   help="also write every figure as JSON: instructions (order, class, clocks, "
                        "us), report_estimate, static_worst_case (counts, clocks, us, "
                        "frames_per_second, fits_frame, margin_clocks), observed (per segment "
                        "worst/mean clocks, max_executed_per_frame), requirement (pass/fail)")
    p.set_defaults(func=cmd_timing)


def cmd_timing(args: argparse.Namespace) -> int:
    from collections import Counter
    from alpha69.firmware.interface import build
    from alpha69.firmware.timing import frame_counts, report
    from alpha69.isa.golden import IOSchedule
    from alpha69.sim.engines import get_engine
    if args.machine == "dda":
        from .run_dda_commands import cmd_timing_dda
        return cmd_timing_dda(args)
    out = check_writable(args.json) if args.json else None      # before the work
    prog, _ = build()
    observed = {"engine": args.engine, "segments": {}}
    counts_all: list[Counter] = []
    busy_all = []
    with progress("timing", total=len(runmod.DEFAULT_SEGMENTS)) as bar:
        for fc, man, _ in runmod.DEFAULT_SEGMENTS:
            bar.describe(f"timing: FC-{fc} {man}")
            bar.advance()
            rec = runmod.fly_segment(fc, man, args.seconds, "none", None, 1, None)
            seg = runmod.Segment(fc, man, rec, prog.input_words(rec))
            runmod.run_segment(prog, seg, get_engine(args.engine))
            busy = [b for b in seg.busy if b is not None]
            observed["segments"][seg.label] = {
                "frames": len(seg.busy), "worst_clocks": max(busy),
                "mean_clocks": float(np.mean(busy)), "missed_idle": len(seg.busy) - len(busy)}
            busy_all += busy
            # executed instruction classes per frame: the golden model's trace of the same frames
            io = IOSchedule(prog.schedule(seg.words, runmod.FRAME_CLOCKS))
            g = get_engine("golden").run(prog.image.rom, prog.initial_scratchpad(seg.words),
                                         frames=min(len(rec), 10), io=io)
            counts_all += frame_counts(g.trace, prog.idle)
    observed["worst_clocks"] = max(busy_all)
    observed["mean_clocks"] = float(np.mean(busy_all))
    observed["frames_per_second"] = 2e6 / max(busy_all)
    per = {k: max(c[k] for c in counts_all) for k in ("add", "multiply", "divide", "shift",
                                                       "jump")}
    observed["max_executed_per_frame"] = per
    rep = report(prog.image, prog.idle, observed)
    rep["requirement"] = requirement(rep)
    _print_timing(rep)
    if out is not None:
        out.write_text(json.dumps(rep, indent=2))
        print(f"wrote {args.json}")
    return 0


REQUIRED_FPS = 50            # the report's frame: 20 ms, 50 computations a second (V.4)


def requirement(rep: dict) -> dict:
    """The report's requirement as a verdict: every frame's work inside 20 ms (40,000 clocks),
    i.e. at least 50 frames/s, on the static worst-case path and in every observed frame."""
    wc, obs = rep["static_worst_case"], rep.get("observed", {})
    worst = max([wc["clocks"]] + ([obs["worst_clocks"]] if obs else []))
    fps = runmod.CLOCK_HZ / worst if worst else float("inf")
    return {"frames_per_second_required": REQUIRED_FPS, "frame_ms": 1000 / REQUIRED_FPS,
            "worst_clocks": worst, "frames_per_second": fps, "pass": fps >= REQUIRED_FPS}


def _print_timing(rep: dict) -> None:
    from rich.table import Table
    con = _console()
    t = Table(title="Instruction times at 2 MHz (isa/tables.py) beside Table II")
    for c in ("order", "class", "clocks", "us", "ROM operand", "report"):
        t.add_column(c, justify="right", no_wrap=True)
    rep_us = {"add": "16 us (Table II)", "multiply": "144 us (Table II)",
              "divide": "288 us (Section 4.2)"}
    for i in rep["instructions"]:
        t.add_row(i["order"], i["class"], str(i["clocks"]), f"{i['us']:g}",
                  f"{i['clocks_rom_operand']} clocks" if i["clocks_rom_operand"] else "-",
                  rep_us.get(i["class"], "-"))
    con.print(t)
    wc, est, obs = rep["static_worst_case"], rep["report_estimate"], rep.get("observed", {})
    t = Table(title="One frame of the alpha program (instructions by class)")
    classes = ("add", "multiply", "divide", "shift", "jump")
    for c in ("", "adds (LOAD/STORE/ADD/SUB)", "multiplies", "divides", "shifts", "jumps",
              "clocks", "us", "frames/s"):
        t.add_column(c, justify="right", no_wrap=True)
    count = lambda counts, k: str(counts[k]) if k in counts else "-"
    t.add_row("report estimate (4.2)", *[count(est["counts"], k) for k in classes],
              f"{est['us'] * 2:.0f}", f"{est['us']:.0f}", f"{est['frames_per_second']:.0f}")
    t.add_row("static worst-case path", *[str(wc["counts"].get(k, 0)) for k in classes],
              str(wc["clocks"]), f"{wc['us']:.0f}", f"{wc['frames_per_second']:.0f}")
    if obs:
        m = obs["max_executed_per_frame"]
        t.add_row(f"observed ({obs['engine']}), most per frame",
                  *[str(m.get(k, 0)) for k in classes],
                  str(obs["worst_clocks"]), f"{obs['worst_clocks'] / 2:.0f}",
                  f"{obs['frames_per_second']:.0f}")
    t.caption = (f"static row: every one of the worst path's {wc['instructions']} instructions "
                 "counted in its class; observed row: the most of each class in any frame and the "
                 "worst frame's clocks")
    con.print(t)
    fits = "inside" if wc["fits_frame"] else "OUTSIDE"
    con.print(f"static worst case {wc['clocks']} clocks: {fits} the 40,000-clock frame, margin "
              f"{wc['margin_clocks']} clocks ({100 * wc['margin_clocks'] / 40000:.0f}%), "
              f"{wc['frames_per_second']:.0f} frames/s against the report's estimate of "
              f"{est['frames_per_second']:.0f}/s ({est['us']:.0f} us a frame).")
    req = rep.get("requirement")
    if req:
        con.print(f"requirement (report V.4: one computation every 20 ms, >= 50 frames/s): "
                  f"{'PASS' if req['pass'] else 'FAIL'}, worst {req['worst_clocks']} clocks = "
                  f"{req['worst_clocks'] / 2000:.2f} ms, {req['frames_per_second']:.0f} frames/s")


def cmd_accuracy(args: argparse.Namespace) -> int:
    from .accuracy import run
    if args.seconds is not None and args.seconds < 1.0:
        # the first 0.5 s of every flight is excluded from the statistics (run.SETTLE_S)
        raise UserError(f"--seconds {args.seconds:g}: a flight must last at least 1 s (its "
                        f"first {runmod.SETTLE_S} s are not counted)")
    out = check_writable(args.output)             # before the minute of work
    run(args.engine, out, args.seconds, scheduler=args.scheduler, sweep_file=args.sweep_file)
    print(f"wrote {args.output}")
    return 0
