"""The DDA's machine parameters (report Section V.3.5): the sizes the report chose, "Given the
clock rate, number of integrators, and word length", as one value, :class:`DDAParams`, so that a
variant of the machine (a longer word, more units) is defined here once and flows to the golden
models, the patch compiler, the RTL, the harness, the gate counts and the docs.

``REPORT`` is the report's machine: 20-bit words ("10 data bits, 1 sign bit, and 9 bits for
scale factor resolution"), 32 integrators and 16 servos, 5 MHz. ``isa.dda.tables``' module
constants are ``REPORT``'s; everything that takes a variant takes a ``DDAParams``.

Timing of a variant (docs/interpretations.md W-1): the clock stays 5 MHz, the technology's
("A clock rate of 5 MHz will be used"), so a word time is ``word_bits`` clocks and the cycle
``units x word_bits`` clocks: a longer word or more units is a longer cycle and a lower slew.
The clock is a parameter of its own (``clock_hz``, W-4: a faster technology): it changes the
cycle's time, not the machine's logic, so the RTL and the golden model of a machine do not
depend on it (``structure``: the same machine at the report's clock).

The increment-memory address map (D5) follows the units: 0..units-1 the units' outputs, then
the 15 A/D channels, the constant "dt" at the last address of the smallest power of two that
holds them all (64 for the report's 48 units, 6-bit addresses; 128, 7-bit, up to 112 units);
the program word's fields are as wide as an address (docs/interpretations.md W-2).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property

from alpha69.errors import UserError

__all__ = ["DDAParams", "REPORT", "CLOCK_HZ", "CHANNELS", "DA_CHANNELS", "WORD_RANGE",
           "parse_params"]

CLOCK_HZ = 5_000_000          # "A clock rate of 5 MHz will be used."
CHANNELS = 15                 # A/D channels of the increment generator ("a minimum of eight")
DA_CHANNELS = 8               # D/A channels (the D/A converter with sample-and-hold outputs)
WORD_RANGE = (16, 32)         # the harness carries a word in 32 bits; 16 keeps 10 data bits
MAX_ADDR_BITS = 7             # a record's unit number is one byte; 7 bits: up to 112 units
CLOCK_RANGE = (1_000_000, 40_000_000)     # Hz: what a clock parameter may be


@dataclass(frozen=True)
class DDAParams:
    """One DDA: word length, units and clock; the rest derived (15 A/D, 8 D/A channels)."""
    word_bits: int = 20
    integrators: int = 32
    servos: int = 16
    clock_hz: int = CLOCK_HZ

    def __post_init__(self):
        if not CLOCK_RANGE[0] <= self.clock_hz <= CLOCK_RANGE[1]:
            raise ValueError(f"a DDA clock of {self.clock_hz / 1e6:g} MHz: give "
                             f"{CLOCK_RANGE[0] / 1e6:g} to {CLOCK_RANGE[1] / 1e6:g} MHz")
        lo, hi = WORD_RANGE
        if not lo <= self.word_bits <= hi:
            raise ValueError(f"a DDA word of {self.word_bits} bits: give {lo} to {hi}")
        if self.integrators < 1 or self.servos < 1:
            raise ValueError("a DDA needs at least one integrator and one servo")
        if self.units < CHANNELS:
            raise ValueError(f"{self.units} units: the increment generator serves its {CHANNELS} "
                             f"A/D channels in the first {CHANNELS} word times, so at least "
                             f"{CHANNELS} units")
        if self.inc_addr_bits > MAX_ADDR_BITS:
            raise ValueError(f"{self.units} units: at most "
                             f"{(1 << MAX_ADDR_BITS) - CHANNELS - 1} (7-bit increment addresses)")

    # --- sizes and timing -------------------------------------------------------------------
    @property
    def units(self) -> int:
        return self.integrators + self.servos

    @property
    def bit_times(self) -> int:           # one word time: a clock per bit
        return self.word_bits

    @property
    def cycle_clocks(self) -> int:
        return self.units * self.bit_times

    @property
    def cycle_seconds(self) -> float:
        return self.cycle_clocks / self.clock_hz

    @property
    def structure(self) -> "DDAParams":
        """The same machine at the report's clock: what its logic (RTL, golden model, builds)
        depends on."""
        return DDAParams(self.word_bits, self.integrators, self.servos)

    @cached_property        # read in the golden model's inner loop
    def word_min(self) -> int:
        return -(1 << (self.word_bits - 1))

    @cached_property
    def word_max(self) -> int:
        return (1 << (self.word_bits - 1)) - 1

    @cached_property
    def word_mask(self) -> int:
        return (1 << self.word_bits) - 1

    # --- increment-memory address map and program word (D4, D5, D18) ------------------------
    @property
    def inc_addr_bits(self) -> int:
        return max(6, (self.units + CHANNELS).bit_length())

    @property
    def inc_addrs(self) -> int:
        return 1 << self.inc_addr_bits

    @property
    def channel_base(self) -> int:
        return self.units

    @property
    def dt_addr(self) -> int:
        return self.inc_addrs - 1

    @property
    def field_width(self) -> int:         # an input field: address, negate bit, enable bit
        return self.inc_addr_bits + 2

    @property
    def trap_bit(self) -> int:
        return 4 * self.field_width

    @property
    def check_lsb(self) -> int:
        return self.trap_bit + 1

    @property
    def check_en(self) -> int:
        return self.check_lsb + self.inc_addr_bits

    @property
    def prog_bits(self) -> int:
        return self.check_en + 1

    @property
    def da_map_bits(self) -> int:         # enable bit above the unit number
        return self.inc_addr_bits + 1

    # --- names ------------------------------------------------------------------------------
    @property
    def is_report(self) -> bool:
        return self == DDAParams()

    @property
    def tag(self) -> str:
        """A short name for builds and folders: "" for the report's machine, else e.g.
        ``w24``, ``i40s16``, ``c20`` (20 MHz) or ``w24-i40s16``."""
        out = [f"w{self.word_bits}"] if self.word_bits != 20 else []
        if (self.integrators, self.servos) != (32, 16):
            out.append(f"i{self.integrators}s{self.servos}")
        if self.clock_hz != CLOCK_HZ:
            out.append(f"c{self.clock_hz / 1e6:g}")
        return "-".join(out)

    def describe(self) -> str:
        return (f"{self.word_bits}-bit words, {self.integrators} integrators + {self.servos} "
                f"servos, {self.cycle_clocks} clocks at {self.clock_hz / 1e6:g} MHz = "
                f"{self.cycle_seconds * 1e6:.4g} us a cycle"
                + (" (the report's machine)" if self.is_report else ""))


REPORT = DDAParams()


def parse_params(word=None, units=None, clock_mhz=None) -> DDAParams:
    """The command line's ``--word BITS``, ``--units I+S`` and ``--clock MHZ`` (None: the
    report's) as a DDAParams; UserError naming the bad one."""
    kw = {}
    if clock_mhz is not None:
        kw["clock_hz"] = int(round(float(clock_mhz) * 1e6))
    if word is not None:
        kw["word_bits"] = int(word)
    if units is not None:
        m = re.fullmatch(r"\s*(\d+)\s*\+\s*(\d+)\s*", str(units))
        if not m:
            raise UserError(f"--units {units!r}: give integrators+servos, e.g. 32+16")
        kw["integrators"], kw["servos"] = int(m.group(1)), int(m.group(2))
    try:
        return DDAParams(**kw)
    except ValueError as exc:
        flag = ("--clock" if "clock" in str(exc) else
                "--word" if word is not None and "word" in str(exc) else "--units")
        raise UserError(f"{flag}: {exc}") from None
