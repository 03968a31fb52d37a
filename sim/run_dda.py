"""The alpha patch on the simulated DDA flying the Appendix aircraft (report Section V.3, Figure
23): the DDA half of `alpha69 run --machine dda`.

The DDA runs its 192 us cycles continuously. Each A/D channel is converted in its own word time
of every cycle (Figure 26: the multiplexer and A/D converter serve the increment generator
channel by channel), so the sensor values are interpolated from the flight record (400 samples
a second) to the clock of channel c's word in each cycle, quantized to the channel's count and
written, where the word changes, at that word boundary. The increment generator then moves its
whole word one count a cycle towards it. D/A channel 0 (alpha) is read at every 20 ms frame end,
so the summary, plot and CSV of `alpha69 run` (sim.run) apply unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from alpha69.isa.dda.tables import BIT_TIMES, CYCLE_CLOCKS, CYCLE_SECONDS

from . import run as runmod

__all__ = ["fly_raw", "reset_point", "ad_events", "run_dda_segment", "float_alpha",
           "RECORD_CHANNELS", "fault_clock"]

# patch input -> (flight record channel, factor to the patch's unit)
RECORD_CHANNELS = {"az": ("az", 1 / 32.174), "qbar": ("qbar", 1.0), "mach": ("mach", 1.0),
                   "de": ("de", 1.0), "azf": ("az", 1 / 32.174), "ax": ("ax", 1 / 32.174),
                   "vt": ("vt", 1.0), "hd": ("hdot", 1.0)}


def fly_raw(fc, maneuver, seconds, turbulence, sensor_errors, seed, aircraft):
    """The flight through the sensors at the flight model's own rate (not frame-sampled)."""
    from alpha69.sim.world.flight import fly
    from alpha69.sim.world.sensors import measure
    rec = fly(fc, maneuver, seconds=seconds, turbulence=turbulence, seed=seed, aircraft=aircraft)
    return measure(rec, runmod.sensor_config(sensor_errors), seed=seed)


def reset_point(rec):
    """The inputs of the first sample: the reset point every register is set to (3.3)."""
    from alpha69.firmware.alpha_dda import ResetPoint
    v = lambda ch: float(rec[ch][0]) if ch in rec else 0.0
    return ResetPoint(v("az") / 32.174, v("qbar"), v("mach"), v("de"), v("df"), v("throttle"),
                      v("ax") / 32.174, v("vt"), v("hdot"))


def ad_events(patch, rec, cycles: int) -> list[tuple[int, int, int]]:
    """``(clock, channel, word)`` whenever a channel's A/D word changes, at the boundary of the
    word time in which the channel is converted (cycle k, word c: clock 960 (k + 1) + 20 c; cycle
    0 is the power-up load cycle)."""
    t = rec["t"] - rec["t"][0]
    out = []
    for name, (ch, scale_name) in patch.channels.items():
        src, factor = RECORD_CHANNELS[name]
        k = np.arange(cycles)
        tk = k * CYCLE_SECONDS + ch * BIT_TIMES / 5e6
        val = np.interp(tk, t, rec[src] * factor)
        words = np.rint(val / getattr(patch.scales, scale_name)).astype(np.int64)
        words = np.clip(words, -(1 << 19), (1 << 19) - 1)
        w0 = patch.scales.word(scale_name, getattr(patch.reset, _RESET[name]))
        change = np.flatnonzero(np.diff(np.concatenate([[w0], words])) != 0)
        clocks = (change + 1) * CYCLE_CLOCKS + ch * BIT_TIMES
        # the A/D holds the reset point's word from clock 0 (the golden model's converter
        # reads 0 until a word is written)
        out += [(0, ch, int(w0))] + [(int(c), ch, int(w)) for c, w in zip(clocks,
                                                                         words[change])]
    out.sort(key=lambda e: e[0])
    return out


_RESET = {"az": "az_g", "qbar": "qbar", "mach": "mach", "de": "de", "azf": "az_g",
          "ax": "ax_g", "vt": "vt", "hd": "hdot"}


def float_alpha(f, rec_frames, m2=None):
    """The patch's equations in double precision on the frame samples (the DDA's float twin):
    the alpha where the model's C_z meets (W Az - Z_T)/(q S), W the aircraft's, or (``m2``, the
    patch's Method II scales) the weight loop's estimate from Method II's alpha_i. Returns
    alpha, or (alpha, alpha_i, weight) with ``m2``."""
    from alpha69.firmware.alpha_dda import _poly, _solve_alpha
    c0, c1, cde = (_poly(f.c[k]) for k in ("c0", "c1", "cde"))
    s = _poly([0.0, 1.0, f.s2, f.s3])
    df = float(rec_frames["df"][0]) if "df" in rec_frames else 0.0
    th = float(rec_frames["throttle"][0]) if "throttle" in rec_frames else 0.0
    zt = f.zt[0] + f.zt[1] * th + f.zt[2] * th * th

    def alpha_at(k, weight):
        u = (rec_frames["mach"][k] - f.mach_center) / f.mach_half_range
        czw = (weight * rec_frames["az"][k] / 32.174 - zt) / (rec_frames["qbar"][k]
                                                                * f.wing_area)
        b0 = c0(u) + cde(u) * rec_frames["de"][k] + f.f0 * df
        b1 = c1(u) + f.f1 * df
        return _solve_alpha(lambda a: b0 + b1 * s(a) - czw)

    if m2 is not None:
        from alpha69.firmware.alpha_dda_m2 import float_method2
        return float_method2(m2, rec_frames, alpha_at, f.weight)
    return np.array([alpha_at(k, f.weight) for k in range(len(rec_frames))])


