"""The digital differential analyzer's semantics, defined once (report Section V.3, Figures 25-28).

Everything the patch compiler, the golden models, the RTL (``rtl/dda/``) and the docs need to
know about the DDA lives here: the machine's sizes and timing, the program-word layout, the
increment encoding, the increment-memory address map, and the arithmetic of one unit time
(``integrator_step``, ``servo_step``, ``generator_step``: plain functions on integers, which the
golden model calls and the RTL must reproduce bit for bit). Choices the report leaves open are
D1-D14 in ``docs/interpretations.md``; section numbers refer to AFFDL-TR-69-93.

One computer cycle (3.5, 3.6): the 48 units in sequence, word time ``u`` for unit ``u``
(integrators 0-31, then servos 32-47), each word time 20 clocks, bits least significant first.
In word time ``u`` the arithmetic unit reads the unit's Y and R words from the two MOS
shift-register memories, its four input increments from the increment memory (at the addresses
the program memory gives for ``u``) and its scale constant q; it writes Y' and R' back into the
shift registers and, at the word's end, its output increment dz into the increment memory. In
word times 0-14 the increment generator (Figure 26) serves A/D channel ``u`` beside it.

Order of increments (D6): an increment is written at the end of its unit's word time, so a unit
sees this cycle's output of every unit (and channel) processed before it, and the previous
cycle's output of itself and of every unit after it: a closed loop always carries at least one
cycle of delay (3.2: "there will be at least one integrator whose inputs were computed during
the previous computation cycle").

The numbers above are the report's machine, ``params.REPORT``. A variant (``params.DDAParams``:
a longer word, more units; docs/interpretations.md W-1, W-2) is passed as ``p`` to the
functions below and travels with a program (``DDAProgram.params``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from alpha69.isa.dda import params as _params
from alpha69.isa.dda.params import REPORT, DDAParams

__all__ = [
    "CLOCK_HZ", "WORD_BITS", "BIT_TIMES", "INTEGRATORS", "SERVOS", "UNITS", "CYCLE_CLOCKS",
    "CYCLE_SECONDS", "CHANNELS", "CHANNEL_BASE", "DT_ADDR", "INC_ADDRS", "INC_ADDR_BITS",
    "DA_CHANNELS", "WORD_MIN", "WORD_MAX", "WORD_MASK", "DY_INPUTS", "InputField", "INPUTS",
    "TRAP_BIT", "CHECK_LSB", "CHECK_EN", "PROG_BITS", "DA_MAP_BITS", "DA_NONE",
    "encode_input", "decode_input", "at_check_point", "channel_at_check_point",
    "encode_program_word", "decode_program_word", "is_servo", "wrap", "signed", "unsigned",
    "encode_increment", "decode_increment", "UnitResult", "integrator_step", "servo_step",
    "generator_step", "DDAProgram", "POWERUP_CYCLES", "DDAParams", "REPORT", "input_fields",
]

# --- Machine constants (Section V.3.5-3.6): the report's machine, ``params.REPORT`` ----------
# A variant of the machine is a ``params.DDAParams``; every function below that depends on the
# word or the units takes one as ``p`` (default: the report's).

CLOCK_HZ = _params.CLOCK_HZ   # "A clock rate of 5 MHz will be used."
WORD_BITS = REPORT.word_bits  # "A word length of 20 bits ... (10 data bits, 1 sign bit, and
                              # 9 bits for scale factor resolution)"; 2's complement (D1)
BIT_TIMES = REPORT.bit_times  # one unit time = 20 clocks = "4 microseconds" per integration
INTEGRATORS = REPORT.integrators   # "a minimum of 32 integrators and 16 servos"
SERVOS = REPORT.servos
UNITS = REPORT.units          # processed "sequentially": integrators 0-31, then servos 32-47
CYCLE_CLOCKS = REPORT.cycle_clocks        # 960 clocks
CYCLE_SECONDS = REPORT.cycle_seconds      # "4 microseconds per integrator ... 192 microseconds"
assert CYCLE_CLOCKS == 960 and abs(CYCLE_SECONDS - 192e-6) < 1e-12
POWERUP_CYCLES = 1            # the initial-condition load cycle after reset (3.3, D10)

WORD_MIN = REPORT.word_min
WORD_MAX = REPORT.word_max
WORD_MASK = REPORT.word_mask

# --- Increment memory address map (Figure 28, D5) -------------------------------------------------
# 64 entries: every unit's latest output increment, every increment-generator channel's, and a
# constant +1 per cycle (the machine's independent variable: "dt", one increment per cycle).
INC_ADDR_BITS = REPORT.inc_addr_bits     # 6
INC_ADDRS = REPORT.inc_addrs
CHANNELS = _params.CHANNELS   # A/D channels of the increment generator ("a minimum of eight")
CHANNEL_BASE = REPORT.channel_base       # channel c's increment is at address 48 + c
DT_ADDR = REPORT.dt_addr      # 63: +1 every cycle
assert DT_ADDR == CHANNEL_BASE + CHANNELS == INC_ADDRS - 1
DA_CHANNELS = _params.DA_CHANNELS   # D/A channels (the D/A converter, sample-and-hold outputs)


def is_servo(unit: int, p: DDAParams = REPORT) -> bool:
    return unit >= p.integrators


# --- Increment encoding (D2): ternary, two bits ---------------------------------------------------
# An increment is -1, 0 or +1 ("positive if the input is larger and negative if the input is
# smaller", 3.3; "an output whenever the contents is anything other than zero", 3.1). Stored as
# (nonzero, negative): 0 = 00, +1 = 01, -1 = 11 (bit 0 = nonzero, bit 1 = negative).

def encode_increment(v: int) -> int:
    return {0: 0b00, 1: 0b01, -1: 0b11}[v]


def decode_increment(bits: int) -> int:
    if not bits & 1:
        return 0
    return -1 if bits & 2 else 1


# --- Program memory word (Figure 28: "provides addresses to the increment memory") (D4) -----------
# Per unit: four input fields (dx, dy1, dy2, dy3), each an increment-memory address, a negate bit
# and an enable bit, and the integration rule. Integrators use dx, dy1, dy2; servos dy1-dy3 and
# optionally dx (which gates and signs the output, 3.1).

@dataclass(frozen=True)
class InputField:
    name: str
    lsb: int
    addr_bits: int = INC_ADDR_BITS
    ADDR = 0                  # bits 0-5 of the field (0-6 with 7-bit addresses)

    @property
    def NEG(self) -> int:     # bit 6: negate the increment
        return self.addr_bits

    @property
    def EN(self) -> int:      # bit 7: the input is connected
        return self.addr_bits + 1

    @property
    def WIDTH(self) -> int:
        return self.addr_bits + 2


def input_fields(p: DDAParams = REPORT) -> tuple[InputField, ...]:
    """The four input fields of a program word of machine ``p``."""
    return tuple(InputField(n, i * p.field_width, p.inc_addr_bits)
                 for i, n in enumerate(("dx", "dy1", "dy2", "dy3")))


INPUTS = input_fields()
TRAP_BIT = REPORT.trap_bit    # bit 32: trapezoidal integration (integrators)
# The check-point correction (3.3, first method; D18): bits 33-38 the increment-memory address of
# the unit's check source, bit 39 its enable. Whenever the source is at its check point (its
# initial value: the flag stored beside its increment), the unit's Y is written back as its
# initial value, "the corresponding value", instead of the computed one (R, the remainder below
# one output increment, keeps its computed value).
CHECK_LSB = REPORT.check_lsb
CHECK_EN = REPORT.check_en
PROG_BITS = REPORT.prog_bits                 # 40-bit program words
DY_INPUTS = {"integrator": 2, "servo": 3}    # dy inputs the four adders can serve (D3)
DA_MAP_BITS = REPORT.da_map_bits             # D/A map word: enable bit 6, unit number bits 0-5
DA_NONE = -1


def encode_input(addr: int | None, negate: bool = False, p: DDAParams = REPORT) -> int:
    """The 8-bit field of one input; ``addr=None``: not connected."""
    if addr is None:
        return 0
    if not 0 <= addr < p.inc_addrs:
        raise ValueError(f"increment address {addr} out of range 0..{p.inc_addrs - 1}")
    return (1 << p.inc_addr_bits + 1) | (int(bool(negate)) << p.inc_addr_bits) | addr


def decode_input(bits: int, p: DDAParams = REPORT) -> tuple[int, bool] | None:
    """``(address, negate)``, or None when the input is not connected."""
    if not bits >> p.inc_addr_bits + 1 & 1:
        return None
    return bits & (p.inc_addrs - 1), bool(bits >> p.inc_addr_bits & 1)


def encode_program_word(dx=None, dy=(), trapezoidal: bool = False,
                        check: int | None = None, p: DDAParams = REPORT) -> int:
    """A program word from ``dx`` and up to three ``dy`` inputs, each ``(addr, negate)`` or
    None, and the check-point source's increment-memory address (or None)."""
    dy = list(dy) + [None] * (3 - len(dy))
    if len(dy) > 3:
        raise ValueError("at most three dy inputs")
    word = 0
    for f, src in zip(input_fields(p), [dx] + dy):
        if src is not None:
            word |= encode_input(*src, p=p) << f.lsb
    if check is not None:
        if not 0 <= check < p.inc_addrs:
            raise ValueError(f"check-point address {check} out of range 0..{p.inc_addrs - 1}")
        word |= (1 << p.check_en) | (check << p.check_lsb)
    return word | (int(bool(trapezoidal)) << p.trap_bit)


