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

A variant of the machine (``AlphaProgram(options={"params": DDAParams(word_bits=24)})``,
``isa.dda.params``): its cycle times every A/D word, reload and readout. The patch is built for
it if ``firmware.dda.alpha.build_patch`` takes ``params``; otherwise the report's patch is
assembled for it with its raw unit words lifted to the longer word (``asm.dda.patch``
``lift_bits``, docs/interpretations.md W-3): the same registers, the extra bits below the
report's LSB. D/A channel 0 is alpha at ALPHA_FS = 2^(word_bits - 1) either way.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import astuple, dataclass, field

import numpy as np

from alpha69.asm.dda.patch import assemble_patch
from alpha69.errors import UserError
from alpha69.firmware.dda.alpha import ALPHA_FS, ResetPoint, build_patch
from alpha69.isa.dda.tables import CYCLE_SECONDS, REPORT, DDAParams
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


def frame_cycles(params: DDAParams = REPORT) -> float:
    """Cycles between two 20 ms samples on machine ``params``."""
    return SAMPLE_S / params.cycle_seconds


def _takes_params(fn) -> bool:
    """Whether the patch generator builds a patch for a variant itself (``params=``)."""
    try:
        return "params" in inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False


@dataclass(eq=False)
class AlphaProgram:
    """The DDA's alpha program for one aircraft: its fit (``alpha69.firmware.fit.Fit``) and the
    patch's options (``firmware.dda.alpha.build_patch``'s: ``check_points``, ``rule``,
    ``method2``, ...); ``patch(reset)`` is the patch and its compiled image for a reset point
    (None: level flight at the fit's centre Mach). ``options["params"]``: the machine
    (``isa.dda.params.DDAParams``, default the report's; see the module docstring)."""
    fit: object
    options: dict = field(default_factory=dict)
    _built: dict = field(default_factory=dict, repr=False)

    @property
    def params(self) -> DDAParams:
        return self.options.get("params") or REPORT

    @property
    def lift_bits(self) -> int:
        """The bits the report's patch is lifted by on this machine (0: built for it)."""
        p = self.params
        if p.word_bits == REPORT.word_bits or _takes_params(build_patch):
            return 0
        return p.word_bits - REPORT.word_bits

    def patch(self, reset: ResetPoint | None):
        key = None if reset is None else astuple(reset)
        if key not in self._built:
            if len(self._built) >= 64:          # a campaign flies few reset points; bound it
                self._built.clear()
            options = {k: v for k, v in self.options.items() if k != "params"}
            p = self.params
            if not p.is_report and _takes_params(build_patch):
                options["params"] = p
            if p.cycle_seconds != REPORT.cycle_seconds:     # Method II's loops run per cycle
                options["cycle_s"] = p.cycle_seconds
            patch = build_patch(self.fit, reset, **options)
            self._built[key] = (patch, assemble_patch(patch.text, "alpha.dda", p,
                                                      self.lift_bits))
        return self._built[key]

    def alpha_lsb(self) -> float:
        """Alpha per LSB of D/A channel 0 (rad): ALPHA_FS at 2^(word_bits - 1)."""
        return ALPHA_FS / (1 << self.params.word_bits - 1)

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


def ad_events(patch, rec, cycles: int, params: DDAParams = REPORT
              ) -> list[tuple[int, int, int]]:
    """``(clock, channel, word)`` whenever a channel's A/D word changes, at the boundary of the
    word time in which the channel is converted (cycle k, word c: clock 960 (k + 1) + 20 c; cycle
    0 is the power-up load cycle; on a variant ``params``, its cycle and word time)."""
    t = rec["t"] - rec["t"][0]
    out = []
    bits, cycle_clocks = params.bit_times, params.cycle_clocks
    for name, (ch, scale_name) in patch.channels.items():
        src, factor = RECORD_CHANNELS[name]
        k = np.arange(cycles)
        tk = k * params.cycle_seconds + ch * bits / params.clock_hz
        val = np.interp(tk, t, rec[src] * factor)
        words = np.rint(val / getattr(patch.scales, scale_name)).astype(np.int64)
        words = np.clip(words, params.word_min, params.word_max)
        w0 = patch.scales.word(scale_name, getattr(patch.reset, RESET_FIELDS[name]))
        change = np.flatnonzero(np.diff(np.concatenate([[w0], words])) != 0)
        clocks = (change + 1) * cycle_clocks + ch * bits
        # the A/D holds the reset point's word from clock 0 (the golden model's converter
        # reads 0 until a word is written)
        out += [(0, ch, int(w0))] + [(int(c), ch, int(w)) for c, w in zip(clocks,
                                                                         words[change])]
    out.sort(key=lambda e: e[0])
    return out


def cycles_of(samples: int, params: DDAParams = REPORT) -> int:
    """Computing cycles that cover ``samples`` 20 ms samples (and the last one's readout)."""
    return int(math.ceil(samples * frame_cycles(params))) + 2


