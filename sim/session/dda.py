"""Stepping sessions of the DDA (report Section V.3): what the DDA's sessions share (the state
dict, the watch and upset names through the machine's descriptor) and the golden model's
session (``isa.dda.golden.DDA``, stepped one unit's word time at a time by the boundary
procedure of the RTL harnesses).

A step is a unit: one word time of ``word_bits`` clocks (20); a cycle the 48 units (960
clocks); 20 ms is 100,000 clocks. The state (``Session.state()``), the same keys on every
engine: ``clock``, ``cycle``, ``unit`` (the unit whose word time runs next), ``bit`` (clocks
into it), ``units`` (word times run), ``load`` (the cycle is a load cycle), ``y``, ``r`` (every
unit's Y and R, signed), ``w`` (the 15 channels' whole words), ``ad`` (the A/D words), ``inc``
(the 64 increments, -1/0/+1), ``cp`` (their check-point flags), ``da`` (the 8 D/A words),
``alarm``, ``last`` (the check port's record of the last word time, ``isa.dda.golden.UnitRecord``
fields; None before the first). Inside a word time (the RTL engines) Y, R and W are the shift
registers' words as they stand: the unit in progress half old, half new.

Watches (``set_watches``): ``y:U`` (unit U's Y changed), ``y:U=V`` (crossed V), ``ovf:U``
(overflowed), read at the end of the unit's word time; ``da:J``, ``ad:C``, ``inc:A``, ``alarm``
(changed at a word boundary). Breakpoints: unit numbers (stop before the unit's word time).
"""

from __future__ import annotations

import copy
import types

from alpha69.errors import UserError, clip
from alpha69.isa.dda.golden import DDA
from alpha69.isa.dda.tables import (CHANNELS, CLOCK_HZ, DA_CHANNELS, REPORT, decode_increment,
                                    signed, unsigned)
from alpha69.rtl.dda import machine_for
from alpha69.sim.engines.dda.golden import golden_flip, refusal
from alpha69.sim.machines.dda.upsets import parse_upset
from alpha69.sim.session.base import Session, enqueue

__all__ = ["DDASession", "GoldenDDA", "RTLDDA", "parse_watch", "record_dict", "VARS",
           "FRAME_CLOCKS"]

FRAME_CLOCKS = CLOCK_HZ // 50          # 20 ms: 100,000 clocks
# a variable watch's RTL cell: (target, word)
VARS = {"da": lambda j: (f"io.da{j}", 0), "ad": lambda c: ("io.ad", c),
        "inc": lambda a: ("increments.storage", a), "alarm": lambda _: ("check_port.alarm", 0)}
_SHIFT = {"y": "y_memory.bits", "r": "r_memory.bits", "w": "generator.whole_words.bits"}


def record_dict(flags, cycle, unit, y, r, dz, w, ch_dz, p) -> dict:
    """The check port's record (raw words, increment codes, the flags of ``dda.h``)."""
    return {"cycle": cycle, "unit": unit, "y": signed(y, p), "r": signed(r, p),
            "dz": decode_increment(dz), "y_overflow": bool(flags & 1), "lost": bool(flags & 2),
            "w": signed(w, p), "ch_dz": decode_increment(ch_dz), "load": bool(flags & 4),
            "checked": bool(flags & 8), "cp": bool(flags & 16), "ch_cp": bool(flags & 32)}


def parse_watch(name: str, units: int):
    """``("unit", U, kind, value)`` or ``("var", part, index)`` for a watch name."""
    head, _, rest = name.partition(":")
    try:
        if head in ("y", "ovf"):
            u, _, v = rest.partition("=")
            u = int(u)
            if not 0 <= u < units:
                raise ValueError
            if head == "ovf":
                return ("unit", u, "ovf", 0)
            return ("unit", u, "cross", int(v)) if v else ("unit", u, "y", 0)
        if head == "alarm" and not rest:
            return ("var", "alarm", 0)
        n = {"da": 8, "ad": CHANNELS, "inc": 64}.get(head)
        if n is not None and 0 <= int(rest) < n:
            return ("var", head, int(rest))
    except ValueError:
        pass
    raise UserError(f"cannot watch {clip(name)!r}: y:UNIT, y:UNIT=VALUE, ovf:UNIT, da:J, ad:C, "
                    "inc:A or alarm")


