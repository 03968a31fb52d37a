"""How the debugger shows a machine (report Section V.4's WNC, V.3's DDA): a word in decimal,
hex and the report's units, the registers, a range of memory, the code around the PC with its
source lines, and one line for where a run stopped.
"""

from __future__ import annotations

from alpha69.isa.wnc import fixed
from alpha69.isa.wnc.tables import FRAME_CLOCKS

__all__ = ["wnc_word", "wnc_where", "wnc_registers", "wnc_disasm", "dda_word", "dda_where",
           "dda_registers", "dda_unit_line"]


def wnc_word(prog, name: str, value: int, addr: int | None = None, width: int = 16) -> str:
    """``NAME = 0x1234  4660  +0.142212 (Q15)`` and, for a word with a full scale, its value
    in the program's unit."""
    if width < 16:
        return f"{name} = {value}  (0x{value:x})"
    s = fixed.signed(value)
    text = f"{name} = 0x{value:04x}  {s:>6}  {s / 32768:+.6f} (Q15)"
    if addr is not None and addr in prog.scales:
        fs = prog.scales[addr]
        text += f"  = {s / 32768 * fs:+.6g} (x {prog.word_names.get(addr, '')}_FS {fs:g})"
    return text


def _at(prog, a: int) -> str:
    label = prog.label_of(a)
    return f"{a:3d} (0o{a:03o})" + (f" <{label}>" if label else "")


def wnc_code_line(prog, a: int, mark: bool = False) -> str:
    src = prog.source_line(a)
    return (f"{'=>' if mark else '  '} {_at(prog, a):<22} {prog.instruction(a):<26}"
            + (f" ; {src}" if src else ""))


def wnc_where(prog, st: dict) -> str:
    """The next fetch (or the instruction in progress) and the registers, on one line."""
    c = st["clock"]
    head = f"clock {c} (frame {c // FRAME_CLOCKS} +{c % FRAME_CLOCKS})"
    regs = f"A=0x{st['a']:04x} MQ=0x{st['mq']:04x} X=0x{st['x']:04x}"
    if st["fetch_pc"] is not None:
        return f"{head}  {regs}\n{wnc_code_line(prog, st['fetch_pc'], True)}"
    return (f"{head}  {regs}  inside: phase {st['phase']}, bit {c % 16}\n"
            + wnc_code_line(prog, st["instr_pc"]).replace("  ", "->", 1))


def wnc_registers(prog, st: dict) -> list[str]:
    out = [f"clock {st['clock']}  frame {st['frame']} +{st['frame_clock']}  "
           f"{st['retired']} instructions retired  phase {st['phase']}",
           f"PC = {_at(prog, st['pc'])}",
           wnc_word(prog, "A ", st["a"]), wnc_word(prog, "MQ", st["mq"]),
           f"E  = {st['e']}", wnc_word(prog, "X ", st["x"], 0)]
    last = st["last"]
    if last is not None:
        kind = "abandoned" if last["interrupt"] else "retired"
        out.append(f"last {kind}: {_at(prog, last['pc'])} at clock {last['clock']} "
                   f"(+{last['clocks']})")
    return out


def wnc_disasm(prog, around: int, before: int = 3, after: int = 6) -> list[str]:
    """The code around ``around``: whole instructions, from a few before it."""
    starts, a = [], 0
    while a < len(prog.rom):
        if prog.rom[a] or prog.image.words[a] is not None:     # not an unused word
            starts.append(a)
        a += prog.size(a)
    if around not in starts:
        starts = sorted(set(starts) | {around})
    i = starts.index(around)
    return [wnc_code_line(prog, a, a == around) for a in starts[max(0, i - before):i + after]]


def dda_word(info, name: str, value: int) -> str:
    """``NAME = 12345 (0x03039)  +0.023544 of full scale``."""
    bits = info.params.word_bits
    raw = value & ((1 << bits) - 1)
    digits = (bits + 3) // 4
    text = f"{name} = {value:>8}  (0x{raw:0{digits}x})  {info.fraction(value):+.6f} of full scale"
    if info.patch is not None and name.startswith("alpha") and " " not in name:
        # deferred: the alpha patch's scale, only for its own unit
        from alpha69.firmware.dda.alpha import ALPHA_FS
        text += f"  = {info.fraction(value) * ALPHA_FS * 57.29577951308232:+.4f} deg"
    return text


def dda_unit_line(info, st: dict, u: int, mark: bool = False) -> str:
    name = info.unit_name(u)
    src = info.source_line(u)
    return (f"{'=>' if mark else '  '} unit {u:2d} {name:<10} Y={st['y'][u]:>8} "
            f"R={st['r'][u]:>8} dz={st['inc'][u]:+d}" + (f"  ; {src}" if src else ""))


def dda_where(info, st: dict) -> str:
    head = (f"clock {st['clock']} (cycle {st['cycle']}, unit {st['unit']}, bit {st['bit']})"
            + ("  load cycle" if st["load"] else "") + ("  ALARM" if st["alarm"] else ""))
    u = st["unit"]
    return f"{head}\n{dda_unit_line(info, st, u, True)}"


def dda_registers(info, st: dict) -> list[str]:
    out = [f"clock {st['clock']}  cycle {st['cycle']}  unit {st['unit']} bit {st['bit']}  "
           f"{st['units']} word times  alarm {'ON' if st['alarm'] else 'off'}"]
    out += [f"D/A {j} = {v}" for j, v in enumerate(st["da"]) if v]
    last = st["last"]
    if last is not None:
        out.append(f"last word: unit {last['unit']} {info.unit_name(last['unit'])} "
                   f"Y={last['y']} dz={last['dz']:+d}"
                   + ("  OVERFLOW" if last["y_overflow"] else ""))
    return out
