"""The names of upsets on a machine's RTL (report Section V.4.1: "an error" in the whole-number
computer; V.3.3: in the DDA), one ``--inject`` language for both machines over the one table of
their state (``rtl.state.targets``), docs/interpretations.md R3:

- ``ff:NAME:CLOCK:BIT``: bit BIT of register NAME (``arith.acc.accumulator``, ``io.da3``);
- ``mem:NAME:WORD:CLOCK:BIT``: bit BIT of word WORD of memory NAME (``scratchpad.storage``,
  ``increments.storage``). The DDA's MOS shift registers are memories of words here
  (``mem:y_memory:UNIT:CLOCK:BIT``: bit BIT of unit UNIT's Y word wherever the recirculating
  register holds it at that clock; ``machine.extra["shift_memories"]``, ``rtl.dda.shiftmem``),
  not registers of 960 flip-flops: ``ff:y_memory.bits`` is refused, naming the ``mem:`` form.

The bit is inverted right after the clock edge that ends clock CLOCK (run clocks counted from
reset, 0 the first, as the records count them). An upset's *engine form* is ``(clock, target,
word, bit)`` with ``target`` a ``rtl.state`` target (word 0 of a register); a shift register's
bit is its position in the register at that clock (``(clock, "y_memory.bits", 0, 937)``), so
the engines flip a register's bit and know nothing of words. ``parse`` reads a text into that
form (one line naming what is wrong otherwise), ``text_of`` writes it back; ``names`` is the
language's table, ``table`` its Markdown for the docs.
"""

from __future__ import annotations

import difflib
import functools
from dataclasses import dataclass
from typing import Callable, Mapping

from alpha69.errors import UserError, clip
from alpha69.rtl import Machine
from alpha69.rtl.state import targets

__all__ = ["Name", "names", "form", "parse", "resolve", "text_of", "check_bit", "table",
           "shift_of"]


@dataclass(frozen=True)
class Name:
    """One name of the language: ``kind`` "ff" (``width`` bits) or "mem" (``words`` words of
    ``width`` bits); ``target`` the ``rtl.state`` target it flips; ``shift`` the shift
    register's view (``rtl.dda.shiftmem.ShiftView``) if it is one."""
    name: str
    kind: str
    width: int
    words: int
    target: str
    shift: object = None

    @property
    def bits(self) -> int:
        return self.width * self.words

    @property
    def module(self) -> str:
        """The module path the name belongs to (for its unit of the block diagram)."""
        return self.name if self.shift is not None else self.name.rpartition(".")[0]


