"""Upsets of the whole-number computer (report Section V.4.1: "any error ... will be corrected the
next cycle"), as ``--inject`` writes them and the campaigns draw them. A flip inverts a bit right
after the clock edge that ends a clock (clocks counted from reset, 0 the first), as on the DDA;
the targets are the RTL's own registers and memories by their design names
(``rtl.state.targets``, the table in docs/interpretations.md R3):

- ``ff:NAME:CLOCK:BIT``: bit BIT of register NAME (``arith.acc.accumulator``,
  ``sequencer.step_r``, ...);
- ``mem:NAME:WORD:CLOCK:BIT``: bit BIT of word WORD of memory NAME (``scratchpad.storage``);
  WORD a number or a scratchpad word of the alpha program (``ALPHA``, ``INDEX``);
- ``word:NAME:FRAME:BIT``: bit BIT of scratchpad word NAME of the alpha program as FRAME begins:
  ``mem:scratchpad.storage:NAME:<40,000 FRAME - 1>:BIT`` (the frame boundary's D/A readout sees
  it; that frame's A/D words replace an input word);
- ``reg:A|MQ:CLOCK:BIT``: a bit of the accumulator or the M-Q register at the first word boundary
  at or after CLOCK (the end of the word time before it).

Every RTL engine takes every upset; the golden model only those on its state (the accumulator,
M-Q register, extension, program counter, scratchpad) at the end of a word time
(``sim.engines.wnc.golden.refusal``), which ``word:``, ``reg:`` and the campaigns' draw are.
"""

from __future__ import annotations

from alpha69.errors import UserError, clip
from alpha69.isa.wnc.tables import BIT_TIMES, CLOCK_HZ, FRAME_CLOCKS, INDEX_ADDR, WORD_BITS
from alpha69.rtl import upset_names
from alpha69.rtl.wnc import MACHINE as RTL
from alpha69.sim.engines.wnc.common import upset_targets
from alpha69.sim.engines.wnc.golden import STATE as GOLDEN_STATE
from alpha69.sim.machines.base import Upset

__all__ = ["parse_upset", "random_upset", "random_state_upset", "upset_text", "target_table",
           "STATE_WORDS", "REGISTERS", "HELP"]

# scratchpad words of alpha.s that carry state from frame to frame or are this frame's inputs
STATE_WORDS = ("AZ", "AX", "VT", "HD", "MA", "QB", "DE", "ALPHA", "ALPHAI", "WT", "VP", "VD")
REGISTERS = {"A": "arith.acc.accumulator", "MQ": "arith.mq.mq"}   # reg: (X is scratchpad word 0)
SCRATCHPAD = "scratchpad.storage"
FORMS = "ff:NAME:CLOCK:BIT, mem:NAME:WORD:CLOCK:BIT, word:NAME:FRAME:BIT or reg:A|MQ:CLOCK:BIT"
HELP = ("WNC: ff:NAME:CLOCK:BIT (a bit of RTL register NAME, e.g. arith.acc.accumulator, "
        "inverted right after the clock edge that ends CLOCK), mem:NAME:WORD:CLOCK:BIT (a bit "
        "of word WORD of memory NAME: scratchpad.storage, WORD a number or a word of alpha.s), "
        "word:NAME:FRAME:BIT (scratchpad word NAME of alpha.s as FRAME begins) or "
        "reg:A|MQ:CLOCK:BIT (at the first word boundary at or after CLOCK); the RTL engines "
        "take all, the golden engine those at the ends of word times on A, MQ, the extension, "
        "PC or the scratchpad")


def _ints(text, parts, names: str) -> list[int]:
    try:
        return [int(p) for p in parts]
    except ValueError:
        raise UserError(f"--inject {clip(text)!r}: {names} are integers") from None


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


