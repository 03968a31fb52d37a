"""Classic DDA programs with known answers (report Section V.3), from the patches in
firmware/dda/, on the golden model: the circle test and the reversibility effect of 3.2,
multiplication by two integrators, an exponential, division by a servo in an implicit loop, and
the increment generator's rate limit (3.4)."""

from __future__ import annotations

import math

import pytest

from alpha69.firmware.dda.classic import at_cycles, circle, compiled, powered, reversal, slots

@pytest.fixture(scope="module")
def circles():
    return {rule: circle(rule, 3) for rule in ("rectangular", "trapezoidal")}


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
    err = reversal(rule)                        # 1500 counts, as docs/dda.md measures it
    assert err == 0 if rule == "trapezoidal" else err >= 1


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


def test_docs_dda_is_current():
    """docs/dda.md's generated tables and measured figures are what the code gives now."""
    from pathlib import Path

    from alpha69.cli.docs import doc_sections
    from alpha69.isa import docgen
    path = Path(__file__).resolve().parents[1] / "docs" / "dda.md"
    text = path.read_text()
    sections = doc_sections()["dda.md"]
    for name in sections:
        assert f"BEGIN GENERATED: {name}" in text
    assert docgen.render(text, sections) == text, "docs/dda.md is stale: run `alpha69 docs`"