def fault_clock(kind: str, slot: int, cycle: int, bit: int, params: DDAParams = REPORT) -> int:
    """The clock of a fault: unit ``slot``'s word of ``cycle`` (0 = the power-up load cycle),
    Y/R bit ``bit`` as it is written back; an increment at the word's last clock."""
    bits = params.bit_times
    return cycle * params.cycle_clocks + slot * bits + (bits - 1 if kind == "inc" else bit)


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
    p = program.params
    cycles = cycles_of(len(rec), p)
    if max_cycles is not None:
        cycles = min(cycles, int(max_cycles))
    reload = set()
    if reload_every_s:
        step = max(1, int(round(reload_every_s / p.cycle_seconds)))
        reload = set(range(step, cycles + 1, step))
    return _Schedule(rec, patch, cp, cycles, ad_events(patch, record, cycles, p), reload,
                     {u.name: u.slot for u in cp.units})


def _outputs(run: FlightRun, program: AlphaProgram, s: _Schedule, res, engine_upsets,
             twin: bool = True) -> FlightRun:
    """The run's outputs from the engine's result: alpha (and Method II's outputs) at the
    samples, the D/A word per cycle; ``detail["steps"]``: (clock at which each cycle's alpha
    is read, alpha), the series the campaigns compare lanes by. ``twin``: the float model
    too (a lane-parallel flight leaves it out)."""
    rec, patch, cp, slots = s.rec, s.patch, s.cp, s.slots
    p, lift = program.params, 1 << program.lift_bits
    n = len(rec)
    cols = np.asarray(res.da, dtype=np.int64).reshape(len(res.da), -1)   # cycle ends x 8
    da = cols[:, 0] * program.alpha_lsb()
    # sample k (time k x 20 ms) is cycle k x 20 ms / 192 us + 1 (cycle 0 is the load cycle):
    # alpha at the same instant as the truth it is compared with
    idx = np.clip(np.rint(np.arange(n) * frame_cycles(p)).astype(int) + 1, 0, len(da) - 1)
    run.outputs = {"ALPHA": da[idx], "ALPHAI": np.full(n, np.nan),
                   "WT": np.full(n, program.fit.weight)}
    m2 = patch.method2
    if m2 is not None:           # D/A 1: alpha_i (Method II), D/A 2: the weight estimate
        run.outputs["ALPHAI"] = cols[idx, 1] * (m2.alpha_i_lsb / lift)
        run.outputs["WT"] = cols[idx, 2] * (m2.weight_lsb / lift)
        if twin:
            fa, fai, fw = float_alpha(program.fit, rec, m2, patch.model)
            run.float_outputs = {"ALPHA": fa, "ALPHAI": fai, "WT": fw}
    elif twin:
        run.float_outputs = {"ALPHA": float_alpha(program.fit, rec)}
    run.busy = [None] * n
    run.clocks_per_second = res.clocks_per_second
    words = cols[:, 0] & p.word_mask
    run.detail = {"patch": patch, "compiled": cp, "da": da, "cycles": s.cycles, "params": p,
                  "reload": sorted(s.reload), "alarm": bool(res.state.get("alarm")),
                  "upsets": engine_upsets, "alpha_words": words[idx].tolist(),
                  "final_y": dict(zip(slots, (res.state["y"][v] for v in slots.values()))),
                  "alpha_y0": cp.program.y0[slots["alpha"]],
                  "steps": (p.cycle_clocks * np.arange(1, len(da) + 1), da),
                  "state": res.state}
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
                                                           d["cycle"], d["bit"], program.params),
                                               d["kind"]))
    extra = {}
    if vcd:
        extra = {"vcd": vcd["path"], "vcd_window": vcd["window"]}
    if engine_upsets:
        extra["upsets"] = engine_upsets
    if progress is not None and engine.frame_progress:    # cycles done -> samples done
        per_sample = frame_cycles(program.params)
        extra["progress"] = lambda c: progress(min(n, int(c / per_sample)))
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
    if not program.params.structure.is_report:     # the lanes are the report's netlist
        raise UserError(f"the gate lanes run the report's machine, not "
                        f"{program.params.describe()}")
    s = _schedule(program, record, frames, None, reload_every_s)
    results = engine.run(s.cp.program, cycles=s.cycles, ad=s.ad, reload=s.reload,
                         records=False, faults=faults, da_array=True)
    runs = [_outputs(FlightRun(fc, maneuver, s.rec), program, s, res, [], twin=False)
            for res in results]
    for run in runs:
        run.detail["end_clock"] = _end_clock(s.cycles)
    return runs


def _end_clock(cycles: int, params: DDAParams = REPORT) -> int:
    return (cycles + 1) * params.cycle_clocks    # the power-up cycle and the computing ones


def end_clock(program: AlphaProgram, record, frames: int | None = None) -> int:
    """The clock a flight of ``record`` ends at (an upset must land before it)."""
    rec = frame_samples(record)
    p = program.params
    return _end_clock(cycles_of(len(rec) if frames is None else min(frames, len(rec)), p), p)
