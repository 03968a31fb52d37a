"""Upsets of the whole-number computer (report Section V.4.1: "any error ... will be corrected the
next cycle"), as ``--inject`` writes them and the campaigns draw them:

- ``word:NAME:FRAME:BIT``: bit BIT of scratchpad word NAME of the alpha program (an input, a state
  or a work word; INDEX is the index register) inverted at the start of FRAME, after the
  interrupt and before that frame's A/D words are written;
- ``reg:A|MQ:CLOCK:BIT``: a bit of the accumulator or the M-Q register inverted at the first word
  boundary at or after CLOCK.

On the golden engine (the only WNC engine with upset inputs so far).
"""

from __future__ import annotations

from alpha69.errors import UserError
from alpha69.isa.wnc.tables import CLOCK_HZ, FRAME_CLOCKS, INDEX_ADDR, WORD_BITS
from alpha69.sim.machines.base import Upset

__all__ = ["parse_upset", "random_upset", "upset_text", "STATE_WORDS", "REGISTERS", "HELP"]

# scratchpad words of alpha.s that carry state from frame to frame or are this frame's inputs
STATE_WORDS = ("AZ", "AX", "VT", "HD", "MA", "QB", "DE", "ALPHA", "ALPHAI", "WT", "VP", "VD")
REGISTERS = {"A": "a", "MQ": "mq"}      # the index register X is scratchpad word 31's
HELP = ("WNC (golden engine): word:NAME:FRAME:BIT (a bit of scratchpad word NAME of alpha.s at "
        "the start of FRAME) or reg:A|MQ:CLOCK:BIT (a register bit at the first word boundary "
        "at or after CLOCK)")


def _when_and_bit(text, parts, when: str, first: int) -> tuple[int, int]:
    """The fault's time (a FRAME or a CLOCK, at least ``first``) and BIT 0..15."""
    try:
        t, bit = int(parts[2]), int(parts[3])
    except ValueError:
        raise UserError(f"--inject {text!r}: {when} and BIT are integers") from None
    if not (0 <= bit < WORD_BITS and t >= first):
        raise UserError(f"--inject {text!r}: BIT 0..{WORD_BITS - 1}, {when} >= {first}")
    return t, bit


def word_address(prog, name: str) -> int | None:
    """The scratchpad address of ``name`` in the program (None: no such word)."""
    sym = prog.image.symbols
    if name in prog.inputs:
        return int(prog.inputs[name][0])
    if name in sym and sym[name].kind != "rom":
        return int(sym[name].value)
    if name == "INDEX":
        return INDEX_ADDR
    return None


def parse_upset(text: str, prog) -> Upset:
    parts = text.split(":")
    if len(parts) != 4 or parts[0] not in ("word", "reg"):
        raise UserError(f"--inject {text!r}: on the WNC expected word:NAME:FRAME:BIT or "
                        "reg:A|MQ:CLOCK:BIT")
    if parts[0] == "reg":
        reg = parts[1].upper()
        if reg not in REGISTERS:
            raise UserError(f"--inject {text!r}: register {parts[1]!r} is not one of "
                            f"{', '.join(REGISTERS)} (the index register is scratchpad "
                            "word INDEX: word:INDEX:FRAME:BIT)")
        clock, bit = _when_and_bit(text, parts, "CLOCK", 0)
        return Upset(text, clock, (clock, REGISTERS[reg], bit), {"word": reg, "bit": bit})
    addr = word_address(prog, parts[1])
    if addr is None:
        raise UserError(f"--inject: alpha.s has no scratchpad word {parts[1]!r}")
    frame, bit = _when_and_bit(text, parts, "FRAME", 1)
    clock = frame * FRAME_CLOCKS
    return Upset(text, clock, (clock, addr, bit), {"word": parts[1], "bit": bit,
                                                   "frame": frame})


def random_upset(rng, prog) -> dict:
    """A bit of a random state or input word, or of a register (the campaigns' draw)."""
    return {"word": rng.choice(STATE_WORDS + tuple(REGISTERS)), "bit": rng.randrange(WORD_BITS)}


def upset_text(spec: dict) -> str:
    """The ``--inject`` text of a campaign's upset ``spec`` (``word``, ``bit``, ``t_fault`` in
    seconds): a register at the clock of ``t_fault``, a word at the start of its frame."""
    clock = int(round(spec["t_fault"] * CLOCK_HZ))
    if spec["word"] in REGISTERS:
        return f"reg:{spec['word']}:{clock}:{spec['bit']}"
    return f"word:{spec['word']}:{max(1, int(round(clock / FRAME_CLOCKS)))}:{spec['bit']}"
