"""Exactness of the DDA's lane engine (issue 17 item 2; report Section V.3; docs/gates.md):
fault-free lanes equal the Verilator RTL (unit records, D/A words per cycle, final state) on
random patches and A/D schedules, each lane with its own A/D words; faulted lanes equal the
one-fault gate engine (``DDAGatesEngine(faults=True)``): output stuck-at on the project's fault
netlist, both values of the whole-word memory's shift enable among them (lanes whose shift
registers part ways), and pins (fanout branches, single readers, DFF D and clock pins) and bit
flips (flip-flops, the increment memory, the Y and R data memories, the whole-word memory) on
that netlist extended with those sites (``lanes.reference``); collapsed faults behave alike.

The faulted runs fly the alpha patch (firmware/dda/alpha.py) over the first cycles of the FC-3
pull-up, its A/D words changing cycle by cycle.
"""

from __future__ import annotations

import functools
import random

import pytest
from hypothesis import given, settings, strategies as st

from alpha69.isa.dda.tables import CYCLE_CLOCKS
from alpha69.sim.engines.dda.common import first_difference
from alpha69.sim.engines.dda.gates import DDAGatesEngine
from alpha69.sim.engines.lanes import sites
from alpha69.sim.engines.lanes.dda import DDALaneEngine
from alpha69.sim.engines.lanes.reference import fault_reference, reference_engine
from alpha69.sim.loop.flights import FlightSpec, fly
from alpha69.sim.machines import machine
from alpha69.sim.machines.dda.fly import ad_events, reset_point

from dda_strategies import ad_schedules, programs

CYCLES = 24              # 23 computing cycles of the patch after the load cycle


def _same(want, got, what=""):
    diff = first_difference(want, got)
    assert diff is None, f"{what}: {diff}"


@pytest.fixture(scope="module")
def lanes():
    eng = DDALaneEngine(lanes=64)
    eng.CHUNK = 7            # several calls a run, the last one shorter (read wrong once)
    eng.prepare()
    return eng


@functools.lru_cache(maxsize=1)
def patch():
    """The alpha patch at the flight's reset point and its A/D words over ``CYCLES``."""
    raw = fly(FlightSpec(3, "pullup", 0.2))
    p, cp = machine("dda").program().patch(reset_point(raw))
    return cp.program, dict(cycles=CYCLES, ad=ad_events(p, raw, CYCLES + 1))


def _cases():
    @st.composite
    def case(draw):
        cycles = draw(st.integers(1, 4))
        return {"program": draw(programs()), "cycles": cycles, "ad": draw(ad_schedules(cycles))}
    return case()


@settings(max_examples=8)
@given(case=_cases())
def test_random_patches_per_lane_inputs(dda_verilator, lanes, case):
    rng = random.Random(case["cycles"] * 7 + len(case["ad"]))
    ads = [[(c, ch, v if lane == 0 else rng.randrange(-(1 << 19), 1 << 19))
            for c, ch, v in case["ad"]] for lane in range(64)]
    got = lanes.run(case["program"], cycles=case["cycles"], ad=ads if case["ad"] else ())
    assert got[0].records
    for lane in (0, 1, 40, 63):
        want = dda_verilator.run(case["program"], cycles=case["cycles"], ad=ads[lane])
        _same(want, got[lane], f"lane {lane}")


def test_alpha_patch_all_lanes_with_reloads(dda_verilator, lanes):
    program, args = patch()
    args = dict(args, reload={5, 11})
    want = dda_verilator.run(program, **args)
    got = lanes.run(program, **args)
    for lane in (0, 31, 63):
        _same(want, got[lane], f"lane {lane}")


def test_output_stuck_at_sample(lanes):
    """Output faults (every cell kind, both values of the whole-word memory's shift enable) in
    one pass, each lane equal to DDAGatesEngine(fault_site=...)."""
    program, args = patch()
    d = lanes.design
    enable = next(s.shift for s in d.shifts if s.shift is not None)      # whole words' shift
    channel = next(c.site for c in d.cells if c.out == enable)
    rng = random.Random(5)
    picked = rng.sample(range(1, len(d.cells) + 1), 45)
    faults = [None, ("out", channel, 0), ("out", channel, 1)] + [
        ("out", s, rng.randrange(2)) for s in picked]
    assert len({d.cells[s - 1].kind for s in picked}) >= 8
    got = lanes.run(program, faults=faults, **args)
    one = DDAGatesEngine(faults=True)
    differ = 0
    for lane, f in enumerate(faults):
        one.fault_site = (f[1], f[2]) if f else (0, 0)
        try:
            want = one.run(program, **args)
        except RuntimeError as e:            # no record at a word boundary: the lane says so
            assert got[lane].error == str(e), (lane, f)
            differ += 1
            continue
        assert got[lane].error is None
        _same(want, got[lane], f"lane {lane} fault {f}")
        differ += lane > 0 and first_difference(got[0], got[lane]) is not None
    assert differ > 10
    # the whole-word ring with room for two lag groups: lanes past them are realigned
    tight = DDALaneEngine(lanes=64)
    tight.defines, tight.CHUNK = ("RING_GROUPS=2",), 7
    for lane, other in enumerate(tight.run(program, faults=faults, **args)):
        _same(got[lane], other, f"lane {lane} fault {faults[lane]}, two lag groups")


