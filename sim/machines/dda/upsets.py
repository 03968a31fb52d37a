"""Upsets of the DDA (report Section V.3.3: "If an error is made in a DDA ... it remains in"), as
``--inject`` writes them and the campaigns draw them:

- ``ff:NAME:CLOCK:BIT`` and ``mem:NAME:WORD:CLOCK:BIT``: a bit of the RTL's state inverted right
  after the clock edge that ends CLOCK, the one language of both machines (``rtl.upset_names``,
  the table in docs/interpretations.md R3): any register (``io.da3``, ``timing.word``), the
  increment memory and the A/D words (``increments.storage``, ``io.ad``), and the MOS shift
  registers as memories of words (``mem:y_memory:UNIT:CLOCK:BIT``, ``r_memory``,
  ``generator.whole_words``); WORD of ``y_memory``, ``r_memory`` and ``increments.storage`` a
  number or a unit name of the alpha patch. The RTL engines take every one, the golden model
  those on its state at the end of a word time (``sim.engines.dda.golden.refusal``);
- ``inc:UNIT:CYCLE``: a wrong increment out of UNIT at the end of its word in CYCLE;
- ``y:UNIT:CYCLE:BIT`` and ``r:UNIT:CYCLE:BIT``: the Y or R bit BIT that UNIT writes back in
  CYCLE inverted (clock 960 CYCLE + 20 slot + BIT); these two and ``inc:`` are the RTL's upset
  inputs (``isa.dda.golden`` "Upsets"), taken by every engine.

UNIT is a unit name of the alpha patch (``alpha.dda``); cycle 0 is the power-up load cycle.
"""

from __future__ import annotations

import difflib

from alpha69.errors import UserError, clip
from alpha69.isa.dda.tables import CYCLE_CLOCKS, CYCLE_SECONDS, WORD_BITS
from alpha69.rtl import upset_names
from alpha69.rtl.dda import MACHINE as RTL
from alpha69.sim.engines.dda.golden import refusal
from alpha69.sim.machines.base import Upset

__all__ = ["parse_upset", "random_upset", "upset_text", "target_table", "HELP", "KINDS"]

KINDS = ("inc", "y", "r")
FORMS = ("ff:NAME:CLOCK:BIT, mem:NAME:WORD:CLOCK:BIT, inc:UNIT:CYCLE, y:UNIT:CYCLE:BIT or "
         "r:UNIT:CYCLE:BIT")
HELP = ("DDA: ff:NAME:CLOCK:BIT (a bit of RTL register NAME, e.g. io.da0, inverted right after "
        "the clock edge that ends CLOCK), mem:NAME:WORD:CLOCK:BIT (a bit of word WORD of "
        "memory NAME: increments.storage, io.ad, or a shift register y_memory, r_memory, "
        "generator.whole_words; WORD a number or a unit name of alpha.dda), inc:UNIT:CYCLE (a "
        "wrong increment out of UNIT at the end of its word), y:UNIT:CYCLE:BIT or "
        "r:UNIT:CYCLE:BIT (the Y/R bit written back at clock 960 CYCLE + 20 slot + BIT "
        "flipped), UNIT a unit name of alpha.dda; the RTL engines take all, the golden engine "
        "inc:, y:, r: and ff:/mem: at the ends of word times on Y, R, the whole words, the "
        "increments, the A/D and D/A words or the alarm")
# the memories whose WORD may be a unit name (the unit's word, or its increment's address)
UNIT_WORDS = ("y_memory", "r_memory", "increments.storage")


def _slots(program) -> dict[str, int]:
    return {u.name: u.slot for u in program.nominal()[1].units}


def _rtl_form(text: str, program) -> Upset:
    slots = _slots(program)
    words = {name: (slots.get, "a unit name of alpha.dda") for name in UNIT_WORDS}
    clock, target, word, bit = form = upset_names.parse(RTL, text, words)
    return Upset(text, clock, form, {"target": target, "word": word, "bit": bit,
                                     "clock": clock, "cycle": clock // CYCLE_CLOCKS})


def parse_upset(text: str, program) -> Upset:
    parts = text.split(":")
    if parts[0] in ("ff", "mem"):
        return _rtl_form(text, program)
    if not parts or parts[0] not in KINDS or len(parts) not in (3, 4):
        raise UserError(f"--inject {clip(text)!r}: on the DDA expected {FORMS}")
    try:
        cycle = int(parts[2])
        bit = int(parts[3]) if len(parts) == 4 else 0
    except ValueError:
        raise UserError(f"--inject {text!r}: CYCLE and BIT are integers") from None
    if parts[0] != "inc" and len(parts) != 4 or not 0 <= bit < WORD_BITS or cycle < 1:
        raise UserError(f"--inject {text!r}: a Y/R fault needs a BIT 0..{WORD_BITS - 1}; "
                        "CYCLE >= 1")
    names = program.unit_names()
    if parts[1] not in names:
        near = difflib.get_close_matches(parts[1], names, n=1)
        hint = (f"did you mean {near[0]!r}?" if near else
                f"its {len(names)} units are {', '.join(names[:6])}, ...: the listing of "
                "`alpha69 dda-asm` names them all")
        raise UserError(f"--inject: no unit {clip(parts[1])!r} in alpha.dda ({hint})")
    return Upset(text, cycle * CYCLE_CLOCKS, (), {"kind": parts[0], "unit": parts[1],
                                                  "cycle": cycle, "bit": bit})


def cycle_at(t_s: float) -> int:
    """The cycle running at ``t_s`` seconds of the flight (cycle 0 is the load cycle)."""
    return int(round(t_s / CYCLE_SECONDS)) + 1


def upset_text(spec: dict) -> str:
    """The ``--inject`` text of a campaign's upset ``spec`` (``kind``, ``unit``, ``bit``,
    ``t_fault`` in seconds)."""
    cycle = cycle_at(spec["t_fault"])
    kind, unit = spec["kind"], spec["unit"]
    return f"inc:{unit}:{cycle}" if kind == "inc" else f"{kind}:{unit}:{cycle}:{spec.get('bit', 0)}"


def random_upset(rng, program) -> dict:
    """A Y or R bit of a random unit of the patch (the campaigns' draw)."""
    kind, unit, bit = rng.choice(("y", "r")), rng.choice(program.unit_names()), \
        rng.randrange(WORD_BITS)
    return {"kind": kind, "unit": unit, "bit": bit}


def target_table() -> str:
    """Markdown: every register and memory of the DDA an upset can flip, its ``--inject``
    form, its unit of Figure 28 and whether the golden model takes it (docs R3)."""
    return upset_names.table(RTL, lambda n: "at clocks 20 k - 1" if refusal(
        (19, n.target, 0, 0)) is None else "no")
