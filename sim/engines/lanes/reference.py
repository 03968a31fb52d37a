"""An independent reference for the lane engine's fault kinds that the project's fault netlist
(``rtl.synth.faults``, output stuck-at only) lacks: the same fault-site netlist extended with
more run-time sites, each one fault built into the hardware, run one fault at a time by the
project's gate-level Verilator engine (``GatesEngine(faults=True)``: ``<machine>_set_fault``
latches the site with the machine held, after the load; the lane engine's
``fault_start="load"``).

``fault_reference(text, mos, design, pins, flips)`` adds, after the cells' output sites
1..n, one site per entry:

- a pin site ``k`` (``sites.pin_sites``): the pin reads ``(net & ~fz) | fo`` (stuck at the
  site's value); a DFF's clock pin makes the flip-flop hold (its D reads its own Q: a clock that
  never rises again keeps the stored bit);
- a flip ``(target, clock)`` (``lanes.faults``): a counter of run clocks (the harnesses' clock)
  and a strobe at ``clock``, selected by the site: a DFF's D input inverted; a memory bit
  rewritten inverted after the array's write ports (a write at that edge is inverted too, as the
  lane harness does); a MOS shift register's next ``bits`` XOR a one-hot word (the module gets
  a port for its strobes).

``reference_engine(machine, text, mos)`` builds that through the project's one Verilator build
(``sim/engines/build.py``, cached by hash) and returns the machine's gate engine running it.
"""

from __future__ import annotations

import re

from alpha69 import buildcache
from alpha69.rtl.synth import simulation_source
from alpha69.rtl.synth.faults import SITE_BITS, fault_netlist
from alpha69.rtl.synth.netlist import cells as netlist_cells
from alpha69.sim.engines.build import build
from alpha69.sim.engines.dda.gates import DDAGatesEngine
from alpha69.sim.engines.lanes.runtime import RTL
from alpha69.sim.engines.lanes.sites import pin_sites
from alpha69.sim.engines.wnc.gates import GatesEngine

__all__ = ["fault_reference", "reference_engine"]


def _site_regs(s: int) -> tuple[str, str]:
    decl = f"  reg fz_{s} = 0;\n  reg fo_{s} = 0;\n"
    latch = (f"    fz_{s} <= fault_site == {SITE_BITS}'d{s}; "
             f"fo_{s} <= fault_site == {SITE_BITS}'d{s} && fault_value;\n")
    return decl, latch


def fault_reference(text: str, mos: str, d, pins: list[int], flips: list) -> tuple[str, str, list]:
    """The extended fault-site netlist and MOS text, and the site number of each entry of
    ``pins`` then ``flips`` (select it with ``fault_site=(site, value)``; a flip's value is
    not used)."""
    base = fault_netlist(text)
    body = base.text
    n = len(base.sites)
    table = pin_sites(d)
    found = netlist_cells(body)
    assert [c.name for c in found] == [c.name for c in d.cells]
    decls, latches, tail, edits = [], [], [], {}
    numbers = []
    for j, k in enumerate(pins):
        s = n + 1 + j
        numbers.append(s)
        dr, la = _site_regs(s)
        decls.append(dr)
        latches.append(la)
        site, pin = table[k - 1]
        c = found[site - 1]
        if c.kind == "DFF" and pin == "C":
            decls.append(f"  wire fp_{s};\n")
            tail.append(f"  assign fp_{s} = fz_{s} ? {c.pins['Q']} : {c.pins['D']};\n")
            edits.setdefault(site, []).append(("D", f"fp_{s}"))
        else:
            decls.append(f"  wire fp_{s};\n")
            tail.append(f"  assign fp_{s} = ({c.pins[pin]} & ~fz_{s}) | fo_{s};\n")
            edits.setdefault(site, []).append((pin, f"fp_{s}"))
    if flips:
        decls.append("  reg [31:0] lanes_cnt = 32'd0;\n")
        tail.append("  always @(posedge clk) if (run) lanes_cnt <= lanes_cnt + 32'd1;\n")
    mem_flips, mos_flips = [], {}
    for j, (target, clock) in enumerate(flips):
        s = n + 1 + len(pins) + j
        numbers.append(s)
        dr, la = _site_regs(s)
        decls += [dr, f"  wire lanes_flip{s};\n"]
        latches.append(la)
        tail.append(f"  assign lanes_flip{s} = fz_{s} & run & (lanes_cnt == 32'd{int(clock)});\n")
        if target[0] == "dff":
            c = found[target[1] - 1]
            assert c.kind == "DFF", c
            edits.setdefault(target[1], []).append(("D^", f"lanes_flip{s}"))
        elif target[0] == "mem":
            mem_flips.append((s, *target[1:]))
        elif target[0] == "shift":
            mos_flips.setdefault(target[1], []).append((s, target[2]))
        else:
            raise ValueError(f"unknown flip target {target!r}")
    body = _edit_cells(body, found, edits)
    tail += _memory_flips(body, d, mem_flips)
    body, mos = _shift_flips(body, mos, d, mos_flips)
    tail.append("  always @(posedge clk) if (!run) begin\n" + "".join(latches) + "  end\n"
                if latches else "")
    at = body.index("  input fault_value;\n") + len("  input fault_value;\n")
    body = body[:at] + "".join(decls) + body[at:]
    top = body.index("module top(")
    end = body.index("endmodule", top)
    return body[:end] + "".join(tail) + body[end:], mos, numbers