def _pin_sample(d, per_kind, rng):
    kinds = {"branch": [], "single": [], "dff_D": [], "dff_C": []}
    for k, (site, pin) in enumerate(sites.pin_sites(d), start=1):
        c = d.cells[site - 1]
        kinds["dff_" + pin if c.kind == "DFF" else
              "branch" if sites.point_of_pin(d, site, pin)[0] == "pin" else "single"].append(k)
    return {kind: rng.sample(ks, per_kind) for kind, ks in kinds.items()}


def test_pins_and_flips_equal_the_one_fault_engine(lanes):
    program, args = patch()
    d = lanes.design
    rng = random.Random(31)
    end = CYCLES * CYCLE_CLOCKS
    when = lambda: rng.randrange(CYCLE_CLOCKS, end - CYCLE_CLOCKS)
    pins = _pin_sample(d, 5, rng)
    flat = [(k, rng.randrange(2)) for ks in pins.values() for k in ks]
    flips = ([(("dff", c.site), when()) for c in rng.sample(d.dffs, 6)]
             + [(("mem", "increments.storage", rng.randrange(64), b), when())
                for b in (0, 0, 0, 0, 0, 1, 2)]     # bit 0 (the increment's sign) shows most
             + [(("shift", name, rng.randrange(length)), when())
                for name, length in (("y_memory", 960), ("r_memory", 960),
                                     ("generator.whole_words", 300)) for _ in range(4)]
             + [(("shift", "y_memory", 959), when()), (("shift", "r_memory", 0), when())])
    text, mos, numbers = fault_reference(lanes.text, lanes.mos, d, [k for k, _ in flat], flips)
    ref = reference_engine("dda", text, mos)
    faults = [None] + [("pin", k, v) for k, v in flat] + [("flip", t, c) for t, c in flips]
    values = [v for _, v in flat] + [0] * len(flips)
    got = lanes.run(program, faults=faults, **args)
    seen = {}
    for lane, (f, site, v) in enumerate(zip(faults[1:], numbers, values), start=1):
        ref.fault_site = (site, v)
        try:
            want = ref.run(program, **args)
        except RuntimeError as e:
            assert got[lane].error == str(e), (lane, f)
            continue
        assert got[lane].error is None, (lane, f)
        _same(want, got[lane], f"lane {lane} fault {f}")
        kind = f[0] if f[0] == "pin" else f[1][0] + ("" if f[1][0] == "dff" else f[1][1])
        seen[kind] = seen.get(kind, 0) + (first_difference(got[0], got[lane]) is not None)
    assert all(seen.get(k) for k in ("dff", "memincrements.storage", "shifty_memory",
                                     "shiftr_memory", "shiftgenerator.whole_words")), seen
    assert seen["pin"] > len(flat) // 4, seen


def test_collapsed_faults_behave_alike(lanes):
    program, args = patch()
    d = lanes.design
    classes = {}
    for f, r in sites.collapse(d).items():
        classes.setdefault(r, []).append(f)
    big = [sorted(m, key=repr) for m in classes.values() if len(m) > 1]
    random.Random(4).shuffle(big)
    lane_faults, groups = [None], []
    for members in big:
        if len(lane_faults) + len(members) > 64:
            continue
        groups.append(range(len(lane_faults), len(lane_faults) + len(members)))
        lane_faults += members
    got = lanes.run(program, faults=lane_faults, **args)
    for g in groups:
        for lane in g[1:]:
            _same(got[g[0]], got[lane], f"{lane_faults[g[0]]} vs {lane_faults[lane]}")
            assert got[g[0]].error == got[lane].error
    assert len(groups) > 15
    assert sum(first_difference(got[0], got[g[0]]) is not None for g in groups) > 5
