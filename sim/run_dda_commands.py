"""`alpha69 run --machine dda` and `alpha69 timing --machine dda`: the alpha patch
(firmware/alpha_dda.py) on the simulated DDA of report Section V.3, flying the same flights as
the whole-number program (sim.run), or a sensor trace (``--input``), with the same summary, CSV
and plot."""

from __future__ import annotations

import json
import math

import numpy as np

from alpha69.errors import UserError
from alpha69.files import OutputSet, check_folder, check_writable
from alpha69.progress import progress

from . import run as runmod
from . import run_dda

__all__ = ["add_options", "cmd_run_dda", "cmd_timing_dda", "parse_inject", "slew_test",
           "predicted_slew_dps", "units_used"]


def add_options(p) -> None:
    p.add_argument("--reload-every", type=float, metavar="SECONDS",
                   help="DDA: the periodic reset-and-slew correction (3.3): a reload cycle "
                        "every SECONDS (default: none)")
    p.add_argument("--vcd-cycles", default="1:3", metavar="FIRST:LAST",
                   help="DDA: the cycle window for --vcd (default 1:3, the first two computing "
                        "cycles; a cycle is 960 clocks, about 4 MB of VCD: every shift-register "
                        "bit is traced)")
    p.add_argument("--check-points", action="store_true",
                   help="DDA: the check-point correction (3.3, D18): a unit's Y is set to its "
                        "initial value whenever its input passes its reset value")
    p.add_argument("--inject", metavar="KIND:WHERE:WHEN[:BIT]",
                   help="a fault. DDA (any engine): inc:UNIT:CYCLE (a wrong increment out of "
                        "UNIT at the end of its word), y:UNIT:CYCLE:BIT or r:UNIT:CYCLE:BIT (the "
                        "Y/R bit written back at clock 960 CYCLE + 20 slot + BIT flipped), UNIT "
                        "a unit name of alpha.dda; WNC (golden engine): word:NAME:FRAME:BIT (a "
                        "bit of scratchpad word NAME of alpha.s at the start of FRAME) or "
                        "reg:A|MQ|X:CLOCK:BIT (a register bit at the first instruction "
                        "boundary at or after CLOCK)")


def wnc_fault_engine(text, prog, engine_name):
    """The WNC golden model with the ``--inject word:NAME:FRAME:BIT`` or
    ``reg:A|MQ:CLOCK:BIT`` fault."""
    from .fault_inject import WNC_REGISTERS, _FaultyWNC
    parts = text.split(":")
    if len(parts) != 4 or parts[0] not in ("word", "reg"):
        raise UserError(f"--inject {text!r}: on the WNC expected word:NAME:FRAME:BIT or "
                        "reg:A|MQ:CLOCK:BIT")
    if engine_name != "golden":
        raise UserError("--inject on the WNC needs --engine golden")
    if parts[0] == "reg":
        reg = parts[1].upper()
        if reg not in WNC_REGISTERS:
            raise UserError(f"--inject {text!r}: register {parts[1]!r} is not one of "
                            f"{', '.join(WNC_REGISTERS)} (the index register is scratchpad "
                            "word INDEX: word:INDEX:FRAME:BIT)")
        clock, bit = _when_and_bit(text, parts, "CLOCK", 0)
        return _FaultyWNC(None, bit, None, WNC_REGISTERS[reg], clock)
    sym = prog.image.symbols
    name = parts[1]
    if name in prog.inputs:
        addr = prog.inputs[name][0]
    elif name in sym and sym[name].kind != "rom":
        addr = int(sym[name].value)
    else:
        raise UserError(f"--inject: alpha.s has no scratchpad word {name!r}")
    frame, bit = _when_and_bit(text, parts, "FRAME", 1)
    return _FaultyWNC(int(addr), bit, frame)


def _when_and_bit(text, parts, when: str, first: int) -> tuple[int, int]:
    """The WNC fault's time (a FRAME or a CLOCK, at least ``first``) and BIT 0..15."""
    try:
        t, bit = int(parts[2]), int(parts[3])
    except ValueError:
        raise UserError(f"--inject {text!r}: {when} and BIT are integers") from None
    if not (0 <= bit < 16 and t >= first):
        raise UserError(f"--inject {text!r}: BIT 0..15, {when} >= {first}")
    return t, bit


