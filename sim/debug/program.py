"""What the debugger knows of the program it runs (report Section V: the WNC's ROM and
scratchpad, V.4; the DDA's patch, V.3): its names (the ROM labels and scratchpad words of the
WNC's listing, the units and channels of a DDA patch), its source lines, and the scales that
turn a word into the report's units (the WNC program's ``NAME_FS`` full scales; a DDA word as
a fraction of full scale).

``load_wnc(path)``: a ROM file (``alpha69 asm``'s output: its symbols, no source; the source
beside it, same name with ``.s``, is assembled for the lines when it makes the same ROM), an
assembler source (``.s``), or None: the built-in alpha program (``firmware/wnc/alpha.s``).
``load_dda(path)``: a DDA image, a patch source (``.dda``), or None: the built-in alpha patch
at level flight.
"""

from __future__ import annotations

from pathlib import Path

from alpha69.asm.dda.image import read_image
from alpha69.asm.dda.patch import assemble_patch_file
from alpha69.asm.lexer import AsmError
from alpha69.asm.wnc.assembler import assemble_file
from alpha69.asm.wnc.hexfile import read_hex
from alpha69.errors import UserError, clip
from alpha69.firmware.wnc import source
from alpha69.isa.wnc.tables import (INDEX_ADDR, ROM_WORDS, SCRATCH_WORDS, format_instruction,
                                    is_extended, decode)

__all__ = ["WNCProgram", "DDAProgramInfo", "load_wnc", "load_dda", "number"]


def number(text: str) -> int | None:
    """An integer in decimal, ``0x`` hex, ``0o`` octal or ``0b`` binary; None if not one."""
    try:
        return int(text, 0)
    except ValueError:
        return None


def _user(exc: Exception) -> UserError:
    return exc if isinstance(exc, UserError) else UserError(str(exc))


class WNCProgram:
    """A WNC program's names, lines and scales (see the module docstring)."""
    machine = "wnc"

    def __init__(self, image, name: str):
        self.image, self.name = image, name
        self.rom = list(image.rom)
        self.labels = image.rom_labels()
        self.words = {n: int(s.value) for n, s in image.symbols.items()
                      if s.kind == "scratch"}
        self.words.setdefault("INDEX", INDEX_ADDR)
        self.word_names = {}
        for n, a in sorted(self.words.items(), key=lambda kv: kv[1]):
            self.word_names.setdefault(a, n)
        self.lines = {}
        for sl in image.lines:
            for a in sl.addresses[:1]:
                self.lines[a] = (sl.loc, sl.text.strip())
        sym = image.symbols
        self.scales = {a: float(sym[f"{n}_FS"].value) for n, a in self.words.items()
                       if f"{n}_FS" in sym}

    def address(self, text: str) -> int:
        """A ROM address: a label, ``label+N`` or a number 0..255."""
        base, _, off = text.partition("+")
        a = number(base)
        if a is None:
            if base not in self.labels:
                raise UserError(f"no label {clip(base)!r} in {self.name}")
            a = self.labels[base]
        if off:
            n = number(off)
            if n is None:
                raise UserError(f"{clip(text)!r}: the offset is a number")
            a += n
        if not 0 <= a < ROM_WORDS:
            raise UserError(f"address {a} is out of range (the ROM has {ROM_WORDS} words)")
        return a

    def word(self, text: str) -> int:
        """A scratchpad address: a word's name or a number 0..30."""
        a = number(text)
        if a is None:
            if text not in self.words:
                raise UserError(f"no scratchpad word {clip(text)!r} in {self.name}")
            a = self.words[text]
        if not 0 <= a < SCRATCH_WORDS:
            raise UserError(f"scratchpad address {a} is out of range (0..30)")
        return a

    def label_of(self, a: int) -> str:
        best = max(((v, n) for n, v in self.labels.items() if v <= a), default=None)
        if best is None:
            return ""
        return best[1] if best[0] == a else f"{best[1]}+{a - best[0]}"

    def instruction(self, a: int) -> str:
        word = self.rom[a]
        info = self.image.words[a]
        if info is not None and info.role != "instruction":
            return f".word 0x{word:03x}   ({info.role})"
        ext = self.rom[a + 1] if is_extended(word) and a + 1 < ROM_WORDS else None
        text = format_instruction(word, ext)
        d = decode(word)
        if ext is not None and d.info is not None and ext in self.labels.values():
            text += f"   -> {self.label_of(ext)}"
        return text

    def rom_constant(self, label: str) -> str:
        """A ROM label: its constant at its scale (``.fix``), or its instruction."""
        a = self.labels[label]
        info = self.image.words[a]
        if info is not None and info.role == "constant-hi" and info.constant is not None:
            value = info.constant / (1 << info.frac_bits)
            return (f"{label} = ROM {a} constant 0x{info.constant & 0xFFFF:04x}  "
                    f"{info.constant:>6}  = {value:+.6g} (x 2^-{info.frac_bits})")
        return f"{label} = ROM {a}: {self.instruction(a)}"

    def size(self, a: int) -> int:
        d = decode(self.rom[a])
        return 2 if d.info is not None and is_extended(self.rom[a]) else 1

    def source_line(self, a: int) -> str:
        got = self.lines.get(a)
        return f"{Path(got[0].file).name}:{got[0].line}  {got[1]}" if got else ""

    def completions(self) -> list[str]:
        return sorted(self.labels) + sorted(self.words)


