"""Classic DDA programs with known answers (report Section V.3), from the patches in
firmware/dda/, on the golden model: the circle test and the reversibility effect of 3.2,
multiplication by two integrators, an exponential, division by a servo in an implicit loop, and
the increment generator's rate limit (3.4)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from alpha69.asm.patch import assemble_patch
from alpha69.isa.dda.golden import DDA, ADSchedule
from alpha69.isa.dda.tables import CYCLE_CLOCKS

PATCHES = Path(__file__).resolve().parents[1] / "firmware" / "dda"


def compiled(name: str, **replace):
    text = (PATCHES / name).read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return assemble_patch(text, name)


def slots(cp) -> dict[str, int]:
    return {u.name: u.slot for u in cp.units}


def powered(cp) -> DDA:
    d = DDA(cp.program)
    d.run(1, records=False)
    return d


def at_cycles(events):
    """A/D words ``(cycle, channel, value)`` written at the start of that computing cycle."""
    return ADSchedule([(k * CYCLE_CLOCKS, ch, v) for k, ch, v in events])


# --- the circle test -----------------------------------------------------------------------------

def circle_run(rule: str, revolutions: int):
    """Radius (fraction of the initial one) and phase error (degrees) at each revolution's end,
    the phase found from sin's zero crossing."""
    cp = compiled("circle.dda", **{".rule trapezoidal": f".rule {rule}"})
    s = slots(cp)
    d = powered(cp)
    a0, q = cp.program.y0[s["cos"]], cp.program.scale[s["cos"]]
    period = 2 * math.pi * (1 << 20) / q
    out = []
    for rev in range(1, revolutions + 1):
        target = rev * period
        d.run(int(target) - 3 - (d.cycle - 1), records=False)
        prev = d.y[s["sin"]]
        while True:                                      # sin crossing upward through zero
            n = d.cycle
            d.run(1, records=False)
            cur = d.y[s["sin"]]
            if prev < 0 <= cur or (prev == 0 < cur and n > target - 3):
                break
            prev = cur
            assert d.cycle < target + 50, "no zero crossing near the expected period"
        crossing = n - 1 + (0 - prev) / (cur - prev) if cur != prev else n - 1
        radius = math.hypot(d.y[s["sin"]], d.y[s["cos"]]) / a0
        out.append((radius, 360.0 * (crossing - target) / period))
    return out


@pytest.fixture(scope="module")
def circles():
    return {rule: circle_run(rule, 3) for rule in ("rectangular", "trapezoidal")}


def test_circle_keeps_amplitude_and_phase(circles):
    for rule, revs in circles.items():
        for radius, phase in revs:
            assert abs(radius - 1) < 0.03, rule
            assert abs(phase) < 1.0, rule                # degrees after up to three turns


def test_circle_trapezoidal_drifts_less_than_rectangular(circles):
    """Section 3.2: trapezoidal integration reduces the irreversibility error; with a loop (one
    delayed connection) it cannot remove it."""
    drift = {rule: (revs[-1][0] - 1) / len(revs) for rule, revs in circles.items()}
    assert drift["rectangular"] > 0 and drift["trapezoidal"] >= 0
    assert drift["trapezoidal"] < 0.7 * drift["rectangular"]


@pytest.mark.parametrize("rule", ["rectangular", "trapezoidal"])
def test_reversing_the_independent_variable(rule):
    """Section 3.2: 'a DDA computing system will exhibit systematic error when the polarity of
    the independent variable is reversed'. Drive the circle by an A/D channel ramping up 1500
    counts and back down: the trapezoidal rule comes back exactly to the start (measured: with
    the loop's one delayed connection too), the rectangular one does not."""
    text = (PATCHES / "circle.dda").read_text().replace(".rule trapezoidal", f".rule {rule}")
    text = text.replace("dx=dt", "dx=x!") + "\ninput x ad=0 w=0\n"
    cp = assemble_patch(text, "circle-reversed.dda")
    s = slots(cp)
    d = powered(cp)
    up, back = 1500, 1500
    d.run(up + back + 4, ad=at_cycles([(1, 0, up), (up + 2, 0, 0)]), records=False)
    err = math.hypot(d.y[s["sin"]] - cp.program.y0[s["sin"]],
                     d.y[s["cos"]] - cp.program.y0[s["cos"]])
    q = cp.program.scale[s["cos"]]
    assert d.w[0] == 0
    if rule == "trapezoidal":
        assert err == 0
    else:
        assert err >= q


# --- the other classic programs ------------------------------------------------------------------

def test_multiply_by_two_integrators():
    cp = compiled("multiply.dda")
    s = slots(cp)
    d = powered(cp)
    d.run(400, ad=at_cycles([(1, 0, 300), (1, 1, -200)]), records=False)
    assert d.y[s["u_int"]] == 512 * 300 and d.y[s["v_int"]] == -512 * 200
    assert abs(d.y[s["product"]] - 300 * -200 / 4) <= 512


def test_exponential():
    cp = compiled("exp.dda")
    s = slots(cp)
    d = powered(cp)
    y0 = cp.program.y0[s["exp"]]
    tol = 0.005 * (1 << 19) * 0.5
    for n in (256, 1024, 2048, 4096):
        d.run(n - (d.cycle - 1), records=False)
        assert abs(d.y[s["exp"]] - y0 * math.exp(-n / 1024)) < tol, n


def test_division_by_a_servo_in_an_implicit_loop():
    cp = compiled("divide.dda")
    s = slots(cp)
    d = powered(cp)
    ad = at_cycles([(1, 0, 100), (1, 1, 800), (1001, 1, 400)])
    d.run(1000, ad=ad, records=False)
    assert abs(d.y[s["quot"]] - (1 << 20) * 100 / 800) <= 2048
    d.run(1000, ad=ad, records=False)
    assert abs(d.y[s["quot"]] - (1 << 20) * 100 / 400) <= 2048


def test_increment_generator_step_at_its_rate_limit():
    cp = compiled("ramp.dda")
    s = slots(cp)
    d = powered(cp)
    seen = []
    d.run(520, ad=at_cycles([(1, 0, 500)]), records=False,
          on_cycle=lambda m: seen.append((m.y[s["level"]], m.y[s["echo"]])))
    for n, (level, echo) in enumerate(seen, start=1):
        assert level == 512 * min(n, 500)
        assert echo == 512 * max(0, min(n - 1, 500))


@pytest.mark.parametrize("counts_per_cycle", [0.5, 1, 2, 3])
def test_increment_generator_tracks_a_ramp_up_to_one_count_per_cycle(counts_per_cycle):
    cp = compiled("ramp.dda")
    s = slots(cp)
    d = powered(cp)
    n = 200
    events = [(k, 0, int(counts_per_cycle * k)) for k in range(1, n + 1)]
    d.run(n, ad=at_cycles(events), records=False)
    lag = int(counts_per_cycle * n) - d.y[s["level"]] // 512
    if counts_per_cycle <= 1:
        assert lag <= 1                       # tracked
    else:
        assert lag == int(counts_per_cycle * n) - n     # slews at exactly one count per cycle
