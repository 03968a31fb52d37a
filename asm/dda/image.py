"""The DDA image file: one text file holding a whole :class:`DDAProgram`, the contents of the
DDA's read-only memories (report Section V.3.6, Figure 28: "the program memory and scale
constant memory are solid-state, read-only types"; 3.3: the initial conditions "stored in the
machine"), and the names the listing and the debuggers show.

Format (``docs/dda-patch.md``): a first line ``// alpha69 DDA image v1``; then for each memory a
header ``@NAME WORDS BITS`` followed by exactly WORDS lines of one hex word each (two's
complement for the signed memories), in the order program, scale, y0, r0, w0, da; a word line may
end in a ``//`` comment. Names are comment lines ``// @unit SLOT NAME``, ``// @channel C NAME``,
``// @da J NAME``; other ``//`` lines are comments. Each memory's data is a ``$readmemh`` block.
"""

from __future__ import annotations

import os
import re

from alpha69.files import write_text_atomic
from alpha69.readers import read_text
from alpha69.isa.dda.tables import (CHANNELS, DA_CHANNELS, DA_MAP_BITS, DA_NONE, INC_ADDR_BITS,
                                    PROG_BITS, UNITS, WORD_BITS, WORD_MASK, DDAProgram,
                                    decode_program_word, signed)

from alpha69.asm.lexer import AsmError

__all__ = ["MAGIC", "MEMORIES", "format_image", "write_image", "read_image", "parse_image"]

MAGIC = "// alpha69 DDA image v1"
# (name, words, bits, signed): the file's sections, in order
MEMORIES = (("program", UNITS, PROG_BITS, False), ("scale", UNITS, WORD_BITS, True),
            ("y0", UNITS, WORD_BITS, True), ("r0", UNITS, WORD_BITS, True),
            ("w0", CHANNELS, WORD_BITS, True), ("da", DA_CHANNELS, DA_MAP_BITS, False))
_DA_EN = 1 << INC_ADDR_BITS
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z", re.ASCII)
_INDEX = re.compile(r"[0-9]{1,3}\Z", re.ASCII)
_NAMES = {"@unit": ("unit_names", UNITS), "@channel": ("channel_names", CHANNELS),
          "@da": ("da_names", DA_CHANNELS)}


def _words(prog: DDAProgram, name: str) -> list[int]:
    if name == "da":
        return [0 if u == DA_NONE else _DA_EN | u for u in prog.da_map]
    if name == "program":
        return list(prog.program)
    return [v & WORD_MASK for v in getattr(prog, name)]


def _comment(prog: DDAProgram, name: str, i: int) -> str:
    if name == "program":
        if not prog.program[i] and i not in prog.unit_names:
            return ""
        d = decode_program_word(prog.program[i])
        ins = [f"{f}={'-' if d[f][1] else ''}{prog.name_of(d[f][0])}"
               for f in ("dx", "dy1", "dy2", "dy3") if d[f] is not None]
        rule = " trapezoidal" if d["trapezoidal"] else ""
        check = f" check={prog.name_of(d['check'])}" if d["check"] is not None else ""
        return f"{i} {prog.name_of(i)}: {' '.join(ins) or 'no inputs'}{rule}{check}"
    if name == "da":
        return f"da{i} -> {prog.name_of(prog.da_map[i])}" if prog.da_map[i] != DA_NONE else ""
    v = getattr(prog, name)[i]
    return f"{i} {v}" if v else ""


def format_image(prog: DDAProgram) -> str:
    prog.check()
    if not prog.params.is_report:         # the image's headers name no machine: the report's
        raise ValueError(f"a program for {prog.params.describe()}: image files are the report's")
    out = [MAGIC, "// memories: @NAME WORDS BITS, then WORDS hex words (docs/dda-patch.md)"]
    for kind, (attr, n_max) in _NAMES.items():
        for i, n in sorted(getattr(prog, attr).items()):
            if not _NAME.match(n) or not 0 <= i < n_max:
                raise ValueError(f"{attr}[{i}] = {n!r}: not an identifier at an index "
                                 f"0-{n_max - 1}")
            out.append(f"// {kind} {i} {n}")
    for name, words, bits, _ in MEMORIES:
        digits = (bits + 3) // 4
        out.append(f"@{name} {words} {bits}")
        for i, w in enumerate(_words(prog, name)):
            note = _comment(prog, name, i)
            out.append(f"{w:0{digits}X}" + (f"  // {note}" if note else ""))
    return "\n".join(out) + "\n"


