"""Reading the flat gate-level netlist of ``rtl.synth.synthesise`` (``write_verilog -noattr
-noexpr`` over the 1969 TTL cells of ``cells.lib``) into the graph the lane-parallel code
generator needs: every net bit becomes a *slot* (one lane word per slot at run time).

What is modelled (the netlist's own parts, report Sections V.3/V.4 hardware):

- the TTL cells (``INV`` ... ``MUX2``, ``DFF``), numbered 1.. in netlist order exactly as
  ``rtl.synth.faults`` numbers its output fault sites;
- the memory arrays (the MOS memory parts: ``reg [W-1:0] \\m [D-1:0]``), their write ports
  (``always @(posedge clk) if (en) m[addr] <= data``, in source order) and asynchronous read
  ports (``assign out = m[addr]``);
- the MOS shift-register parts kept as RTL modules (the DDA's Y/R data memories and the
  whole-word memory, ``mos_modules_text``), recognised by their interface and checked against
  the one behaviour modelled: shift ``{din, bits[N-1:1]}`` when ``run`` (and ``shift``), clear on
  ``rst``, ``dout = bits[0]``, ``tail`` = the top word, ``peek`` = word ``peek_addr`` gated by
  ``peek_en``;
- ``assign`` aliases and constants; top-level ports.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

__all__ = ["Design", "Cell", "MemPort", "Memory", "Shift", "parse", "GATE_KINDS", "CONST0",
           "CONST1"]

GATE_KINDS = {"INV": "A", "NAND2": "AB", "NOR2": "AB", "AND2": "AB", "NAND3": "ABC",
              "NAND4": "ABCD", "AOI22": "ABCD", "XOR2": "AB", "MUX2": "ABS", "DFF": "CD"}
CONST0, CONST1 = 0, 1          # slots 0 and 1: the constants (all lanes 0 / all lanes 1)

_IDENT = r"(?:\\\S+|[A-Za-z_][\w$]*)"
_DECL = re.compile(r"^\s*(input|output|wire)\s+(?:\[(\d+):(\d+)\]\s+)?(" + _IDENT + r")\s*;",
                   re.M)
_MEMDECL = re.compile(r"^\s*reg \[(\d+):0\] (" + _IDENT + r")\s+\[(\d+):0\];", re.M)
_INST = re.compile(r"^  (" + _IDENT + r")\s+(" + _IDENT + r")\s+\((.*?)\n  \);", re.M | re.S)
_PIN = re.compile(r"^\s*\.(\w+)\((.*)\),?\s*$")
_ASSIGN = re.compile(r"^  assign (.*?) = (.*?);\s*$", re.M)
_WRITE = re.compile(r"^  always @\(posedge clk\) begin\n\s*if \((.*?)\)\n\s*(" + _IDENT +
                    r")\s*\[(.*?)\] <= (.*?);\n\s*end", re.M)
_MEMINIT = re.compile(r"^\s*(" + _IDENT + r")\s*\[(\d+)\] = (\d+)'h([0-9a-fA-F]+);", re.M)


@dataclass
class Cell:
    kind: str
    name: str
    site: int                 # 1-based, netlist order (rtl.synth.faults numbering)
    ins: dict                 # pin -> slot (pin order as GATE_KINDS)
    out: int                  # slot of Y (gates) or Q (DFF)


@dataclass
class MemPort:
    en: int | None            # write enable slot (None: read port)
    addr: list                # slots, lsb first
    data: list                # write: data slots; read: output slots


@dataclass
class Memory:
    name: str
    width: int
    depth: int
    writes: list = field(default_factory=list)
    reads: list = field(default_factory=list)
    init: dict = field(default_factory=dict)          # word -> value


@dataclass
class Shift:
    """One MOS shift-register part: ``length`` bits, ``word``-bit tail and peek words."""
    module: str
    name: str
    length: int
    word: int
    words: int                # peek-able words
    din: int
    shift: int | None         # shift-enable slot (None: shifts whenever run)
    run: int
    rst: int
    peek_en: int
    peek_addr: list
    dout: int | None
    tail: list                # slots (lsb first) of bits[length-word .. length-1]; may hold None
    peek: list


@dataclass
class Design:
    nslots: int
    names: list               # slot -> a readable net name
    inputs: dict              # port -> [slot] lsb first
    outputs: dict
    cells: list               # every TTL cell, netlist order
    memories: list
    shifts: list
    readers: dict = field(default_factory=dict)       # slot -> [(kind, index, pin)]

    @property
    def gates(self):
        return [c for c in self.cells if c.kind != "DFF"]

    @property
    def dffs(self):
        return [c for c in self.cells if c.kind == "DFF"]


class _Nets:
    """Net bits -> slots, through assign aliases (union-find over (name, bit) keys)."""

    def __init__(self):
        self.width: dict = {}          # name -> (msb, lsb)
        self.parent: dict = {}

    def find(self, k):
        while self.parent.get(k, k) != k:
            self.parent[k] = self.parent.get(self.parent[k], self.parent[k])
            k = self.parent[k]
        return k

    def union(self, a, b):
        ra, rb = self.find(a), self.find(b)
        if ra == rb:
            return
        if isinstance(ra, int):                       # a constant stays the root
            ra, rb = rb, ra
        self.parent[ra] = rb

    def bits(self, expr: str) -> list:
        """Bit keys of a net expression, lsb first: ids, selects, constants, ``{...}``."""
        expr = expr.strip()
        if expr.startswith("{"):
            assert expr.endswith("}"), expr
            out = []
            for part in reversed(_split_concat(expr[1:-1])):
                out += self.bits(part)
            return out
        m = re.fullmatch(r"(\d+)'([hbd])([0-9a-fA-FxXzZ]+)", expr)
        if m:
            n, base, digits = int(m.group(1)), m.group(2), m.group(3)
            if set(digits.lower()) <= {"x", "z"}:
                return ["x"] * n                      # undefined: Verilator's fast x is 0
            v = int(digits, {"h": 16, "b": 2, "d": 10}[base])
            return [CONST1 if v >> i & 1 else CONST0 for i in range(n)]
        m = re.fullmatch(r"(" + _IDENT + r")\s*(?:\[(\d+)(?::(\d+))?\])?", expr)
        assert m, f"cannot read net expression {expr!r}"
        name = m.group(1).lstrip("\\")
        msb, lsb = self.width.get(name, (0, 0))
        if m.group(2) is None:
            hi, lo = msb, lsb
        else:
            hi = int(m.group(2))
            lo = int(m.group(3)) if m.group(3) is not None else hi
        return [(name, i) for i in range(lo, hi + 1)]


def _split_concat(body: str) -> list:
    parts, depth, cur = [], 0, ""
    for ch in body:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += ch == "{"
        depth -= ch == "}"
        cur += ch
    parts.append(cur)
    return [p.strip() for p in parts]


def _top_body(text: str) -> str:
    at = text.index("module top(")
    return text[at:text.index("endmodule", at)]


def _mos_module(mos_text: str, module: str) -> dict:
    """The facts of one MOS shift-register module, checked against the modelled behaviour."""
    head = f"module \\{module} ("
    at = mos_text.index(head)
    body = mos_text[at:mos_text.index("endmodule", at)]
    n = int(re.search(r"reg \[(\d+):0\] bits\b", body).group(1)) + 1
    w = int(re.search(r"output \[(\d+):0\] peek;", body).group(1)) + 1
    words = len(re.findall(r"^\s*6'h[0-9a-f]+:\s*$", body, re.M))
    has_shift = re.search(r"input shift;", body) is not None
    checks = [rf"\\\$2\s+= \{{ din, bits\[{n - 1}:1\] \}};", r"if \(run\) begin",
              r"if \(rst\) begin", r"assign dout = bits\[0\];",
              rf"assign tail = bits\[{n - 1}:{n - w}\];", r"if \(peek_en\) begin",
              r"always @\(posedge clk\)\s+bits <= \\\$2 ;"]
    if has_shift:
        checks.append(r"if \(shift\) begin")
    for pat in checks:
        if not re.search(pat, body):
            raise ValueError(f"MOS module {module}: not the modelled shift register ({pat})")
    for k in range(words):
        if f"= bits[{w * k + w - 1}:{w * k}];" not in body:
            raise ValueError(f"MOS module {module}: peek word {k} is not bits[{w*k+w-1}:{w*k}]")
    return {"length": n, "word": w, "words": words, "has_shift": has_shift}


def parse(text: str, mos_text: str = "") -> Design:
    body = _top_body(text)
    nets = _Nets()
    ports: dict = {}
    for m in _DECL.finditer(body):
        kind, msb, lsb, name = m.group(1), m.group(2), m.group(3), m.group(4).lstrip("\\")
        if msb is not None:
            nets.width[name] = (int(msb), int(lsb))
        else:
            nets.width.setdefault(name, (0, 0))
        if kind in ("input", "output"):
            ports[name] = kind
    mems = {}
    for m in _MEMDECL.finditer(body):
        name = m.group(2).lstrip("\\")
        mems[name] = Memory(name, int(m.group(1)) + 1, int(m.group(3)) + 1)
    for m in _MEMINIT.finditer(body):
        name = m.group(1).lstrip("\\")
        if name in mems and int(m.group(4), 16):
            mems[name].init[int(m.group(2))] = int(m.group(4), 16)
    # assigns: aliases, or memory reads
    mem_reads = []
    for m in _ASSIGN.finditer(body):
        lhs, rhs = m.group(1), m.group(2)
        mr = re.fullmatch(r"(" + _IDENT + r")\s*\[(.*)\]", rhs.strip())
        if mr and mr.group(1).lstrip("\\") in mems:
            mem_reads.append((mr.group(1).lstrip("\\"), lhs, mr.group(2)))
            continue
        lb, rb = nets.bits(lhs), nets.bits(rhs)
        assert len(lb) == len(rb), (lhs, rhs)
        for a, b in zip(lb, rb):
            if b == "x":
                continue                              # an undefined bit: left undriven (0)
            nets.union(a, b)
    # the drivers of every net class: cells, memory reads, MOS outputs, inputs, constants
    slot_of: dict = {CONST0: CONST0, CONST1: CONST1}
    names = ["1'b0", "1'b1"]

    def drive(key, label):
        r = nets.find(key)
        if isinstance(r, int):
            raise ValueError(f"{label} drives a constant net")
        if r in slot_of:
            raise ValueError(f"net {r} has two drivers ({label})")
        slot_of[r] = len(names)
        names.append(label)
        return slot_of[r]

    undriven: dict = {}

    def read(key):
        if key == "x":
            return CONST0
        r = nets.find(key)
        if r in slot_of:
            return slot_of[r]
        undriven.setdefault(r, []).append(key)
        return ("pending", r)

    for name, kind in ports.items():
        if kind == "input":
            for k in nets.bits(name):
                drive(k, f"{k[0]}[{k[1]}]")
    insts = []
    for m in _INST.finditer(body):
        kind, name = m.group(1).lstrip("\\"), m.group(2).lstrip("\\")
        pins = {}
        for line in m.group(3).splitlines():
            p = _PIN.match(line)
            if p:
                pins[p.group(1)] = p.group(2).strip()
        insts.append((kind, name, pins))
    cells, shifts, site = [], [], 0
    outs_of = {}
    for kind, name, pins in insts:
        if kind in GATE_KINDS:
            site += 1
            opin = "Q" if kind == "DFF" else "Y"
            (k,) = nets.bits(pins[opin])
            outs_of[site] = drive(k, name)
        elif kind.startswith("top."):
            info = _mos_module(mos_text, kind)
            outs_of[name] = {p: [drive(k, f"{name}.{p}[{i}]") if k != "x" else None
                                 for i, k in enumerate(nets.bits(pins[p]))]
                             for p in ("dout", "tail", "peek") if p in pins}
        else:
            raise ValueError(f"unknown cell or module {kind}")
    for mname, lhs, addr in mem_reads:
        mems[mname].reads.append(MemPort(None, addr, [drive(k, f"{mname}.rd[{i}]")
                                                      for i, k in enumerate(nets.bits(lhs))]))
    # now every driver has a slot; resolve the readers
    site = 0
    for kind, name, pins in insts:
        if kind in GATE_KINDS:
            site += 1
            ins = {p: read(nets.bits(pins[p])[0]) for p in GATE_KINDS[kind]}
            cells.append(Cell(kind, name, site, ins, outs_of[site]))
        else:
            info = _mos_module(mos_text, kind)
            o = outs_of[name]
            one = lambda p: read(nets.bits(pins[p])[0])
            shifts.append(Shift(kind, name, info["length"], info["word"], info["words"],
                                one("din"), one("shift") if info["has_shift"] else None,
                                one("run"), one("rst"), one("peek_en"),
                                [read(k) for k in nets.bits(pins["peek_addr"])],
                                o.get("dout", [None])[0], o.get("tail", []), o.get("peek", [])))
    for mem in mems.values():
        for p in mem.reads:
            p.addr = [read(k) for k in nets.bits(p.addr)]
    for m in _WRITE.finditer(body):
        mem = mems[m.group(2).lstrip("\\")]
        mem.writes.append(MemPort(read(nets.bits(m.group(1))[0]),
                                  [read(k) for k in nets.bits(m.group(3))],
                                  [read(k) for k in nets.bits(m.group(4))]))
    inputs = {p: [slot_of[nets.find(k)] for k in nets.bits(p)]
              for p, kind in ports.items() if kind == "input"}
    outputs = {p: [read(k) for k in nets.bits(p)] for p, kind in ports.items()
               if kind == "output"}
    # an undriven net reads as 0 (Verilator); give those the constant slot
    def fix(s):
        return CONST0 if isinstance(s, tuple) else s
    for c in cells:
        c.ins = {p: fix(s) for p, s in c.ins.items()}
    for sh in shifts:
        for f in ("din", "shift", "run", "rst", "peek_en"):
            setattr(sh, f, None if getattr(sh, f) is None else fix(getattr(sh, f)))
        sh.peek_addr = [fix(s) for s in sh.peek_addr]
    for mem in mems.values():
        for p in mem.reads + mem.writes:
            p.addr = [fix(s) for s in p.addr]
            if p.en is not None:
                p.en = fix(p.en)
                p.data = [fix(s) for s in p.data]
    outputs = {p: [fix(s) for s in v] for p, v in outputs.items()}
    d = Design(len(names), names, inputs, outputs, cells, list(mems.values()), shifts)
    d.readers = _readers(d)
    return d


def _readers(d: Design) -> dict:
    """slot -> who reads it: ("cell", site, pin), ("mem", i, ...), ("shift", ...), ("port", ...)"""
    r: dict = {}
    add = lambda s, who: r.setdefault(s, []).append(who)
    for c in d.cells:
        for p, s in c.ins.items():
            add(s, ("cell", c.site, p))
    for i, m in enumerate(d.memories):
        for p in m.reads:
            for s in p.addr:
                add(s, ("mem", i, "raddr"))
        for p in m.writes:
            for s in [p.en] + p.addr + p.data:
                add(s, ("mem", i, "write"))
    for i, sh in enumerate(d.shifts):
        for s in [sh.din, sh.shift, sh.run, sh.rst, sh.peek_en] + sh.peek_addr:
            if s is not None:
                add(s, ("shift", i, ""))
    for p, slots in d.outputs.items():
        for s in slots:
            add(s, ("port", p, ""))
    return r
