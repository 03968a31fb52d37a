"""The golden model of the digital differential analyzer (report Section V.3, Figures 25-28):
bit-exact, cycle by cycle and unit by unit. It is the specification the RTL (``rtl/dda/``) is
checked against; the arithmetic of one unit time is ``tables.integrator_step`` /
``servo_step`` / ``generator_step``, and this module only sequences it.

Timing (D6, D10): reset releases at clock 0. Cycle 0 (clocks 0-959) is the power-up load cycle
(3.3: "fixed constant numbers are stored in the machine so that when power is initially applied
these numbers are automatically set into the registers"); cycles 1, 2, ... compute. Unit ``u``
of cycle ``k`` occupies clocks ``960k + 20u`` to ``960k + 20u + 19``. A/D words due at a clock
are written at the first word boundary at or after it, before that word's first clock (the
harness holds the machine meanwhile, as for the whole-number computer), so the channel being
served in that word already sees them. A cycle listed in ``reload`` is a load cycle too (the
periodic reset of 3.3's second correction method).

Every word time yields a :class:`UnitRecord`, load cycles included: what the RTL's check port
shows at the end of the unit's 20 clocks.

A variant of the machine (``params.DDAParams``: a longer word, more units) is the program's
(``DDAProgram.params``): the numbers above are then its word time (``word_bits`` clocks, bit
``word_bits - 1`` the last) and its cycle (``units x word_bits`` clocks).

Upsets (the fault experiments of 3.3; the RTL's upset inputs): ``(clock, kind)``. Kind "y" or
"r" inverts the bit the arithmetic unit writes back into the Y or R memory at that clock (unit
``(clock % 960) // 20``, bit ``clock % 20``), before anything else reads it (the check-point
comparator, the D/A latch, the check port); kind "inc" replaces the output increment the unit
writes at the end of its word (the clock must be a word's last, bit 19): +1 where it sent 0 or
-1, 0 where it sent +1, a one-count error every later reader sees.

Flips (``run(flips=...)``; the RTL's flips of its state, ``rtl.upset_names``): ``(clock, part,
index, bit)`` inverts bit ``bit`` of ``part`` ``index`` right after the word time that ends at
``clock`` (a word's last clock, 20 n - 1; -1: before the first word), before the next word's A/D
writes and anything else reads it: part "y", "r" (unit ``index``'s Y, R), "w" (channel
``index``'s whole word), "ad" (its A/D word), "da" (D/A channel ``index``), "inc" (increment
entry ``index``: bits 0-1 its code, bit 2 its check-point flag) or "alarm". The record of the
word just ended shows its unit's Y, R and whole word as the shift registers' tails do: flipped
if the flip is of that word.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Iterable, NamedTuple

from alpha69.isa.dda.tables import (CHANNELS, DA_CHANNELS, DA_NONE, REPORT, DDAParams,
                                    DDAProgram, at_check_point, channel_at_check_point,
                                    decode_increment, decode_input, decode_program_word,
                                    encode_increment, generator_step, input_fields,
                                    integrator_step, is_servo, servo_step, signed, unsigned, wrap)

__all__ = ["UnitRecord", "DDA", "ADSchedule", "decode_program", "UPSET_KINDS", "check_upsets",
           "FLIP_PARTS", "check_flips", "flip_parts"]

UPSET_KINDS = ("y", "r", "inc")


def flip_parts(p: DDAParams = REPORT) -> dict[str, tuple[int, int]]:
    """Flip part -> (entries, bits of each), on machine ``p``."""
    w = p.word_bits
    return {"y": (p.units, w), "r": (p.units, w), "w": (CHANNELS, w), "ad": (CHANNELS, w),
            "da": (DA_CHANNELS, w), "inc": (p.inc_addrs, 3), "alarm": (1, 1)}


FLIP_PARTS = flip_parts()


def check_flips(flips, p: DDAParams = REPORT) -> list[tuple[int, str, int, int]]:
    """``flips`` (see the module docstring) checked and sorted by clock (stable)."""
    out = []
    parts, bit_times = flip_parts(p), p.bit_times
    for clock, part, index, bit in flips:
        clock, index, bit = int(clock), int(index), int(bit)
        if part not in parts:
            raise ValueError(f"flip of {part!r}: expected one of {', '.join(parts)}")
        if clock != -1 and clock % bit_times != bit_times - 1:
            raise ValueError(f"a flip lands at the end of a word time (clock {bit_times} n - 1), "
                             f"not at clock {clock}")
        n, width = parts[part]
        if not (0 <= index < n and 0 <= bit < width):
            raise ValueError(f"flip of {part} {index} bit {bit}: {n} entries of {width} bits")
        out.append((clock, part, index, bit))
    return sorted(out, key=lambda f: f[0])


def check_upsets(upsets, p: DDAParams = REPORT) -> list[tuple[int, str]]:
    """``upsets`` sorted by clock, each checked (ValueError naming the bad one); the same
    upset twice is one upset (an input is high or low at a clock)."""
    out = []
    bits = p.bit_times
    for clock, kind in upsets:
        clock = int(clock)
        if kind not in UPSET_KINDS:
            raise ValueError(f"upset kind {kind!r}: expected one of {', '.join(UPSET_KINDS)}")
        if clock < 0:
            raise ValueError(f"upset at clock {clock}: clocks start at 0")
        if kind == "inc" and clock % bits != bits - 1:
            raise ValueError(f"an increment upset must be at a word's last clock (bit "
                             f"{bits - 1}), not clock {clock} (bit {clock % bits})")
        out.append((clock, kind))
    return sorted(set(out))


class UnitRecord(NamedTuple):
    cycle: int
    unit: int
    y: int                  # Y' (signed)
    r: int                  # R'
    dz: int                 # the unit's output increment
    y_overflow: bool
    lost: bool
    w: int                  # channel ``unit``'s whole word after the word time (unit < 15), else 0
    ch_dz: int              # channel ``unit``'s increment (unit < 15), else 0
    load: bool              # a load cycle
    checked: bool = False   # the unit's source was at its check point: Y' set to y0
    cp: bool = False        # the unit's check-point flag written (Y' == y0)
    ch_cp: bool = False     # channel ``unit``'s check-point flag written (unit < 15), else 0


class ADSchedule:
    """A/D words ``(clock, channel, value)``; :meth:`due` gives those with ``after < clock <=
    now`` in clock order (ties in the given order)."""

    def __init__(self, events: Iterable[tuple[int, int, int]] = (), p: DDAParams = REPORT):
        self.events = sorted(((int(c), int(ch), int(v)) for c, ch, v in events),
                             key=lambda e: e[0])
        self._clocks = [e[0] for e in self.events]
        for _, ch, v in self.events:
            if not 0 <= ch < CHANNELS:
                raise ValueError(f"A/D channel {ch} out of range 0..{CHANNELS - 1}")
            if wrap(v, p) != v:
                raise ValueError(f"A/D word {v} does not fit a signed {p.word_bits}-bit word")

    def due(self, after: int, now: int) -> list[tuple[int, int, int]]:
        lo = bisect.bisect_right(self._clocks, after)
        hi = bisect.bisect_right(self._clocks, now)
        return self.events[lo:hi]


def decode_program(program: DDAProgram) -> list[tuple]:
    """Per unit: ``(inputs, trapezoidal, check)`` with ``inputs`` four ``(addr, sign)`` or None
    and ``check`` the check-point source's address or None."""
    out = []
    p = program.params
    mask = (1 << p.field_width) - 1
    for word in program.program:
        ins = []
        for f in input_fields(p):
            d = decode_input(word >> f.lsb & mask, p)
            ins.append(None if d is None else (d[0], -1 if d[1] else 1))
        out.append((tuple(ins), bool(word >> p.trap_bit & 1),
                    decode_program_word(word, p)["check"]))
    return out


