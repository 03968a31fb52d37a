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
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

__all__ = [
    "CLOCK_HZ", "WORD_BITS", "BIT_TIMES", "INTEGRATORS", "SERVOS", "UNITS", "CYCLE_CLOCKS",
    "CYCLE_SECONDS", "CHANNELS", "CHANNEL_BASE", "DT_ADDR", "INC_ADDRS", "INC_ADDR_BITS",
    "DA_CHANNELS", "WORD_MIN", "WORD_MAX", "WORD_MASK", "DY_INPUTS", "InputField", "INPUTS",
    "TRAP_BIT", "CHECK_LSB", "CHECK_EN", "PROG_BITS", "DA_MAP_BITS", "DA_NONE",
    "encode_input", "decode_input", "at_check_point", "channel_at_check_point",
    "encode_program_word", "decode_program_word", "is_servo", "wrap", "signed", "unsigned",
    "encode_increment", "decode_increment", "UnitResult", "integrator_step", "servo_step",
    "generator_step", "DDAProgram", "POWERUP_CYCLES",
]

# --- Machine constants (Section V.3.5-3.6) -------------------------------------------------------

CLOCK_HZ = 5_000_000          # "A clock rate of 5 MHz will be used."
WORD_BITS = 20                # "A word length of 20 bits ... (10 data bits, 1 sign bit, and
                              # 9 bits for scale factor resolution)"; 2's complement (D1)
BIT_TIMES = WORD_BITS         # one unit time = 20 clocks = "4 microseconds" per integration
INTEGRATORS = 32              # "a minimum of 32 integrators and 16 servos"
SERVOS = 16
UNITS = INTEGRATORS + SERVOS  # processed "sequentially": integrators 0-31, then servos 32-47
CYCLE_CLOCKS = UNITS * BIT_TIMES          # 960 clocks
CYCLE_SECONDS = CYCLE_CLOCKS / CLOCK_HZ   # "4 microseconds per integrator ... 192 microseconds"
assert CYCLE_CLOCKS == 960 and abs(CYCLE_SECONDS - 192e-6) < 1e-12
POWERUP_CYCLES = 1            # the initial-condition load cycle after reset (3.3, D10)

WORD_MIN = -(1 << (WORD_BITS - 1))
WORD_MAX = (1 << (WORD_BITS - 1)) - 1
WORD_MASK = (1 << WORD_BITS) - 1

# --- Increment memory address map (Figure 28, D5) -------------------------------------------------
# 64 entries: every unit's latest output increment, every increment-generator channel's, and a
# constant +1 per cycle (the machine's independent variable: "dt", one increment per cycle).
INC_ADDR_BITS = 6
INC_ADDRS = 1 << INC_ADDR_BITS
CHANNELS = 15                 # A/D channels of the increment generator ("a minimum of eight")
CHANNEL_BASE = UNITS          # channel c's increment is at address 48 + c
DT_ADDR = CHANNEL_BASE + CHANNELS    # 63: +1 every cycle
assert DT_ADDR == INC_ADDRS - 1
DA_CHANNELS = 8               # D/A channels (the D/A converter with sample-and-hold outputs)


def is_servo(unit: int) -> bool:
    return unit >= INTEGRATORS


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
    ADDR = 0                  # bits 0-5 of the field
    NEG = INC_ADDR_BITS       # bit 6: negate the increment
    EN = INC_ADDR_BITS + 1    # bit 7: the input is connected
    WIDTH = INC_ADDR_BITS + 2


INPUTS = tuple(InputField(n, i * InputField.WIDTH) for i, n in enumerate(("dx", "dy1", "dy2", "dy3")))
TRAP_BIT = len(INPUTS) * InputField.WIDTH    # bit 32: trapezoidal integration (integrators)
# The check-point correction (3.3, first method; D18): bits 33-38 the increment-memory address of
# the unit's check source, bit 39 its enable. Whenever the source is at its check point (its
# initial value: the flag stored beside its increment), the unit's Y is written back as its
# initial value, "the corresponding value", instead of the computed one (R, the remainder below
# one output increment, keeps its computed value).
CHECK_LSB = TRAP_BIT + 1
CHECK_EN = CHECK_LSB + INC_ADDR_BITS
PROG_BITS = CHECK_EN + 1                     # 40-bit program words
DY_INPUTS = {"integrator": 2, "servo": 3}    # dy inputs the four adders can serve (D3)
DA_MAP_BITS = INC_ADDR_BITS + 1              # D/A map word: enable bit 6, unit number bits 0-5
DA_NONE = -1


