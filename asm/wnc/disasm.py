"""Disassembler: ROM image -> WNC assembly source that reassembles to the identical ROM.

Classification of the 256 words, first claim wins:

1. role hints carried by the image (from the assembler, or a ROM file's ``// @roles`` line):
   instructions and constants;
2. code reachable from address 0 (the restart address), following fall-through, extended jumps
   (both ways for JN) and, for an indexed extended jump, its base address; an indirect jump (through
   a scratchpad word) ends the path;
3. the words that extended data operands (LOAD/ADD/SUB/MUL/DIV of a ROM address) name, as
   16-bit constants (two words, the second with its top four bits zero); an indexed operand
   continues as a table of constants while the words allow;
4. everything else that is not zero (or that the image marks as used) is a ``.word``; zero words
   are skipped with ``.org``.

A word that would not reassemble to itself as an instruction (undefined order code, extended form
at the last ROM word, an address word with its top bits set, a STORE to ROM) becomes ``.word``.
"""

from __future__ import annotations

import re

from alpha69.isa.wnc.tables import EXTENDED, ROM_WORDS, Order, OperandKind, decode, is_extended

from alpha69.asm.wnc.assembler import CONST_LO_BITS, ROM_ADDR_MAX, join_constant
from alpha69.asm.wnc.image import Image

__all__ = ["disassemble", "classify"]

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z", re.ASCII)
_DATA = OperandKind.DATA
_TARGET = OperandKind.TARGET


class _Item:
    __slots__ = ("addr", "size", "kind", "frac")

    def __init__(self, addr: int, size: int, kind: str, frac: int = 0):
        self.addr, self.size, self.kind, self.frac = addr, size, kind, frac


def _valid_instruction(rom: list[int], a: int) -> int:
    """Size (1 or 2) of the instruction at ``a`` if it reassembles to itself, else 0."""
    d = decode(rom[a])
    if d.order is None:
        return 0
    if not is_extended(rom[a]):
        return 1
    if d.info.operand == OperandKind.STORE or a + 1 >= ROM_WORDS or rom[a + 1] > ROM_ADDR_MAX:
        return 0
    return 2


def classify(image: Image, hints: bool = True) -> dict[int, _Item]:
    rom = image.rom
    claim: list[_Item | None] = [None] * ROM_WORDS
    items: dict[int, _Item] = {}

    def free(a: int, n: int) -> bool:
        return a + n <= ROM_WORDS and all(claim[b] is None for b in range(a, a + n))

    def take(item: _Item) -> None:
        items[item.addr] = item
        for b in range(item.addr, item.addr + item.size):
            claim[b] = item

    def take_constant(a: int, frac: int = 0) -> bool:
        if free(a, 2) and rom[a + 1] >> CONST_LO_BITS == 0:
            take(_Item(a, 2, "const", frac))
            return True
        return False

    entries = [0]
    if hints:
        for a, w in enumerate(image.words):
            if w is None:
                continue
            if w.role == "instruction" and claim[a] is None:
                n = _valid_instruction(rom, a)
                if n and free(a, n):
                    take(_Item(a, n, "ins"))
                    entries.append(a)
            elif w.role == "constant-hi":
                take_constant(a, w.frac_bits if 0 <= w.frac_bits <= 32 else 0)

    # 2. reachable code
    seen = set()
    work = list(entries)
    while work:
        pc = work.pop()
        if pc >= ROM_WORDS or pc in seen:
            continue
        seen.add(pc)
        item = claim[pc]
        if item is not None and (item.addr != pc or item.kind != "ins"):
            continue
        if item is None:
            n = _valid_instruction(rom, pc)
            if n and free(pc, n):
                item = _Item(pc, n, "ins")
            else:
                item = _Item(pc, 1, "exec")     # executed, but only a .word reassembles to it
            take(item)
        d = decode(rom[pc])
        size = 2 if is_extended(rom[pc]) else 1
        if d.order is None:
            work.append(pc + 1)
            continue
        if d.info.operand == _TARGET and size == 2 and pc + 1 < ROM_WORDS:
            work.append(rom[pc + 1] & ROM_ADDR_MAX)
            if d.order == Order.JN:
                work.append(pc + 2)
        elif d.order == Order.JMP:
            pass                        # indirect: target unknown
        else:
            work.append(pc + size)

    # 3. constants named by extended data operands
    used = [w is not None for w in image.words]
    for a in sorted(items):
        it = items[a]
        if it.kind != "ins" or it.size != 2:
            continue
        d = decode(rom[a])
        if d.info.operand != _DATA:
            continue
        r = rom[a + 1]
        known = r in items and items[r].kind == "const"
        if (take_constant(r) or known) and d.index:
            r += 2
            while r + 1 < ROM_WORDS and (rom[r] or rom[r + 1] or used[r]) and take_constant(r):
                r += 2

    # 4. the rest
    for a in range(ROM_WORDS):
        if claim[a] is None and (rom[a] != 0 or used[a]):
            take(_Item(a, 1, "word"))
    return items