def parse_inject(text):
    """``kind, unit, cycle, bit`` from ``--inject``."""
    parts = text.split(":")
    if not parts or parts[0] not in ("inc", "y", "r") or len(parts) not in (3, 4):
        raise UserError(f"--inject {text!r}: expected inc:UNIT:CYCLE, y:UNIT:CYCLE:BIT or "
                        "r:UNIT:CYCLE:BIT")
    try:
        cycle = int(parts[2])
        bit = int(parts[3]) if len(parts) == 4 else 0
    except ValueError:
        raise UserError(f"--inject {text!r}: CYCLE and BIT are integers") from None
    if parts[0] != "inc" and len(parts) != 4 or not 0 <= bit < 20 or cycle < 1:
        raise UserError(f"--inject {text!r}: a Y/R fault needs a BIT 0..19; CYCLE >= 1")
    return parts[0], parts[1], cycle, bit


def _engine(name):
    from alpha69.sim.engines import get_engine
    return get_engine(name, machine="dda")


def units_used(cp) -> tuple[int, int]:
    kinds = [u.kind for u in cp.units]
    return kinds.count("integrator"), kinds.count("servo")


def cmd_run_dda(args, console, fly_raw_fn) -> int:
    from alpha69.firmware.alpha_dda import default_fit
    from alpha69.sim.world.aircraft import load_aircraft
    from .run_commands import _check_run_options, _default_output, _write_csv
    _check_run_options(args)
    window = _vcd_cycles(args.vcd_cycles) if args.vcd else None
    if args.vcd and args.engine != "verilator":
        raise UserError("--machine dda --vcd needs --engine verilator (it traces a window of "
                        "cycles; the Amaranth simulator would trace the whole flight)")
    if args.engine not in ("golden", "verilator", "amaranth", "gates"):
        raise UserError(f"--machine dda runs on the golden, verilator, amaranth or gates "
                        f"engine, not {args.engine}")
    if args.reload_every is not None and not 0.001 <= args.reload_every <= 3600:
        raise UserError(f"--reload-every {args.reload_every:g}: give 0.001 to 3600 seconds")
    inject = parse_inject(args.inject) if args.inject is not None else None
    folder = check_folder(args.output or _default_output(args).replace("build/run",
                                                                       "build/run-dda", 1))
    outputs = OutputSet()
    csv_out = outputs.add(folder / "frames.csv", folder=folder)
    png_out = outputs.add(folder / "alpha.png", ".png", folder=folder)
    json_out = outputs.add(args.json, ".json") if args.json else None
    vcd_out = outputs.add(args.vcd, ".vcd") if args.vcd else None
    aircraft = load_aircraft(args.aircraft) if args.aircraft else None
    if args.aircraft:
        from alpha69.firmware.fit import fit
        from alpha69.sim.world.aero import AeroModel
        from .run_commands import fit_options
        f = fit(AeroModel(aircraft), **fit_options(args))
    else:
        f = default_fit()
    segs = []
    with progress("alpha69 run --machine dda") as bar:
        flights = _flights(args, bar, fly_raw_fn, aircraft)
        bar.set(0)
        bar.total(len(flights) * 2)
        for fc, name, get_raw in flights:
            raw = get_raw()
            rec = runmod.frame_samples(raw)
            bar.advance()
            seg = runmod.Segment(fc, name, rec, {})
            bar.describe(f"DDA ({args.engine}): {seg.label}, {len(rec)} frames")
            vcd = None
            if vcd_out is not None and not segs:       # the first flight's window
                vcd = {"vcd": str(vcd_out.stage()), "vcd_window": window}
            run_dda.run_dda_segment(seg, raw, _engine(args.engine), f,
                                    reload_every_s=args.reload_every, check=args.check_points,
                                    faults=[inject] if inject else (), vcd=vcd)
            bar.advance()
            segs.append(seg)
        with outputs:
            _write_csv(segs, csv_out.stage())
            plot(segs, png_out)
            if json_out is not None:
                from .run_commands import _finite
                summary = runmod.summary_json(segs, f"dda-{args.engine}", _usage(segs))
                json_out.stage().write_text(json.dumps(_finite(summary), indent=2) + "\n")
    console.print(f"alpha patch: {_usage(segs)}")
    console.print(summary_table(segs, args.engine))
    console.print(f"wrote {folder / 'frames.csv'} and {folder / 'alpha.png'}"
                  + (f", {args.json}" if args.json else ""))
    if args.vcd:
        console.print(f"wrote {args.vcd} (cycles {args.vcd_cycles} of {segs[0].label}, "
                      "200 ns a clock; word_count / bit_count give the unit and bit)")
    return 0


def _vcd_cycles(text):
    """``FIRST:LAST`` cycles -> the clock window ``[960 FIRST, 960 LAST)``."""
    from alpha69.isa.dda.tables import CYCLE_CLOCKS
    try:
        a, b = (int(x) for x in text.split(":"))
    except ValueError:
        raise UserError(f"--vcd-cycles {text!r}: expected FIRST:LAST, e.g. 100:102") from None
    if not 0 <= a < b or b - a > 1000:
        raise UserError(f"--vcd-cycles {text!r}: need 0 <= FIRST < LAST, at most 1000 cycles "
                        "(about 4 MB of VCD a cycle)")
    return a * CYCLE_CLOCKS, b * CYCLE_CLOCKS


