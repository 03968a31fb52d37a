"""Fault sites of the lane engine (the TTL logic of the netlist; report Sections V.3/V.4) and
the injection points the generated code needs for them.

Numbering (stable, derived from the netlist text alone):

- output site ``k`` (1-based): the output (Y, or Q of a DFF) of the k-th cell in netlist
  order, the numbering of ``rtl.synth.faults`` (``GatesEngine(fault_site=(k, v))``);
- pin site ``k`` (1-based): the k-th input pin of all cells, cells in netlist order, each
  cell's pins in the order A, B, C, D, S (gates) and C, D (DFF: clock, data); see
  :func:`pin_sites`.

Injection points (what the generated C++ applies masks at):

- ``("stem", slot)``: the net itself, seen by every reader; a cell's output fault, and a pin
  fault on a net with exactly one reader (cell pin, memory port, MOS part or top port), which
  is then the same fault;
- ``("pin", site, pin)``: one reader's view of a net with several readers (a fanout branch);
- ``("clk", site)``: a DFF's clock pin (stuck at 0 or at 1 alike: the flip-flop never clocks
  again and keeps its value).
"""

from __future__ import annotations

from dataclasses import dataclass

from alpha69.sim.engines.lanes.netlist import Design

__all__ = ["pin_sites", "point_of_output", "point_of_pin", "all_points", "describe_pin",
           "describe", "stuck_at_faults", "collapse", "StateGroup", "state_groups",
           "state_size", "state_bit"]


def pin_sites(d: Design) -> list[tuple[int, str]]:
    """Pin site k (1-based) is ``pin_sites(d)[k - 1]`` = (cell site, pin)."""
    return [(c.site, p) for c in d.cells for p in c.ins]


def point_of_output(d: Design, site: int) -> tuple:
    return ("stem", d.cells[site - 1].out)


def point_of_pin(d: Design, site: int, pin: str) -> tuple:
    c = d.cells[site - 1]
    if c.kind == "DFF" and pin == "C":
        return ("clk", site)
    s = c.ins[pin]
    if len(d.readers.get(s, ())) == 1:
        return ("stem", s)
    return ("pin", site, pin)


def all_points(d: Design) -> list[tuple]:
    """Every injection point the generic build carries: a stem for every driven net, a branch
    for every pin of a net with several readers, a clock hold for every DFF."""
    pts = [("stem", s) for s in range(2, d.nslots)]
    for c in d.cells:
        for p, s in c.ins.items():
            pt = point_of_pin(d, c.site, p)
            if pt[0] != "stem":
                pts.append(pt)
    return pts


def describe_pin(d: Design, k: int) -> str:
    site, pin = pin_sites(d)[k - 1]
    c = d.cells[site - 1]
    return f"{c.kind} {c.name} pin {pin} ({d.names[c.ins[pin]]})"


def describe(d: Design, fault: tuple) -> str:
    """One line naming a stuck-at fault ``("out", k, v)`` / ``("pin", k, v)``."""
    kind, k, v = fault
    if kind == "out":
        c = d.cells[k - 1]
        return f"{c.kind} {c.name} output {'Q' if c.kind == 'DFF' else 'Y'} stuck at {v}"
    return f"{describe_pin(d, k)} stuck at {v}"


def stuck_at_faults(d: Design) -> list[tuple]:
    """Every stuck-at fault: each cell output and each input pin, at 0 and at 1."""
    return ([("out", c.site, v) for c in d.cells for v in (0, 1)]
            + [("pin", k, v) for k in range(1, len(pin_sites(d)) + 1) for v in (0, 1)])