def encode_input(addr: int | None, negate: bool = False) -> int:
    """The 8-bit field of one input; ``addr=None``: not connected."""
    if addr is None:
        return 0
    if not 0 <= addr < INC_ADDRS:
        raise ValueError(f"increment address {addr} out of range 0..{INC_ADDRS - 1}")
    return (1 << InputField.EN) | (int(bool(negate)) << InputField.NEG) | addr


def decode_input(bits: int) -> tuple[int, bool] | None:
    """``(address, negate)``, or None when the input is not connected."""
    if not bits >> InputField.EN & 1:
        return None
    return bits & (INC_ADDRS - 1), bool(bits >> InputField.NEG & 1)


def encode_program_word(dx=None, dy=(), trapezoidal: bool = False,
                        check: int | None = None) -> int:
    """A program word from ``dx`` and up to three ``dy`` inputs, each ``(addr, negate)`` or
    None, and the check-point source's increment-memory address (or None)."""
    dy = list(dy) + [None] * (3 - len(dy))
    if len(dy) > 3:
        raise ValueError("at most three dy inputs")
    word = 0
    for f, src in zip(INPUTS, [dx] + dy):
        if src is not None:
            word |= encode_input(*src) << f.lsb
    if check is not None:
        if not 0 <= check < INC_ADDRS:
            raise ValueError(f"check-point address {check} out of range 0..{INC_ADDRS - 1}")
        word |= (1 << CHECK_EN) | (check << CHECK_LSB)
    return word | (int(bool(trapezoidal)) << TRAP_BIT)


def decode_program_word(word: int) -> dict:
    """``{"dx": (addr, neg) | None, "dy1": ..., "dy2": ..., "dy3": ..., "trapezoidal": bool,
    "check": addr | None}``."""
    out = {f.name: decode_input(word >> f.lsb & 0xFF) for f in INPUTS}
    out["trapezoidal"] = bool(word >> TRAP_BIT & 1)
    out["check"] = (word >> CHECK_LSB & (INC_ADDRS - 1)) if word >> CHECK_EN & 1 else None
    return out


# --- Words ---------------------------------------------------------------------------------------

def wrap(v: int) -> int:
    """``v`` reduced to a signed 20-bit word (what a 20-bit serial adder leaves in the register)."""
    return ((v - WORD_MIN) & WORD_MASK) + WORD_MIN


def signed(bits: int) -> int:
    return wrap(bits)


def unsigned(v: int) -> int:
    return v & WORD_MASK


def _in_range(v: int) -> bool:
    return WORD_MIN <= v <= WORD_MAX


# --- One unit time (3.1, Figure 25; the four serial adder/subtractors of Figure 28) --------------

class UnitResult(NamedTuple):          # a tuple: made 48 times a cycle by the golden model
    y: int                     # Y' written back
    r: int                     # R' written back
    dz: int                    # output increment, -1/0/+1
    y_overflow: bool = False   # a Y adder wrapped (overflow detection logic, D8)
    lost: bool = False         # two R overflows in one direction: one increment lost (D8)


def integrator_step(y: int, r: int, q: int, dx: int, dy1: int, dy2: int,
                    trapezoidal: bool) -> UnitResult:
    """The integrator of Figure 25, through the four adders in cascade (D3, D7, D8):

    adder 1: Y1 = Y + dy1*q;  adder 2: Y' = Y1 + dy2*q          (each wraps; overflow -> alarm)
    adder 3: T = R + dx*Y     (Y before this cycle's dy: rectangular)
    adder 4: R' = T + dx*(dy1+dy2)*(q >> 1)   (trapezoidal only; 0 for rectangular)

    With q even the trapezoidal sum is dx*(Y + Y')/2. The output increment is the net number of
    times adders 3 and 4 overflowed (R + Y "exceeds p", p = 2^20: the R register holds the
    remainder in [-2^19, 2^19)); two in the same direction cannot be sent as one ternary
    increment, so one is lost and flagged.
    """
    y1 = y + dy1 * q
    v1 = not _in_range(y1)
    y1 = wrap(y1)
    y2 = y1 + dy2 * q
    v2 = not _in_range(y2)
    y2 = wrap(y2)
    t = r + dx * y
    k3 = _overflow_direction(t)
    t = wrap(t)
    r2 = t + (dx * (dy1 + dy2) * (q >> 1) if trapezoidal else 0)
    k4 = _overflow_direction(r2)
    r2 = wrap(r2)
    k = k3 + k4
    return UnitResult(y2, r2, max(-1, min(1, k)), v1 or v2, abs(k) == 2)