def load_wnc(path: str | None) -> WNCProgram:
    try:
        if path is None:
            return WNCProgram(assemble_file(source("alpha.s")), "alpha.s")
        p = Path(path)
        if not p.exists():
            raise UserError(f"{path}: no such file")
        if p.suffix == ".s":
            return WNCProgram(assemble_file(p), p.name)
        image = read_hex(p)
        src = p.with_suffix(".s")
        if src.exists():
            try:
                full = assemble_file(src)
                if full.rom == image.rom:           # the lines of the very ROM
                    return WNCProgram(full, p.name)
            except AsmError:
                pass
        return WNCProgram(image, p.name)
    except AsmError as exc:
        raise _user(exc) from None


class DDAProgramInfo:
    """A DDA program's names (units, channels, D/A channels) and patch lines."""
    machine = "dda"

    def __init__(self, program, name: str, compiled=None, patch=None):
        self.program, self.name, self.compiled, self.patch = program, name, compiled, patch
        self.params = program.params
        self.units = {n: s for s, n in program.unit_names.items()}
        self.unit_lines = {}
        if compiled is not None:
            text = compiled.lines
            for u in compiled.units:
                line = text[u.line - 1].strip() if 0 < u.line <= len(text) else ""
                self.unit_lines[u.slot] = (u.line, line)

    def unit(self, text: str) -> int:
        """A unit: its name or a number."""
        u = number(text)
        if u is None:
            if text not in self.units:
                raise UserError(f"no unit {clip(text)!r} in {self.name}")
            u = self.units[text]
        if not 0 <= u < self.params.units:
            raise UserError(f"unit {u} is out of range (0..{self.params.units - 1})")
        return u

    def unit_name(self, u: int) -> str:
        return self.program.unit_names.get(u, "")

    def source_line(self, u: int) -> str:
        got = self.unit_lines.get(u)
        return f"{self.name}:{got[0]}  {got[1]}" if got else ""

    def fraction(self, word: int) -> float:
        """A signed word as a fraction of full scale."""
        return word / (1 << (self.params.word_bits - 1))

    def completions(self) -> list[str]:
        return sorted(self.units)


def load_dda(path: str | None) -> DDAProgramInfo:
    try:
        if path is None:
            # deferred: the alpha patch needs the machine's descriptor and the fit
            from alpha69.sim.machines import machine
            patch, cp = machine("dda").program().nominal()
            return DDAProgramInfo(cp.program, "alpha.dda", cp, patch)
        p = Path(path)
        if not p.exists():
            raise UserError(f"{path}: no such file")
        if p.suffix == ".dda":
            cp = assemble_patch_file(p)
            return DDAProgramInfo(cp.program, p.name, cp)
        return DDAProgramInfo(read_image(p), p.name)
    except AsmError as exc:
        raise _user(exc) from None