@dataclass(frozen=True)
class StateGroup:
    """A part of the machine's state that a flip can hit: all flip-flops (``kind`` "dff"), one
    memory array ("mem") or one MOS shift register ("shift"); ``bits`` of it. ``role``:
    "flip-flops", "ram" (written by the machine), "rom" (written only through the load port:
    the program and constants), "input" (written only by the harness: the A/D words) or
    "shift register"."""
    kind: str
    name: str
    role: str
    bits: int
    width: int = 1            # a memory's word width (bit i is word i // width, bit i % width)
    sites: tuple = ()         # the DFFs' cell sites (kind "dff")

    def target(self, i: int) -> tuple:
        """Bit ``i`` (0 <= i < bits) as a flip target of ``faults`` (``("flip", target, clock)``)."""
        if not 0 <= i < self.bits:
            raise ValueError(f"{self.name} has {self.bits} bits, not bit {i}")
        if self.kind == "dff":
            return ("dff", self.sites[i])
        if self.kind == "mem":
            return ("mem", self.name, i // self.width, i % self.width)
        return ("shift", self.name, i)


def _memory_role(d: Design, m) -> str:
    """"ram" if a write enable depends on the machine's state, else "rom" or "input" (its
    writes come from the top inputs alone: the load port, or the harness's A/D port)."""
    driver = {c.out: c for c in d.gates}
    state = {c.out for c in d.dffs} | {s for sh in d.shifts for s in [sh.dout, *sh.tail, *sh.peek]}
    state |= {s for mm in d.memories for p in mm.reads for s in p.data}
    names, seen, todo = set(), set(), [p.en for p in m.writes]
    while todo:
        s = todo.pop()
        if s in seen:
            continue
        seen.add(s)
        if s in state:
            return "ram"
        if s in driver:
            todo += list(driver[s].ins.values())
        else:
            names |= {p for p, slots in d.inputs.items() if s in slots}
    return "rom" if any("load" in n for n in names) else "input"


def state_groups(d: Design) -> list[StateGroup]:
    """The machine's state bits, in groups: the flip-flops, each memory, each shift register."""
    out = [StateGroup("dff", "flip-flops", "flip-flops", len(d.dffs),
                      sites=tuple(c.site for c in d.dffs))]
    out += [StateGroup("mem", m.name, _memory_role(d, m), m.depth * m.width, m.width)
            for m in d.memories]
    out += [StateGroup("shift", sh.name, "shift register", sh.length) for sh in d.shifts]
    return out


def state_size(d: Design, roles=None) -> int:
    """How many state bits there are (of the ``roles`` given; default all)."""
    return sum(g.bits for g in state_groups(d) if roles is None or g.role in roles)


def state_bit(d: Design, i: int, roles=None) -> tuple:
    """State bit ``i`` of ``state_size(d, roles)`` as a flip target: a uniform draw of ``i``
    hits each part by its share of the state."""
    for g in state_groups(d):
        if roles is not None and g.role not in roles:
            continue
        if i < g.bits:
            return g.target(i)
        i -= g.bits
    raise ValueError(f"no state bit {i}")


# input value that decides a gate's output alone, and the output it forces
_CONTROLLING = {"AND2": (0, 0), "NAND2": (0, 1), "NAND3": (0, 1), "NAND4": (0, 1),
                "NOR2": (1, 0)}


def collapse(d: Design) -> dict:
    """Equivalence classes of the stuck-at faults ``("out", k, v)`` / ``("pin", k, v)``:
    fault -> its class representative. Rules (each gives identical behaviour in every lane at
    every clock, so one simulation covers the class):

    1. a pin fault on a net with exactly one reader is the net's stem fault; where the net is
       a cell's output, that is the driver's output fault;
    2. INV: input stuck at v == output stuck at ~v;
    3. AND/NAND/NOR: an input stuck at the controlling value == the output stuck at the value
       it forces (AND 0->0, NAND 0->1, NOR 1->0);
    4. AOI22: A and B stuck at 0 are one fault (the term A.B is 0), C and D likewise;
    5. a DFF's clock pin stuck at 0 == stuck at 1 (the flip-flop never clocks again).
    """
    driver = {c.out: c.site for c in d.cells}
    rep: dict = {}
    for k, (site, pin) in enumerate(pin_sites(d), start=1):
        c = d.cells[site - 1]
        s = c.ins[pin]
        for v in (0, 1):
            f = ("pin", k, v)
            single = len(d.readers.get(s, ())) == 1 and not (c.kind == "DFF" and pin == "C")
            if c.kind == "INV":
                rep[f] = ("out", site, 1 - v)
            elif c.kind in _CONTROLLING and v == _CONTROLLING[c.kind][0]:
                rep[f] = ("out", site, _CONTROLLING[c.kind][1])
            elif single and s in driver:
                rep[f] = ("out", driver[s], v)
            elif c.kind == "AOI22" and v == 0 and pin in "BD":
                rep[f] = ("pin", k - 1, 0)             # A (or C) of the same cell
            elif c.kind == "DFF" and pin == "C" and v == 1:
                rep[f] = ("pin", k, 0)
            else:
                rep[f] = f
    for c in d.cells:
        for v in (0, 1):
            rep[("out", c.site, v)] = ("out", c.site, v)

    def root(f):
        while rep[f] != f:
            f = rep[f]
        return f
    return {f: root(f) for f in rep}