def decode_program_word(word: int, p: DDAParams = REPORT) -> dict:
    """``{"dx": (addr, neg) | None, "dy1": ..., "dy2": ..., "dy3": ..., "trapezoidal": bool,
    "check": addr | None}``."""
    mask = (1 << p.field_width) - 1
    out = {f.name: decode_input(word >> f.lsb & mask, p) for f in input_fields(p)}
    out["trapezoidal"] = bool(word >> p.trap_bit & 1)
    out["check"] = (word >> p.check_lsb & (p.inc_addrs - 1)) if word >> p.check_en & 1 else None
    return out


# --- Words ---------------------------------------------------------------------------------------

def wrap(v: int, p: DDAParams = REPORT) -> int:
    """``v`` reduced to a signed 20-bit word (what a 20-bit serial adder leaves in the register);
    a ``p.word_bits``-bit word on a variant."""
    return ((v - p.word_min) & p.word_mask) + p.word_min


def signed(bits: int, p: DDAParams = REPORT) -> int:
    return wrap(bits, p)


def unsigned(v: int, p: DDAParams = REPORT) -> int:
    return v & p.word_mask


def _in_range(v: int, p: DDAParams = REPORT) -> bool:
    return p.word_min <= v <= p.word_max


# --- One unit time (3.1, Figure 25; the four serial adder/subtractors of Figure 28) --------------

