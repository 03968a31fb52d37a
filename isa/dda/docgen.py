"""Generates the reference tables of docs/dda.md from ``isa.dda.tables`` (report Section V.3), so
the manual cannot drift from the machine; ``alpha69 docs`` rewrites the marked sections (with
``isa.docgen.update``) and a test checks they are current. ``params_table``: the machine's
parameters (``isa.dda.params``) and the timing and sizes of its variants."""

from __future__ import annotations

from alpha69.isa.dda.params import CLOCK_RANGE, MAX_ADDR_BITS, WORD_RANGE, DDAParams
from alpha69.isa.dda.tables import (BIT_TIMES, CHANNEL_BASE, CHANNELS, CLOCK_HZ, CYCLE_CLOCKS,
                                    CYCLE_SECONDS, DA_CHANNELS, DT_ADDR, DY_INPUTS, INC_ADDR_BITS,
                                    INC_ADDRS, INPUTS, INTEGRATORS, PROG_BITS, SERVOS,
                                    TRAP_BIT, UNITS, WORD_BITS, CHECK_EN, CHECK_LSB)

__all__ = ["SECTIONS"]


def constants_table() -> str:
    return "\n".join([
        "| quantity | value | report (V.3.5-3.6) |", "|---|---|---|",
        f"| clock | {CLOCK_HZ / 1e6:g} MHz | \"A clock rate of 5 MHz\" |",
        f"| word | {WORD_BITS} bits, two's complement, LSB first | \"10 data bits, 1 sign bit, "
        "and 9 bits for scale factor resolution\" |",
        f"| unit time | {BIT_TIMES} clocks = {BIT_TIMES / CLOCK_HZ * 1e6:g} us | \"4 "
        "microseconds\" per integration |",
        f"| units | {INTEGRATORS} integrators (0-{INTEGRATORS - 1}), {SERVOS} servos "
        f"({INTEGRATORS}-{UNITS - 1}) | \"a minimum of 32 integrators and 16 servos\" |",
        f"| cycle | {UNITS} x {BIT_TIMES} = {CYCLE_CLOCKS} clocks = "
        f"{CYCLE_SECONDS * 1e6:g} us | \"192 microseconds\" |",
        f"| Y and R memories | 2 x {UNITS * WORD_BITS}-bit shift registers | \"a pair of long "
        "shift registers\" |",
        f"| A/D channels | {CHANNELS}, whole-word memory {CHANNELS * WORD_BITS}-bit shift "
        "register | \"a minimum of eight inputs\" |",
        f"| D/A channels | {DA_CHANNELS} | (not given) |",
        f"| program word | {PROG_BITS} bits a unit | (not given) |",
        f"| dy inputs | integrator {DY_INPUTS['integrator']}, servo {DY_INPUTS['servo']} | "
        "\"incremented by each of several dy inputs\" |",
    ])


def program_word_table() -> str:
    rows = ["| bits | field | meaning |", "|---|---|---|"]
    for f in INPUTS:
        lo = f.lsb
        rows.append(f"| {lo + INC_ADDR_BITS - 1}..{lo} | {f.name} address | "
                    "increment-memory address of the input |")
        rows.append(f"| {lo + f.NEG} | {f.name} negate | use minus the increment |")
        rows.append(f"| {lo + f.EN} | {f.name} connected | 0: the input is 0 |")
    rows.append(f"| {TRAP_BIT} | trapezoidal | integrators: trapezoidal rule (D7) |")
    rows.append(f"| {CHECK_LSB + INC_ADDR_BITS - 1}..{CHECK_LSB} | check address | "
                "increment-memory address of the unit's check-point source (3.3, D18) |")
    rows.append(f"| {CHECK_EN} | check enable | Y is written back as y0 whenever the source is "
                "at its check point |")
    return "\n".join(rows)


def address_table() -> str:
    return "\n".join([
        "| increment address | holds |", "|---|---|",
        f"| 0-{INTEGRATORS - 1} | integrator outputs dz |",
        f"| {INTEGRATORS}-{UNITS - 1} | servo outputs |",
        f"| {CHANNEL_BASE}-{CHANNEL_BASE + CHANNELS - 1} | increment generator, A/D channels "
        f"0-{CHANNELS - 1} |",
        f"| {DT_ADDR} | `dt`: +1 every cycle |",
        f"| ({INC_ADDRS} entries of 3 bits: bit 0 nonzero, bit 1 negative, bit 2 the "
        "source's check-point flag, D18) | |",
    ])


# the variants the cross-check runs (tests/test_dda_crosscheck.py) and one with both changes
EXAMPLE_VARIANTS = (DDAParams(), DDAParams(word_bits=24), DDAParams(integrators=40, servos=16),
                    DDAParams(word_bits=24, integrators=40, servos=16),
                    DDAParams(clock_hz=20_000_000))


def params_table() -> str:
    """The machine's parameters (``isa.dda.params``) and what each variant's timing and sizes
    become (docs/interpretations.md W-1, W-2)."""
    lo, hi = WORD_RANGE
    rows = ["| parameter | the report's | a variant | option |", "|---|---|---|---|",
            f"| word length | {WORD_BITS} bits | {lo} to {hi} bits | `--word BITS` |",
            f"| integrators + servos | {INTEGRATORS} + {SERVOS} | at least {CHANNELS} units, at "
            f"most {(1 << MAX_ADDR_BITS) - CHANNELS - 1} | `--units I+S` |",
            f"| clock | {CLOCK_HZ / 1e6:g} MHz | {CLOCK_RANGE[0] / 1e6:g} to "
            f"{CLOCK_RANGE[1] / 1e6:g} MHz (the same logic) | `--clock MHZ` |", "",
            "| machine | word time | cycle | slew at 0.025 deg | Y and R memories | increment "
            "addresses | program word |", "|---|---|---|---|---|---|---|"]
    for p in EXAMPLE_VARIANTS:
        name = "the report's" if p.is_report else f"`{p.tag}`"
        rows.append(
            f"| {name}: {p.word_bits} bits, {p.integrators} + {p.servos}, "
            f"{p.clock_hz / 1e6:g} MHz | {p.bit_times} clocks "
            f"= {p.bit_times / p.clock_hz * 1e6:g} us | {p.cycle_clocks} clocks = "
            f"{p.cycle_seconds * 1e6:g} us | {0.025 / p.cycle_seconds:.1f} deg/s | 2 x "
            f"{p.units * p.word_bits} bits | {p.inc_addrs} ({p.inc_addr_bits} bits) | "
            f"{p.prog_bits} bits |")
    return "\n".join(rows)


SECTIONS = {"dda_constants": constants_table, "dda_program_word": program_word_table,
            "dda_addresses": address_table, "dda_params": params_table}
