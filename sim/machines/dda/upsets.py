"""Upsets of the DDA (report Section V.3.3: "If an error is made in a DDA ... it remains in"), as
``--inject`` writes them and the campaigns draw them, on every engine (the RTL's upset inputs,
``isa.dda.golden`` "Upsets"):

- ``inc:UNIT:CYCLE``: a wrong increment out of UNIT at the end of its word in CYCLE;
- ``y:UNIT:CYCLE:BIT`` and ``r:UNIT:CYCLE:BIT``: the Y or R bit BIT that UNIT writes back in
  CYCLE inverted (clock 960 CYCLE + 20 slot + BIT).

UNIT is a unit name of the alpha patch (``alpha.dda``); cycle 0 is the power-up load cycle.
"""

from __future__ import annotations

import difflib

from alpha69.errors import UserError, clip
from alpha69.isa.dda.tables import CYCLE_CLOCKS, CYCLE_SECONDS, WORD_BITS
from alpha69.sim.machines.base import Upset

__all__ = ["parse_upset", "random_upset", "upset_text", "HELP", "KINDS"]

KINDS = ("inc", "y", "r")
HELP = ("DDA (any engine): inc:UNIT:CYCLE (a wrong increment out of UNIT at the end of its word), "
        "y:UNIT:CYCLE:BIT or r:UNIT:CYCLE:BIT (the Y/R bit written back at clock 960 CYCLE + 20 "
        "slot + BIT flipped), UNIT a unit name of alpha.dda")


def parse_upset(text: str, program) -> Upset:
    parts = text.split(":")
    if not parts or parts[0] not in KINDS or len(parts) not in (3, 4):
        raise UserError(f"--inject {text!r}: expected inc:UNIT:CYCLE, y:UNIT:CYCLE:BIT or "
                        "r:UNIT:CYCLE:BIT")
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