class DDASession(Session):
    """The DDA's sessions, of ``program`` (an ``isa.dda.tables.DDAProgram``, the machine its
    ``params``)."""
    machine = "dda"
    step_name = "unit"
    cycle_name = "cycle"
    frame_clocks = FRAME_CLOCKS
    clock_hz = CLOCK_HZ

    def __init__(self, program):
        super().__init__()
        self.program = program.check()
        self.params = p = getattr(program, "params", REPORT)
        self.word_clocks = p.bit_times
        self.cycle_clocks = p.cycle_clocks
        self.units = p.units
        self.reload_every = 0
        names = dict(program.unit_names)
        units = [types.SimpleNamespace(name=n, slot=s) for s, n in sorted(names.items())]
        self._names = types.SimpleNamespace(
            nominal=lambda: (None, types.SimpleNamespace(units=units)),
            unit_names=lambda: [u.name for u in units])

    def _parse_upset(self, text: str):
        return parse_upset(text, self._names)

    def _input_upset(self, u) -> int:
        d = u.detail
        slot = {x.name: x.slot for x in self._names.nominal()[1].units}[d["unit"]]
        b = self.word_clocks
        clock = d["cycle"] * self.cycle_clocks + slot * b + (b - 1 if d["kind"] == "inc"
                                                             else d["bit"])
        if clock < self.clock:
            raise UserError(f"upset {clip(u.text)!r}: clock {clock} has passed (the session "
                            f"is at clock {self.clock})")
        self._input(clock, d["kind"])
        return clock

    def feed(self, words: dict[int, int], clock: int | None = None) -> None:
        """A/D words (channel -> signed word), written at the first word boundary at or after
        ``clock`` (default: now, the next word boundary)."""
        p = self.params
        for ch, value in words.items():
            if not 0 <= int(ch) < CHANNELS:
                raise UserError(f"A/D channel {ch}: 0..{CHANNELS - 1}")
            if signed(int(value), p) != int(value):
                raise UserError(f"A/D word {value} does not fit a signed {p.word_bits}-bit word")
            self._feed(self.clock if clock is None else int(clock), int(ch), int(value))

    def set_reload(self, every: int) -> None:
        """Every ``every``-th cycle a load cycle (3.3's periodic reset; 0: never)."""
        self.reload_every = int(every)

    def _common(self, y, r, w, ad, inc, cp, da, alarm, last) -> dict:
        c = self.clock
        k = c // self.cycle_clocks
        every = self.reload_every
        return {"machine": "dda", "engine": self.engine, "clock": c, "cycle": k,
                "unit": (c % self.cycle_clocks) // self.word_clocks,
                "bit": c % self.word_clocks, "units": self.steps_done,
                "load": k == 0 or bool(every and k % every == 0),
                "y": list(y), "r": list(r), "w": list(w), "ad": list(ad), "inc": list(inc),
                "cp": [bool(x) for x in cp], "da": list(da), "alarm": bool(alarm),
                "last": last}


