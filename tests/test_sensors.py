"""Sensor models (sim/world/sensors.py): each error term does what docs/sensors.md says."""

from pathlib import Path

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.sim.world import sensors as S
from alpha69.sim.world.channels import CHANNELS, G, FlightRecord


def _record(seconds=2.0, dt=1 / 400, **over):
    t = np.arange(0.0, seconds, dt)
    n = len(t)
    d = {k: np.zeros(n) for k in CHANNELS}
    d.update(t=t, az=np.full(n, -G), ax=np.full(n, 0.2 * G), vt=np.full(n, 1004.6),
             rho=np.full(n, 0.002378), mach=np.full(n, 0.9), qbar=np.full(n, 1200.0),
             mass=np.full(n, 680.0), throttle=np.full(n, 0.5), theta=np.full(n, 0.03))
    for k, v in over.items():
        d[k] = np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
    return FlightRecord(d, {"fc": 3})


def _cfg(tmp_path: Path, text: str) -> S.SensorConfig:
    p = tmp_path / "s.toml"
    p.write_text(text)
    return S.load_sensor_config(p)


def test_default_is_perfect_but_quantized():
    cfg = S.load_sensor_config()
    rec = _record()
    m = S.measure(rec, cfg)
    assert len(m) == 100                       # 50 Hz A/D samples of 2 s
    lsb = S.quantization_scale(cfg, "az")
    assert lsb == pytest.approx(16.0 / 32768 * G)
    assert np.all(np.abs(m["az"] + G) <= lsb / 2 + 1e-12)
    assert np.all(np.abs(m["az"] / lsb - np.rint(m["az"] / lsb)) < 1e-9)   # on the A/D grid
    assert m.meta["sensors"]["lsb"]["az"] == pytest.approx(lsb)
    np.testing.assert_array_equal(m["mass"], 680.0)                       # truth passes through


def test_scale_and_bias(tmp_path):
    cfg = _cfg(tmp_path, "[defaults]\nquantize = false\n[channels.az]\nscale_error = 0.05\n"
                         "bias = 0.01\n")
    m = S.measure(_record(), cfg)
    np.testing.assert_allclose(m["az"], (-1.0 * 1.05 + 0.01) * G)
    np.testing.assert_allclose(m["ax"], 0.2 * G)                  # others untouched


def test_noise_is_seeded(tmp_path):
    cfg = _cfg(tmp_path, "[defaults]\nquantize = false\n[channels.theta]\nnoise = 0.1\n")
    a, b, c = (S.measure(_record(seconds=20), cfg, seed=s) for s in (1, 1, 2))
    np.testing.assert_array_equal(a["theta"], b["theta"])
    assert not np.array_equal(a["theta"], c["theta"])
    assert np.std(np.degrees(a["theta"])) == pytest.approx(0.1, rel=0.1)


def test_quantization_step_and_saturation(tmp_path):
    cfg = _cfg(tmp_path, "[adc]\nsample_rate_hz = 0\n[channels.az]\nbits = 8\nfull_scale = 2.0\n")
    n = len(_record())
    m = S.measure(_record(az=np.linspace(-3, 3, n) * G), cfg)
    steps = np.unique(np.round(np.diff(np.unique(m["az"] / G)), 9))
    assert steps.tolist() == [round(2.0 / 128, 9)]
    assert m["az"].min() / G == pytest.approx(-2.0)
    assert m["az"].max() / G == pytest.approx(2.0 - 2.0 / 128)
    words = S.to_words(m, cfg)["az"]
    assert words.min() == -128 and words.max() == 127


def test_lag_time_constant(tmp_path):
    cfg = _cfg(tmp_path, "[adc]\nsample_rate_hz = 0\n[defaults]\nquantize = false\n"
                         "[channels.theta]\nlag_s = 0.25\n")
    t = np.arange(0, 3, 1 / 400)
    step = np.where(t >= 1.0, 0.1, 0.0)
    m = S.measure(_record(seconds=3, theta=step), cfg)
    k = np.searchsorted(m["t"], 1.25 - 1e-9)
    assert m["theta"][k] / 0.1 == pytest.approx(1 - np.exp(-1), abs=0.01)


def test_air_data_lag_depends_on_density(tmp_path):
    cfg = _cfg(tmp_path, "[adc]\nsample_rate_hz = 0\n[defaults]\nquantize = false\n"
                         "[air_data]\nlag_sea_level_s = 0.1\nlag_density_exponent = 1.0\n")
    assert S.air_data_time_constant(0.002378, cfg) == pytest.approx(0.1)
    assert S.air_data_time_constant(0.000736, cfg) == pytest.approx(0.1 * 0.002378 / 0.000736)
    t = np.arange(0, 3, 1 / 400)
    ramp = 1000 + np.where(t >= 1, 10.0, 0.0)
    for rho, tau in ((0.002378, 0.1), (0.000736, 0.1 * 0.002378 / 0.000736)):
        m = S.measure(_record(seconds=3, vt=ramp, rho=rho), cfg)
        k = np.searchsorted(m["t"], 1.0 + tau - 1e-9)
        assert (m["vt"][k] - 1000) / 10 == pytest.approx(1 - np.exp(-1), abs=0.02)


def test_lever_arm_and_misalignment(tmp_path):
    cfg = _cfg(tmp_path, "[adc]\nsample_rate_hz = 0\n[defaults]\nquantize = false\n"
                         "[channels.az]\nposition_ft = [10.0, 0.0, 0.0]\n"
                         "[channels.ax]\nmisalignment_deg = [0.0, 1.0]\n")
    t = np.arange(0, 2, 1 / 400)
    q = 0.5 * t                                  # q_dot = 0.5 rad/s^2, q up to 1 rad/s
    m = S.measure(_record(q=q), cfg)
    # a_z at x = 10 ft: - q_dot x (w_dot x r, z component) ; w x (w x r) has no z part
    np.testing.assert_allclose(m["az"][10:-10], -G - 0.5 * 10.0, rtol=1e-9)
    expect_ax = (0.2 * G + np.tan(np.radians(1.0)) * -G) / np.hypot(1, np.tan(np.radians(1.0)))
    np.testing.assert_allclose(m["ax"], expect_ax)


@pytest.mark.parametrize("text, key", [
    ("[channels.az]\nscale_eror = 0.01\n", "channels.az.scale_eror"),
    ("[channels.azz]\nbias = 0.01\n", "channels.azz"),
    ("[channels.az]\nbias = 'x'\n", "channels.az.bias"),
    ("[channels.az]\nbits = 40\n", "channels.az.bits"),
    ("[channels.theta]\nposition_ft = [1, 0, 0]\n", "channels.theta.position_ft"),
    ("[air_data]\nlag_sea_level_s = -1\n", "air_data.lag_sea_level_s"),
    ("[adc]\nrate = 3\n", "adc.rate"),
    ("[channels.az\n", "TOML"),
])
def test_bad_file_names_file_and_key(tmp_path, text, key):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(UserError) as exc:
        S.load_sensor_config(p)
    assert str(p) in str(exc.value) and key in str(exc.value)


def test_shipped_files_load():
    one = S.load_sensor_config(S.ONE_PERCENT_CONFIG)
    assert one.spec("az").scale_error == 0.01 and one.spec("vt").scale_error == 0.01
    with pytest.raises(UserError):
        S.load_sensor_config(S.DATA_DIR / "sensors_example_bad.toml")
    with pytest.raises(UserError, match="cannot read"):
        S.load_sensor_config("/nonexistent/x.toml")