def servo_step(y: int, r: int, q: int, dx: int | None, dy1: int, dy2: int,
               dy3: int) -> UnitResult:
    """The DDA servo (3.1): the register summed from up to three dy inputs (adders 1-3), and an
    output increment whenever the register is not zero (zero detection logic), of the
    register's sign; where a dx input is connected it gates and signs the output (dz = dx *
    sign). R is not used and recirculates unchanged."""
    v = False
    for d in (dy1, dy2, dy3):
        y = y + d * q
        v = v or not _in_range(y)
        y = wrap(y)
    sign = (y > 0) - (y < 0)
    dz = sign if dx is None else sign * dx
    return UnitResult(y, r, dz, v, False)


def at_check_point(y_new: int, y0: int) -> bool:
    """A unit's check-point flag, stored beside its output increment: its Y' (after any
    check-point correction of its own) equals its initial value (D18)."""
    return y_new == y0


def channel_at_check_point(w_new: int, dz: int, w0: int) -> bool:
    """A channel's check-point flag (D18): the value its increments stand for, the whole word
    W' plus the increment just sent (W' lags its increments by one cycle, D11), equals the
    channel's initial whole word. A channel moves one count a cycle, so it cannot pass its
    check point without the flag rising."""
    return wrap(w_new + dz) == w0


def _overflow_direction(v: int) -> int:
    return 1 if v > WORD_MAX else -1 if v < WORD_MIN else 0


def generator_step(w: int, pending: int, a: int) -> tuple[int, int]:
    """The increment generator (3.3, Figure 26) on one channel, once per cycle: the stored whole
    word takes the increment sent last cycle (its adder/subtractor), then the comparator sends
    +1 if the A/D word is larger, -1 if smaller, 0 if equal. Returns (W', increment): the
    channel's rate limit is one increment (one A/D count) per cycle (3.4)."""
    w = wrap(w + pending)
    d = a - w
    return w, (d > 0) - (d < 0)


# --- A program: what the patch compiler produces and every engine loads ----------------------

@dataclass
class DDAProgram:
    """The contents of the DDA's read-only memories (program, scale constants, initial
    conditions, D/A map), as loaded through the load port, plus names for listings.

    ``program[u]``: 33-bit program word; ``scale[u]``: q (signed 20-bit); ``y0[u]``, ``r0[u]``:
    initial Y and R; ``w0[c]``: initial whole word of channel c; ``da_map[j]``: the unit whose Y
    register D/A channel j shows, or -1."""
    program: list[int] = field(default_factory=lambda: [0] * UNITS)
    scale: list[int] = field(default_factory=lambda: [0] * UNITS)
    y0: list[int] = field(default_factory=lambda: [0] * UNITS)
    r0: list[int] = field(default_factory=lambda: [0] * UNITS)
    w0: list[int] = field(default_factory=lambda: [0] * CHANNELS)
    da_map: list[int] = field(default_factory=lambda: [DA_NONE] * DA_CHANNELS)
    unit_names: dict[int, str] = field(default_factory=dict)
    channel_names: dict[int, str] = field(default_factory=dict)
    da_names: dict[int, str] = field(default_factory=dict)

    def check(self) -> "DDAProgram":
        """Raise ValueError if a memory has the wrong size or a value does not fit."""
        for name, n in (("program", UNITS), ("scale", UNITS), ("y0", UNITS), ("r0", UNITS),
                        ("w0", CHANNELS), ("da_map", DA_CHANNELS)):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} has {len(getattr(self, name))} words, the DDA has {n}")
        for u, w in enumerate(self.program):
            if not 0 <= w < 1 << PROG_BITS:
                raise ValueError(f"program word {u} = {w} does not fit {PROG_BITS} bits")
        for name in ("scale", "y0", "r0", "w0"):
            for i, v in enumerate(getattr(self, name)):
                if not _in_range(v):
                    raise ValueError(f"{name}[{i}] = {v} does not fit a signed 20-bit word")
        for j, u in enumerate(self.da_map):
            if not (u == DA_NONE or 0 <= u < UNITS):
                raise ValueError(f"D/A channel {j} maps to unit {u}, not 0..{UNITS - 1}")
        return self

    def name_of(self, addr: int) -> str:
        """A readable name for an increment-memory address."""
        if addr < UNITS:
            return self.unit_names.get(addr, f"{'s' if is_servo(addr) else 'i'}{addr}")
        if addr == DT_ADDR:
            return "dt"
        c = addr - CHANNEL_BASE
        return self.channel_names.get(c, f"ad{c}")
