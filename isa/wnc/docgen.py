"""The generated tables of docs/isa.md, from ``isa.wnc.tables``, so the manual cannot drift from
the machine (report Section V.4, Table III). ``alpha69 docs`` rewrites the marked sections
(``isa.docgen``); a test checks they are current."""

from __future__ import annotations

from alpha69.isa.wnc.tables import (BIT_TIMES, CLOCK_HZ, EXTENDED, FIELDS, FRAME_CLOCKS,
                                    INDEX_ADDR, ORDERS, ROM_WORDS, SCRATCH_WORDS, OperandKind,
                                    clocks, encode, phases)

__all__ = ["SECTIONS"]

_US = 1e6 / CLOCK_HZ


def _phase_summary(seq) -> str:
    out, prev, n = [], None, 0
    for p in list(seq) + [None]:
        if p == prev:
            n += 1
            continue
        if prev is not None:
            out.append(prev.name if n == 1 else f"{prev.name} x{n}")
        prev, n = p, 1
    return ", ".join(out)


def _pairs(seq) -> str:
    # compress the divide's alternating SHIFT/STEP pairs for the table
    s = _phase_summary(seq)
    pair = "DIV_SHIFT, DIV_STEP"
    k = s.count(pair)
    if k > 1:
        s = s.replace(", ".join([pair] * k), f"({pair}) x{k}")
    return s


def instruction_table() -> str:
    rows = ["| code | mnemonic | report name (Table III) | field names | short form | extended "
            "form | semantics |", "|---|---|---|---|---|---|---|"]
    kind = {OperandKind.DATA: "operand address", OperandKind.STORE: "destination address",
            OperandKind.TARGET: "jump target", OperandKind.COUNT: "shift count"}
    for info in ORDERS.values():
        short = encode(info.order, 1)
        c = clocks(short)
        sf = f"{c} clocks, {c * _US:g} us"
        if info.extendable:
            ce = clocks(encode(info.order, EXTENDED))
            ef = f"{ce} clocks, {ce * _US:g} us"
        else:
            ef = "none (31 is a count)"
        rows.append(f"| {info.order.value} (0o{info.order.value:02o}) | `{info.mnemonic}` | "
                    f"{info.name} | {kind[info.operand]} | {sf} | {ef} | {info.summary} |")
    rows.append("| 0, 11-15 | (none) | not an order | - | 16 clocks, 8 us (no-op) | - | nothing |")
    return "\n".join(rows)


def phase_table() -> str:
    rows = ["| order | form | word times (phases, in order) | count | clocks |",
            "|---|---|---|---|---|"]
    for info in ORDERS.values():
        forms = [("short", encode(info.order, 1))]
        if info.extendable:
            forms.append(("extended", encode(info.order, EXTENDED)))
        for name, word in forms:
            ph = phases(word)
            rows.append(f"| `{info.mnemonic}` | {name} | {_pairs(ph)} | {len(ph)} | "
                        f"{len(ph) * BIT_TIMES} |")
    return "\n".join(rows)


def field_table() -> str:
    rows = ["| field | report bits | word bits | width |", "|---|---|---|---|"]
    for f in FIELDS.values():
        rows.append(f"| {f.name} | {f.report_bits} | {f.lsb + f.width - 1}..{f.lsb} | {f.width} |")
    return "\n".join(rows)


def memory_table() -> str:
    return "\n".join([
        "| space | addresses | contents |", "|---|---|---|",
        f"| scratchpad | {INDEX_ADDR} | index register X (read by the index adder) |",
        f"| scratchpad | 1..{SCRATCH_WORDS - 1} | program variables, A/D and D/A words |",
        f"| (address field) | {EXTENDED} | extended form: the next ROM word is the operand's ROM "
        "address; reached by indexing, a word that does not exist (reads 0, stores lost) |",
        f"| ROM | 0..{ROM_WORDS - 1} | program and constants, 10 bits a word; execution starts "
        "at 0 after reset and after every real-time interrupt |",
        f"| real-time clock | every {FRAME_CLOCKS} clocks | {FRAME_CLOCKS * _US / 1000:g} ms "
        "frame |",
    ])


SECTIONS = {"fields": field_table, "instructions": instruction_table, "phases": phase_table,
            "memory": memory_table}