class GoldenDDA(DDASession):
    """The golden model's session: a state at word boundaries only."""
    engine = "golden"
    clock_granular = False

    def __init__(self, program):
        super().__init__(program)
        self.d = DDA(self.program)
        self.d._upsets = {}               # the upset inputs, by word (run() would set them)
        self._clock = 0
        self._units = 0
        self._checked, self._io_done = True, False
        self._rec = self._last = None
        self._queue: list[tuple[int, int, int]] = []
        self._unit_watches: list = []
        self._var_watches: list = []

    @property
    def clock(self) -> int:
        return self._clock

    @property
    def steps_done(self) -> int:
        return self._units

    def _feed(self, clock, ch, value):
        enqueue(self._queue, clock, ch, value)

    def _input(self, clock, kind):
        b = self.word_clocks
        self.d._upsets.setdefault(clock // b, []).append((clock % b, kind))

    def _sync_watches(self):
        self._unit_watches, self._var_watches = [], []
        for name in self.watches:
            w = parse_watch(name, self.units)
            if w[0] == "unit":
                self._unit_watches.append([name, w[1], w[2], w[3], self.d.y[w[1]]])
            else:
                self._var_watches.append((name, w[1], w[2]))

    def _var(self, part, i):
        return self.d.alarm if part == "alarm" else getattr(self.d, part)[i]

    def _fired(self, rec) -> str | None:
        for w in self._unit_watches:
            name, u, kind, value, was = w
            if u != rec.unit:
                continue
            w[4] = y = rec.y
            if (kind == "y" and y != was) or (kind == "ovf" and rec.y_overflow) or (
                    kind == "cross" and ((was < value <= y) or (was > value >= y))):
                return name
        return None

    def _run(self, stop, steps):
        d, b, c = self.d, self.word_clocks, self.cycle_clocks
        done = 0
        seen = [self._var(part, i) for _, part, i in self._var_watches]
        for w in self._unit_watches:
            w[4] = d.y[w[1]]
        while True:
            if not self._checked:
                self._checked = True
                fired = None
                if self._clock > 0:
                    self._last = self._rec
                    self._units += 1
                    done += 1
                    fired = self._fired(self._rec)
                if self._clock > 0 and steps is not None and done >= steps:
                    return "step", None
                if (self._clock % c) // b in self.breaks:
                    return "break", None
                if fired is None:
                    fired = next((n for (n, part, i), v in zip(self._var_watches, seen)
                                  if self._var(part, i) != v), None)
                if fired is not None:
                    return "watch", fired
            if self._clock >= stop:
                return "clock", None
            if not self._io_done:
                self._io_done = True
                while self._queue and self._queue[0][0] <= self._clock:
                    _, ch, value = self._queue.pop(0)
                    d.ad[ch] = value
            k, u = self._clock // c, (self._clock % c) // b
            every = self.reload_every
            load = k == 0 or bool(every and k % every == 0)
            # one word time as the model's run() makes it (its own per-unit steps)
            self._rec = d._load_word(k, u) if load else d._word(k, u)
            self._clock += b
            if u == self.units - 1:
                d.cycle += 1
            self._checked = self._io_done = False

    def read_da(self, j: int) -> int:
        return self.d.da[j]

    def clone(self) -> "GoldenDDA":
        return copy.deepcopy(self, {id(self.program): self.program})

    def _refuse_flip(self, form):
        return refusal(form, self.params)

    def _flip(self, target, word, bit):
        clock = self._clock - 1
        d = self.d
        d.pending_flips = [golden_flip((clock, target, word, bit), self.params)]
        d._flip(clock, None)

    def write(self, name: str, value: int) -> None:
        """Set ``y:U``, ``r:U``, ``w:C``, ``ad:C`` or ``da:J`` (a signed word)."""
        part, _, i = name.partition(":")
        words = getattr(self.d, part, None) if part in ("y", "r", "w", "ad", "da") else None
        try:
            i = int(i)
            words[i] = signed(unsigned(int(value), self.params), self.params)
        except (TypeError, ValueError, IndexError):
            raise UserError(f"cannot set {clip(name)!r}: y:U, r:U, w:C, ad:C or da:J") from None

    def state(self) -> dict:
        d = self.d
        last = None if self._last is None else self._last._asdict()
        return self._common(d.y, d.r, d.w, d.ad, d.inc, d.cp, d.da, d.alarm, last)


class RTLDDA(DDASession):
    """What the RTL engines' sessions share: the state read from the design's registers,
    memories and shift registers by their ``rtl.state`` names (``_read_many``: the engine's
    reads of (target, word) cells; ``_poke``: a write), the shift registers' words where the
    recirculating register holds them at the session's clock (``rtl.dda.shiftmem.ShiftView``)."""
    clock_granular = True

    def __init__(self, program):
        super().__init__(program)
        self.rtl = machine_for(self.params)
        self._views = {v.register: v for v in self.rtl.extra["shift_memories"]}

    def _read_many(self, cells) -> list[int]:
        raise NotImplementedError

    def _poke(self, target: str, value: int, word: int = 0) -> None:
        raise NotImplementedError

    def _last_record(self) -> dict | None:
        raise NotImplementedError

    def read(self, target: str, word: int = 0) -> int:
        """Any register or memory word of the design by its ``rtl.state`` name (raw)."""
        return self._read_many([(target, word)])[0]

    def read_da(self, j: int) -> int:
        """D/A word ``j`` (signed; one read: cheaper than ``state()``)."""
        return signed(self.read(f"io.da{j}"), self.params)

    def _flip(self, target, word, bit):
        self._poke(target, self.read(target, word) ^ (1 << bit), word)

    def _rotate(self, register: str, raw: int, back: bool = False) -> int:
        """``raw`` turned so that word k is at bits ``k * word_bits`` (``back``: the other
        way): after ``s`` shifts, bit b of word k is at position (k w + b - s) mod length."""
        v = self._views[register]
        n = v.length
        s = v.shifts(self.clock - 1) % n
        if back:
            s = (n - s) % n
        return ((raw << s) | (raw >> (n - s))) & ((1 << n) - 1)

    def _words(self, register: str, raw: int) -> list[int]:
        rot, b = self._rotate(register, raw), self.word_clocks
        return [signed((rot >> (b * k)) & ((1 << b) - 1), self.params)
                for k in range(self._views[register].words)]

    def write(self, name: str, value: int, word: int = 0) -> None:
        """Set ``y:U``, ``r:U``, ``w:C``, ``ad:C``, ``da:J`` (a signed word) or any
        ``rtl.state`` target (raw)."""
        if name in self._views or (":" not in name and "." in name):
            self._poke(name, value, word)
            return
        part, _, i = name.partition(":")
        try:
            i = int(i)
            if part in _SHIFT and 0 <= i < self._views[_SHIFT[part]].words:
                reg, b = _SHIFT[part], self.word_clocks
                rot = self._rotate(reg, self.read(reg))
                mask = ((1 << b) - 1) << (b * i)
                rot = (rot & ~mask) | ((int(value) & ((1 << b) - 1)) << (b * i))
                return self._poke(reg, self._rotate(reg, rot, back=True))
            if part in ("ad", "da") and 0 <= i < (CHANNELS if part == "ad" else DA_CHANNELS):
                target, word = VARS[part](i)
                return self._poke(target, int(value), word)
        except ValueError:
            pass
        raise UserError(f"cannot set {clip(name)!r}: y:U, r:U, w:C, ad:C or da:J")

    def state(self) -> dict:
        p = self.params
        cells = ([(_SHIFT[k], 0) for k in ("y", "r", "w")]
                 + [("increments.storage", a) for a in range(p.inc_addrs)]
                 + [("io.ad", c) for c in range(CHANNELS)]
                 + [(f"io.da{j}", 0) for j in range(DA_CHANNELS)] + [("check_port.alarm", 0)])
        v = self._read_many(cells)
        y, r, w = (self._words(_SHIFT[k], raw) for k, raw in zip("yrw", v[:3]))
        inc = v[3:3 + p.inc_addrs]
        inc[p.dt_addr] = 1                    # dt: the constant +1, never stored (D5)
        rest = v[3 + p.inc_addrs:]
        ad, da = rest[:CHANNELS], rest[CHANNELS:CHANNELS + DA_CHANNELS]
        return self._common(y, r, w, [signed(x, p) for x in ad],
                            [decode_increment(c & 3) for c in inc], [c >> 2 & 1 for c in inc],
                            [signed(x, p) for x in da], rest[-1], self._last_record())
