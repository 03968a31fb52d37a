"""The simulated aircraft's data (Appendix Table IV), the C_z reconstruction and trim."""

import math

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.sim.world import aero, atmosphere
from alpha69.sim.world.aircraft import DEFAULT_PATH, default_aircraft, load_aircraft
from alpha69.sim.world.trim import reconstruct, table_i_slope, trim

D = 180 / math.pi
FCS = (1, 3, 7, 8, 10, 11)


def test_table_iv_loaded():
    ac = default_aircraft()
    assert sorted(ac.flight_conditions) == list(FCS)
    assert (ac.S, ac.b, ac.c, ac.mass) == (375.0, 38.7, 10.8, 680.0)
    assert (ac.Ix, ac.Iy, ac.Iz, ac.Ixz) == (13635.0, 58966.0, 67560.0, 2933.0)
    f1 = ac.fc(1)
    assert f1.C_z_de == -0.568179 and f1.C_m_q == -3.787501 and f1.C_n_r == -0.304765
    assert math.isclose(f1.alpha0 * D, 11.2) and math.isclose(f1.de0 * D, -7.4)
    assert ac.fc(11).d["C_m_alpha"] == -2.00191      # printed +2.00191, sign read as lost
    for f in ac.flight_conditions.values():          # U0, W0 agree with V_a, alpha0
        assert math.hypot(f.u0, f.w0) == pytest.approx(f.va, rel=2e-3)
        assert math.atan2(f.w0, f.u0) * D == pytest.approx(f.alpha0 * D, abs=0.06)


def test_atmosphere_matches_table_iv_density():
    ac = default_aircraft()
    for f in ac.flight_conditions.values():
        assert atmosphere.density(f.h) == pytest.approx(f.rho, rel=2e-3)
        assert f.va / atmosphere.speed_of_sound(f.h) == pytest.approx(f.mach, abs=5e-3)


@pytest.mark.parametrize("fc", FCS)
def test_trim_reproduces_table_iv(fc):
    f = default_aircraft().fc(fc)
    tp = trim(fc)
    assert abs(tp.alpha - f.alpha0) * D < 0.05          # by construction: about 1e-8 deg
    assert abs(tp.de - f.de0) * D < 0.1
    assert tp.va == f.va and 0.0 < tp.throttle < 1.0
    assert tp.residual < 1e-9


def test_reconstruction_numbers_are_the_packaged_ones():
    ac = default_aircraft()
    r = reconstruct(ac)
    np.testing.assert_allclose(r["mach"], ac.cz.mach, rtol=1e-8)
    np.testing.assert_allclose(r["cz_alpha"], ac.cz.cz_alpha, rtol=1e-8)
    np.testing.assert_allclose(r["cz0"], ac.cz.cz0, rtol=1e-7)
    assert r["flap_dcz0"] == pytest.approx(ac.flap["dcz0"], rel=1e-8)
    assert r["flap_dcz_alpha"] == pytest.approx(ac.flap["dcz_alpha"], rel=1e-8)
    for n, cm0 in r["cm0"].items():
        assert cm0 == pytest.approx(ac.fc(n).cm0, rel=1e-7, abs=1e-12)


@pytest.mark.parametrize("fc", FCS)
def test_model_slope_is_table_i_slope(fc):
    tp = trim(fc)
    slope = aero.dcz_dalpha(tp.alpha, tp.mach, tp.de, tp.df)
    assert slope == pytest.approx(table_i_slope(fc)["de"], rel=1e-6)