def _flights(args, bar, fly_raw_fn, aircraft):
    """``[(fc, name, raw)]``, raw a function giving the flight at its own sample rate (the
    A/D channels are interpolated per word time from it): the trace of ``--input`` as read,
    or the built-in flights (sim.run_commands._segments) flown through the sensors."""
    from .run_commands import _segments
    if args.input:
        from pathlib import Path
        from alpha69.sim.world.trace import read_trace
        bar.describe(f"reading {args.input}")          # read first, as the WNC run does
        raw = read_trace(args.input, progress=bar)
        return [(None, Path(args.input).name, lambda: raw)]

    def flown(fc, name, secs):
        bar.describe(f"flying FC-{fc} {name}")
        return fly_raw_fn(fc, name, secs, args, aircraft)
    return [(fc, name, lambda fc=fc, name=name, secs=secs: flown(fc, name, secs))
            for fc, name, secs in _segments(args, bar)]


def _usage(segs) -> str:
    if not segs:
        return ""
    return segs[0].dda["compiled"].usage()


def alpha_rate_dps(seg) -> np.ndarray:
    """|d alpha/dt| of the true alpha per frame (deg/s); NaN for a trace without it."""
    if "alpha" not in seg.record:
        return np.full(len(seg.record), np.nan)
    a = np.degrees(seg.record["alpha"])
    return np.abs(np.gradient(a, seg.record["t"]))


def summary_table(segs, engine):
    from rich.table import Table
    t = Table(title=f"alpha69 run: alpha on the DDA ({engine}), 192 us cycles")
    t.add_column("flight", no_wrap=True)
    for col in ("frames", "error vs true\nrms / peak", "target\n(IV.4)",
                "vs float model\nrms / peak", "max true\nalpha rate", "scales\nq_fs / dC_z"):
        t.add_column(col, justify="right", no_wrap=True)
    for seg in segs:
        e = runmod.segment_errors(seg)
        vt = e.get("vs_true", (float("nan"),) * 2)
        target = runmod.target_deg(float(np.min(seg.record["vt"])))
        # no true alpha (a trace without it): no verdict, as on the WNC (run_commands)
        verdict = ("-" if np.isnan(vt[1]) else
                   f"+-{target} " + ("met" if vt[1] <= target else "missed"))
        sc = seg.dda["patch"].scales
        rate = alpha_rate_dps(seg).max()
        t.add_row(seg.label, str(e["frames"]), f"{vt[0]:.3f} / {vt[1]:.3f}", verdict,
                  f"{e['vs_float'][0]:.3f} / {e['vs_float'][1]:.3f}",
                  "-" if np.isnan(rate) else f"{rate:.1f} deg/s", f"{sc.q_fs:g} / {sc.dc:.4f}")
    t.caption = (f"errors in degrees after the first {runmod.SETTLE_S} s; slew capability "
                 f"{predicted_slew_dps():.0f} deg/s (one 0.025 deg increment a cycle)")
    return t