def write_image(prog: DDAProgram, path: str | os.PathLike) -> None:
    """Write the image file atomically (a failure leaves no partial file)."""
    write_text_atomic(path, format_image(prog))


def read_image(path: str | os.PathLike) -> DDAProgram:
    return parse_image(read_text(path, "DDA image"), os.fspath(path))


def parse_image(text: str, filename: str = "<image>") -> DDAProgram:
    """The program an image file holds; every malformed line is an error at its line."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    if not lines or lines[0].rstrip("\r") != MAGIC:
        raise AsmError(f"not a DDA image (the first line must be {MAGIC!r})", file=filename,
                       line=1)
    prog = DDAProgram()
    memory: dict[str, list[int]] = {}
    current: tuple[str, int, int, bool] | None = None
    start = 0
    for lineno, raw in enumerate(lines[1:], start=2):
        def err(msg: str) -> AsmError:
            return AsmError(msg, file=filename, line=lineno)

        line = raw.strip()
        if line.startswith("//"):
            parts = line[2:].split()
            if parts and parts[0].startswith("@"):
                _name_line(parts, prog, err)
            continue
        if "//" in line:
            line = line[:line.index("//")].strip()
        if not line:
            continue
        if line.startswith("@"):
            _finish(current, memory, filename, lineno, start)
            current = _header(line, memory, err)
            memory[current[0]] = []
            start = lineno
            continue
        if current is None:
            raise err(f"word {line!r} before the first @memory header")
        name, words, bits, is_signed = current
        if len(memory[name]) == words:
            raise err(f"memory {name!r} has {words} words; this is one more")
        digits = (bits + 3) // 4
        if not re.fullmatch(f"[0-9A-Fa-f]{{1,{digits}}}", line) or int(line, 16) >> bits:
            raise err(f"bad {name} word {line!r} (expected {bits} bits in hex)")
        w = int(line, 16)
        if name == "da" and w & _DA_EN and w & ~_DA_EN >= UNITS:
            raise err(f"bad D/A word {line!r}: unit {w & ~_DA_EN} is not 0-{UNITS - 1}")
        if name == "da" and w and not w & _DA_EN:
            raise err(f"bad D/A word {line!r}: not enabled (bit {INC_ADDR_BITS}) but names a "
                      f"unit")
        memory[name].append(w)
    _finish(current, memory, filename, len(lines) + 1, start)
    for name, words, bits, is_signed in MEMORIES:
        if name not in memory:
            raise AsmError(f"no @{name} memory (the image must hold all of "
                           f"{', '.join(m[0] for m in MEMORIES)})", file=filename,
                           line=len(lines) + 1)
    prog.program = memory["program"]
    for name in ("scale", "y0", "r0", "w0"):
        setattr(prog, name, [signed(w) for w in memory[name]])
    prog.da_map = [w & ~_DA_EN if w & _DA_EN else DA_NONE for w in memory["da"]]
    return prog.check()


def _header(line: str, memory: dict, err) -> tuple[str, int, int, bool]:
    parts = line[1:].split()
    known = {m[0]: m for m in MEMORIES}
    if len(parts) != 3 or parts[0] not in known:
        raise err(f"bad memory header {line!r} (expected '@NAME WORDS BITS' with NAME one of "
                  f"{', '.join(known)})")
    m = known[parts[0]]
    if parts[1:] != [str(m[1]), str(m[2])]:
        raise err(f"memory {m[0]!r} is {m[1]} words of {m[2]} bits, not "
                  f"{parts[1]} x {parts[2]}")
    if m[0] in memory:
        raise err(f"memory {m[0]!r} given twice")
    return m


def _finish(current, memory: dict, filename: str, lineno: int, start: int) -> None:
    if current is not None and len(memory[current[0]]) != current[1]:
        raise AsmError(f"memory {current[0]!r} (line {start}) ends after "
                       f"{len(memory[current[0]])} of {current[1]} words", file=filename,
                       line=lineno)


def _name_line(parts: list[str], prog: DDAProgram, err) -> None:
    if parts[0] not in _NAMES:
        raise err(f"unknown name line '// {parts[0]}' (expected {', '.join(_NAMES)})")
    attr, n = _NAMES[parts[0]]
    if len(parts) != 3 or not _INDEX.match(parts[1]) or int(parts[1]) >= n \
            or not _NAME.match(parts[2]):
        raise err(f"bad name line (expected '// {parts[0]} INDEX NAME', INDEX 0-{n - 1})")
    names = getattr(prog, attr)
    if int(parts[1]) in names:
        raise err(f"{parts[0]} {parts[1]} named twice")
    names[int(parts[1])] = parts[2]
