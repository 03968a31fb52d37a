"""Assembly listing: every source line with the ROM words it produced.

Columns: ROM address (octal), the word in octal and in hex, the instruction's clock count (from
``isa.tables.clocks``), then the source. Address words and constants get a line each, with their
role and value (a constant as an integer and as a real number at its scale).
"""

from __future__ import annotations

from alpha69.isa.wnc.tables import (BIT_TIMES, CLOCK_HZ, ROM_WORDS, clocks, decode,
                                    format_instruction, is_extended)

from alpha69.asm.wnc.assembler import join_constant
from alpha69.asm.wnc.image import Image, WordInfo

__all__ = ["listing", "describe_word"]

_HEAD = "addr  oct  hex   clk  source"


def describe_word(image: Image, a: int) -> str:
    """What the word at ``a`` is, for the listing (and the ROM file's comments)."""
    w: WordInfo | None = image.words[a]
    word = image.rom[a]
    if w is None:
        return "unused"
    if w.role == "address-word":
        return f"  address word -> {word:03o} ({word})"
    if w.role in ("constant-hi", "constant-lo"):
        hi_a = a if w.role == "constant-hi" else a - 1
        value = w.constant
        if value is None and 0 <= hi_a < ROM_WORDS - 1:
            value = join_constant(image.rom[hi_a], image.rom[hi_a + 1])
        half = "bits 15..6" if w.role == "constant-hi" else "bits 5..0"
        text = f"  constant {half}: {value}"
        if w.frac_bits and value is not None:
            text += f" = {value / (1 << w.frac_bits)!r} (x 2^-{w.frac_bits})"
        return text
    if w.role == "instruction":
        d = decode(word)
        if d.info is None:
            return f"no-op (order code {d.code})"
        ext = image.rom[a + 1] if is_extended(word) and a + 1 < ROM_WORDS else None
        return format_instruction(word, ext)
    return "word"


def _row(image: Image, a: int, text: str) -> str:
    w = image.words[a]
    word = image.rom[a]
    clk = f"{clocks(word):4d}" if w is not None and w.role == "instruction" else "    "
    return f"{a:03o}  {word:04o} {word:03X} {clk}  {text}"


def listing(image: Image) -> str:
    out = [f"; alpha69 listing: {image.usage()}", _HEAD]
    if image.lines:
        last_file = None
        for sl in image.lines:
            if sl.loc.file != last_file:
                out.append(f"{'':20}; --- {sl.loc.file}")
                last_file = sl.loc.file
            if not sl.addresses:
                out.append(f"{'':20}{sl.loc.line:5d}  {sl.text}")
                continue
            for i, a in enumerate(sl.addresses):
                w = image.words[a]
                if i == 0:
                    text = f"{sl.loc.line:5d}  {sl.text}"
                    if w is not None and w.role.startswith("constant"):
                        text += f"    ;{describe_word(image, a)}"
                    out.append(_row(image, a, text))
                else:
                    out.append(_row(image, a, f"{'':5}  {describe_word(image, a).strip()}"))
    else:
        for a in range(ROM_WORDS):
            if image.words[a] is not None or image.rom[a]:
                out.append(_row(image, a, describe_word(image, a)))
    # timing summary, symbols, notes
    out.append("")
    out.append(f"; clocks: {BIT_TIMES} per word time, {CLOCK_HZ // 1_000_000} MHz")
    if image.symbols:
        out.append("; symbols")
        for s in sorted(image.symbols.values(), key=lambda s: (s.kind, s.name)):
            v = s.value
            shown = f"{v:03o} ({v})" if s.kind == "rom" and isinstance(v, int) else repr(v)
            extra = f", {s.words} words" if s.words > 1 else ""
            use = f" {s.io}" if s.io else ""
            out.append(f";   {s.name:<16} {s.kind:<8}{use:<8} {shown}{extra}")
    if image.inputs:
        out.append("; A/D input words: " + ", ".join(f"{n}={a}" for n, a in image.inputs.items()))
    if image.outputs:
        out.append("; D/A output words: " + ", ".join(f"{n}={a}"
                                                    for n, a in image.outputs.items()))
    for note in image.notes:
        out.append(f"; {note}")
    return "\n".join(out) + "\n"