def plot(segs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(segs)
    fig, axes = plt.subplots(3, n, figsize=(3.2 * n + 1, 7), squeeze=False, sharex="col")
    for j, seg in enumerate(segs):
        r, o = seg.record, seg.outputs
        t = r["t"]
        if "alpha" in r:                # a trace may have no true alpha
            axes[0][j].plot(t, np.degrees(r["alpha"]), "k", lw=1.2, label="true")
            axes[1][j].plot(t, np.degrees(o["ALPHA"] - r["alpha"]), "C0", lw=0.8,
                            label="DDA - true")
        axes[0][j].plot(t, np.degrees(o["ALPHA"]), "C0", lw=0.9, label="DDA (Method III)")
        axes[0][j].set_title(seg.label, fontsize=9)
        axes[1][j].plot(t, np.degrees(o["ALPHA"] - seg.float_outputs["ALPHA"]), "C3", lw=0.8,
                        label="DDA - float model")
        target = runmod.target_deg(float(np.min(r["vt"])))
        for s in (1, -1):
            axes[1][j].axhline(s * target, color="grey", ls=":", lw=0.7)
        axes[2][j].plot(t, alpha_rate_dps(seg), "C2", lw=0.8)
        axes[2][j].axhline(predicted_slew_dps(), color="C3", ls="--", lw=0.7)
        axes[2][j].set_xlabel("t (s)")
    for i, lab in enumerate(("alpha (deg)", "alpha error (deg)", "|true alpha rate| (deg/s)")):
        axes[i][0].set_ylabel(lab)
    axes[0][0].legend(fontsize=7)
    axes[1][0].legend(fontsize=6)
    fig.tight_layout()
    from alpha69.sim.world.reproduce import save_figure
    save_figure(fig, path, dpi=90)
    plt.close(fig)


# --- timing and slew ---------------------------------------------------------------------------

def predicted_slew_dps(increment_deg: float = 0.025) -> float:
    """One increment per cycle (3.4): increment / (48 units x 20 clocks / 5 MHz)."""
    from alpha69.isa.dda.tables import CYCLE_SECONDS
    return increment_deg / CYCLE_SECONDS


def slew_test(engine_name: str = "verilator", cycles: int = 1200) -> dict:
    """The alpha patch's output slew measured on an engine: from level flight at FC-3 the Az
    word steps to a 4 g pull-up's at once; alpha on D/A channel 0 ramps to the new value at the
    machine's slew rate. Returns the measured rate (deg/s) over the middle of the ramp."""
    from alpha69.asm.patch import assemble_patch
    from alpha69.firmware.alpha_dda import ALPHA_FS, ResetPoint, build_patch, default_fit
    from alpha69.isa.dda.tables import CYCLE_SECONDS
    f = default_fit()
    rp = ResetPoint(-1.0, 300.0, 0.6, 0.0)
    patch = build_patch(f, rp)
    cp = assemble_patch(patch.text, "alpha.dda")
    ch, name = patch.channels["az"]
    ad = [(0, c, patch.scales.word(sn, getattr(rp, run_dda._RESET[n])))
          for n, (c, sn) in patch.channels.items()]
    ad.append((960 * 50, ch, patch.scales.word(name, -6.0)))
    res = _engine(engine_name).run(cp.program, cycles=cycles, ad=ad, records=False)
    a = np.degrees(np.asarray([d[0] for d in res.da], dtype=float) * ALPHA_FS / (1 << 19))
    lo, hi = a[40], a[-1]
    # the ramp between 20 % and 80 % of the step
    k1 = int(np.argmax(a >= lo + 0.2 * (hi - lo)))
    k2 = int(np.argmax(a >= lo + 0.8 * (hi - lo)))
    rate = (a[k2] - a[k1]) / ((k2 - k1) * CYCLE_SECONDS)
    i, s = units_used(cp)
    return {"engine": engine_name, "from_deg": float(lo), "to_deg": float(hi),
            "ramp_cycles": k2 - k1, "measured_dps": float(rate),
            "predicted_dps": predicted_slew_dps(), "report_dps": 130.0,
            "ratio": float(rate / predicted_slew_dps()), "integrators": i, "servos": s}


def cmd_timing_dda(args) -> int:
    from alpha69.isa.dda.tables import (CLOCK_HZ, CYCLE_CLOCKS, CYCLE_SECONDS, INTEGRATORS,
                                        SERVOS, UNITS, WORD_BITS)
    out = check_writable(args.json) if args.json else None
    engine = args.engine if args.engine in ("golden", "verilator", "amaranth") else "verilator"
    st = slew_test(engine)
    rep = {"clock_hz": CLOCK_HZ, "word_bits": WORD_BITS, "units": UNITS,
           "cycle_clocks": CYCLE_CLOCKS, "cycle_us": CYCLE_SECONDS * 1e6,
           "units_used": {"integrators": st["integrators"], "integrators_of": INTEGRATORS,
                          "servos": st["servos"], "servos_of": SERVOS},
           "slew": st}
    print(f"DDA: {CLOCK_HZ / 1e6:g} MHz, {WORD_BITS}-bit words, {UNITS} units x {WORD_BITS} "
          f"clocks = {CYCLE_CLOCKS} clocks = {CYCLE_SECONDS * 1e6:.0f} us a cycle (report: "
          "192 us)")
    print(f"alpha.dda uses {st['integrators']}/{INTEGRATORS} integrators and {st['servos']}/"
          f"{SERVOS} servos (report, Figure 27: 30 and 13)")
    print(f"slew: predicted {st['predicted_dps']:.1f} deg/s (0.025 deg a cycle; report 130), "
          f"measured on {engine} {st['measured_dps']:.1f} deg/s over {st['ramp_cycles']} cycles "
          f"({100 * (st['ratio'] - 1):+.1f} %): "
          + ("PASS" if abs(st["ratio"] - 1) <= 0.05 else "FAIL") + " (within 5 %)")
    if out is not None:
        out.write_text(json.dumps(rep, indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0
