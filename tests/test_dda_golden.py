"""The DDA's golden model (isa/dda/golden.py) and its vectorised twin (isa/dda/vector.py), against
independent formulas and against each other (report Section V.3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from alpha69.isa.dda.golden import DDA, ADSchedule
from alpha69.isa.dda.tables import (CHANNELS, CYCLE_CLOCKS, DT_ADDR, UNITS, WORD_MAX, WORD_MIN,
                                    DDAProgram, decode_increment, decode_program_word,
                                    encode_increment, encode_program_word, generator_step,
                                    integrator_step, servo_step, wrap)
from alpha69.isa.dda.vector import DDAVector

from dda_strategies import ad_schedules, programs, words

tern = st.sampled_from([-1, 0, 1])
P = 1 << 20


@given(words, words, words, tern, tern, tern, st.booleans())
def test_integrator_step_is_the_exact_remainder_arithmetic(y, r, q, dx, dy1, dy2, trap):
    res = integrator_step(y, r, q, dx, dy1, dy2, trap)
    n = dy1 + dy2
    assert res.y == wrap(y + n * q)
    s = r + dx * y + (dx * n * (q >> 1) if trap else 0)      # the exact sum into R
    overflows = (s + P // 2) // P                              # times R + Y "exceeded p"
    assert res.r == s - overflows * P and WORD_MIN <= res.r <= WORD_MAX
    assert res.dz == max(-1, min(1, overflows))
    assert res.lost == (abs(overflows) == 2)
    stage1 = y + dy1 * q
    assert res.y_overflow == (not WORD_MIN <= stage1 <= WORD_MAX
                              or not WORD_MIN <= wrap(stage1) + dy2 * q <= WORD_MAX)


def test_two_overflows_in_one_direction_cannot_happen():
    """D8: the `lost` flag's path is unreachable; tried at every extreme of Y, R and q (the
    largest sums) with every increment pattern, both integration rules."""
    edges = sorted({WORD_MIN, WORD_MIN + 1, WORD_MIN + 2, -2, -1, 0, 1, 2,
                    WORD_MAX - 2, WORD_MAX - 1, WORD_MAX})
    ternary = (-1, 0, 1)
    tried = 0
    for y in edges:
        for r in edges:
            for q in edges:
                for dx in ternary:
                    for dy1 in ternary:
                        for dy2 in ternary:
                            for trap in (False, True):
                                assert not integrator_step(y, r, q, dx, dy1, dy2, trap).lost, \
                                    (y, r, q, dx, dy1, dy2, trap)
                                tried += 1
    assert tried == len(edges) ** 3 * 27 * 2
    # while single overflows, both ways, do happen at these extremes
    assert integrator_step(WORD_MAX, WORD_MAX, 0, 1, 0, 0, False).dz == 1
    assert integrator_step(WORD_MIN, WORD_MIN, 0, 1, 0, 0, False).dz == -1


@given(words, words, tern, tern, tern)
def test_trapezoidal_is_the_mean_of_old_and_new_y_for_even_q(y, q, dx, dy1, dy2):
    q &= ~1
    new = y + (dy1 + dy2) * q
    if not WORD_MIN <= new <= WORD_MAX:
        return
    r = 0
    res = integrator_step(y, r, q, dx, dy1, dy2, True)
    assert (y + new) % 2 == 0
    assert res.r + res.dz * P == dx * (y + new) // 2


@given(words, words, tern, tern, tern, st.one_of(st.none(), tern))
def test_servo_step_sums_and_signs(y, q, dy1, dy2, dy3, dx):
    res = servo_step(y, 7, q, dx, dy1, dy2, dy3)
    assert res.y == wrap(y + (dy1 + dy2 + dy3) * q) and res.r == 7
    sign = (res.y > 0) - (res.y < 0)
    assert res.dz == (sign if dx is None else sign * dx)
    assert not res.lost


@given(words, tern, words)
def test_generator_step_moves_one_count_toward_the_input(w, pending, a):
    w2, inc = generator_step(w, pending, a)
    assert w2 == wrap(w + pending)
    assert inc == (a > w2) - (a < w2)


def test_increment_and_program_word_encodings_round_trip():
    for v in (-1, 0, 1):
        assert decode_increment(encode_increment(v)) == v
    w = encode_program_word((DT_ADDR, False), [(3, True), None, (50, False)], True)
    d = decode_program_word(w)
    assert d == {"dx": (DT_ADDR, False), "dy1": (3, True), "dy2": None, "dy3": (50, False),
                 "trapezoidal": True, "check": None}
    assert decode_program_word(encode_program_word(None, [], False, check=50))["check"] == 50
    assert decode_program_word(encode_program_word(None, [], False, check=0))["check"] == 0
    assert w < 1 << 33


def test_power_up_cycle_loads_initial_conditions_then_computes():
    p = DDAProgram()
    p.y0[5], p.r0[5], p.w0[2] = 1000, -3, 77
    p.program[5] = encode_program_word((DT_ADDR, False), [], False)
    p.da_map[3] = 5
    d = DDA(p)
    recs = d.run(1)
    assert len(recs) == UNITS and all(r.load and r.cycle == 0 for r in recs)
    assert (d.y[5], d.r[5], d.w[2], d.da[3], d.clock) == (1000, -3, 77, 1000, CYCLE_CLOCKS)
    recs = d.run(2)
    assert [r.cycle for r in recs[::UNITS]] == [1, 2] and not any(r.load for r in recs)
    assert d.r[5] == -3 + 2 * 1000 and d.clock == 3 * CYCLE_CLOCKS


def test_increment_order_within_a_cycle():
    # unit 1 copies unit 0's dz this cycle (0 < 1); unit 0 sees unit 1's only a cycle later
    p = DDAProgram()
    p.program[0] = encode_program_word((DT_ADDR, False), [], False)
    p.y0[0] = WORD_MAX                                   # overflows on the second dt
    p.program[32] = encode_program_word(None, [(0, False)], False)   # a servo summing unit 0
    p.program[2] = encode_program_word(None, [(32, False)], False)   # sees the servo next cycle
    p.scale[32] = p.scale[2] = 1
    d = DDA(p)
    d.run(1)
    recs = d.run(3)
    dz0 = [r.dz for r in recs if r.unit == 0]
    y32 = [r.y for r in recs if r.unit == 32]
    y2 = [r.y for r in recs if r.unit == 2]
    assert dz0 == [0, 1, 0]
    assert y32 == [0, 1, 1]                 # same cycle as unit 0's increment
    assert y2 == [0, 0, 1]                  # one cycle later: the servo comes after unit 2


def test_increment_generator_is_rate_limited_to_one_count_per_cycle():
    p = DDAProgram()
    p.program[32] = encode_program_word(None, [(UNITS + 4, False)], False)   # servo sums ch 4
    p.scale[32] = 1
    d = DDA(p)
    d.run(1)
    d.run(30, ad=ADSchedule([(CYCLE_CLOCKS, 4, 10)]))
    assert d.w[4] + d.inc[UNITS + 4] == 10 and d.y[32] == 10
    d2 = DDA(p)
    d2.run(1)
    recs = d2.run(6, ad=ADSchedule([(CYCLE_CLOCKS, 4, 10)]))
    assert [r.ch_dz for r in recs if r.unit == 4] == [1] * 6
    assert [r.y for r in recs if r.unit == 32] == [1, 2, 3, 4, 5, 6]


def test_a_word_written_mid_cycle_reaches_its_channel_at_the_next_word_boundary():
    p = DDAProgram()
    for when, first_ch_dz in ((CYCLE_CLOCKS + 3 * 20, 1), (CYCLE_CLOCKS + 3 * 20 + 1, 0)):
        d = DDA(p)
        d.run(1)
        recs = d.run(1, ad=ADSchedule([(when, 3, 5)]))
        assert recs[3].ch_dz == first_ch_dz


def test_reload_cycle_restores_initial_conditions():
    p = DDAProgram()
    p.program[0] = encode_program_word(None, [(DT_ADDR, False)], False)
    p.scale[0], p.y0[0] = 10, 5
    d = DDA(p)
    d.run(4, reload={3})
    assert d.y[0] == 5 and d.inc[0] == 0
    d.run(1)
    assert d.y[0] == 15


@settings(max_examples=60, deadline=None)
@given(programs(), st.data())
def test_vectorised_model_equals_the_scalar_one(prog, data):
    cycles = 12
    progs = [prog, data.draw(programs())]
    events = [data.draw(ad_schedules(cycles, at_cycle_boundaries=True)) for _ in progs]
    reload = data.draw(st.sets(st.integers(2, cycles), max_size=1))
    ad = np.zeros((cycles + 1, len(progs), CHANNELS), np.int64)
    for i, ev in enumerate(events):
        for clock, ch, v in sorted(ev, key=lambda e: e[0]):
            ad[clock // CYCLE_CLOCKS:, i, ch] = v
    vec = DDAVector(progs)
    scalars = [DDA(p) for p in progs]
    seen = []
    vec.run(cycles + 1, ad=ad, reload=reload, on_cycle=lambda v: seen.append(
        (v.y.copy(), v.r.copy(), v.w.copy(), v.inc.copy(), v.da.copy(), v.alarm.copy(),
         v.cp.copy())))
    for i, (d, ev) in enumerate(zip(scalars, events)):
        states = []
        d.run(cycles + 1, ad=ADSchedule(ev), reload=reload, records=False,
              on_cycle=lambda m: states.append(m.state()))
        for k, s in enumerate(states):
            y, r, w, inc, da, alarm, cp = (a[i] for a in seen[k])
            assert s["y"] == y.tolist() and s["r"] == r.tolist(), f"machine {i}, cycle {k}"
            assert s["cp"] == cp.tolist(), f"machine {i}, cycle {k}"
            assert s["w"] == w.tolist() and s["inc"] == inc.tolist(), f"machine {i}, cycle {k}"
            assert s["da"] == da.tolist() and s["alarm"] == bool(alarm)


def test_cycle_is_960_clocks_of_20_unit_times():
    assert CYCLE_CLOCKS == 960 == UNITS * 20
    d = DDA(DDAProgram())
    d.run(5, records=False)
    assert d.clock == 5 * 960


@pytest.mark.parametrize("trap", [False, True])
def test_vector_and_scalar_agree_on_the_circle(trap):
    p = DDAProgram()
    p.program[0] = encode_program_word((DT_ADDR, False), [(1, False)], trap)
    p.program[1] = encode_program_word((DT_ADDR, False), [(0, True)], trap)
    p.scale[0] = p.scale[1] = 512
    p.y0[1] = 1 << 18
    d, v = DDA(p), DDAVector([p, p])
    d.run(400, records=False)
    v.run(400)
    assert v.y[0, :2].tolist() == d.y[:2] == v.y[1, :2].tolist()


# --- the check-point correction (3.3, first method; D18) -------------------------------------

def _check_point_program(check: bool) -> DDAProgram:
    """Channel 0 (an angle, say) drives integrator 0 (Y = its "sine": dx = the channel, a
    constant Y, so it sends Y/2^20 increments per count) and integrator 1 sums the channel
    (Y = the angle's count times q): both exact functions of the channel, so both may take the
    channel's return to its initial word as their check point."""
    from alpha69.isa.dda.tables import CHANNEL_BASE
    p = DDAProgram()
    ch = CHANNEL_BASE
    p.program[0] = encode_program_word((ch, False), [], True, ch if check else None)
    p.program[1] = encode_program_word(None, [(ch, False)], True, ch if check else None)
    p.scale[1] = 1000
    p.y0[0], p.r0[0] = 300_000, 12_345
    p.y0[1], p.r0[1] = -7, 3
    p.w0[0] = 40
    return p


def _excursion(top=60, back=40, hold=20):
    """The channel's A/D word: up from 40 to ``top``, back to ``back``, held."""
    out = [(0, 0, 40)]
    clock = 2 * CYCLE_CLOCKS
    out.append((clock, 0, top))
    clock += (top - 40 + 5) * CYCLE_CLOCKS
    out.append((clock, 0, back))
    return out, (top - 40) * 2 + 5 + hold + 4


def test_channel_check_flag_rises_when_its_increments_return_to_w0():
    p = _check_point_program(False)
    ad, n = _excursion()
    recs = [r for r in DDA(p).run(n, ad=ADSchedule(ad)) if r.unit == 0 and not r.load]
    for r in recs:      # the flag is W' + the increment just sent == w0, checked independently
        assert r.ch_cp == (r.w + r.ch_dz == 40)
    assert [r.ch_cp for r in recs].count(True) >= 2        # at the start and on the way back


def test_check_points_change_nothing_when_there_is_no_error():
    """3.3: "If any errors have been made, they are corrected; if not, no change is made"."""
    ad, n = _excursion()
    plain, checked = DDA(_check_point_program(False)), DDA(_check_point_program(True))
    a = plain.run(n, ad=ADSchedule(ad))
    b = checked.run(n, ad=ADSchedule(ad))
    assert any(r.checked for r in b)
    assert [(r.y, r.r, r.dz) for r in a] == [(r.y, r.r, r.dz) for r in b]


@pytest.mark.parametrize("check", [False, True])
def test_check_point_removes_an_upset_when_the_input_returns(check):
    ad, n = _excursion()
    sched = ADSchedule(ad)
    d = DDA(_check_point_program(check))
    d.run(10, ad=sched, records=False)             # on the way up
    d.y[0] ^= 1 << 12                              # an upset in the Y register of both units
    d.y[1] ^= 1 << 9
    d.run(n - 10, ad=sched, records=False)
    ref = DDA(_check_point_program(False))
    ref.run(n, ad=ADSchedule(ad), records=False)
    assert (d.y[:2] == ref.y[:2]) == check         # it remains in (3.3) unless corrected