def disassemble(image: Image, *, hints: bool = True, title: str | None = None) -> str:
    """Source text for ``image``; assembling it gives ``image.rom`` again, word for word."""
    rom = image.rom
    items = classify(image, hints)
    refs: set[int] = set()
    for a, it in items.items():
        if it.kind == "ins" and it.size == 2:
            refs.add(rom[a + 1])
    # zero words that are referenced but were skipped get a line of their own
    covered = {b for it in items.values() for b in range(it.addr, it.addr + it.size)}
    for r in refs:
        if r not in covered:
            items[r] = _Item(r, 1, "word")
            covered.add(r)
    start_of = {}
    for it in items.values():
        for b in range(it.addr, it.addr + it.size):
            start_of[b] = it.addr

    # --- names ---------------------------------------------------------------------------------
    symbols = image.symbols if hints else {}
    taken: set[str] = {"INDEX", "X", "x"}
    labels: dict[int, str] = {}
    for n, s in symbols.items():
        if _NAME.match(n):
            taken.add(n)
    for n, s in symbols.items():
        if s.kind == "rom" and _NAME.match(n) and n != "INDEX" and isinstance(s.value, int) \
                and s.value in items and s.value not in labels:
            labels[s.value] = n

    def fresh(base: str) -> str:
        name = base
        while name in taken:
            name += "_"
        taken.add(name)
        return name

    need = {start_of[r] for r in refs}
    for a in sorted(need):
        if a not in labels:
            prefix = {"ins": "L", "const": "K"}.get(items[a].kind, "D")
            labels[a] = fresh(f"{prefix}{a:02X}")

    def rom_ref(r: int) -> str:
        s = start_of[r]
        return labels[s] if s == r else f"{labels[s]}+{r - s}"

    scratch_name: dict[int, str] = {0: "INDEX"}
    scratch_lines: list[str] = []
    for n, s in symbols.items():
        if s.kind != "scratch" or n == "INDEX" or not _NAME.match(n) \
                or not isinstance(s.value, int) or not 0 < s.value < EXTENDED:
            continue
        if any(scratch_name.get(b) for b in range(s.value, s.value + 1)):
            continue
        directive = {"input": ".input", "output": ".output"}.get(s.io or "", ".reg")
        note = f"    ; {s.words} words" if s.words > 1 else ""
        scratch_lines.append(f"{directive} {n}, {s.value}{note}")
        scratch_name[s.value] = n
        for k in range(1, s.words):
            if s.value + k < EXTENDED and s.value + k not in scratch_name:
                scratch_name[s.value + k] = f"{n}+{k}"
        taken.add(n)

    def operand(it: _Item) -> str:
        d = decode(rom[it.addr])
        if it.size == 2:
            text = rom_ref(rom[it.addr + 1])
        elif d.info.operand == OperandKind.COUNT:
            text = str(d.address)
        else:
            text = scratch_name.get(d.address, str(d.address))
        return text + (",X" if d.index else "")

    # --- text ----------------------------------------------------------------------------------
    out = [f"; {title or 'disassembled by alpha69'}", f"; {image.usage()}"]
    equs = [(n, s) for n, s in symbols.items() if s.kind == "equ" and _NAME.match(n)
            and n != "INDEX"
            and n not in labels.values() and n not in scratch_name.values()]
    for n, s in equs:
        out.append(f".equ {n}, {s.value!r}")
    out.extend(scratch_lines)
    for n, s in symbols.items():
        if s.kind == "rom" and labels.get(s.value) != n:
            out.append(f"; ROM label {n} = {s.value} (not at the start of a line here)")
    out.append("")
    pc = 0
    for a in sorted(items):
        it = items[a]
        if a != pc:
            out.append(f"        .org 0x{a:02X}")
        pc = a + it.size
        label = f"{labels[a]}:" if a in labels else ""
        if it.kind == "ins":
            d = decode(rom[a])
            body = f"{d.info.mnemonic:<5} {operand(it)}"
        elif it.kind == "const":
            value = join_constant(rom[a], rom[a + 1])
            if it.frac:
                body = f".fix {value / (1 << it.frac)!r}, {it.frac}"
            else:
                body = f".int {value}"
        else:
            body = f".word 0x{rom[a]:03X}"
            d = decode(rom[a])
            if it.kind == "exec" and d.order is None:
                body += f"    ; executed: no-op (order code {d.code})"
            elif it.kind == "exec":
                body += "    ; executed"
        line = f"{label:<8}{body}"
        if len(label) >= 8:
            line = f"{label} {body}"
        out.append(f"{line:<31} ; {a:03o}")
    return "\n".join(out) + "\n"
