"""The hardware count of a synthesised machine, unit by unit of the report's block diagrams
(Figure 29, the whole-number computer; Figure 28, the DDA): gates, flip-flops, DIP packages and
typical power of the TTL logic, the MOS memory parts, and the totals beside the report's own
estimates (Table II and Section V.3).

Packages are counted per unit (a unit's gates share packages, two units never share one), so
the total is what a board-per-unit layout needs. Logic that exists only for checking (the DDA's
check port) and the parallel taps of the DDA's shift-register memories are listed but not
counted: the 1969 machine had neither.
"""

from __future__ import annotations

import re
from collections import Counter

from alpha69.rtl import Machine
from alpha69.rtl.synth.netlist import cells, memories, unit_path
from alpha69.rtl.synth.parts import MOS_PARTS, TTL_PARTS, Memory, memory_packages, packages

__all__ = ["analyse", "markdown"]


def _shift_bits(mos_modules_text: str) -> dict[str, int]:
    """Bits of each MOS shift-register part: its RTL's storage register ``bits`` (or a chain of
    ``segmentN`` registers, the earlier form of rtl/dda/shiftmem.py)."""
    out = {}
    for m in re.finditer(r"^module \\top\.(\S+) \(.*?^endmodule", mos_modules_text, re.M | re.S):
        out[m.group(1)] = sum(int(w) + 1 for w in
                              re.findall(r"^\s*reg \[(\d+):0\] (?:bits|segment\d+)\b", m.group(0),
                                         re.M))
    return out


def analyse(machine: Machine, netlist_text: str, mos_modules_text: str = "") -> dict:
    """Counts per unit, per part and per memory, and the totals (a JSON-able dict).
    ``mos_modules_text``: the RTL of the shift-register parts the netlist keeps whole."""
    table = machine.units
    per_unit: dict[str, Counter] = {}
    for c in cells(netlist_text):
        per_unit.setdefault(machine.unit_of(unit_path(c.name)), Counter())[c.kind] += 1
    shift = _shift_bits(mos_modules_text)
    for path in shift:
        per_unit.setdefault(path, Counter())
    units, parts, mems = [], Counter(), []
    for path in list(table) + sorted(set(per_unit) - set(table)):
        if path not in per_unit:
            continue
        kinds = per_unit[path]
        label, how = table.get(path, (path, "logic"))
        ffs = kinds["DFF"] + kinds["JKFF"]
        gates = sum(kinds.values()) - ffs
        row = {"unit": path, "label": label, "counted": how, "gates": gates, "flip_flops": ffs,
               "cells": dict(sorted(kinds.items())), "packages": 0, "mw": 0.0}
        if how == "logic":
            for kind, n in kinds.items():
                row["packages"] += packages(kind, n)
                row["mw"] += packages(kind, n) * TTL_PARTS[kind].mw
                parts[kind] += n
        elif how == "shift register":
            mems.append(Memory(path, path, "shift register", 1, shift.get(path, ffs)))
        units.append(row)
    for m in memories(netlist_text):
        path = unit_path(m.name)
        kind = "ROM" if path.startswith("rom") else "RAM"
        mems.append(Memory(path, m.name.split("$")[0], kind, m.width, m.depth))
    mem_rows = [{"unit": m.unit, "name": m.name, "kind": m.kind, "width": m.width,
                 "depth": m.depth, "bits": m.bits, "part": MOS_PARTS[m.kind].description,
                 "packages": memory_packages(m),
                 "mw": memory_packages(m) * MOS_PARTS[m.kind].mw} for m in mems]
    part_rows = [{"cell": k, "part": TTL_PARTS[k].number, "function": TTL_PARTS[k].function,
                  "cells": n, "per_package": TTL_PARTS[k].per_package,
                  "packages": sum(packages(k, u["cells"].get(k, 0)) for u in units
                                  if u["counted"] == "logic"),
                  "mw_per_package": TTL_PARTS[k].mw} for k, n in sorted(parts.items())]
    logic = [u for u in units if u["counted"] == "logic"]
    totals = {
        "gates": sum(u["gates"] for u in logic), "flip_flops": sum(u["flip_flops"] for u in logic),
        "ttl_packages": sum(u["packages"] for u in logic),
        "ttl_w": sum(u["mw"] for u in logic) / 1000,
        "mos_packages": sum(m["packages"] for m in mem_rows),
        "mos_w": sum(m["mw"] for m in mem_rows) / 1000,
        "memory_bits": sum(m["bits"] for m in mem_rows),
        "not_counted_cells": sum(u["gates"] + u["flip_flops"] for u in units
                                 if u["counted"] != "logic"),
    }
    totals["packages"] = totals["ttl_packages"] + totals["mos_packages"]
    totals["power_w"] = totals["ttl_w"] + totals["mos_w"]
    out = {"machine": machine.name, "units": units, "parts": part_rows, "memories": mem_rows,
           "totals": totals, "report": dict(machine.report)}
    if machine.extra.get("variant"):      # a machine with parameters (the DDA): which one
        out["variant"] = machine.extra["variant"]
    return out