def _edit_cells(body: str, found, edits: dict) -> str:
    out, pos = [], 0
    for site, changes in sorted(edits.items()):
        c = found[site - 1]
        a, b = c.span
        inst = body[a:b]
        now = dict(c.pins)
        for pin, new in changes:                # a pin's new net; then the flips' XORs
            if pin != "D^":
                now[pin] = new
        for pin, new in changes:
            if pin == "D^":                     # a flip: D inverted at the strobe
                now["D"] = f"{now['D']} ^ {new}"
        for pin, net in c.pins.items():
            if now[pin] != net:
                pat = f".{pin}({net})"
                assert inst.count(pat) == 1, (inst, pat)
                inst = inst.replace(pat, f".{pin}({now[pin]})")
        out += [body[pos:a], inst]
        pos = b
    out.append(body[pos:])
    return "".join(out)


def _memory_flips(body: str, d, mem_flips: list) -> list[str]:
    """The memory bit rewritten inverted after the array's write ports, at the strobe."""
    out = []
    for s, name, word, bit in mem_flips:
        mem = next(m for m in d.memories if m.name == name)
        if not (0 <= word < mem.depth and 0 <= bit < mem.width):
            raise ValueError(f"no bit {word}/{bit} in {name}")
        esc = "\\" + name + " "
        ports = re.findall(r"^  always @\(posedge clk\) begin\n\s*if \((.*?)\)\n\s*"
                           + re.escape(esc) + r"\s*\[(.*?)\] <= (.*?);\n\s*end", body, re.M)
        assert len(ports) == len(mem.writes), (name, ports)
        val = f"{esc}[{word}][{bit}]"
        for k, (en, addr, data) in enumerate(ports):
            out.append(f"  wire [{mem.width - 1}:0] lanes_wd{s}_{k} = {data};\n")
            val = f"(({en}) && ({addr}) == {word} ? lanes_wd{s}_{k}[{bit}] : {val})"
        out.append(f"  always @(posedge clk) if (lanes_flip{s}) {esc}[{word}][{bit}] <= ~{val};\n")
    return out


def _shift_flips(body: str, mos: str, d, mos_flips: dict) -> tuple[str, str]:
    """A port ``lanes_flip`` on each MOS module with flips, its strobes XORed into the next
    ``bits``; the instance connects the top's strobes."""
    for name, items in mos_flips.items():
        sh = next(x for x in d.shifts if x.name == name)
        head = f"module \\{sh.module} ("
        at = mos.index(head)
        stop = mos.index("endmodule", at)
        mod = mos[at:stop]
        close = mod.index(");\n")
        k, n = len(items), sh.length
        mod = (mod[:close] + ", lanes_flip);\n" + f"  input [{k - 1}:0] lanes_flip;\n"
               + mod[close + 3:])
        terms = " ^ ".join(f"({{{n}{{lanes_flip[{j}]}}}} & ({n}'d1 << {bit}))"
                           for j, (_, bit) in enumerate(items))
        new = mod.replace("    bits <= \\$2 ;", f"    bits <= \\$2  ^ {terms};")
        assert new != mod, name
        mos = mos[:at] + new + mos[stop:]
        inst = re.search(r"^  " + re.escape("\\" + sh.module) + r"\s+\\?" + re.escape(name)
                         + r"\s+\(", body, re.M).start()
        end = body.index("\n  );", inst)
        strobes = ", ".join(f"lanes_flip{s}" for s, _ in reversed(items))
        body = body[:end] + f",\n    .lanes_flip({{{strobes}}})" + body[end:]
    return body, mos


def reference_engine(machine: str, text: str, mos: str):
    """The machine's gate-level engine (faults=True) on ``text`` / ``mos`` (``fault_reference``)."""
    rtl = RTL[machine]
    cls = GatesEngine if machine == "wnc" else DDAGatesEngine
    tag = "lanesref-" + buildcache.key([text, mos], 8)
    defines = (f"{machine.upper()}_FAULTS",)

    class Reference(cls):
        def library(self, trace=False, progress=None):
            return build(rtl, source=simulation_source(text, mos), tag=tag, defines=defines,
                         progress=progress, fast_symbols=self.fast_symbols)
    return Reference(faults=True)
