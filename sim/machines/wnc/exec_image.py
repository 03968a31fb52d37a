"""``alpha69 exec ROM.hex`` on the whole-number computer (report Section V.4): the ROM file read,
the initial scratchpad words of ``--set``, the run's limit (clocks, frames or instructions; one
20 ms frame by default), and the trace and final state as text.
"""

from __future__ import annotations

from alpha69.asm.wnc.hexfile import MAGIC, read_hex
from alpha69.errors import UserError, clip, describe_number
from alpha69.isa.wnc import fixed
from alpha69.isa.wnc.tables import (FRAME_CLOCKS, INDEX_ADDR, SCRATCH_WORDS, Order, decode,
                                    is_extended)

__all__ = ["OPTIONS", "MAGIC", "footprint", "load_image", "run_arguments", "format_records", "format_state",
           "initial_scratch", "is_idle"]

# what a run keeps in memory: its trace, one record an instruction (measured: about 210 B a
# record, one record per 40 clocks of alpha.s; the shortest order, 32 clocks, bounds it)
RECORD_BYTES = 256
CLOCKS_PER_RECORD = 32

# the exec options that are this machine's (the command refuses them on another machine)
OPTIONS = {"clocks": "--clocks", "frames": "--frames", "instructions": "--instructions",
           "set": "--set"}


def load_image(path: str):
    """The ROM file (``alpha69 asm``'s output; a DDA image is refused with a hint)."""
    return read_hex(path)


def initial_scratch(image, settings: list[str]) -> list[int]:
    """The scratchpad at power-up: zero, but for ``WORD=VALUE`` settings (an address or a
    scratchpad symbol of the image; an integer that fits a 16-bit word)."""
    scratch = [0] * SCRATCH_WORDS
    symbols = {n: s for n, s in image.symbols.items() if s.kind == "scratch"}
    for item in settings:
        name, sep, value = item.partition("=")
        shown = repr(clip(item))
        if not sep:
            raise UserError(f"--set {shown}: expected WORD=VALUE")
        try:
            addr = int(name, 0)
        except ValueError:
            if name not in symbols:
                raise UserError(f"--set {shown}: no scratchpad symbol {clip(name)!r} in the "
                                "image")
            addr = int(symbols[name].value)
        try:
            v = int(value, 0)
        except ValueError:
            raise UserError(f"--set {shown}: {clip(value)!r} is not an integer")
        if not 0 <= addr < SCRATCH_WORDS:
            raise UserError(f"--set {shown}: address {describe_number(addr)} is not a "
                            "scratchpad word (0..30)")
        if not fixed.MIN <= v <= fixed.MASK:
            raise UserError(f"--set {shown}: {describe_number(v)} does not fit in a 16-bit word")
        scratch[addr] = v & fixed.MASK
    return scratch


def run_arguments(args, image) -> dict:
    """``engine.run``'s arguments for ``alpha69 exec``'s options."""
    limits = {"clocks": args.clocks, "frames": args.frames, "instructions": args.instructions}
    limits = {k: v for k, v in limits.items() if v is not None} or {"clocks": FRAME_CLOCKS}
    return {"rom": image.rom, "scratch": initial_scratch(image, args.set or []), **limits}


def footprint(run_args: dict) -> tuple[int, str]:
    """About how many bytes the run keeps, and what it keeps them for."""
    if "instructions" in run_args:
        n = run_args["instructions"]
    else:
        clocks = run_args.get("clocks") or run_args["frames"] * FRAME_CLOCKS
        n = clocks // CLOCKS_PER_RECORD + 1
    return n * RECORD_BYTES, f"its trace (a record an instruction, about {RECORD_BYTES} B)"


def format_records(records, image) -> str:
    lines = ["    clock +clk  pc  word  instruction      registers afterwards"]
    lines += [rec.line() for rec in records]
    return "\n".join(lines)


def format_state(state: dict, image=None, records=None) -> str:
    names = {}
    if image is not None:
        for n, s in image.symbols.items():
            if s.kind == "scratch":
                names.setdefault(int(s.value), n)
    names.setdefault(INDEX_ADDR, "INDEX")
    retired = None if records is None else sum(r.kind == "retire" for r in records)
    a, mq = state["a"], state["mq"]
    lines = [f"clock {state['clock']} ({state['clock'] / 2000:.3f} ms)"
             + (f", {retired} instructions retired" if retired is not None else ""),
             f"PC  {state['pc']:03o} (octal)",
             f"A   {a:04x}  {fixed.signed(a):>6}  {fixed.from_fixed(a, 15):+.6f} (Q15)",
             f"MQ  {mq:04x}  {fixed.signed(mq):>6}",
             "scratchpad (nonzero words):"]
    for addr, w in enumerate(state["mem"]):
        if w or addr == INDEX_ADDR:
            label = names.get(addr, "")
            lines.append(f"  {addr:>2} {label:<10} {w:04x}  {fixed.signed(w):>6}  "
                         f"{fixed.from_fixed(w, 15):+.6f}")
    return "\n".join(lines)


def is_idle(rec) -> bool:
    """A jump to itself: the idle loop that waits for the real-time interrupt."""
    d = decode(rec.word)
    return d.order == Order.JMP and is_extended(rec.word) and rec.ext == rec.pc and not d.index