def test_cz_shape_and_derivative():
    for mach in (0.2, 0.25, 0.5, 0.9, 1.3, 2.5):
        for df in (0.0, 15 / D, 30 / D):
            for a in np.linspace(-30, 35, 27) / D:
                h = 1e-6
                fd = (aero.cz(a + h, mach, 0.0, df) - aero.cz(a - h, mach, 0.0, df)) / (2 * h)
                assert aero.dcz_dalpha(a, mach, 0.0, df) == pytest.approx(fd, abs=1e-4)
                assert aero.dcz_dalpha(a, mach, 0.0, df) <= 0.0   # monotonic: invertible
    # more alpha -> more lift (negative C_z); trailing-edge-down elevator and flaps add lift
    assert aero.cz(0.1, 0.5, 0.0) < aero.cz(0.0, 0.5, 0.0)
    assert aero.cz(0.1, 0.5, 0.05) < aero.cz(0.1, 0.5, 0.0)
    assert aero.cz(0.1, 0.2, 0.0, 30 / D) < aero.cz(0.1, 0.2, 0.0, 0.0)
    # the stall: slope falls to zero at alpha_stall
    assert aero.dcz_dalpha(28.5 / D, 0.25) == 0.0


def test_z_thrust_small_and_upward():
    t = trim(1)
    zt = aero.z_thrust(t.throttle, t.mach, t.rho)
    assert -0.05 * t.thrust < zt < 0.0


def _write(tmp_path, text):
    p = tmp_path / "ac.toml"
    p.write_text(text)
    return p


def test_bad_files_name_file_and_key(tmp_path):
    base = DEFAULT_PATH.read_text()
    with pytest.raises(UserError, match="not found"):
        load_aircraft(tmp_path / "nope.toml")
    p = _write(tmp_path, base.replace("Iy_slugft2 = 58966.0", "Iy_slugft2 = \"big\""))
    with pytest.raises(UserError) as e:
        load_aircraft(p)
    assert str(p) in str(e.value) and "constants.Iy_slugft2" in str(e.value)
    p = _write(tmp_path, base.replace("C_m_q = -3.787501\n", "", 1))
    with pytest.raises(UserError, match=r"flight_condition\[0\]\.C_m_q.*missing"):
        load_aircraft(p)
    p = _write(tmp_path, base.replace("[cz]", "[cz", 1))
    with pytest.raises(UserError, match="not valid TOML"):
        load_aircraft(p)
    p = _write(tmp_path, base.replace('model = "reconstructed"', 'model = "spline"'))
    with pytest.raises(UserError, match="cz.model"):
        load_aircraft(p)
    with pytest.raises(UserError, match="no flight condition 2"):
        default_aircraft().fc(2)


def test_table_form_of_cz(tmp_path):
    """An aircraft file may give C_z(alpha, Mach) as a table (bilinear, clamped)."""
    ac = default_aircraft()
    alphas = np.arange(-10.0, 12.01, 2.0)
    machs = list(ac.cz.mach)
    rows = [[float(aero.cz(a / D, m, 0.0)) for a in alphas] for m in machs]
    base = DEFAULT_PATH.read_text()
    start = base.index("[cz]")
    end = base.index("[flap]")
    table = ("[cz]\nmodel = \"table\"\nalpha_deg = [" + ", ".join(f"{a:.1f}" for a in alphas)
             + "]\nmach = [" + ", ".join(repr(float(m)) for m in machs) + "]\ncz = [\n"
             + "".join("  [" + ", ".join(repr(v) for v in r) + "],\n" for r in rows) + "]\n\n")
    ac2 = load_aircraft(_write(tmp_path, base[:start] + table + base[end:]))
    assert ac2.cz.model == "table"
    for m in machs:
        for a in alphas:
            # at the table's own points the table is the model
            assert aero.cz(a / D, m, 0.01, 0.0, ac2) == pytest.approx(aero.cz(a / D, m, 0.01),
                                                                      abs=1e-12)
    for m in machs + [0.4, 1.0]:
        for a in (-7.3, 0.0, 3.3, 11.2):
            # between them, bilinear interpolation of a smooth curve: close, not equal
            assert aero.cz(a / D, m, 0.01, 0.0, ac2) == pytest.approx(aero.cz(a / D, m, 0.01),
                                                                      abs=0.03)
    # and it trims near Table IV like the packaged file
    assert abs(trim(1, ac2).alpha - ac.fc(1).alpha0) * D < 0.1


