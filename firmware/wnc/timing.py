"""Timing of a whole-number-computer program (report Section V.4.2-4.3, Table II).

``worst_case(image)`` finds the longest path from the frame start (ROM address 0) to the idle
loop by exploring the program abstractly: the accumulator and scratchpad words hold either a known
value (from ROM constants and the instructions applied to them) or "unknown" (anything that
depends on an A/D word). A conditional jump on a known accumulator is followed; on an unknown one
both ways are explored. Loop counters set from constants (the index register in alpha.s) are
therefore known, which bounds every loop; a loop whose exit depends on sensor data is reported as
unbounded. A right shift by 15 or more of an unknown word leaves its sign, 0 or all ones: both
are explored (alpha.s picks its Mach table by the sign of u). Instruction times do not depend
on operand values (W3), so a path's clock count is exact.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from alpha69.errors import UserError
from alpha69.isa.wnc import fixed
from alpha69.isa.wnc.golden import Machine, rom_constant
from alpha69.isa.wnc.tables import (BIT_TIMES, CLOCK_HZ, EXTENDED, FRAME_CLOCKS, INDEX_ADDR,
                                    ORDERS, ROM_WORDS, SCRATCH_WORDS, Order, clocks, decode,
                                    encode, is_extended)

# instruction classes of the report's estimate (4.2): "Additions* ... *Add, Subtract, Load, and
# Store", multiplications, divisions; jumps and shifts are ours to count separately.
CLASS = {Order.LOAD: "add", Order.STORE: "add", Order.ADD: "add", Order.SUB: "add",
         Order.MUL: "multiply", Order.DIV: "divide", Order.JMP: "jump", Order.JN: "jump",
         Order.SR: "shift", Order.SL: "shift"}
REPORT_ESTIMATE = {"add": (120, 16.0), "multiply": (85, 144.0), "divide": (5, 288.0)}


class Unknown:
    """A word that depends on sensor data. Each is its own object, so that `x - x` is still
    known to be zero (alpha.s clears a word that way)."""
    __slots__ = ()


def _unknown(v) -> bool:
    return v is None or isinstance(v, Unknown)


@dataclass
class Path:
    clocks: int = 0
    counts: Counter = field(default_factory=Counter)
    pcs: list[int] = field(default_factory=list)


def _exec_known(order, a, m):
    """Result of an arithmetic order on known words, using the golden model itself."""
    rom = [(int(Order.LOAD.value) << 5) | 1, (int(order.value) << 5) | 2]
    mach = Machine(rom, [0, a, m])
    mach.run(instructions=2, trace=False)
    return mach.a


def worst_case(image, idle: int, max_steps: int = 20000) -> Path:
    """Longest path (clocks) from address 0 to the fetch of ``idle``."""
    rom = image.rom
    best = Path(clocks=-1)
    # state: (pc, A, scratch tuple) ; None = unknown
    start = (0, Unknown(), tuple(Unknown() for _ in range(SCRATCH_WORDS)), Path())
    stack = [start]
    explored = 0
    while stack:
        pc, a, mem, path = stack.pop()
        mem = list(mem)
        while True:
            explored += 1
            if explored > max_steps:
                raise UserError(f"timing analysis: more than {max_steps} steps; a loop at "
                                f"{pc:03o} (octal) seems bounded only by sensor data")
            if pc == idle:
                if path.clocks > best.clocks:
                    best = path
                break
            word = rom[pc]
            d = decode(word)
            c = clocks(word)
            path = Path(path.clocks + c, path.counts + Counter([CLASS.get(d.order, "no-op")]),
                        path.pcs + [pc])
            nxt = (pc + 1) % ROM_WORDS
            if d.order is None:
                pc = nxt
                continue
            x = mem[INDEX_ADDR]
            ext = is_extended(word)
            if d.index and _unknown(x):
                raise UserError(f"timing analysis: indexed instruction at {pc:03o} (octal) with "
                                "an index register that depends on sensor data")
            xi = (x or 0) if d.index else 0
            if ext:
                target = (rom[nxt] + xi) % ROM_WORDS
                nxt = (nxt + 1) % ROM_WORDS
                operand = rom_constant(rom, target)
            else:
                ea = (d.address + xi) % 32
                operand = 0 if ea == EXTENDED else mem[ea]
            o = d.order
            if o == Order.LOAD:
                a = operand
            elif o == Order.STORE:
                if not ext and ea != EXTENDED:
                    mem[ea] = a
            elif o == Order.SUB and a is operand and isinstance(a, Unknown):
                a = 0                                   # x - x
            elif o in (Order.ADD, Order.SUB, Order.MUL, Order.DIV):
                a = Unknown() if _unknown(a) or _unknown(operand) else _exec_known(o, a, operand)
            elif o == Order.SR and _unknown(a) and ea >= 15:
                # a sign word (alpha.s picks a table by it): 0 or all ones, both explored
                stack.append((nxt, 0xFFFF, tuple(mem), path))
                a = 0
            elif o == Order.SR:
                a = Unknown() if _unknown(a) else (fixed.signed(a) >> min(ea, 16)) & 0xFFFF
            elif o == Order.SL:
                n = ea % 16
                a = Unknown() if _unknown(a) else ((a << n) | (a >> (16 - n))) & 0xFFFF
            elif o in (Order.JMP, Order.JN):
                if not ext:
                    raise UserError(f"timing analysis: indirect jump at {pc:03o} (octal)")
                if o == Order.JMP:
                    nxt = target
                elif _unknown(a):
                    stack.append((target, a, tuple(mem), path))
                elif a & 0x8000:
                    nxt = target
            pc = nxt
    if best.clocks < 0:
        raise UserError("timing analysis: the idle loop is never reached")
    return best


def report(image, idle: int, observed: dict | None = None) -> dict:
    """The timing report as a dict (printed by `alpha69 timing`, also written as JSON)."""
    us = 1e6 / CLOCK_HZ
    classes = []
    for info in ORDERS.values():
        short = clocks(encode(info.order, 1))
        ext = clocks(encode(info.order, EXTENDED)) if info.extendable else None
        classes.append({"order": info.mnemonic, "class": CLASS[info.order],
                        "clocks": short, "us": short * us,
                        "clocks_rom_operand": ext, "us_rom_operand": ext * us if ext else None})
    wc = worst_case(image, idle)
    est_us = sum(n * t for n, t in REPORT_ESTIMATE.values())
    out = {
        "clock_hz": CLOCK_HZ, "frame_clocks": FRAME_CLOCKS,
        "table_ii": {"add_us": 16.0, "multiply_us": 144.0, "divide_us_section_4_2": 288.0},
        "instructions": classes,
        "report_estimate": {"counts": {k: v[0] for k, v in REPORT_ESTIMATE.items()},
                            "us": est_us, "frames_per_second": 1e6 / est_us},
        "static_worst_case": {"clocks": wc.clocks, "us": wc.clocks * us,
                              "counts": dict(wc.counts), "instructions": len(wc.pcs),
                              "frames_per_second": CLOCK_HZ / wc.clocks,
                              "margin_clocks": FRAME_CLOCKS - wc.clocks,
                              "fits_frame": wc.clocks <= FRAME_CLOCKS},
    }
    if observed:
        out["observed"] = observed
    return out


def frame_counts(trace, idle: int) -> list[Counter]:
    """Executed instruction classes per frame, up to the idle loop, from a retirement trace."""
    frames: dict[int, Counter] = {}
    done: set[int] = set()
    for r in trace:
        if r.kind != "retire":
            continue
        k = r.clock // FRAME_CLOCKS
        if k in done:
            continue
        if r.pc == idle:
            done.add(k)
            continue
        frames.setdefault(k, Counter())[CLASS.get(decode(r.word).order, "no-op")] += 1
    return [frames[k] for k in sorted(frames) if k in done]


__all__ = ["worst_case", "report", "frame_counts", "CLASS", "REPORT_ESTIMATE", "BIT_TIMES"]
