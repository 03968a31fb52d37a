"""Exactness of the whole-number computer's lane engine (issue 17 item 2; report Section V.4;
docs/gates.md): every fault-free lane equals the Verilator RTL record by record (retirements,
D/A words per frame, final state, busy clocks), each lane with its own A/D words; a netlist
with one gate changed is caught, the real-time interrupt's logic only past clock 40,000; a
faulted lane equals the one-fault gate engine (``GatesEngine(faults=True)``) on the same fault:
output stuck-at on the project's fault netlist, pin stuck-at (fanout branches, single readers,
DFF D and clock pins) and bit flips (flip-flops, scratchpad and ROM bits) on that netlist
extended with those sites (``lanes.reference``); collapsed faults behave alike.

The faulted runs fly the alpha program (firmware/wnc/alpha.s) over three frames of the FC-3
pull-up: two real-time interrupts, the A/D words and the D/A words of a flight.
"""

from __future__ import annotations

import functools
import random

import pytest
from hypothesis import given, settings

from alpha69.isa.wnc.golden import IOSchedule
from alpha69.isa.wnc.tables import FRAME_CLOCKS
from alpha69.sim.engines.lanes import sites
from alpha69.sim.engines.lanes.reference import fault_reference, reference_engine
from alpha69.sim.engines.lanes.runtime import netlist_texts
from alpha69.sim.engines.lanes.wnc import WNCLaneEngine
from alpha69.sim.engines.wnc.common import first_difference
from alpha69.sim.engines.wnc.gates import GatesEngine
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly, frame_samples
from alpha69.sim.machines import machine
from alpha69.sim.machines.wnc.fly import input_words
from lockstep import engine_of

from test_crosscheck import PINNED, cases

LONG = 45_000            # past the first real-time interrupt (clock 40,000)


def _same(want, got, what=""):
    diff = first_difference(want, got)
    assert diff is None, f"{what}: {diff}"


@pytest.fixture(scope="module")
def lanes():
    eng = WNCLaneEngine(lanes=64)
    eng.prepare()
    return eng


@functools.lru_cache(maxsize=1)
def flight():
    """The alpha program's run arguments over three frames of the FC-3 pull-up."""
    prog = machine("wnc").program()
    rec = frame_samples(fly(FlightSpec(3, "pullup", 3 * SAMPLE_S + 0.1)))
    rec = type(rec)({k: v[:2] for k, v in rec.data.items()}, dict(rec.meta))
    words = input_words(prog, rec)
    return prog.image.rom, prog.initial_scratchpad(words), dict(
        frames=3, io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)), readout=prog.readout,
        watch_pc=prog.idle)


def test_pinned_all_lanes(verilator_engine, lanes):
    for case in PINNED:
        args = dict(clocks=case["clocks"], io=IOSchedule(list(case["io"])), readout=[1, 30])
        want = verilator_engine.run(case["rom"], case["scratch"], **args)
        for lane, got in enumerate(lanes.run(case["rom"], case["scratch"], **args)):
            _same(want, got, f"lane {lane}")


@settings(max_examples=12)
@given(case=cases())
def test_random_programs_per_lane_inputs(verilator_engine, lanes, case):
    """Every lane its own A/D words (same clocks and addresses): each lane equals the RTL run
    with its own schedule."""
    rng = random.Random(case["clocks"])
    scheds = [IOSchedule([(c, a, v if lane == 0 else rng.randrange(1 << 16))
                          for c, a, v in case["io"]]) for lane in range(64)]
    got = lanes.run(case["rom"], case["scratch"], clocks=case["clocks"], io=scheds)
    for lane in (0, 1, 2, 33, 63):
        want = verilator_engine.run(case["rom"], case["scratch"], clocks=case["clocks"],
                                    io=scheds[lane])
        _same(want, got[lane], f"lane {lane}")


@settings(max_examples=3)
@given(case=cases(max_clocks=4000, max_words=40))
def test_over_frames_with_interrupts(verilator_engine, lanes, case):
    args = dict(clocks=2 * FRAME_CLOCKS + case["clocks"], io=IOSchedule(list(case["io"])),
                readout=[1, 2, 30], watch_pc=3)
    want = verilator_engine.run(case["rom"], case["scratch"], **args)
    _same(want, lanes.run(case["rom"], case["scratch"], faults=[None], **args)[0])


def test_alpha_flight_all_lanes(lanes):
    rom, scratch, args = flight()
    want = engine_of("wnc", "verilator").run(rom, scratch, trace=True, **args)
    got = lanes.run(rom, scratch, faults=[None] * 64, **args)
    assert want.busy and want.da
    for lane in (0, 63):
        _same(want, got[lane], f"lane {lane}")


def _changed(text, kind, name, new):
    """The netlist with the first cell ``kind`` whose name starts with ``name`` made ``new``."""
    at = text.index(f"  {kind} \\{name}")
    return text[:at] + f"  {new}" + text[at + 2 + len(kind):]


@pytest.mark.parametrize("kind,name,new,clocks,caught", [
    ("XOR2", "arith.adder.", "AND2", 800, True),   # the serial adder
    ("NAND2", "rtc.g1 ", "NOR2", 3000, False),        # the real-time clock: quiet until ...
    ("NAND2", "rtc.g1 ", "NOR2", LONG, True)])        # ... the interrupt at clock 40,000