def _rtl_form(text: str, prog) -> Upset:
    words = {SCRATCHPAD: (lambda name: word_address(prog, name), "a scratchpad word of alpha.s")}
    clock, target, word, bit = form = upset_names.parse(RTL, text, words)
    return Upset(text, clock, form, {"target": target, "word": word, "bit": bit, "clock": clock})


def parse_upset(text: str, prog) -> Upset:
    parts = text.split(":")
    if parts[0] in ("ff", "mem"):
        return _rtl_form(text, prog)
    if len(parts) != 4 or parts[0] not in ("word", "reg"):
        raise UserError(f"--inject {clip(text)!r}: on the WNC expected {FORMS}")
    if parts[0] == "reg":
        reg = parts[1].upper()
        if reg not in REGISTERS:
            raise UserError(f"--inject {clip(text)!r}: register {clip(parts[1])!r} is not one "
                            f"of {', '.join(REGISTERS)} (the index register is scratchpad "
                            "word INDEX: word:INDEX:FRAME:BIT; any register: ff:NAME:CLOCK:BIT)")
        clock, bit = _ints(text, parts[2:], "CLOCK and BIT")
        upset_names.check_bit(text, upset_names.names(RTL)[REGISTERS[reg]], bit, clock)
        boundary = -(-clock // BIT_TIMES) * BIT_TIMES
        return Upset(text, clock, (boundary - 1, REGISTERS[reg], 0, bit),
                     {"word": reg, "bit": bit})
    addr = word_address(prog, parts[1])
    if addr is None:
        raise UserError(f"--inject: alpha.s has no scratchpad word {clip(parts[1])!r}")
    frame, bit = _ints(text, parts[2:], "FRAME and BIT")
    if not (0 <= bit < WORD_BITS and frame >= 1):
        raise UserError(f"--inject {clip(text)!r}: BIT 0..{WORD_BITS - 1}, FRAME >= 1")
    clock = frame * FRAME_CLOCKS
    return Upset(text, clock, (clock - 1, SCRATCHPAD, addr, bit),
                 {"word": parts[1], "bit": bit, "frame": frame})


def random_upset(rng, prog) -> dict:
    """A bit of a random state or input word, or of a register (the campaigns' draw: one the
    golden model takes too)."""
    return {"word": rng.choice(STATE_WORDS + tuple(REGISTERS)), "bit": rng.randrange(WORD_BITS)}


def random_state_upset(rng) -> dict:
    """A bit of the RTL's state drawn uniformly: every flip-flop and scratchpad bit alike (a
    register or memory drawn by its share of the bits), for the RTL engines."""
    table = list(upset_targets().values())
    t = rng.choices(table, weights=[x.bits for x in table])[0]
    return {"target": t.name, "word": rng.randrange(t.words), "bit": rng.randrange(t.width)}


def upset_text(spec: dict) -> str:
    """The ``--inject`` text of a campaign's upset ``spec`` (``t_fault`` in seconds; ``word``
    and ``bit`` of ``random_upset``, or ``target``, ``word`` and ``bit`` of
    ``random_state_upset``): a register at the clock of ``t_fault``, a word of the program at
    the start of its frame."""
    clock = int(round(spec["t_fault"] * CLOCK_HZ))
    if "target" in spec:
        if upset_targets()[spec["target"]].kind == "ff":
            return f"ff:{spec['target']}:{clock}:{spec['bit']}"
        return f"mem:{spec['target']}:{spec['word']}:{clock}:{spec['bit']}"
    if spec["word"] in REGISTERS:
        return f"reg:{spec['word']}:{clock}:{spec['bit']}"
    return f"word:{spec['word']}:{max(1, int(round(clock / FRAME_CLOCKS)))}:{spec['bit']}"


def target_table() -> str:
    """Markdown: every register and memory an upset can flip, its ``--inject`` form, its unit
    of Figure 29 and whether the golden model takes it (docs/interpretations.md R3)."""
    return upset_names.table(RTL, lambda n: "at clocks 16 k - 1" if n.target in GOLDEN_STATE
                             else "no")
