"""The gate lanes' flip targets by the RTL's names (report Section V.4.1: an upset of either
machine's state; docs/interpretations.md R3): the one ``--inject`` language of the RTL engines
(``ff:NAME:CLOCK:BIT``, ``mem:NAME:WORD:CLOCK:BIT``, ``rtl.upset_names``) spoken by the lane
engine, so a campaign's upset is written as text the RTL engines run again.

The mapping is read from the two texts, never from a list kept by hand:

- a flip-flop of the netlist (``DFF \\arith.acc.g40 (.Q(accumulator[4]))``) is the register bit
  its Q net is: the Q net's name (a top port, or a flattened ``\\path.wire [bit]``) is found in
  the exported RTL Verilog (``rtl.export.verilog_text``, the text the netlist was synthesised
  from) and followed through its ``assign`` aliases and port connections to the bit of the one
  register (a variable assigned at a clock edge) of that net, named as ``rtl.state`` names it;
- a memory array of the netlist (``\\scratchpad.storage``) is the memory of the same flattened
  name, word for word and bit for bit (its width and depth checked);
- a MOS shift register part (``y_memory``) is its module's register ``bits``: lane bit ``i`` is
  the register's bit ``i`` (position 0 the head), which ``mem:y_memory:UNIT:CLOCK:BIT`` reaches
  through ``rtl.dda.shiftmem.ShiftView`` at that clock.

A register bit no flip-flop holds (synthesis removed it as constant, or merged it with another
of the same logic) has no lane target: its text is refused in one line (``missing``); a
flip-flop of a read-only register (the DDA's D/A map) or whose net names no register is no
target either (``read_only``, ``unnamed``). ``parts`` lists every name with the bits it has on
the lanes, for drawing upsets by share of state.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from alpha69.errors import UserError, clip
from alpha69.rtl import upset_names
from alpha69.rtl.export import verilog_text
from alpha69.rtl.state import clocked_variables, verilator_names
from alpha69.rtl.synth.netlist import cells
from alpha69.sim.engines.lanes import sites
from alpha69.sim.engines.lanes.runtime import RTL as MACHINES, design_of, netlist_texts

__all__ = ["Part", "LaneTargets", "lane_targets"]

_MODULE = re.compile(r"^module \\?(\S+?) ?\((.*?)^endmodule", re.M | re.S)
_DECL = re.compile(r"^\s*(?:input|output|inout|wire|reg)\s+(?:\[(\d+):(\d+)\]\s+)?"
                   r"(\\\S+|[A-Za-z_][\w$]*)\s*(\[\d+:\d+\])?\s*[;=]", re.M)
_INST = re.compile(r"^  (\\\S+|[A-Za-z_][\w$.]*)\s+(\\\S+|[A-Za-z_][\w$]*)\s*\(\n(.*?)^  \);",
                   re.M | re.S)
_PORT = re.compile(r"^\s*\.(\\\S+|\w+)\s*\((.*)\),?\s*$", re.M)
_ASSIGN = re.compile(r"^  assign (.*?) = (.*?);\s*$", re.M)
_TOKEN = re.compile(r"\s*(\\\S+|[A-Za-z_][\w$]*|\d+'[hbd][0-9a-fA-FxXzZ]+|\d+|[\[\]:{},])")


@dataclass(frozen=True)
class Part:
    """One name of the machine's state on the lanes: ``bits`` of it have a lane target;
    ``role``: "flip-flops", "ram" (a memory the machine writes), "input" (the A/D words),
    "shift register", or "check" (the DDA's check port, a simulation-only register)."""
    name: str
    kind: str
    role: str
    width: int
    words: int
    bits: int


def _tokens(expr: str):
    pos, out = 0, []
    expr = expr.strip()
    while pos < len(expr):
        m = _TOKEN.match(expr, pos)
        if not m:
            return None                       # an operator: not an alias
        out.append(m.group(1))
        pos = m.end()
    return out


def _bits(expr: str, width_of) -> list | None:
    """Bit keys ``(wire, index)`` (or None for a constant bit) of an alias expression, lsb
    first; None if the expression computes something."""
    toks = _tokens(expr)
    if not toks:
        return None
    pos = 0

    def term():
        nonlocal pos
        t = toks[pos]
        pos += 1
        if t == "{":
            parts = [term()]
            while toks[pos] == ",":
                pos += 1
                parts.append(term())
            pos += 1                          # "}"
            return [b for p in reversed(parts) for b in p]
        if "'" in t:
            return [None] * int(t.split("'")[0])
        name = t[1:] if t.startswith("\\") else t
        lo, hi = width_of(name)
        if pos < len(toks) and toks[pos] == "[":
            hi = lo = int(toks[pos + 1])
            pos += 2
            if toks[pos] == ":":
                lo = int(toks[pos + 1])
                pos += 2
            pos += 1                          # "]"
        return [(name, i) for i in range(lo, hi + 1)]
    try:
        out = term()
    except (IndexError, ValueError):
        return None
    return out if pos == len(toks) else None


class _Aliases:
    """The exported RTL's nets: every bit ``(module path, wire, index)`` joined with the bits it
    is the same net as (an ``assign`` of an alias, a port connection)."""

    def __init__(self, text: str):
        self.parent: dict = {}
        bodies = {m.group(1): m.group(2) for m in _MODULE.finditer(text)}
        self.widths = {mod: {self._name(m.group(3)): (int(m.group(2) or 0), int(m.group(1) or 0))
                             for m in _DECL.finditer(body) if not m.group(4)}
                       for mod, body in bodies.items()}
        self.children: dict = {}               # path -> {instance name: child path}
        self.module_of = {"": "top"}
        todo = [("", "top")]
        while todo:
            path, mod = todo.pop()
            body = bodies[mod]
            kids = self.children.setdefault(path, {})
            width = lambda n, mod=mod: self.widths[mod].get(n, (0, 0))
            for m in _ASSIGN.finditer(body):
                lhs, rhs = _bits(m.group(1), width), _bits(m.group(2), width)
                if lhs and rhs and len(lhs) == len(rhs):
                    for a, b in zip(lhs, rhs):
                        if a is not None and b is not None:
                            self.union((path,) + a, (path,) + b)
            for m in _INST.finditer(body):
                child_mod, inst = self._name(m.group(1)), self._name(m.group(2))
                if child_mod not in bodies:
                    continue
                child = f"{path}.{inst}" if path else inst
                kids[inst] = child
                self.module_of[child] = child_mod
                todo.append((child, child_mod))
                cwidth = lambda n, cm=child_mod: self.widths[cm].get(n, (0, 0))
                for p in _PORT.finditer(m.group(3)):
                    outer, inner = _bits(p.group(2), width), _bits(self._name(p.group(1)), cwidth)
                    if outer and inner and len(outer) == len(inner):
                        for a, b in zip(outer, inner):
                            if a is not None and b is not None:
                                self.union((path,) + a, (child,) + b)

    @staticmethod
    def _name(s: str) -> str:
        return s.strip().lstrip("\\")

    def find(self, k):
        while self.parent.get(k, k) != k:
            self.parent[k] = self.parent.get(self.parent[k], self.parent[k])
            k = self.parent[k]
        return k

    def union(self, a, b):
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[ra] = rb

    def split(self, flat: str) -> tuple[str, str]:
        """A flattened name (``arith.mq$53.lsb``) as (instance path, wire)."""
        path, rest = "", flat
        while True:
            for inst, child in self.children.get(path, {}).items():
                if rest.startswith(inst + "."):
                    path, rest = child, rest[len(inst) + 1:]
                    break
            else:
                return path, rest

    def key(self, flat_expr: str) -> tuple | None:
        """The net bit ``(path, wire, index)`` of a netlist net (``\\index.ea [7]``)."""
        m = re.fullmatch(r"\\?(\S+?)\s*(?:\[(\d+)\])?", flat_expr.strip())
        if not m:
            return None
        path, wire = self.split(m.group(1))
        lo = self.widths[self.module_of[path]].get(wire, (0, 0))[0]
        return (path, wire, int(m.group(2)) if m.group(2) is not None else lo)


def _netlist_names(text: str) -> dict:
    """Each net bit ``(name, index)`` of the netlist's top module -> every name of its net (its
    ``assign`` aliases: synthesis may give a register's flip-flop a comb signal's name and
    alias the register's port to it, ``assign word_count[5] = \\timing.servo``)."""
    body = next(m.group(2) for m in _MODULE.finditer(text) if m.group(1) == "top")
    widths = {_Aliases._name(m.group(3)): (int(m.group(2) or 0), int(m.group(1) or 0))
              for m in _DECL.finditer(body) if not m.group(4)}
    width = lambda n: widths.get(n, (0, 0))
    classes: dict = {}
    for m in _ASSIGN.finditer(body):
        lhs, rhs = _bits(m.group(1), width), _bits(m.group(2), width)
        if lhs and rhs and len(lhs) == len(rhs):
            for a, b in zip(lhs, rhs):
                if a is not None and b is not None:
                    joined = classes.get(a, {a}) | classes.get(b, {b})
                    for k in joined:
                        classes[k] = joined
    return classes


class LaneTargets:
    """The lane engine's flip targets of ``machine`` ("wnc" or "dda") by the RTL's names
    (``netlist_text``/``mos_text``: default the project's synthesis, as the lane engine's)."""

    def __init__(self, machine: str, netlist_text: str | None = None, mos_text: str | None = None):
        if machine not in MACHINES:
            raise ValueError(f"no machine {machine!r}")
        self.machine = MACHINES[machine]
        if netlist_text is None:
            netlist_text, default_mos = netlist_texts(machine)
            mos_text = default_mos if mos_text is None else mos_text
        self.design = d = design_of(netlist_text, mos_text or "")
        rtl_text = verilog_text(self.machine)
        al = _Aliases(rtl_text)
        names = verilator_names(self.machine, rtl_text)      # target -> (module, variable)
        by_var = {(mod, var): t for t, (mod, var) in names.items()}
        path_of = {mod: path for path, mod in al.module_of.items()}
        table = upset_names.names(self.machine)
        targets = {n.target: n for n in table.values()}
        # every register bit of the RTL, read-only ones too: its net class -> (target, bit)
        register_of: dict = {}
        for mod, var in clocked_variables(rtl_text):
            if mod not in path_of or var not in al.widths[mod]:
                continue                      # a memory (no packed width of its own)
            lo, hi = al.widths[mod][var]
            for i in range(lo, hi + 1):
                register_of[al.find((path_of[mod], var, i))] = (by_var.get((mod, var)),
                                                                f"{path_of[mod]}.{var}", i - lo)
        self.dff: dict[int, tuple[str, int]] = {}        # site -> (target, bit)
        self.read_only: dict[int, str] = {}               # site -> the register's Verilog name
        self.unnamed: list[int] = []
        q_of = {c.name: c.pins.get("Q", "") for c in cells(netlist_text) if c.kind == "DFF"}
        aliases = _netlist_names(netlist_text)
        self.merged: dict[int, list] = {}                 # site -> the register bits it holds
        for c in d.dffs:
            q = _bits(q_of.get(c.name, ""), lambda n: (0, 0))
            hits = set()
            for name, i in (aliases.get(q[0], {q[0]}) if q and len(q) == 1 and q[0] else ()):
                key = al.key(f"{name} [{i}]")
                hit = register_of.get(al.find(key)) if key else None
                if hit is not None:
                    hits.add(hit)
            if not hits:
                self.unnamed.append(c.site)
            elif len(hits) > 1:                           # one flip would be two bits' flip
                self.merged[c.site] = sorted(hits, key=repr)
            else:
                (hit,) = hits
                if hit[0] is None or hit[0] not in targets:
                    self.read_only[c.site] = f"{hit[1]}[{hit[2]}]"
                else:
                    self.dff[c.site] = (hit[0], hit[2])
        self._site = {v: k for k, v in self.dff.items()}
        self.missing = [(n.target, b) for n in table.values() if n.kind == "ff"
                        for b in range(n.width) if (n.target, b) not in self._site]
        # memories and shift registers, by their flattened names
        self.mem: dict[str, str] = {}                     # netlist array -> target
        for m in d.memories:
            path, var = al.split(m.name)
            t = by_var.get((al.module_of.get(path), var))
            if t in targets:
                n = targets[t]
                if (n.words, n.width) != (m.depth, m.width):
                    raise ValueError(f"memory {m.name} of the netlist is {m.depth} x {m.width}, "
                                     f"the RTL's {t} {n.words} x {n.width}")
                self.mem[m.name] = t
        self.shift: dict[str, str] = {}                   # shift part -> its register
        for sh in d.shifts:
            t = by_var.get((al.module_of.get(al.split(sh.name + ".bits")[0]), "bits"))
            if t in targets and targets[t].bits == sh.length:
                self.shift[sh.name] = t
        self._array = {t: a for a, t in self.mem.items()}
        self._part = {t: s for s, t in self.shift.items()}
        roles = {g.name: g.role for g in sites.state_groups(d)}
        self._roles = {t: roles[a] for a, t in self.mem.items()}

    # --- both ways ---------------------------------------------------------------------------

    def lane_target(self, upset) -> tuple:
        """The lane flip target of an engine form ``(clock, target, word, bit)``; one line if
        the lanes have no such bit."""
        clock, target, word, bit = upset
        if target in self._part:
            return ("shift", self._part[target], bit)
        if target in self._array:
            return ("mem", self._array[target], word, bit)
        site = self._site.get((target, bit))
        if site is None:
            text = upset_names.text_of(self.machine, (max(clock, 0), target, word, bit))
            raise UserError(f"--inject {clip(text)!r}: synthesis removed bit {bit} of {target} "
                            "(a constant, or merged with a flip-flop of the same logic): the "
                            "gate lanes have no flip-flop for it")
        return ("dff", site)

    def engine_form(self, target: tuple, clock: int) -> tuple[int, str, int, int]:
        """The RTL engines' form of the lane flip target ``target`` at ``clock``."""
        kind = target[0]
        if kind == "dff":
            if target[1] not in self.dff:
                why = ("a read-only register, " + self.read_only[target[1]]
                       if target[1] in self.read_only else "no register of the RTL")
                raise ValueError(f"flip-flop {target[1]} is {why}")
            t, bit = self.dff[target[1]]
            return (clock, t, 0, bit)
        if kind == "mem":
            if target[1] not in self.mem:
                raise ValueError(f"memory {target[1]} is not state an upset flips (read-only)")
            return (clock, self.mem[target[1]], target[2], target[3])
        if kind == "shift" and target[1] in self.shift:
            return (clock, self.shift[target[1]], 0, target[2])
        raise ValueError(f"unknown flip target {target!r}")

    def flip(self, text: str, words=None) -> tuple:
        """``--inject TEXT`` (``ff:``/``mem:``; ``words``: WORD names, ``rtl.upset_names``) as
        the lane engine's fault spec ``("flip", target, clock)``."""
        return self.flip_of(upset_names.parse(self.machine, text, words))

    def flip_of(self, upset) -> tuple:
        """An engine form as the lane engine's fault spec (the lanes start at clock 0)."""
        if upset[0] < 0:
            raise UserError(f"--inject {clip(upset_names.text_of(self.machine, upset))!r} at "
                            f"clock {upset[0]}: the gate lanes take CLOCK >= 0")
        return ("flip", self.lane_target(upset), upset[0])

    def text(self, spec: tuple) -> str:
        """The ``--inject`` text of a lane fault spec ``("flip", target, clock)``."""
        _, target, clock = spec
        return upset_names.text_of(self.machine, self.engine_form(target, clock))

    # --- the state, for draws by share -------------------------------------------------------

    def parts(self, roles=None) -> list[Part]:
        """Every name of the machine's state with the bits it has on the lanes (``roles``:
        only those, see :class:`Part`)."""
        out = []
        for n in upset_names.names(self.machine).values():
            if n.shift is not None:
                role = "shift register"
            elif n.kind == "mem":
                role = self._roles.get(n.target, "ram")
            else:
                unit = self.machine.units.get(self.machine.unit_of(n.module), ("", "logic"))
                role = "check" if unit[1] == "check" else "flip-flops"
            bits = n.bits if n.kind == "mem" else sum((n.target, b) in self._site
                                                      for b in range(n.width))
            if bits and (roles is None or role in roles):
                out.append(Part(n.name, n.kind, role, n.width, n.words, bits))
        return out

    def state_size(self, roles=None) -> int:
        return sum(p.bits for p in self.parts(roles))

    def state_bit(self, i: int, clock: int, roles=None) -> tuple[int, str, int, int]:
        """State bit ``i`` of ``state_size(roles)`` at ``clock`` as an engine form (a uniform
        ``i`` hits each part by its share): ``flip_of`` gives its lane spec, ``text_of`` in
        ``rtl.upset_names`` its text."""
        table = upset_names.names(self.machine)
        for p in self.parts(roles):
            if i < p.bits:
                n = table[p.name]
                if n.kind == "mem":
                    return upset_names.resolve(n, i // n.width, i % n.width, clock)
                bit = [b for b in range(n.width) if (n.target, b) in self._site][i]
                return (clock, n.target, 0, bit)
            i -= p.bits
        raise ValueError(f"no state bit {i}")


@functools.lru_cache(maxsize=4)
def lane_targets(machine: str) -> LaneTargets:
    """The mapping of ``machine``'s project netlist (cached: it reads two texts)."""
    return LaneTargets(machine)
