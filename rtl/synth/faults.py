"""The fault-site netlist of the stuck-at campaign (``alpha69 faults``): the netlist of
``synthesise`` with every gate and flip-flop output led through a fault site, so that one
compiled model can run any single stuck-at fault chosen at run time.

Site ``k`` (1-based, in netlist order) turns the output net ``n`` of cell ``k`` into

    assign n = (fs_k & ~fz_k) | fo_k;

where ``fz_k`` (force) and ``fo_k`` (force to 1) are flip-flops of site ``k`` alone, loaded from
two new inputs of ``top``, ``fault_site`` (0: no fault) and ``fault_value`` (the stuck level), at
a clock while ``run`` is low (the harness's ``wnc_set_fault`` gives that clock). Why so: logic fed
by a top input is evaluated by Verilator on every call, a compare per site costs a branch, and a
bit of one wide mask register a word extraction; one-bit registers per site run the model at
about 0.4 of the plain netlist's speed (a compare per site: 0.08). The memory arrays (the MOS
memory parts) have no sites: the campaign covers the TTL logic (docs/faults.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from alpha69.rtl.synth.netlist import cells, unit_path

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
        assigns.append(f"  assign {c.pins[c.output]} = (fs_{k} & ~fz_{k}) | fo_{k};\n")
    out.append(text[pos:])
    body = "".join(out)
    head = "module top("
    at = body.index(head)
    end = body.index(");\n", at) + 3
    # one wire per site: bits of one wide vector written and read by gates would look to
    # Verilator like a combinational loop through that vector (settled by iteration: 40x slower)
    n = len(found)
    decl = (f"  input [{SITE_BITS - 1}:0] fault_site;\n  input fault_value;\n"
            + "".join(f"  wire fs_{k};\n  reg fz_{k} = 0;\n  reg fo_{k} = 0;\n"
                      for k in range(1, n + 1))
            + "  always @(posedge clk) if (!run) begin\n"
            + "".join(f"    fz_{k} <= fault_site == {SITE_BITS}'d{k}; "
                      f"fo_{k} <= fault_site == {SITE_BITS}'d{k} && fault_value;\n"
                      for k in range(1, n + 1))
            + "  end\n")
    body = body[:at] + "module top(fault_site, fault_value, " + body[at + len(head):end] + decl \
        + body[end:]
    close = body.index("endmodule", end)
    body = body[:close] + "".join(assigns) + body[close:]
    return FaultNetlist(body, found)


