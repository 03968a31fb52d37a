"""Fuzzing the numbers of the two files whose numbers feed arithmetic, at the extremes (0,
negative, the largest and smallest doubles, NaN, infinity, a 23-digit integer): the aircraft
file through its reader, every flight condition's trim, the fit and the WNC program built from
it; the DDA patch through its compiler. Whatever the value: a good result, or one short line of
UserError naming the file (sim/world/aircraft_limits.py says which numbers an aircraft may
have, and why).

Examples per target: a few dozen to a few hundred in the default ``ci`` profile; 10,000 per
reader (1,000 for the fit, about 0.6 s each) with HYPOTHESIS_PROFILE=long (``make check-long``).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from hypothesis import example, given, settings, strategies as st

from alpha69.asm.dda.patch import assemble_patch
from alpha69.errors import UserError
from alpha69.firmware.wnc.include import include_text
from alpha69.sim.loop.fits import fit_aircraft
from alpha69.sim.world.aircraft import DEFAULT_PATH, load_aircraft
from alpha69.sim.world.trim import trim

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
READER = settings(max_examples=10_000 if LONG else 300)
FIT = settings(max_examples=1_000 if LONG else 15)

FIRMWARE = Path(__file__).parents[1] / "firmware" / "dda"
PATCHES = {p.name: p.read_text() for p in sorted(FIRMWARE.glob("*.dda"))}
AIRCRAFT = DEFAULT_PATH.read_text()

NUMBER = re.compile(r"(?<![\w.#])[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?(?![\w.])")
EXTREMES = ["0", "0.0", "-0.0", "-1", "-3.5", "1e308", "-1e308", "1e-308", "-1e-308", "1e300",
            "1e20", "nan", "-nan", "inf", "-inf", "99999999999999999999999", "1e400"]


@st.composite
def numbers_replaced(draw, text: str, comment: str) -> str:
    """``text`` with one to three of its numbers (outside comments) replaced by an extreme."""
    lines = text.split("\n")
    has = [i for i, line in enumerate(lines) if NUMBER.search(line.split(comment)[0])]
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.sampled_from(has))
        code, sep, note = lines[i].partition(comment)
        spots = list(NUMBER.finditer(code))
        if not spots:                       # its only number was replaced by a word (nan)
            continue
        m = draw(st.sampled_from(spots))
        code = code[:m.start()] + draw(st.sampled_from(EXTREMES)) + code[m.end():]
        lines[i] = code + sep + note
    return "\n".join(lines)


def _one_line(exc: UserError, name: str) -> None:
    text = str(exc)
    assert "\n" not in text and "np.float64" not in text and len(text) < 300, text
    assert name in text, text


def _aircraft(tmp_path_factory, text: str):
    path = tmp_path_factory.mktemp("a") / "a.toml"
    path.write_text(text)
    try:
        return load_aircraft(path)
    except UserError as exc:
        _one_line(exc, "a.toml")
    return None


@READER
@given(numbers_replaced(AIRCRAFT, "#"))
@example(AIRCRAFT.replace("q_psf = 92.70", "q_psf = 0"))
@example(AIRCRAFT.replace("density_exponent = 0.8", "density_exponent = -1e12"))
@example(AIRCRAFT.replace("va_fps = 279.3", "va_fps = 1e308"))
def test_aircraft_numbers_read_and_trim(tmp_path_factory, text):
    ac = _aircraft(tmp_path_factory, text)
    if ac is None:
        return
    for n in ac.flight_conditions:          # what run does first with an aircraft
        try:
            tp = trim(n, ac)
        except UserError as exc:
            _one_line(exc, "a.toml")
        else:
            assert all(map(_finite, (tp.alpha, tp.de, tp.throttle)))


@FIT
@given(numbers_replaced(AIRCRAFT, "#"))
@example(AIRCRAFT.replace("mach = 0.9\n", "mach = 1e308\n"))
@example(AIRCRAFT.replace("C_z_de = -0.568179", "C_z_de = -1e308"))
@example(AIRCRAFT.replace("tmax_sl_lb = 30000.0", "tmax_sl_lb = 1e308"))
def test_aircraft_numbers_fit_and_build_the_program(tmp_path_factory, text):
    ac = _aircraft(tmp_path_factory, text)
    if ac is None:
        return
    try:
        f = fit_aircraft(ac.path, ac)
        include_text(f, "a.toml")
    except UserError as exc:
        _one_line(exc, "a.toml")


@READER
@given(st.sampled_from(sorted(PATCHES)).flatmap(
    lambda name: st.tuples(st.just(name), numbers_replaced(PATCHES[name], ";"))))
@example(("ramp.dda", PATCHES["ramp.dda"].replace("q=#512", "q=1e400", 1)))
@example(("ramp.dda", PATCHES["ramp.dda"].replace("q=#512", "q=#512 y=1e308", 1)))
@example(("ramp.dda", PATCHES["ramp.dda"].replace("q=#512", "q=1e300", 1)))
def test_patch_numbers_compile(case):
    name, text = case
    try:
        assemble_patch(text, name)
    except UserError as exc:
        _one_line(exc, name)


def _finite(v: float) -> bool:
    return v == v and abs(v) != float("inf")
