"""Per-lane fault specifications of the lane engine and what they compile to (docs/gates.md).

A lane's entry is ``None`` (fault-free), one spec or a list of specs:

- ``("out", site, value)``: output of cell ``site`` (``rtl.synth.faults`` numbering) stuck at
  ``value``; the same fault as ``GatesEngine(fault_site=(site, value))``;
- ``("pin", k, value)``: input pin site ``k`` (``sites.pin_sites``) stuck at ``value``;
- ``("flip", target, clock)``: the bit ``target`` inverted after the clock edge that ends run
  clock ``clock`` (the harness's clock count, 0-based): ``("dff", site)``,
  ``("mem", name, word, bit)`` (a memory array, e.g. ``scratchpad.storage``) or
  ``("shift", name, bit)`` (a MOS shift register's logical bit, e.g. ``y_memory``).

``plan(design, lanes_faults, lanes)`` returns the injection points to compile (stuck-at
faults only; flips need no code), the masks ``fa``/``fo`` per point and the flip schedule.
"""

from __future__ import annotations

from dataclasses import dataclass

from alpha69.sim.engines.lanes.netlist import Design
from alpha69.sim.engines.lanes.sites import pin_sites, point_of_output, point_of_pin

__all__ = ["Plan", "plan", "normalise"]


def normalise(entry) -> list:
    if entry is None:
        return []
    if isinstance(entry, tuple) and entry and isinstance(entry[0], str):
        return [entry]
    return list(entry)


@dataclass
class Plan:
    points: list              # injection points to compile (sorted, deterministic)
    fa: list                  # per point: lane mask (python int) of the and-mask's zeros
    fo: list                  # per point: lanes forced to 1 (clock points: lanes held)
    flips: list               # (clock, kind, a, b, lane mask)


def plan(d: Design, faults: list, lanes: int, points: list | None = None) -> Plan:
    """``points``: the points a library was compiled with (a generic build); default: just
    those the faults need."""
    pins = pin_sites(d)
    want: dict = {}
    flips = []
    dff_index = {c.site: k for k, c in enumerate(d.dffs)}
    mem_index = {m.name: i for i, m in enumerate(d.memories)}
    shift_index = {s.name: i for i, s in enumerate(d.shifts)}
    for lane, entry in enumerate(faults):
        if lane >= lanes:
            raise ValueError(f"{len(faults)} fault entries for {lanes} lanes")
        for spec in normalise(entry):
            kind = spec[0]
            if kind in ("out", "pin"):
                _, k, value = spec
                if kind == "out":
                    if not 1 <= k <= len(d.cells):
                        raise ValueError(f"no output site {k}")
                    pt = point_of_output(d, k)
                else:
                    if not 1 <= k <= len(pins):
                        raise ValueError(f"no pin site {k}")
                    pt = point_of_pin(d, *pins[k - 1])
                a, o = want.setdefault(pt, [0, 0])
                want[pt] = [a | 1 << lane, o | (int(value) & 1 or pt[0] == "clk") << lane]
            elif kind == "flip":
                _, target, clock = spec
                if target[0] == "dff":
                    flips.append((int(clock), 0, dff_index[target[1]], 0, 1 << lane))
                elif target[0] == "mem":
                    i = mem_index[target[1]]
                    m = d.memories[i]
                    if not (0 <= target[2] < m.depth and 0 <= target[3] < m.width):
                        raise ValueError(f"no bit {target[2:]} in {m.name}")
                    flips.append((int(clock), 1, i, target[2] << 8 | target[3], 1 << lane))
                elif target[0] == "shift":
                    i = shift_index[target[1]]
                    if not 0 <= target[2] < d.shifts[i].length:
                        raise ValueError(f"no bit {target[2]} in {target[1]}")
                    flips.append((int(clock), 2, i, target[2], 1 << lane))
                else:
                    raise ValueError(f"unknown flip target {target!r}")
            else:
                raise ValueError(f"unknown fault kind {kind!r}")
    if points is None:
        points = sorted(want, key=repr)
    missing = [pt for pt in want if pt not in set(points)]
    if missing:
        raise ValueError(f"the library has no injection point for {missing[:3]}")
    full = (1 << lanes) - 1
    fa = [full & ~want.get(pt, [0, 0])[0] for pt in points]
    fo = [want.get(pt, [0, 0])[1] for pt in points]
    flips.sort(key=lambda f: f[0])
    return Plan(list(points), fa, fo, flips)
