"""Dryden turbulence (Section III.3): statistics, reproducibility, calibration on the report."""

import math

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.sim.world import turbulence as turb
from alpha69.sim.world.channels import G
from alpha69.sim.world.flight import fly


def test_gust_rms_matches_intensity():
    d = turb.Dryden(10.0, seed=3)
    ds = 10.0                                   # ft per step; L = 1750 ft
    g = np.array([d.advance(ds) for _ in range(60000)])   # 600,000 ft: about 340 scale lengths
    rms = np.sqrt(np.mean(g ** 2, axis=0))
    np.testing.assert_allclose(rms, 10.0, rtol=0.15)
    assert abs(np.mean(g[:, 2])) < 2.0


def test_correlation_length_of_u_gust():
    d = turb.Dryden(1.0, seed=5)
    ds = 25.0
    u = np.array([d.advance(ds)[0] for _ in range(40000)])
    lag = int(turb.SCALE_FT / ds)               # exp(-1) at one scale length (first-order filter)
    rho = np.corrcoef(u[:-lag], u[lag:])[0, 1]
    assert rho == pytest.approx(math.exp(-1), abs=0.1)


def test_seeded_and_none():
    a = [turb.make("moderate", seed=7).advance(5.0) for _ in range(3)]
    b = [turb.make("moderate", seed=7).advance(5.0) for _ in range(3)]
    assert a == b
    d1, d2 = turb.make("heavy", seed=1), turb.make("heavy", seed=2)
    assert d1.value() != d2.value()
    n = turb.make("none")
    assert n.value() == (0.0, 0.0, 0.0) and n.advance(100.0) == (0.0, 0.0, 0.0)
    assert turb.intensity(4.5) == 4.5
    with pytest.raises(UserError, match="unknown turbulence"):
        turb.make("severe")


def test_flight_in_turbulence_reproducible_and_alpha_differs_from_inertial():
    a = fly(1, "steady", 3.0, turbulence="moderate", seed=11)
    b = fly(1, "steady", 3.0, turbulence="moderate", seed=11)
    assert np.array_equal(a["az"], b["az"]) and np.array_equal(a["wg"], b["wg"])
    # eq. (10)-(14): true alpha differs from inertial alpha by about w_g / V
    diff = a["alpha"] - a["alpha_i"]
    approx = -a["wg"] * np.cos(a["alpha"]) / a["vt"]
    assert np.max(np.abs(diff - approx)) < 0.2 * np.max(np.abs(diff)) + 1e-4


@pytest.mark.parametrize("fc,category,target", [(1, "slight", 0.10), (3, "very-heavy", 0.35)])
def test_report_section_iii3_normal_acceleration_rms(fc, category, target):
    # report: FC-1 slight 0.1 g RMS, Mach 0.9 sea level very heavy 0.35 g RMS. One 40 s record
    # scatters about +-25 % at FC-1 (the gusts' long wavelengths), hence four seeds, a wide band.
    rms = np.mean([np.std(fly(fc, "steady", 40.0, turbulence=category, seed=s)["az"]) / G
                   for s in (21, 22, 23, 24)])
    assert rms == pytest.approx(target, rel=0.3)
