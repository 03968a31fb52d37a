"""The DDA patch listing (report Section V.3.6: the program memory "provides addresses to the
increment memory at the proper times"): per unit its slot (word time), kind, name, inputs with
their source names and whether each arrives in the same cycle or one cycle late (and why), q and
the initial values as integers and fractions of full scale; then the A/D channels, the D/A map,
every delayed connection and the usage of the machine.
"""

from __future__ import annotations

from alpha69.isa.dda.tables import CYCLE_SECONDS, DA_CHANNELS, decode_program_word

from alpha69.asm.dda.patch import CompiledPatch, word_fraction

__all__ = ["patch_listing", "format_word"]


def format_word(w: int) -> str:
    """``#262144 (0.5)``: a word as the patch language writes it and as a fraction."""
    return f"#{w} ({word_fraction(w)!r})"


def _source(c, prog) -> str:
    if c.src == "dt":
        return "dt"
    if isinstance(c.src, int):
        return f"{prog.channel_names.get(c.src, f'ad{c.src}')} (A/D {c.src})"
    return c.src


def patch_listing(cp: CompiledPatch) -> str:
    prog = cp.program
    slot_of = {u.name: u.slot for u in cp.units}
    out = [f"; alpha69 DDA patch listing of {cp.file}",
           f"; {cp.usage()}",
           f"; one cycle = 48 word times = {CYCLE_SECONDS * 1e6:g} us; a unit sees this cycle's "
           f"increments", "; of lower slots and channels, last cycle's of itself and higher slots",
           ""]
    for u in cp.units:
        rule = (" trapezoidal" if u.trapezoidal else " rectangular") \
            if u.kind == "integrator" else ""
        out.append(f"unit {u.slot:2d}  {u.kind:<10} {u.name}{rule}    ; line {u.line}")
        word = decode_program_word(prog.program[u.slot])
        neg = {f: word[f] is not None and word[f][1] for f in ("dx", "dy1", "dy2", "dy3")}
        neg["check"] = False
        for f, c in sorted(u.conns.items(), key=lambda fc: ("dx", "dy1", "dy2", "dy3", "check")
                           .index(fc[0])):
            src = ("-" if neg[f] else "") + _source(c, prog)
            where = f" (slot {slot_of[c.src]})" if isinstance(c.src, str) and c.src in slot_of \
                else ""
            if c.same:
                when = "same cycle" + (" (constant)" if c.src == "dt" else "") \
                    + (", required" if c.required else "")
            else:
                when = f"delayed one cycle: {c.reason}"
            if f == "check":
                when = "check point (D18): " + when
            out.append(f"    {f:<4} {src + where:<28} {when}")
        out.append(f"    q    {format_word(u.q)}")
        out.append(f"    y0   {format_word(u.y0)}")
        if u.r0 or u.kind == "integrator":
            out.append(f"    r0   {format_word(u.r0)}")
    out.append("")
    out.append("; A/D channels (increment generator)")
    for i in cp.inputs:
        out.append(f";   ad {i.channel:2d}  {i.name:<16} w0 {format_word(i.w0)}")
    if not cp.inputs:
        out.append(";   none")
    out.append("; D/A map")
    for j in range(DA_CHANNELS):
        u = prog.da_map[j]
        if u >= 0:
            out.append(f";   da {j}  {prog.da_names.get(j, f'da{j}'):<16} shows Y of "
                       f"{prog.name_of(u)} (slot {u})")
    if all(u < 0 for u in prog.da_map):
        out.append(";   none")
    out.append("; delayed connections (one cycle)")
    for u, f, c in cp.delayed:
        out.append(f";   {_source(c, prog)} -> {u.name}.{f} (line {c.line}): {c.reason}")
    if not cp.delayed:
        out.append(";   none")
    return "\n".join(out) + "\n"
