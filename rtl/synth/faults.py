"""The fault-site netlist of the stuck-at campaign (``alpha69 faults``): the netlist of
``synthesise`` with every gate and flip-flop output led through a fault site, so that one
compiled model can run any single stuck-at fault chosen at run time.

Site ``k`` (1-based, in netlist order) turns the output net ``n`` of cell ``k`` into

    assign n = (fault_site_r == k) ? fault_value_r : fs_k;

with two new inputs of ``top``: ``fault_site`` (0: no fault) and ``fault_value`` (the stuck
level), latched into registers at a clock while ``run`` is low (the harness's
``wnc_set_fault`` gives that clock). The memory arrays (the MOS memory parts) have no sites:
the campaign covers the TTL logic (docs/faults.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from .netlist import cells, unit_path

__all__ = ["FaultNetlist", "fault_netlist", "SITE_BITS"]

SITE_BITS = 16


@dataclass(frozen=True)
class FaultNetlist:
    text: str
    sites: list           # site k (1-based) is sites[k - 1]: the Cell whose output it forces

    def describe(self, site: int) -> str:
        c = self.sites[site - 1]
        return f"{c.kind} {c.name} output {c.output} ({c.pins.get(c.output, '?')})"

    def unit(self, site: int) -> str:
        return unit_path(self.sites[site - 1].name)


def fault_netlist(text: str) -> FaultNetlist:
    found = cells(text)
    if len(found) >= 2 ** SITE_BITS:
        raise ValueError("too many cells for the fault-site number")
    out, pos, assigns = [], 0, []
    for k, c in enumerate(found, start=1):
        a, b = c.span
        inst = text[a:b]
        pin = f".{c.output}({c.pins[c.output]})"
        assert inst.count(pin) == 1, inst
        out.append(text[pos:a])
        out.append(inst.replace(pin, f".{c.output}(fs_{k})"))
        pos = b
        assigns.append(f"  assign {c.pins[c.output]} = (fault_site_r == {SITE_BITS}'d{k}) ? "
                       f"fault_value_r : fs_{k};\n")
    out.append(text[pos:])
    body = "".join(out)
    head = "module top("
    at = body.index(head)
    end = body.index(");\n", at) + 3
    # one wire per site: bits of one wide vector written and read by gates would look to
    # Verilator like a combinational loop through that vector (settled by iteration: 40x slower)
    # the selection is latched while the machine is held (run low): logic fed by a top input
    # is evaluated by Verilator on every call, logic fed by a register only after a clock edge
    decl = (f"  input [{SITE_BITS - 1}:0] fault_site;\n  input fault_value;\n"
            f"  reg [{SITE_BITS - 1}:0] fault_site_r = 0;\n  reg fault_value_r = 0;\n"
            "  always @(posedge clk) if (!run) begin fault_site_r <= fault_site; "
            "fault_value_r <= fault_value; end\n"
            + "".join(f"  wire fs_{k};\n" for k in range(1, len(found) + 1)))
    body = body[:at] + "module top(fault_site, fault_value, " + body[at + len(head):end] + decl \
        + body[end:]
    close = body.index("endmodule", end)
    body = body[:close] + "".join(assigns) + body[close:]
    return FaultNetlist(body, found)


