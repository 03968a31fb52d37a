"""Hypothesis strategies for DDA programs and A/D schedules (isa/dda/tables.py), shared by the
golden-model, patch-language and RTL cross-check tests."""

from __future__ import annotations

from hypothesis import strategies as st

from alpha69.isa.dda.tables import (CHANNELS, CYCLE_CLOCKS, DA_CHANNELS, DA_NONE, INC_ADDRS,
                                    UNITS, WORD_MAX, WORD_MIN, DDAProgram,
                                    encode_program_word, is_servo)

__all__ = ["words", "programs", "ad_schedules"]

# words with the corners weighted in: extremes, small values, one data-bit LSB (2^9) multiples
words = st.one_of(
    st.integers(WORD_MIN, WORD_MAX),
    st.sampled_from([WORD_MIN, WORD_MIN + 1, -1, 0, 1, WORD_MAX - 1, WORD_MAX, 1 << 18,
                     -(1 << 18), 512, -512]),
    st.integers(-64, 64),
    st.integers(-1024, 1023).map(lambda k: k * 512),
)
scales = st.one_of(words, st.integers(1, 4096), st.sampled_from([512, 1024, 1 << 15]))


@st.composite
def _input(draw, p_connected=0.7):
    if not draw(st.booleans()) and draw(st.floats(0, 1)) > p_connected:
        return None
    return draw(st.integers(0, INC_ADDRS - 1)), draw(st.booleans())


@st.composite
def programs(draw, max_units: int = UNITS) -> DDAProgram:
    """A random valid program: ``max_units`` caps how many units are wired (the others are
    left unconnected, as a patch that uses few units leaves them)."""
    p = DDAProgram()
    used = draw(st.sets(st.integers(0, UNITS - 1), max_size=max_units))
    for u in sorted(used):
        n_dy = 3 if is_servo(u) else 2
        dx = draw(_input())
        dy = [draw(_input()) for _ in range(n_dy)]
        trap = (not is_servo(u)) and draw(st.booleans())
        # a check-point source (D18) on some units: any address, itself and dt included
        check = draw(st.one_of(st.none(), st.integers(0, INC_ADDRS - 1)))
        p.program[u] = encode_program_word(dx, dy, trap, check)
        p.scale[u] = draw(scales)
        p.y0[u] = draw(words)
        p.r0[u] = 0 if is_servo(u) else draw(words)
    p.w0 = [draw(words) for _ in range(CHANNELS)]
    p.da_map = [draw(st.one_of(st.just(DA_NONE), st.integers(0, UNITS - 1)))
                for _ in range(DA_CHANNELS)]
    return p


@st.composite
def ad_schedules(draw, cycles: int, at_cycle_boundaries: bool = False):
    """A/D events ``(clock, channel, value)`` within ``cycles`` computing cycles after the
    power-up cycle: ramps, steps and random values. With ``at_cycle_boundaries`` every event
    falls on a cycle's first clock (what the vectorised model supports)."""
    events = []
    for ch in draw(st.sets(st.integers(0, CHANNELS - 1), max_size=4)):
        kind = draw(st.sampled_from(["step", "ramp", "random"]))
        base = draw(st.integers(-2000, 2000))
        for k in range(1, cycles + 1):
            clock = k * CYCLE_CLOCKS
            if not at_cycle_boundaries:
                clock += draw(st.integers(0, CYCLE_CLOCKS - 1))
            if kind == "step":
                v = base if k < cycles // 2 else base + draw(st.integers(-5, 5))
            elif kind == "ramp":
                v = base + 2 * k
            else:
                v = draw(st.one_of(st.integers(-8, 8), words))
            events.append((clock, ch, v))
    return events
