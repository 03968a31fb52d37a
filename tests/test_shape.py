"""The C_z model's alpha shape (firmware/shape.py, interpretations F5 and J-13): the peak norm
lowers the largest alpha error on a lift table with a corner, a shape that steepens toward the
alpha word's ends is held (not flattened to a straight line), and the program built with such a
shape forms no sum that could wrap, for every alpha word, checked in the machine's own integer
arithmetic."""

import math
import re

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.firmware.fit import fit
from alpha69.firmware.shape import _flatten
from alpha69.firmware.wnc.include import constants
from alpha69.firmware.wnc.interface import build
from alpha69.firmware.wnc.words import s_fits
from alpha69.sim.loop.fits import fit_aircraft
from alpha69.sim.loop.flights import FlightSpec, fly
from alpha69.sim.loop.metrics import errors
from alpha69.sim.machines import machine
from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import DEFAULT_PATH, load_aircraft

BAND = (math.radians(-4.0), math.radians(10.0))


def aircraft_with(tmp_path, name, cz_of_alpha_deg) -> str:
    """The Appendix aircraft with its C_z replaced by a table of ``cz_of_alpha_deg`` (the same
    at every Mach)."""
    mach = [0.15, 0.4, 0.6, 0.9, 1.1, 1.6, 2.5, 2.8]
    alpha = list(range(-10, 31, 1))
    row = [round(float(cz_of_alpha_deg(a)), 6) for a in alpha]
    body = ",\n".join(f"  {row}" for _ in mach)
    table = f'[cz]\nmodel = "table"\nmach = {mach}\nalpha_deg = {alpha}\ncz = [\n{body}\n]\n'
    text = re.sub(r"^\[cz\]\n(.*\n)*?\n", table + "\n", DEFAULT_PATH.read_text(), count=1,
                  flags=re.M)
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    return str(p)


def corner(a):            # a lift slope that falls by a third at 2 deg (the 787-8's table)
    return -0.08 * a if a < 2 else -0.16 - 0.053 * (a - 2)


def steepening(a):        # a lift slope that grows toward both ends of the band
    r = math.radians(a)
    return -0.1 - 4.0 * r - 12.0 * r ** 3


def test_the_peak_norm_lowers_the_largest_error_on_a_corner(tmp_path):
    aero = AeroModel(load_aircraft(aircraft_with(tmp_path, "corner", corner)))
    l2 = fit(aero, alpha_range=BAND, weighting="uniform")
    peak = fit(aero, alpha_range=BAND, weighting="uniform", norm="peak")
    e_l2, e_pk = l2.report["alpha_error_deg_max"], peak.report["alpha_error_deg_max"]
    assert e_pk < 0.8 * e_l2                      # measured: 0.13 against 0.22 deg
    assert peak.report["norm"] == "peak" and l2.report["norm"] == "l2"
    with pytest.raises(UserError, match="fit norm 'linf'"):
        fit(aero, alpha_range=BAND, norm="linf")


def test_a_shape_that_steepens_at_the_ends_is_held(tmp_path):
    # s3 > 0: s(a) passes 1 before the alpha word's end (0.5 rad), which the weight path once
    # formed whole; the fit then flattened such a shape to a straight line
    f = fit(AeroModel(load_aircraft(aircraft_with(tmp_path, "steep", steepening))),
            alpha_range=BAND, weighting="uniform")
    assert f.s3 > 0 and f.report["alpha_shape_scale"] == 1.0
    a = 0.5                                                 # rad: the alpha word's end
    assert a + f.s2 * a ** 2 + f.s3 * a ** 3 > 0.5          # s beyond the word there
    assert f.report["alpha_error_deg_max"] < 0.05


def test_the_shape_is_flattened_only_as_far_as_the_words_need():
    s2, s3 = 0.2, 72.0                           # the DHC-6's corner asks for this
    k = _flatten(s2, s3)
    assert 0 < k < 0.1 and s_fits(s2 * k, s3 * k)
    assert not s_fits(s2 * (k + 2 / 1024), s3 * (k + 2 / 1024))
    assert _flatten(0.1, -1.0) == 1.0


def _mul(x: int, y: int) -> int:
    """The machine's Multiply of two 16-bit fractions: the product's high word (W7)."""
    return (x * y) >> 15


@pytest.mark.parametrize("shape", [steepening, corner])
def test_no_sum_of_the_shape_can_wrap_for_any_alpha_word(tmp_path, shape):
    f = fit_aircraft(aircraft_with(tmp_path, shape.__name__, shape), alpha_range=BAND,
                     norm="peak")
    c = constants(f)
    s3, s2 = (round(c[k] * 32768) for k in ("CZ_S3", "CZ_S2"))
    a = np.arange(-32768, 32768, dtype=np.int64)            # every alpha word
    inner = _mul(s3, a) + s2                                # ADD CZ_S2
    assert np.abs(inner).max() < 32768
    mid = _mul(inner, a) + 0x4000                           # weight path: ADD HALF
    assert np.abs(mid).max() < 32768
    s_half = _mul(mid, a)                                   # s/2
    t_half = _mul(_mul(inner, a), a)                        # Method III: a^2 (S2 + S3 a)/2
    assert np.abs(t_half).max() < 16384                     # subtracted from s/2 (<= 1/2)
    # and s/2 is s(alpha)/2: the real shape within two LSB of the words' rounding
    x = a / 32768.0
    want = (x + f.s2 * 0.5 * x ** 2 + f.s3 * 0.25 * x ** 3) / 2
    assert np.abs(s_half / 32768.0 - want).max() < 4 / 32768 + 1e-4


def test_the_program_with_a_steepening_shape_flies_as_its_twin(tmp_path, verilator_engine):
    path = aircraft_with(tmp_path, "steep", steepening)
    prog = build(fit_aircraft(path, alpha_range=BAND, norm="peak"))
    ac = load_aircraft(path)
    run = machine("wnc").fly(prog, fly(FlightSpec(8, "doublet", 3.0), "moderate", aircraft=ac),
                             verilator_engine)
    e = errors(run)
    assert e["vs_float"][0] < 0.05 and e["vs_true"][1] < 0.2
    assert abs(run.outputs["WT"][-1] / ac.W - 1) < 0.02
