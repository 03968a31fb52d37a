"""Hypothesis strategies for DDA programs and A/D schedules (isa/dda/tables.py), shared by the
golden-model, patch-language and RTL cross-check tests. Each takes the machine
(``params``, ``isa.dda.params.DDAParams``; default the report's): its word, units and address
map."""

from __future__ import annotations

import functools

from hypothesis import strategies as st

from alpha69.isa.dda.tables import (CHANNELS, DA_CHANNELS, DA_NONE, REPORT, DDAProgram,
                                    encode_program_word, is_servo)

__all__ = ["words", "words_of", "programs", "ad_schedules"]


@functools.lru_cache(maxsize=None)
def words_of(p=REPORT):
    """Words with the corners weighted in: extremes, small values, one data-bit LSB (2^9)
    multiples."""
    lo, hi = p.word_min, p.word_max
    return st.one_of(
        st.integers(lo, hi),
        st.sampled_from([lo, lo + 1, -1, 0, 1, hi - 1, hi, 1 << p.word_bits - 2,
                         -(1 << p.word_bits - 2), 512, -512]),
        st.integers(-64, 64),
        st.integers(-1024, 1023).map(lambda k: k * 512),
    )


words = words_of()


def _scales(p):
    return st.one_of(words_of(p), st.integers(1, 4096), st.sampled_from([512, 1024, 1 << 15]))


@st.composite
def _input(draw, p, p_connected=0.7):
    if not draw(st.booleans()) and draw(st.floats(0, 1)) > p_connected:
        return None
    return draw(st.integers(0, p.inc_addrs - 1)), draw(st.booleans())


@st.composite
def programs(draw, max_units: int | None = None, params=REPORT) -> DDAProgram:
    """A random valid program: ``max_units`` caps how many units are wired (the others are
    left unconnected, as a patch that uses few units leaves them)."""
    mp = params
    p = DDAProgram(params=mp)
    n = mp.units
    used = draw(st.sets(st.integers(0, n - 1), max_size=n if max_units is None else max_units))
    for u in sorted(used):
        servo = is_servo(u, mp)
        n_dy = 3 if servo else 2
        dx = draw(_input(mp))
        dy = [draw(_input(mp)) for _ in range(n_dy)]
        trap = (not servo) and draw(st.booleans())
        # a check-point source (D18) on some units: any address, itself and dt included
        check = draw(st.one_of(st.none(), st.integers(0, mp.inc_addrs - 1)))
        p.program[u] = encode_program_word(dx, dy, trap, check, mp)
        p.scale[u] = draw(_scales(mp))
        p.y0[u] = draw(words_of(mp))
        p.r0[u] = 0 if servo else draw(words_of(mp))
    p.w0 = [draw(words_of(mp)) for _ in range(CHANNELS)]
    p.da_map = [draw(st.one_of(st.just(DA_NONE), st.integers(0, n - 1)))
                for _ in range(DA_CHANNELS)]
    return p


@st.composite
def ad_schedules(draw, cycles: int, at_cycle_boundaries: bool = False, params=REPORT):
    """A/D events ``(clock, channel, value)`` within ``cycles`` computing cycles after the
    power-up cycle: ramps, steps and random values. With ``at_cycle_boundaries`` every event
    falls on a cycle's first clock (what the vectorised model supports)."""
    events = []
    cycle_clocks = params.cycle_clocks
    for ch in draw(st.sets(st.integers(0, CHANNELS - 1), max_size=4)):
        kind = draw(st.sampled_from(["step", "ramp", "random"]))
        base = draw(st.integers(-2000, 2000))
        for k in range(1, cycles + 1):
            clock = k * cycle_clocks
            if not at_cycle_boundaries:
                clock += draw(st.integers(0, cycle_clocks - 1))
            if kind == "step":
                v = base if k < cycles // 2 else base + draw(st.integers(-5, 5))
            elif kind == "ramp":
                v = base + 2 * k
            else:
                v = draw(st.one_of(st.integers(-8, 8), words_of(params)))
            events.append((clock, ch, v))
    return events