def markdown(a: dict, machine: Machine) -> str:
    """The analysis as Markdown tables (``alpha69 gates`` writes it as report.md)."""
    name = machine.figure
    t, r = a["totals"], a["report"]
    out = [f"### The {name} in 1969 parts", ""]
    if a.get("variant"):
        out += [f"The machine: {a['variant']}.", ""]
    out += ["| Unit | Gates | Flip-flops | TTL packages | Power (W) |", "|---|---:|---:|---:|---:|"]
    for u in a["units"]:
        note = {"logic": "", "shift register": " (MOS part, below)",
                "check": " (not counted)"}[u["counted"]]
        out.append(f"| {u['label']}{note} | {u['gates']} | {u['flip_flops']} | "
                   f"{u['packages'] or ''} | {u['mw'] / 1000:.2f} |" if u["counted"] == "logic"
                   else f"| {u['label']}{note} | {u['gates']} | {u['flip_flops']} | | |")
    out.append(f"| **TTL logic** | **{t['gates']}** | **{t['flip_flops']}** | "
               f"**{t['ttl_packages']}** | **{t['ttl_w']:.1f}** |")
    out += ["", "| Part | Function | Cells | Packages | mW each |", "|---|---|---:|---:|---:|"]
    out += [f"| {p['part']} | {p['function']} | {p['cells']} | {p['packages']} | "
            f"{p['mw_per_package']:.0f} |" for p in a["parts"]]
    out += ["", "| Memory | Organisation | Part | Packages | Power (W) |",
            "|---|---|---|---:|---:|"]
    for m in a["memories"]:
        org = f"{m['bits']} bits" if m["kind"] == "shift register" else \
            f"{m['depth']} x {m['width']}"
        out.append(f"| {m['name']} | {org} | {m['part']} | {m['packages']} | "
                   f"{m['mw'] / 1000:.2f} |")
    out += ["", "| | This netlist | The report (" + r["where"] + ") |", "|---|---:|---:|",
            f"| DIP packages | {t['ttl_packages']} TTL + {t['mos_packages']} MOS = "
            f"{t['packages']} | not given |",
            f"| Power | {t['power_w']:.1f} W ({t['ttl_w']:.1f} TTL + {t['mos_w']:.1f} MOS), "
            f"logic and memories only | {r['power_w']:.0f} W |",
            f"| Weight | not estimated | {r['weight_lb']} lb |",
            f"| Price | not estimated | about ${r['price_usd']} |", ""]
    if t["not_counted_cells"]:
        out += [f"{t['not_counted_cells']} cells of the netlist are not counted: logic that "
                "exists for checking only (the check port).", ""]
    return "\n".join(out)
