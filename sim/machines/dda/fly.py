"""One flight of the alpha patch on the DDA (report Section V.3, Figure 23).

The DDA runs its 192 us cycles continuously. Each A/D channel is converted in its own word time
of every cycle (Figure 26: the multiplexer and A/D converter serve the increment generator
channel by channel), so the sensor values are interpolated from the flight record (at the flight
model's rate) to the clock of channel c's word in each cycle, quantized to the channel's count
and written, where the word changes, at that word boundary. The increment generator then moves
its whole word one count a cycle towards it. D/A channel 0 (alpha) is read at every 20 ms
sample, at the same instant as the truth it is compared with.

The patch is built for each flight: every register is set at the flight's first sample (the
reset point of 3.3), so :class:`AlphaProgram` holds the fit and the patch's options and builds
the patch of a reset point on demand.

:func:`fly_lanes` flies the same flight (the same A/D events and reload cycles) on every lane of
the lane-parallel gate engine, each lane with its own fault: the campaigns of
``sim.studies.stuck_at`` and ``sim.studies.upset_campaign``.
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, field

import numpy as np

from alpha69.asm.dda.patch import assemble_patch
from alpha69.errors import UserError
from alpha69.firmware.dda.alpha import ALPHA_FS, ResetPoint, build_patch
from alpha69.isa.dda.tables import BIT_TIMES, CLOCK_HZ, CYCLE_CLOCKS, CYCLE_SECONDS
from alpha69.sim.loop.flights import SAMPLE_S, frame_samples
from alpha69.sim.loop.result import FlightRun
from alpha69.sim.machines.dda.twin import float_alpha
from alpha69.sim.world.channels import G

__all__ = ["AlphaProgram", "RECORD_CHANNELS", "reset_point", "ad_events", "fly", "fly_lanes",
           "end_clock", "cycles_of", "fault_clock"]

# patch input -> (flight record channel, factor to the patch's unit)
RECORD_CHANNELS = {"az": ("az", 1 / G), "qbar": ("qbar", 1.0), "mach": ("mach", 1.0),
                   "de": ("de", 1.0), "azf": ("az", 1 / G), "ax": ("ax", 1 / G),
                   "vt": ("vt", 1.0), "hd": ("hdot", 1.0)}
# patch input -> the ResetPoint field of its reset value
RESET_FIELDS = {"az": "az_g", "qbar": "qbar", "mach": "mach", "de": "de", "azf": "az_g",
          "ax": "ax_g", "vt": "vt", "hd": "hdot"}
FRAME_CYCLES = SAMPLE_S / CYCLE_SECONDS       # 104.17 cycles between two samples


@dataclass(eq=False)
class AlphaProgram:
    """The DDA's alpha program for one aircraft: its fit (``alpha69.firmware.fit.Fit``) and the
    patch's options (``firmware.dda.alpha.build_patch``'s: ``check_points``, ``rule``,
    ``method2``, ...); ``patch(reset)`` is the patch and its compiled image for a reset point
    (None: level flight at the fit's centre Mach)."""
    fit: object
    options: dict = field(default_factory=dict)
    _built: dict = field(default_factory=dict, repr=False)

    def patch(self, reset: ResetPoint | None):
        key = None if reset is None else astuple(reset)
        if key not in self._built:
            if len(self._built) >= 64:          # a campaign flies few reset points; bound it
                self._built.clear()
            patch = build_patch(self.fit, reset, **self.options)
            self._built[key] = (patch, assemble_patch(patch.text, "alpha.dda"))
        return self._built[key]

    def nominal(self):
        """The patch at level flight at the fit's centre Mach (its units, whatever the flight)."""
        return self.patch(None)

    def unit_names(self) -> list[str]:
        return [u.name for u in self.nominal()[1].units]


def reset_point(rec) -> ResetPoint:
    """The inputs of the first sample: the reset point every register is set to (3.3)."""
    v = lambda ch: float(rec[ch][0]) if ch in rec else 0.0
    return ResetPoint(v("az") / G, v("qbar"), v("mach"), v("de"), v("df"), v("throttle"),
                      v("ax") / G, v("vt"), v("hdot"))


def ad_events(patch, rec, cycles: int) -> list[tuple[int, int, int]]:
    """``(clock, channel, word)`` whenever a channel's A/D word changes, at the boundary of the
    word time in which the channel is converted (cycle k, word c: clock 960 (k + 1) + 20 c; cycle
    0 is the power-up load cycle)."""
    t = rec["t"] - rec["t"][0]
    out = []
    for name, (ch, scale_name) in patch.channels.items():
        src, factor = RECORD_CHANNELS[name]
        k = np.arange(cycles)
        tk = k * CYCLE_SECONDS + ch * BIT_TIMES / CLOCK_HZ
        val = np.interp(tk, t, rec[src] * factor)
        words = np.rint(val / getattr(patch.scales, scale_name)).astype(np.int64)
        words = np.clip(words, -(1 << 19), (1 << 19) - 1)
        w0 = patch.scales.word(scale_name, getattr(patch.reset, RESET_FIELDS[name]))
        change = np.flatnonzero(np.diff(np.concatenate([[w0], words])) != 0)
        clocks = (change + 1) * CYCLE_CLOCKS + ch * BIT_TIMES
        # the A/D holds the reset point's word from clock 0 (the golden model's converter
        # reads 0 until a word is written)
        out += [(0, ch, int(w0))] + [(int(c), ch, int(w)) for c, w in zip(clocks,
                                                                         words[change])]
    out.sort(key=lambda e: e[0])
    return out


def cycles_of(samples: int) -> int:
    """Computing cycles that cover ``samples`` 20 ms samples (and the last one's readout)."""
    return int(math.ceil(samples * FRAME_CYCLES)) + 2


def fault_clock(kind: str, slot: int, cycle: int, bit: int) -> int:
    """The clock of a fault: unit ``slot``'s word of ``cycle`` (0 = the power-up load cycle),
    Y/R bit ``bit`` as it is written back; an increment at the word's last clock."""
    return cycle * CYCLE_CLOCKS + slot * BIT_TIMES + (BIT_TIMES - 1 if kind == "inc" else bit)


@dataclass
class _Schedule:
    """What a flight of the patch is built from, single-lane or lane-parallel: the record at
    its samples, the patch at the flight's reset point and its compiled image, the cycles run,
    the A/D events and the reload cycles."""
    rec: object
    patch: object
    cp: object
    cycles: int
    ad: list
    reload: set
    slots: dict


def _schedule(program: AlphaProgram, record, frames, max_cycles, reload_every_s) -> _Schedule:
    rec = frame_samples(record)
    if frames is not None:
        rec = type(rec)({k: v[:frames] for k, v in rec.data.items()}, dict(rec.meta))
    patch, cp = program.patch(reset_point(record))
    cycles = cycles_of(len(rec))
    if max_cycles is not None:
        cycles = min(cycles, int(max_cycles))
    reload = set()
    if reload_every_s:
        step = max(1, int(round(reload_every_s / CYCLE_SECONDS)))
        reload = set(range(step, cycles + 1, step))
    return _Schedule(rec, patch, cp, cycles, ad_events(patch, record, cycles), reload,
                     {u.name: u.slot for u in cp.units})


def _outputs(run: FlightRun, program: AlphaProgram, s: _Schedule, res, engine_upsets,
             twin: bool = True) -> FlightRun:
    """The run's outputs from the engine's result: alpha (and Method II's outputs) at the
    samples, the D/A word per cycle; ``detail["steps"]``: (clock at which each cycle's alpha
    is read, alpha), the series the campaigns compare lanes by. ``twin``: the float model
    too (a lane-parallel flight leaves it out)."""
    rec, patch, cp, slots = s.rec, s.patch, s.cp, s.slots
    n = len(rec)
    cols = np.asarray(res.da, dtype=np.int64).reshape(len(res.da), -1)   # cycle ends x 8
    da = cols[:, 0] * (ALPHA_FS / (1 << 19))
    # sample k (time k x 20 ms) is cycle k x 20 ms / 192 us + 1 (cycle 0 is the load cycle):
    # alpha at the same instant as the truth it is compared with
    idx = np.clip(np.rint(np.arange(n) * FRAME_CYCLES).astype(int) + 1, 0, len(da) - 1)
    run.outputs = {"ALPHA": da[idx], "ALPHAI": np.full(n, np.nan),
                   "WT": np.full(n, program.fit.weight)}
    m2 = patch.method2
    if m2 is not None:           # D/A 1: alpha_i (Method II), D/A 2: the weight estimate
        run.outputs["ALPHAI"] = cols[idx, 1] * m2.alpha_i_lsb
        run.outputs["WT"] = cols[idx, 2] * m2.weight_lsb
        if twin:
            fa, fai, fw = float_alpha(program.fit, rec, m2)
            run.float_outputs = {"ALPHA": fa, "ALPHAI": fai, "WT": fw}
    elif twin:
        run.float_outputs = {"ALPHA": float_alpha(program.fit, rec)}
    run.busy = [None] * n
    run.clocks_per_second = res.clocks_per_second
    words = cols[:, 0] & 0xFFFFF
    run.detail = {"patch": patch, "compiled": cp, "da": da, "cycles": s.cycles,
                  "reload": sorted(s.reload), "alarm": bool(res.state.get("alarm")),
                  "upsets": engine_upsets, "alpha_words": words[idx].tolist(),
                  "final_y": dict(zip(slots, (res.state["y"][v] for v in slots.values()))),
                  "alpha_y0": cp.program.y0[slots["alpha"]],
                  "steps": (CYCLE_CLOCKS * np.arange(1, len(da) + 1), da), "state": res.state}
    return run


def fly(program: AlphaProgram, record, engine, *, fc=None, maneuver="", upsets=(), vcd=None,
        progress=None, reload_every_s: float | None = None, max_cycles: int | None = None,
        frames: int | None = None) -> FlightRun:
    """The alpha patch over ``record`` (at the flight model's rate) on ``engine``.
    ``reload_every_s``: the periodic reset-and-slew (3.3); ``max_cycles``: stop there (the
    outputs after it repeat the last); ``frames``: only the first so many samples; ``upsets``:
    ``sim.machines.base.Upset`` objects of ``parse_upset`` (``ff:``/``mem:``: the RTL engines'
    form; ``inc:``/``y:``/``r:``: a unit, a cycle, a bit)."""
    s = _schedule(program, record, frames, max_cycles, reload_every_s)
    run = FlightRun(fc, maneuver, s.rec)
    n, cycles = len(s.rec), s.cycles
    engine_upsets = []
    for u in upsets:
        d = u.detail                     # its unit checked by parse_upset
        if d["cycle"] >= cycles + 1:
            raise UserError(f"--inject: cycle {d['cycle']} is after the flight's end ({cycles} "
                            f"cycles after the power-up cycle)")
        # ff:/mem: come as the RTL engines' form already; inc:/y:/r: name a unit's word time
        engine_upsets.append(u.engine_form or (fault_clock(d["kind"], s.slots[d["unit"]],
                                                           d["cycle"], d["bit"]), d["kind"]))
    extra = {}
    if vcd:
        extra = {"vcd": vcd["path"], "vcd_window": vcd["window"]}
    if engine_upsets:
        extra["upsets"] = engine_upsets
    if progress is not None and engine.frame_progress:    # cycles done -> samples done
        extra["progress"] = lambda c: progress(min(n, int(c / FRAME_CYCLES)))
    res = engine.run(s.cp.program, cycles=cycles, ad=s.ad, reload=s.reload, records=False,
                     **extra)
    return _outputs(run, program, s, res, engine_upsets)


def fly_lanes(program: AlphaProgram, record, engine, faults, *, fc=None, maneuver="",
              reload_every_s: float | None = None, frames: int | None = None
              ) -> list[FlightRun]:
    """The same flight on every lane of a lane-parallel gate engine (``sim.engines.lanes``),
    each lane with its entry of ``faults`` (lane 0: None, the fault-free machine), from the
    same A/D events and reload cycles as :func:`fly`: one FlightRun per entry, without the
    float model; ``detail["end_clock"]``: the clock the flight ends at."""
    s = _schedule(program, record, frames, None, reload_every_s)
    results = engine.run(s.cp.program, cycles=s.cycles, ad=s.ad, reload=s.reload,
                         records=False, faults=faults, da_array=True)
    runs = [_outputs(FlightRun(fc, maneuver, s.rec), program, s, res, [], twin=False)
            for res in results]
    for run in runs:
        run.detail["end_clock"] = _end_clock(s.cycles)
    return runs


def _end_clock(cycles: int) -> int:
    return (cycles + 1) * CYCLE_CLOCKS          # the power-up cycle and the computing ones


def end_clock(program: AlphaProgram, record, frames: int | None = None) -> int:
    """The clock a flight of ``record`` ends at (an upset must land before it)."""
    rec = frame_samples(record)
    return _end_clock(cycles_of(len(rec) if frames is None else min(frames, len(rec))))