class UnitResult(NamedTuple):          # a tuple: made 48 times a cycle by the golden model
    y: int                     # Y' written back
    r: int                     # R' written back
    dz: int                    # output increment, -1/0/+1
    y_overflow: bool = False   # a Y adder wrapped (overflow detection logic, D8)
    lost: bool = False         # two R overflows in one direction: one increment lost (D8)


def integrator_step(y: int, r: int, q: int, dx: int, dy1: int, dy2: int,
                    trapezoidal: bool, p: DDAParams = REPORT) -> UnitResult:
    """The integrator of Figure 25, through the four adders in cascade (D3, D7, D8):

    adder 1: Y1 = Y + dy1*q;  adder 2: Y' = Y1 + dy2*q          (each wraps; overflow -> alarm)
    adder 3: T = R + dx*Y     (Y before this cycle's dy: rectangular)
    adder 4: R' = T + dx*(dy1+dy2)*(q >> 1)   (trapezoidal only; 0 for rectangular)

    With q even the trapezoidal sum is dx*(Y + Y')/2. The output increment is the net number of
    times adders 3 and 4 overflowed (R + Y "exceeds p", p = 2^20: the R register holds the
    remainder in [-2^19, 2^19)); two in the same direction cannot be sent as one ternary
    increment, so one is lost and flagged. (On a variant ``p``: its word, p = 2^word_bits.)
    """
    lo, hi, mask = p.word_min, p.word_max, p.word_mask
    y1 = y + dy1 * q
    v1 = not lo <= y1 <= hi
    y1 = ((y1 - lo) & mask) + lo
    y2 = y1 + dy2 * q
    v2 = not lo <= y2 <= hi
    y2 = ((y2 - lo) & mask) + lo
    t = r + dx * y
    k3 = 1 if t > hi else -1 if t < lo else 0
    t = ((t - lo) & mask) + lo
    r2 = t + (dx * (dy1 + dy2) * (q >> 1) if trapezoidal else 0)
    k4 = 1 if r2 > hi else -1 if r2 < lo else 0
    r2 = ((r2 - lo) & mask) + lo
    k = k3 + k4
    return UnitResult(y2, r2, max(-1, min(1, k)), v1 or v2, abs(k) == 2)