TEXT = DEFAULT_PATH.read_text()


@pytest.mark.parametrize("old, new, key, words", [
    # the numbers that once crashed fit or run (ZeroDivisionError, OverflowError, NaN)
    ("q_psf = 92.70", "q_psf = 0", "flight_condition[0].q_psf", "must be positive"),
    ("density_exponent = 0.8", "density_exponent = -1e12", "thrust.density_exponent",
     "-1e+12 is outside 0 to 2"),
    ("mach = 0.9\n", "mach = 1e308\n", "flight_condition[1].mach",
     "is not va_fps over the speed of sound"),
    ("C_z_de = -0.568179", "C_z_de = -1e308", "flight_condition[0].C_z_de",
     "more than a whole thin wing lifts"),
    ("va_fps = 279.3", "va_fps = 1e308", "flight_condition[0].u0_fps", "not va_fps = 1e+308"),
    ("rho_slugft3 = 0.002378", "rho_slugft3 = 1e308", "flight_condition[0].q_psf",
     "is not rho V^2 / 2 = more than a double holds"),
    ("h_ft = 0.0\nmach = 0.25", "h_ft = 1e308\nmach = 0.25", "flight_condition[0].h_ft",
     "outside the atmosphere"),
    ("alpha0_deg = 11.2", "alpha0_deg = 1e308", "flight_condition[0].alpha0_deg",
     "more than a right angle"),
    ("u0_fps = 274.0", "u0_fps = 0", "flight_condition[0].u0_fps", "give a speed of 54.2 ft/s"),
    ("de_deg = [-25.0, 15.0]", "de_deg = [-100.0, 15.0]", "limits.de_deg", "right angle"),
    ("throttle = [0.0, 1.0]", "throttle = [0.0, 1e308]", "limits.throttle", "within [0, 1]"),
    ("mach_gain = 0.6", "mach_gain = -1e308", "thrust.mach_gain", "makes the thrust negative"),
    ("cz0 = [0.19030731", "cz0 = [1e308", "cz.cz0", "reach a C_z beyond 10"),
    ("alpha_stall_deg = 28.0", "alpha_stall_deg = 1e308", "cz.alpha_stall_deg", "0 and 90"),
    ("df_ref_deg = 30.0", "df_ref_deg = 1e-308", "flap.dcz0", "change C_z or C_D by more"),
    ("dcz0 = -0.713618961", "dcz0 = 1e308", "flap.dcz0", "no flap does"),
    ("cd0 = [0.020", "cd0 = [1e308", "drag.cd0", "outside 0 to 10"),
    ("k = [0.10", "k = [-1", "drag.k", "drag holds the aircraft back"),
    ("W_lb = 21889.0", "W_lb = 0", "constants.W_lb", "must be positive"),
])
def test_numbers_no_aircraft_has_are_refused_naming_the_key(tmp_path, old, new, key, words):
    """sim/world/aircraft_limits.py: each limit is physics (q = rho V^2 / 2, Mach = V / a,
    W = m g), the atmosphere we have, or a coefficient no aircraft reaches."""
    assert old in TEXT
    p = tmp_path / "odd.toml"
    p.write_text(TEXT.replace(old, new, 1))
    with pytest.raises(UserError) as e:
        load_aircraft(p)
    msg = str(e.value)
    assert msg.startswith(f"{p}: error: key '{key}'") and words in msg, msg
    assert len(msg) < 300


def test_a_misspelt_table_is_named(tmp_path):
    """Not "key 'drag': unknown key", which pointed the wrong way."""
    p = tmp_path / "a.toml"
    p.write_text(TEXT.replace("[[flight_condition]]", "[[flight_conditon]]"))
    with pytest.raises(UserError, match="key 'flight_conditon': unknown table "
                                        r"\(did you mean 'flight_condition'\?\)"):
        load_aircraft(p)
