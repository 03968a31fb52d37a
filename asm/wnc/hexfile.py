"""ROM files: ``$readmemh`` text, one 3-hex-digit word per line, symbols in ``//`` comments.

A Verilog ``$readmemh`` reads the words and skips the comments; :func:`read_hex` also restores
from the comment lines the symbol table (``// @sym NAME KIND VALUE WORDS USE``), the I/O words
(``// @input NAME ADDR``, ``// @output NAME ADDR``) and the role of every ROM word (``// @roles``
followed by one letter per word: i instruction, a address word, h/l constant high/low word,
w raw word, - unused; ``// @frac ADDR BITS`` gives a constant's scale). ``@addr`` lines (hex)
move the load address, as in ``$readmemh``.

``// @words N`` says how many word lines the file holds; :func:`parse_hex` requires it and
counts them, so a truncated or empty file is an error instead of a ROM of no-ops (a plain
``$readmemh`` file from elsewhere needs that one line added).
"""

from __future__ import annotations

import math
import os
import re

from alpha69.errors import UserError
from alpha69.files import write_text_atomic
from alpha69.readers import decode_utf8, read_bytes
from alpha69.isa.wnc.tables import ROM_WORDS, SCRATCH_WORDS

from alpha69.asm.wnc.assembler import join_constant
from alpha69.asm.wnc.image import Image, Symbol, WordInfo
from alpha69.asm.lexer import AsmError

__all__ = ["format_hex", "write_hex", "read_hex", "parse_hex", "write_text_atomic", "MAGIC"]

_ROLE_LETTER = {"instruction": "i", "address-word": "a", "constant-hi": "h", "constant-lo": "l",
                "word": "w"}
_LETTER_ROLE = {v: k for k, v in _ROLE_LETTER.items()}
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z", re.ASCII)
_HEX = re.compile(r"[0-9A-Fa-f]{1,3}\Z", re.ASCII)
_ADDR = re.compile(r"[0-9A-Fa-f]{1,8}\Z", re.ASCII)
_DEC = re.compile(r"[0-9]{1,9}\Z", re.ASCII)
_KINDS = ("rom", "scratch", "equ")
MAGIC = "// alpha69 whole-number computer ROM"     # how a ROM file begins
_USES = ("var", "reg", "input", "output", "-")


def format_hex(image: Image, comments: dict[int, str] | None = None) -> str:
    """The ROM file text. ``comments`` (address -> text) annotate word lines."""
    out = [f"{MAGIC}: {ROM_WORDS} words x 10 bits, $readmemh format",
           f"// {image.usage()}", f"// @words {len(image.rom)}"]
    for s in image.symbols.values():
        value = repr(s.value) if isinstance(s.value, float) else str(s.value)
        out.append(f"// @sym {s.name} {s.kind} {value} {s.words} {s.io or '-'}")
    for n, a in image.inputs.items():
        out.append(f"// @input {n} {a}")
    for n, a in image.outputs.items():
        out.append(f"// @output {n} {a}")
    out.append("// @roles " + "".join("-" if w is None else _ROLE_LETTER.get(w.role, "w")
                                       for w in image.words))
    for a, w in enumerate(image.words):
        if w is not None and w.role == "constant-hi" and w.frac_bits:
            out.append(f"// @frac {a} {w.frac_bits}")
    out.append("@000")
    for a, word in enumerate(image.rom):
        note = (comments or {}).get(a)
        out.append(f"{word:03X}" + (f"  // {a:03o} {note}" if note else ""))
    return "\n".join(out) + "\n"


def write_hex(image: Image, path: str | os.PathLike, comments: dict[int, str] | None = None) -> None:
    write_text_atomic(path, format_hex(image, comments))


def read_hex(path: str | os.PathLike) -> Image:
    path = os.fspath(path)
    try:
        data = read_bytes(path, "ROM file")
    except UserError as exc:
        raise AsmError(exc.message, file=path) from None
    if b"\0" in data:
        raise AsmError("not a text file", file=path)
    try:
        text = decode_utf8(data, path)
    except UserError as exc:
        raise AsmError("not a text file: " + exc.message, file=path, line=exc.line) from None
    return parse_hex(text, path)