def test_changed_gate_is_caught(verilator_engine, kind, name, new, clocks, caught):
    text, mos = netlist_texts("wnc")
    eng = WNCLaneEngine(_changed(text, kind, name, new), mos, lanes=64)
    found = False
    for case in PINNED[:4]:
        args = dict(clocks=clocks, io=IOSchedule(list(case["io"])), readout=[1, 2])
        want = verilator_engine.run(case["rom"], case["scratch"], **args)
        got = eng.run(case["rom"], case["scratch"], faults=[None], **args)[0]
        found |= first_difference(want, got) is not None
    assert found == caught


def test_output_stuck_at_sample(lanes):
    """63 output faults (gates of every kind and flip-flops, both values) in one pass, each
    lane equal to GatesEngine(fault_site=...) over the flight."""
    d = lanes.design
    rng = random.Random(17)
    picked = rng.sample(range(1, len(d.cells) + 1), 63)
    faults = [None] + [("out", s, rng.randrange(2)) for s in picked]
    assert len({d.cells[s - 1].kind for s in picked}) >= 8
    rom, scratch, args = flight()
    got = lanes.run(rom, scratch, faults=faults, **args)
    one = GatesEngine(faults=True)
    differ = 0
    for lane, f in enumerate(faults):
        one.fault_site = (f[1], f[2]) if f else (0, 0)
        _same(one.run(rom, scratch, **args), got[lane], f"lane {lane} fault {f}")
        differ += lane > 0 and first_difference(got[0], got[lane]) is not None
    assert differ > 15                       # the sample has faults that matter


def _pin_sample(d, per_kind, rng):
    """Pin sites of each kind: fanout branch, single reader, DFF D, DFF clock."""
    kinds = {"branch": [], "single": [], "dff_D": [], "dff_C": []}
    for k, (site, pin) in enumerate(sites.pin_sites(d), start=1):
        c = d.cells[site - 1]
        kinds["dff_" + pin if c.kind == "DFF" else
              "branch" if sites.point_of_pin(d, site, pin)[0] == "pin" else "single"].append(k)
    return {kind: rng.sample(ks, per_kind) for kind, ks in kinds.items()}


def test_pins_and_flips_equal_the_one_fault_engine(lanes):
    """Pins of every kind and flips of every kind of state bit, one per lane, each lane equal
    to the one-fault engine on the netlist with those sites added."""
    d = lanes.design
    rng = random.Random(29)
    pins = _pin_sample(d, 8, rng)
    acc = [c.site for c in d.dffs if c.name.startswith("arith.acc.")]
    flips = ([(("dff", s), rng.randrange(100, 110_000)) for s in rng.sample(acc, 3)]
             + [(("dff", c.site), rng.randrange(100, 110_000)) for c in rng.sample(d.dffs, 5)]
             + [(("mem", "scratchpad.storage", rng.randrange(31), rng.randrange(16)),
                 rng.randrange(100, 110_000)) for _ in range(10)]
             + [(("mem", "rom.storage", rng.randrange(180), rng.randrange(10)),
                 rng.randrange(100, 110_000)) for _ in range(4)])
    flat = [(k, rng.randrange(2)) for ks in pins.values() for k in ks]
    text, mos, numbers = fault_reference(lanes.text, lanes.mos, d, [k for k, _ in flat], flips)
    ref = reference_engine("wnc", text, mos)
    faults = [None] + [("pin", k, v) for k, v in flat] + [("flip", t, c) for t, c in flips]
    values = [v for _, v in flat] + [0] * len(flips)
    rom, scratch, args = flight()
    got = lanes.run(rom, scratch, faults=faults, **args)
    seen = {}
    for lane, (f, site, v) in enumerate(zip(faults[1:], numbers, values), start=1):
        ref.fault_site = (site, v)
        _same(ref.run(rom, scratch, **args), got[lane], f"lane {lane} fault {f}")
        kind = f[0] if f[0] == "pin" else f[1][0] + (f[1][1] if f[1][0] == "mem" else "")
        seen.setdefault(kind, 0)
        seen[kind] += first_difference(got[0], got[lane]) is not None
    # every kind of flip and at least a third of the pins changed the run
    assert all(seen[k] for k in ("dff", "memscratchpad.storage", "memrom.storage")), seen
    assert seen["pin"] > len(flat) // 3, seen


def test_collapsed_faults_behave_alike(lanes):
    """Members of one equivalence class (sites.collapse) give identical lanes, for a sample of
    classes of every rule."""
    d = lanes.design
    classes = {}
    for f, r in sites.collapse(d).items():
        classes.setdefault(r, []).append(f)
    big = [sorted(m, key=repr) for m in classes.values() if len(m) > 1]
    random.Random(3).shuffle(big)
    lane_faults, groups = [None], []
    for members in big:
        if len(lane_faults) + len(members) > 64:
            continue
        groups.append(range(len(lane_faults), len(lane_faults) + len(members)))
        lane_faults += members
    rom, scratch, args = flight()
    got = lanes.run(rom, scratch, faults=lane_faults, trace=False, **args)
    for g in groups:
        for lane in g[1:]:
            _same(got[g[0]], got[lane], f"{lane_faults[g[0]]} vs {lane_faults[lane]}")
    assert len(groups) > 15
    assert sum(first_difference(got[0], got[g[0]]) is not None for g in groups) > 5