@functools.lru_cache(maxsize=None)
def _tables(machine: Machine):
    views = {v.register: v for v in machine.extra.get("shift_memories", ())}
    out = {}
    for t in targets(machine):
        v = views.get(t.name)
        if v is not None:
            out[v.name] = Name(v.name, "mem", t.width // v.words, v.words, t.name, v)
        else:
            out[t.name] = Name(t.name, t.kind, t.width, t.words, t.name)
    return out, views


def names(machine: Machine) -> dict[str, Name]:
    """Every name of ``machine``'s upsets, in the design's order."""
    return dict(_tables(machine)[0])


def shift_of(machine: Machine, target: str):
    """The ShiftView of ``target`` (a ``rtl.state`` register), or None: not a shift register."""
    return _tables(machine)[1].get(target)


def form(n: Name) -> str:
    return f"ff:{n.name}:CLOCK:BIT" if n.kind == "ff" else f"mem:{n.name}:WORD:CLOCK:BIT"


def _ints(text: str, parts, what: str) -> list[int]:
    try:
        return [int(p) for p in parts]
    except ValueError:
        raise UserError(f"--inject {clip(text)!r}: {what} are integers") from None


def _name(machine: Machine, text: str, given: str, kind: str) -> Name:
    """The name ``given`` of ``kind`` ("ff" or "mem"), or one line naming close ones."""
    table, views = _tables(machine)
    n = table.get(given)
    what = "register" if kind == "ff" else "memory"
    label = machine.name.upper()
    if n is None:
        if given in views:
            v = views[given]
            raise UserError(f"--inject {clip(text)!r}: {given} is the MOS shift register "
                            f"{v.name}, its bits named by word: mem:{v.name}:WORD:CLOCK:BIT")
        if given in machine.extra.get("read_only", ()):
            raise UserError(f"--inject {clip(text)!r}: {given} is read-only in operation "
                            "(mask-programmed, written only through the load port before "
                            "start): not state an upset flips")
        same = [k for k, x in table.items() if x.kind == kind]
        near = difflib.get_close_matches(given, same, n=3, cutoff=0.5)
        hint = (f"did you mean {' or '.join(repr(k) for k in near)}?" if near else
                f"its {what}s are {', '.join(same[:4])}, ... (docs/interpretations.md R3)")
        raise UserError(f"--inject {clip(text)!r}: the {label} RTL has no {what} "
                        f"{clip(given)!r} ({hint})")
    if n.kind != kind:
        raise UserError(f"--inject {clip(text)!r}: {given} is a "
                        f"{'register' if n.kind == 'ff' else 'memory'}: {form(n)}")
    return n


def check_bit(text: str, n: Name, bit: int, clock: int, first: int = 0) -> None:
    """One line if ``bit`` is not a bit of ``n``'s words or ``clock`` is before ``first``."""
    if not 0 <= bit < n.width:
        raise UserError(f"--inject {clip(text)!r}: BIT 0..{n.width - 1} ({n.name} has "
                        f"{n.width} bit{'s' if n.width > 1 else ''})")
    if clock < first:
        raise UserError(f"--inject {clip(text)!r}: CLOCK >= {first}")


def _word(text: str, given: str, n: Name, words) -> int:
    """WORD of a ``mem:`` upset: a number below the memory's depth or, where ``words`` has a
    lookup for the memory, a name (``words[name] = (lookup, what the names are)``)."""
    lookup, what = words.get(n.name, (None, ""))
    try:
        word = int(given)
    except ValueError:
        word = lookup(given) if lookup is not None else None
        if word is None:
            names_ = f" or {what}" if what else ""
            raise UserError(f"--inject {clip(text)!r}: WORD is a number 0..{n.words - 1}"
                            f"{names_}, not {clip(given)!r}") from None
    if not 0 <= word < n.words:
        raise UserError(f"--inject {clip(text)!r}: WORD 0..{n.words - 1} ({n.name} has "
                        f"{n.words} words)")
    return word


def resolve(n: Name, word: int, bit: int, clock: int) -> tuple[int, str, int, int]:
    """The engine form of bit ``bit`` of word ``word`` of ``n`` at ``clock``."""
    if n.shift is not None:
        return (clock, n.target, 0, n.shift.position(word, bit, clock))
    return (clock, n.target, word, bit)


def parse(machine: Machine, text: str,
          words: Mapping[str, tuple[Callable[[str], int | None], str]] | None = None,
          first: int = 0) -> tuple[int, str, int, int]:
    """The engine form of an ``ff:`` or ``mem:`` text (``words``: WORD names, see ``_word``;
    ``first``: the first CLOCK taken)."""
    parts = text.split(":")
    if parts[0] == "ff":
        if len(parts) != 4:
            raise UserError(f"--inject {clip(text)!r}: expected ff:NAME:CLOCK:BIT")
        n = _name(machine, text, parts[1], "ff")
        clock, bit = _ints(text, parts[2:], "CLOCK and BIT")
        word = 0
    elif parts[0] == "mem":
        if len(parts) != 5:
            raise UserError(f"--inject {clip(text)!r}: expected mem:NAME:WORD:CLOCK:BIT")
        n = _name(machine, text, parts[1], "mem")
        clock, bit = _ints(text, parts[3:], "CLOCK and BIT")
        word = _word(text, parts[2], n, words or {})
    else:
        raise UserError(f"--inject {clip(text)!r}: expected ff:NAME:CLOCK:BIT or "
                        "mem:NAME:WORD:CLOCK:BIT")
    check_bit(text, n, bit, clock, first)
    return resolve(n, word, bit, clock)


def text_of(machine: Machine, upset) -> str:
    """The ``ff:``/``mem:`` text of an engine form ``(clock, target, word, bit)``."""
    clock, target, word, bit = upset
    v = shift_of(machine, target)
    if v is not None:
        word, bit = v.word_bit(bit, clock)
        return f"mem:{v.name}:{word}:{clock}:{bit}"
    n = _tables(machine)[0][target]
    if n.kind == "ff":
        return f"ff:{n.name}:{clock}:{bit}"
    return f"mem:{n.name}:{word}:{clock}:{bit}"


def table(machine: Machine, golden: Callable[[Name], str]) -> str:
    """Markdown: every name, its ``--inject`` form, its unit of the block diagram, its size
    and ``golden(name)`` (whether and when the golden model takes it)."""
    rows = [f"| `--inject` | unit ({machine.figure.split('(')[-1].rstrip(')')}) | bits | "
            "golden model |", "|---|---|---:|---|"]
    table_ = names(machine)
    for n in table_.values():
        unit = machine.label(machine.unit_of(n.module))
        size = str(n.width) if n.words == 1 else f"{n.words} x {n.width}"
        rows.append(f"| `{form(n)}` | {unit} | {size} | {golden(n)} |")
    total = sum(n.bits for n in table_.values())
    flops = sum(n.bits for n in table_.values() if n.kind == "ff")
    rows.append(f"| all | {flops} flip-flops, {total - flops} memory bits | {total} | |")
    return "\n".join(rows)