def parse_hex(text: str, filename: str = "<rom>") -> Image:
    img = Image()
    roles: str | None = None
    fracs: dict[int, int] = {}
    written = [False] * ROM_WORDS
    declared: list[tuple[int, int]] = []           # (count, line) of the @words line
    given = 0
    addr = 0
    lineno = 1
    for lineno, raw in enumerate(text.split("\n"), start=1):
        def err(msg: str) -> AsmError:
            return AsmError(msg, file=filename, line=lineno)

        line = raw.strip()
        if line.startswith("//"):
            parts = line[2:].split()
            if parts and parts[0] == "@words":
                if len(parts) != 2 or not _DEC.match(parts[1]) \
                        or not 1 <= int(parts[1]) <= ROM_WORDS or declared:
                    raise err(f"bad @words line (expected one '// @words N', N = 1..{ROM_WORDS})")
                declared.append((int(parts[1]), lineno))
            elif parts and parts[0].startswith("@"):
                roles = _directive(parts, img, fracs, err) or roles
            continue
        if "//" in line:
            line = line[:line.index("//")]
        for tok in line.split():
            if tok.startswith("@"):
                if not _ADDR.match(tok[1:]) or int(tok[1:], 16) >= ROM_WORDS:
                    raise err(f"bad address {tok!r} (expected @0-@{ROM_WORDS - 1:X} in hex)")
                addr = int(tok[1:], 16)
                continue
            if not _HEX.match(tok) or int(tok, 16) >= 1 << 10:
                raise err(f"bad word {tok!r} (expected 3 hex digits, 000-3FF)")
            if addr >= ROM_WORDS:
                raise err(f"more than {ROM_WORDS} words")
            if written[addr]:
                raise err(f"ROM word {addr:03X} given twice")
            img.rom[addr] = int(tok, 16)
            written[addr] = True
            addr += 1
            given += 1
    if not declared:
        raise AsmError("no '// @words N' line: cannot tell a complete ROM file from a truncated "
                       "one" + (" (the file is empty)" if not text.strip() else ""),
                       file=filename, line=1)
    if given != declared[0][0]:
        raise AsmError(f"{given} words, but the @words line (line {declared[0][1]}) says "
                       f"{declared[0][0]}: truncated or edited file", file=filename,
                       line=lineno)
    if roles is not None:
        for a, letter in enumerate(roles):
            role = _LETTER_ROLE.get(letter)
            if role is None:
                continue
            info = WordInfo(role)
            if role in ("constant-hi", "constant-lo"):
                hi_a = a if role == "constant-hi" else a - 1
                if 0 <= hi_a < ROM_WORDS - 1:
                    info.constant = join_constant(img.rom[hi_a], img.rom[hi_a + 1])
                    info.frac_bits = fracs.get(hi_a, 0)
            img.words[a] = info
    else:
        for a in range(ROM_WORDS):
            if written[a] and img.rom[a]:
                img.words[a] = WordInfo("word")
    for name, s in img.symbols.items():
        if s.kind == "scratch" and isinstance(s.value, int):
            for b in range(s.value, min(s.value + s.words, SCRATCH_WORDS)):
                if name != "INDEX":
                    img.scratch_map[b] = name
    return img


def _directive(parts: list[str], img: Image, fracs: dict[int, int], err) -> str | None:
    key = parts[0]
    if key == "@sym":
        if len(parts) != 6 or not _NAME.match(parts[1]) or parts[2] not in _KINDS \
                or parts[5] not in _USES:
            raise err("bad @sym line (expected '// @sym NAME KIND VALUE WORDS USE')")
        name, kind = parts[1], parts[2]
        value: int | float
        if re.fullmatch(r"-?[0-9]{1,19}", parts[3], re.ASCII):
            value = int(parts[3])
        else:
            try:
                value = float(parts[3])
            except ValueError:
                raise err(f"bad @sym value {parts[3]!r}") from None
            if kind != "equ" or not math.isfinite(value) or abs(value) > 1e300:
                raise err(f"bad @sym value {parts[3]!r}")
        if not _DEC.match(parts[4]) or not 1 <= int(parts[4]) <= SCRATCH_WORDS:
            raise err(f"bad @sym size {parts[4]!r}")
        if kind == "rom" and not 0 <= value <= ROM_WORDS:
            raise err(f"ROM symbol {name} value {value} out of range")
        if kind == "scratch" and not 0 <= value < SCRATCH_WORDS:
            raise err(f"scratchpad symbol {name} value {value} out of range")
        use = None if parts[5] == "-" else parts[5]
        img.symbols[name] = Symbol(name, kind, value, int(parts[4]), None, use)
    elif key in ("@input", "@output"):
        if len(parts) != 3 or not _NAME.match(parts[1]) or not _DEC.match(parts[2]) \
                or int(parts[2]) >= SCRATCH_WORDS:
            raise err(f"bad {key} line (expected '// {key} NAME ADDR')")
        (img.inputs if key == "@input" else img.outputs)[parts[1]] = int(parts[2])
    elif key == "@roles":
        if len(parts) != 2 or len(parts[1]) != ROM_WORDS \
                or any(c not in "-iahlw" for c in parts[1]):
            raise err(f"bad @roles line (expected {ROM_WORDS} letters from '-iahlw')")
        return parts[1]
    elif key == "@frac":
        if len(parts) != 3 or not all(_DEC.match(p) for p in parts[1:]) \
                or int(parts[1]) >= ROM_WORDS or int(parts[2]) > 32:
            raise err("bad @frac line (expected '// @frac ADDR BITS')")
        fracs[int(parts[1])] = int(parts[2])
    return None