def servo_step(y: int, r: int, q: int, dx: int | None, dy1: int, dy2: int,
               dy3: int, p: DDAParams = REPORT) -> UnitResult:
    """The DDA servo (3.1): the register summed from up to three dy inputs (adders 1-3), and an
    output increment whenever the register is not zero (zero detection logic), of the
    register's sign; where a dx input is connected it gates and signs the output (dz = dx *
    sign). R is not used and recirculates unchanged."""
    lo, hi, mask = p.word_min, p.word_max, p.word_mask
    v = False
    for d in (dy1, dy2, dy3):
        y = y + d * q
        v = v or not lo <= y <= hi
        y = ((y - lo) & mask) + lo
    sign = (y > 0) - (y < 0)
    dz = sign if dx is None else sign * dx
    return UnitResult(y, r, dz, v, False)


def at_check_point(y_new: int, y0: int) -> bool:
    """A unit's check-point flag, stored beside its output increment: its Y' (after any
    check-point correction of its own) equals its initial value (D18)."""
    return y_new == y0


def channel_at_check_point(w_new: int, dz: int, w0: int, p: DDAParams = REPORT) -> bool:
    """A channel's check-point flag (D18): the value its increments stand for, the whole word
    W' plus the increment just sent (W' lags its increments by one cycle, D11), equals the
    channel's initial whole word. A channel moves one count a cycle, so it cannot pass its
    check point without the flag rising."""
    return wrap(w_new + dz, p) == w0


def generator_step(w: int, pending: int, a: int, p: DDAParams = REPORT) -> tuple[int, int]:
    """The increment generator (3.3, Figure 26) on one channel, once per cycle: the stored whole
    word takes the increment sent last cycle (its adder/subtractor), then the comparator sends
    +1 if the A/D word is larger, -1 if smaller, 0 if equal. Returns (W', increment): the
    channel's rate limit is one increment (one A/D count) per cycle (3.4)."""
    w = wrap(w + pending, p)
    d = a - w
    return w, (d > 0) - (d < 0)


# --- A program: what the patch compiler produces and every engine loads ----------------------

@dataclass
class DDAProgram:
    """The contents of the DDA's read-only memories (program, scale constants, initial
    conditions, D/A map), as loaded through the load port, plus names for listings.

    ``program[u]``: 33-bit program word; ``scale[u]``: q (signed 20-bit); ``y0[u]``, ``r0[u]``:
    initial Y and R; ``w0[c]``: initial whole word of channel c; ``da_map[j]``: the unit whose Y
    register D/A channel j shows, or -1. ``params``: the machine it is for (a variant's
    memories are its sizes: ``params.units`` words of ``params.word_bits``), by default the
    report's; the lists left out are zeros of those sizes."""
    program: list[int] = None
    scale: list[int] = None
    y0: list[int] = None
    r0: list[int] = None
    w0: list[int] = None
    da_map: list[int] = None
    unit_names: dict[int, str] = field(default_factory=dict)
    channel_names: dict[int, str] = field(default_factory=dict)
    da_names: dict[int, str] = field(default_factory=dict)
    params: DDAParams = REPORT

    def __post_init__(self):
        n = self.params.units
        for name, size, fill in (("program", n, 0), ("scale", n, 0), ("y0", n, 0), ("r0", n, 0),
                                 ("w0", CHANNELS, 0), ("da_map", DA_CHANNELS, DA_NONE)):
            if getattr(self, name) is None:
                setattr(self, name, [fill] * size)

    def check(self) -> "DDAProgram":
        """Raise ValueError if a memory has the wrong size or a value does not fit."""
        p = self.params
        units = p.units
        for name, n in (("program", units), ("scale", units), ("y0", units), ("r0", units),
                        ("w0", CHANNELS), ("da_map", DA_CHANNELS)):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} has {len(getattr(self, name))} words, the DDA has {n}")
        for u, w in enumerate(self.program):
            if not 0 <= w < 1 << p.prog_bits:
                raise ValueError(f"program word {u} = {w} does not fit {p.prog_bits} bits")
        for name in ("scale", "y0", "r0", "w0"):
            for i, v in enumerate(getattr(self, name)):
                if not _in_range(v, p):
                    raise ValueError(f"{name}[{i}] = {v} does not fit a signed "
                                     f"{p.word_bits}-bit word")
        for j, u in enumerate(self.da_map):
            if not (u == DA_NONE or 0 <= u < units):
                raise ValueError(f"D/A channel {j} maps to unit {u}, not 0..{units - 1}")
        return self

    def name_of(self, addr: int) -> str:
        """A readable name for an increment-memory address."""
        p = self.params
        if addr < p.units:
            return self.unit_names.get(addr, f"{'s' if is_servo(addr, p) else 'i'}{addr}")
        if addr == p.dt_addr:
            return "dt"
        c = addr - p.channel_base
        return self.channel_names.get(c, f"ad{c}")