@dataclass
class DDAState:
    clock: int
    cycle: int
    y: list[int]
    r: list[int]
    w: list[int]
    inc: list[int]
    da: list[int]
    alarm: bool


class DDA:
    """One DDA. ``run(cycles)`` continues from where the last run stopped (a new object starts
    at reset). The machine is the program's (``program.params``)."""

    def __init__(self, program: DDAProgram):
        self.program = program.check()
        self.params = p = program.params
        self._decoded = decode_program(program)
        self.y = [0] * p.units
        self.r = [0] * p.units
        self.w = [0] * CHANNELS
        self.ad = [0] * CHANNELS
        self.inc = [0] * p.inc_addrs
        self.inc[p.dt_addr] = 1
        self.cp = [False] * p.inc_addrs    # check-point flags beside the increments (D18)
        self.da = [0] * DA_CHANNELS
        self.alarm = False
        self.cycle = 0              # the next cycle to run
        self._last_io = -1
        self._raw = {}              # increment entries a flip left as a code the RTL never
                                    # writes (0b10): their raw code, until next written
        self._da_of = {}
        for j, u in enumerate(program.da_map):
            if u != DA_NONE:
                self._da_of.setdefault(u, []).append(j)

    @property
    def clock(self) -> int:
        return self.cycle * self.params.cycle_clocks

    def state(self) -> dict:
        return {"clock": self.clock, "cycle": self.cycle, "y": list(self.y), "r": list(self.r),
                "w": list(self.w), "inc": list(self.inc), "cp": list(self.cp),
                "da": list(self.da), "alarm": self.alarm}

    def run(self, cycles: int, ad: ADSchedule | None = None, reload: Iterable[int] = (),
            records: bool = True, on_cycle=None, upsets=(), flips=()) -> list[UnitRecord]:
        """Run ``cycles`` more cycles (the first call's first cycle is the power-up load cycle,
        so ``DDA(p).run(n + 1)`` is power-up plus ``n`` computing cycles). ``on_cycle(dda)`` is
        called at every cycle end (D/A readout). ``upsets``: ``(clock, kind)``; ``flips``:
        ``(clock, part, index, bit)``; see above. Returns the records; the flips the run ended
        before are left in ``pending_flips``."""
        reload = set(reload)
        p = self.params
        bits, cycle_clocks = p.bit_times, p.cycle_clocks
        self._upsets = {}
        for clock, kind in check_upsets(upsets, p):
            self._upsets.setdefault(clock // bits, []).append((clock % bits, kind))
        pending = self.pending_flips = check_flips(flips, p)
        self._flip(self.clock - 1, None)
        out: list[UnitRecord] = []
        for _ in range(cycles):
            k = self.cycle
            load = k == 0 or k in reload
            for u in range(p.units):
                if ad is not None:
                    now = k * cycle_clocks + u * bits
                    for _, ch, v in ad.due(self._last_io, now):
                        self.ad[ch] = v
                    self._last_io = now
                rec = self._load_word(k, u) if load else self._word(k, u, records)
                if pending and pending[0][0] < (k * cycle_clocks + (u + 1) * bits):
                    rec = self._flip(k * cycle_clocks + u * bits + bits - 1, rec)
                if records:
                    out.append(rec)
            self.cycle += 1
            if on_cycle is not None:
                on_cycle(self)
        return out

    def _flip(self, clock: int, rec: UnitRecord | None) -> UnitRecord | None:
        """The flips at ``clock`` (the end of the word of ``rec``, whose Y, R and whole word
        are the shift registers' tails and show a flip of that word)."""
        pending = self.pending_flips
        while pending and pending[0][0] <= clock:
            _, part, i, bit = pending.pop(0)
            if part == "inc":
                if i == self.params.dt_addr:    # the constant's entry is never read (its +1 is)
                    continue
                if bit == 2:
                    self.cp[i] = not self.cp[i]
                else:
                    code = self._raw.get(i, encode_increment(self.inc[i])) ^ (1 << bit)
                    self._raw[i] = code
                    self.inc[i] = decode_increment(code)
            elif part == "alarm":
                self.alarm = not self.alarm
            else:
                words = getattr(self, part)
                words[i] = signed(unsigned(words[i], self.params) ^ (1 << bit), self.params)
                if rec is not None and part in ("y", "r", "w") and i == rec.unit and (
                        part != "w" or i < CHANNELS):
                    rec = rec._replace(**{part: words[i]})
        return rec

    def _upset(self, k: int, u: int, y: int, r: int, dz: int) -> tuple[int, int, int]:
        p = self.params
        for bit, kind in self._upsets.get(k * p.units + u, ()):
            if kind == "y":
                y = wrap(y ^ (1 << bit), p)
            elif kind == "r":
                r = wrap(r ^ (1 << bit), p)
            else:
                dz = 1 if dz <= 0 else 0
        return y, r, dz

    def _load_word(self, k: int, u: int) -> UnitRecord:
        p = self.program
        self.y[u], self.r[u], dz = self._upset(k, u, p.y0[u], p.r0[u], 0)
        w = 0
        if u < CHANNELS:
            self.w[u] = w = p.w0[u]
        for j in self._da_of.get(u, ()):
            self.da[j] = self.y[u]
        # the flags as the load cycle writes them: every unit and channel at its initial value
        self.cp[u] = at_check_point(self.y[u], p.y0[u])
        base = self.params.channel_base
        if u < CHANNELS:
            self.cp[base + u] = True
        self.inc[u] = 0           # a load cycle writes zeros at each word's end (D16)
        if u < CHANNELS:
            self.inc[base + u] = 0
        if self._raw:
            self._raw.pop(u, None)
            self._raw.pop(base + u, None)
        return UnitRecord(k, u, self.y[u], self.r[u], dz, False, False, w, 0, True, False,
                          self.cp[u], u < CHANNELS)

    def _word(self, k: int, u: int, record: bool = True) -> UnitRecord | None:
        inc, cp, p, mp = self.inc, self.cp, self.program, self.params
        base = mp.channel_base
        ins, trap, check = self._decoded[u]
        # the inputs as the increment memory holds them at the start of the word time
        vals = [0 if i is None else inc[i[0]] * i[1] for i in ins]
        checked = check is not None and cp[check]
        q = p.scale[u]
        if is_servo(u, mp):
            res = servo_step(self.y[u], self.r[u], q, None if ins[0] is None else vals[0],
                             vals[1], vals[2], vals[3], mp)
        else:
            res = integrator_step(self.y[u], self.r[u], q, vals[0], vals[1], vals[2], trap, mp)
        y, r = (p.y0[u] if checked else res.y), res.r      # D18: Y written back as y0
        y, r, dz = self._upset(k, u, y, r, res.dz)
        w = ch = 0
        ch_cp = False
        if u < CHANNELS:             # the increment generator serves channel u beside unit u
            w, ch = generator_step(self.w[u], inc[base + u], self.ad[u], mp)
            self.w[u] = w
            inc[base + u] = ch
            cp[base + u] = ch_cp = channel_at_check_point(w, ch, p.w0[u], mp)
        self.y[u], self.r[u] = y, r
        inc[u] = dz
        if self._raw:
            self._raw.pop(u, None)
            self._raw.pop(base + u, None)
        cp[u] = unit_cp = at_check_point(y, p.y0[u])
        self.alarm = self.alarm or res.y_overflow or res.lost
        for j in self._da_of.get(u, ()):
            self.da[j] = y
        if not record:                   # the record only when a trace is kept
            return None
        return UnitRecord(k, u, y, r, dz, res.y_overflow, res.lost, w, ch, False, checked,
                          unit_cp, ch_cp)
