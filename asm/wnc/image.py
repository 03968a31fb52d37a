"""The assembler's output: a ROM image with its symbols, I/O words and per-word provenance."""

from __future__ import annotations

from dataclasses import dataclass, field

from alpha69.isa.wnc.tables import INDEX_ADDR, ROM_WORDS, SCRATCH_WORDS

__all__ = ["SourceLoc", "WordInfo", "Symbol", "Image", "ROLES", "SourceLine"]

# What a ROM word is, as the assembler placed it.
ROLES = ("instruction", "address-word", "constant-hi", "constant-lo", "word")


@dataclass(frozen=True)
class SourceLoc:
    file: str
    line: int
    column: int = 1

    def __str__(self) -> str:
        return f"{self.file}:{self.line}"


@dataclass
class WordInfo:
    role: str                       # one of ROLES
    loc: SourceLoc | None = None
    constant: int | None = None     # constant-hi/-lo: the 16-bit constant (signed)
    frac_bits: int = 0              # constant-hi/-lo: its scale (value = constant / 2**frac_bits)


@dataclass
class Symbol:
    name: str
    kind: str                       # "rom", "scratch", "equ"
    value: int | float
    words: int = 1                  # scratch: words allocated (arrays)
    loc: SourceLoc | None = None
    io: str | None = None           # scratch: "input", "output", "reg", "var" (None: predefined)


@dataclass
class SourceLine:
    """One source line as the listing shows it: where it came from and the ROM words it made."""
    loc: SourceLoc
    text: str
    addresses: list[int] = field(default_factory=list)


@dataclass
class Image:
    rom: list[int] = field(default_factory=lambda: [0] * ROM_WORDS)
    words: list[WordInfo | None] = field(default_factory=lambda: [None] * ROM_WORDS)
    symbols: dict[str, Symbol] = field(default_factory=dict)
    inputs: dict[str, int] = field(default_factory=dict)      # A/D words: name -> scratch address
    outputs: dict[str, int] = field(default_factory=dict)     # D/A words: name -> scratch address
    notes: list[str] = field(default_factory=list)            # e.g. .fix quantization
    lines: list[SourceLine] = field(default_factory=list)     # for the listing
    scratch_map: dict[int, str] = field(default_factory=dict) # scratch address -> owning symbol

    @property
    def rom_used(self) -> int:
        return sum(1 for w in self.words if w is not None)

    @property
    def scratch_used(self) -> int:
        """Scratchpad words in use, the index register (word 0) always included."""
        used = set(self.scratch_map)
        used.add(INDEX_ADDR)
        return len(used)

    def usage(self) -> str:
        return (f"ROM {self.rom_used}/{ROM_WORDS} words, "
                f"scratchpad {self.scratch_used}/{SCRATCH_WORDS} words")

    def scratch_symbols(self) -> dict[str, Symbol]:
        return {n: s for n, s in self.symbols.items() if s.kind == "scratch"}

    def rom_labels(self) -> dict[str, int]:
        return {n: int(s.value) for n, s in self.symbols.items() if s.kind == "rom"}

    def initial_scratchpad(self) -> list[int]:
        """All-zero scratchpad of the machine's size (a convenience for the golden model)."""
        return [0] * SCRATCH_WORDS