def fault_clock(kind: str, slot: int, cycle: int, bit: int) -> int:
    """The clock of a fault: unit ``slot``'s word of ``cycle`` (0 = the power-up load cycle),
    Y/R bit ``bit`` as it is written back; an increment at the word's last clock."""
    return cycle * CYCLE_CLOCKS + slot * BIT_TIMES + (BIT_TIMES - 1 if kind == "inc" else bit)


def run_dda_segment(seg, raw, engine, f, *, reload_every_s: float | None = None,
                    patch_options=None, check=False, faults=(), max_cycles=None, vcd=None):
    """Run the alpha patch over ``raw`` (the flight at the model's rate) on ``engine``; fill
    ``seg.outputs`` (alpha per 20 ms frame end, rad) like sim.run.run_segment. ``check``: the
    patch with its check points (D18); ``faults``: ``(kind, unit name, cycle, bit)`` upsets
    (kind y, r or inc); ``max_cycles``: stop there (the outputs after it repeat the last);
    ``vcd``: ``{"vcd": path, "vcd_window": (clock, clock)}`` for the engine."""
    from alpha69.asm.patch import assemble_patch
    from alpha69.firmware.alpha_dda import ALPHA_FS, build_patch
    patch = build_patch(f, reset_point(raw), check_points=check, **(patch_options or {}))
    cp = assemble_patch(patch.text, "alpha.dda")
    n = len(seg.record)
    frame_cycles = runmod.FRAME_S / CYCLE_SECONDS
    cycles = int(math.ceil(n * frame_cycles)) + 2
    if max_cycles is not None:
        cycles = min(cycles, int(max_cycles))
    ad = ad_events(patch, raw, cycles)
    reload = ()
    if reload_every_s:
        step = max(1, int(round(reload_every_s / CYCLE_SECONDS)))
        reload = set(range(step, cycles + 1, step))
    slots = {u.name: u.slot for u in cp.units}
    upsets = []
    for kind, unit, cycle, bit in faults:
        if unit not in slots:
            from alpha69.errors import UserError
            raise UserError(f"--inject: no unit {unit!r} in alpha.dda (units: "
                            f"{', '.join(slots)})")
        if cycle >= cycles + 1:
            from alpha69.errors import UserError
            raise UserError(f"--inject: cycle {cycle} is after the flight's end ({cycles} "
                            f"cycles after the power-up cycle)")
        upsets.append((fault_clock(kind, slots[unit], cycle, bit), kind))
    extra = dict(vcd or {})
    if upsets:
        extra["upsets"] = upsets
    res = engine.run(cp.program, cycles=cycles, ad=ad, reload=reload, records=False, **extra)
    da = np.asarray([d[0] for d in res.da], dtype=float) * (ALPHA_FS / (1 << 19))
    # sample k (time k x 20 ms) is cycle k x 20 ms / 192 us + 1 (cycle 0 is the load cycle):
    # alpha at the same instant as the truth it is compared with
    idx = np.clip(np.rint(np.arange(n) * frame_cycles).astype(int) + 1, 0, len(da) - 1)
    seg.outputs = {"ALPHA": da[idx], "ALPHAI": np.full(n, np.nan), "WT": np.full(n, f.weight)}
    m2 = patch.method2
    if m2 is not None:           # D/A 1: alpha_i (Method II), D/A 2: the weight estimate
        seg.outputs["ALPHAI"] = np.asarray([d[1] for d in res.da], float)[idx] * m2.alpha_i_lsb
        seg.outputs["WT"] = np.asarray([d[2] for d in res.da], float)[idx] * m2.weight_lsb
    if m2 is not None:
        fa, fai, fw = float_alpha(f, seg.record, m2)
        seg.float_outputs = {"ALPHA": fa, "ALPHAI": fai, "WT": fw}
    else:
        seg.float_outputs = {"ALPHA": float_alpha(f, seg.record)}
    seg.busy = [None] * n
    seg.clocks_per_second = res.clocks_per_second
    seg.limits = {}
    seg.dda = {"patch": patch, "compiled": cp, "da": da, "cycles": cycles,
               "reload": sorted(reload), "alarm": bool(res.state.get("alarm")),
               "upsets": upsets, "final_y": dict(zip(slots, (res.state["y"][v]
                                                             for v in slots.values()))),
               "alpha_y0": cp.program.y0[slots["alpha"]]}
    return seg
