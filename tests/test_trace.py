"""Sensor-trace CSV (sim/world/trace.py, docs/trace-format.md): round trip and every bad-file error."""

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.sim.world import sensors, trace
from alpha69.sim.world.channels import CHANNELS, G, FlightRecord


def _record(n=50):
    t = np.arange(n) * 0.02
    d = {k: np.zeros(n) for k in trace.REQUIRED}
    d.update(t=t, az=-G + 0.1 * np.sin(t), ax=0.05 * G + 0 * t, theta=0.04 + 0.01 * t,
             phi=0.1 * np.sin(t), vt=np.full(n, 279.3), hdot=np.cos(t), mach=np.full(n, 0.25),
             rho=np.full(n, 0.002378), qbar=np.full(n, 92.7), de=np.full(n, -0.13),
             throttle=np.full(n, 0.4), alpha=np.full(n, 0.195), mass=np.full(n, 680.0))
    return FlightRecord(d, {"fc": 1, "maneuver": "steady", "seed": 7})


def test_round_trip(tmp_path):
    rec = _record()
    p = trace.write_trace(rec, tmp_path / "t.csv")
    text = p.read_text().splitlines()
    assert text[0] == "# format: alpha69 sensor trace v1"
    header = next(line for line in text if not line.startswith("#"))
    assert header.split(",")[:5] == ["t_s", "ax_g", "ay_g", "az_g", "theta_deg"]
    assert "alpha_deg" in header and "mass_slug" in header
    back = trace.read_trace(p)
    assert back.meta["fc"] == 1 and back.meta["maneuver"] == "steady" and back.meta["seed"] == 7
    for k in rec.data:
        np.testing.assert_allclose(back[k], rec[k], rtol=1e-15, atol=1e-15)


def test_round_trip_of_measured_record_keeps_lsb(tmp_path):
    rec = _record(400)
    m = sensors.measure(FlightRecord({**rec.data, "t": np.arange(400) / 400}, rec.meta))
    back = trace.read_trace(trace.write_trace(m, tmp_path / "m.csv"))
    assert back.meta["lsb"]["az"] == pytest.approx(m.meta["sensors"]["lsb"]["az"])
    np.testing.assert_array_equal(back["az"], m["az"])


def test_no_partial_file_on_failure(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("old contents\n")
    bad = _record()
    del bad.data["az"]
    with pytest.raises(UserError, match="az"):
        trace.write_trace(bad, p)
    assert p.read_text() == "old contents\n"
    assert [f.name for f in tmp_path.iterdir()] == ["t.csv"]


def _write(tmp_path, rec=None, edit=None):
    p = trace.write_trace(rec or _record(), tmp_path / "t.csv")
    if edit:
        lines = p.read_text().splitlines()
        edit(lines)
        p.write_text("\n".join(lines) + "\n")
    return p


def _hdr(lines):
    return next(i for i, line in enumerate(lines) if not line.startswith("#"))


def _set(lines, row, col, value):
    """Replace data row ``row`` (0-based), column ``col`` (name)."""
    h = _hdr(lines)
    j = lines[h].split(",").index(col)
    f = lines[h + 1 + row].split(",")
    f[j] = value
    lines[h + 1 + row] = ",".join(f)
    return h + 2 + row            # 1-based line number of that row


@pytest.mark.parametrize("col, value", [
    ("az_g", "-15.5"), ("az_g", "16"), ("mach_1", "-0.1"), ("vt_fps", "0"), ("vt_fps", "-3"),
    ("rho_slugft3", "0"), ("theta_deg", "95"), ("throttle_1", "1.5"), ("mass_slug", "0"),
])
def test_out_of_range(tmp_path, col, value):
    line = {}
    p = _write(tmp_path, edit=lambda ls: line.setdefault("n", _set(ls, 7, col, value)))
    with pytest.raises(UserError) as exc:
        trace.read_trace(p)
    msg = str(exc.value)
    assert f"{p}:{line['n']}:" in msg and f"'{col}'" in msg and "out of range" in msg


@pytest.mark.parametrize("value", ["abc", "", "nan", "inf", "1e400"])
def test_not_a_number(tmp_path, value):
    line = {}
    p = _write(tmp_path, edit=lambda ls: line.setdefault("n", _set(ls, 3, "qbar_psf", value)))
    with pytest.raises(UserError) as exc:
        trace.read_trace(p)
    assert f"{p}:{line['n']}:" in str(exc.value) and "'qbar_psf'" in str(exc.value)
    assert "not a number" in str(exc.value)


def test_time_not_increasing(tmp_path):
    line = {}
    p = _write(tmp_path, edit=lambda ls: line.setdefault("n", _set(ls, 10, "t_s", "0.1")))
    with pytest.raises(UserError) as exc:
        trace.read_trace(p)
    assert f"{p}:{line['n']}:" in str(exc.value) and "'t_s'" in str(exc.value)


def test_missing_required_column(tmp_path):
    def drop(lines):
        h = _hdr(lines)
        j = lines[h].split(",").index("hdot_fps")
        for i in range(h, len(lines)):
            f = lines[i].split(",")
            del f[j]
            lines[i] = ",".join(f)
    p = _write(tmp_path, edit=drop)
    with pytest.raises(UserError, match="missing required column.*hdot_fps"):
        trace.read_trace(p)


def test_unknown_unit_and_unknown_column(tmp_path):
    def unit(lines):
        h = _hdr(lines)
        lines[h] = lines[h].replace("az_g", "az_mps2")
    p = _write(tmp_path, edit=unit)
    with pytest.raises(UserError) as exc:
        trace.read_trace(p)
    assert "unknown unit 'mps2'" in str(exc.value) and "'az_mps2'" in str(exc.value)
    assert f"{p}:" in str(exc.value)

    def other(lines):
        h = _hdr(lines)
        lines[h] = lines[h].replace("mass_slug", "weight_lb")
    p = _write(tmp_path, edit=other)
    with pytest.raises(UserError, match="unknown column 'weight_lb'"):
        trace.read_trace(p)


def test_wrong_field_count_and_duplicate(tmp_path):
    line = {}

    def short(lines):
        h = _hdr(lines)
        lines[h + 5] = lines[h + 5].rsplit(",", 1)[0]
        line["n"] = h + 6
    p = _write(tmp_path, edit=short)
    with pytest.raises(UserError) as exc:
        trace.read_trace(p)
    assert f"{p}:{line['n']}:" in str(exc.value)

    def dup(lines):
        h = _hdr(lines)
        lines[h] = lines[h].replace("mass_slug", "az_g")
    p = _write(tmp_path, edit=dup)
    with pytest.raises(UserError, match="twice"):
        trace.read_trace(p)


def test_empty_files(tmp_path):
    p = tmp_path / "e.csv"
    p.write_text("")
    with pytest.raises(UserError, match="empty"):
        trace.read_trace(p)
    p.write_text("# format: alpha69 sensor trace v1\n")
    with pytest.raises(UserError, match="empty"):
        trace.read_trace(p)
    p.write_text(",".join(CHANNELS[n].column for n in trace.REQUIRED) + "\n")
    with pytest.raises(UserError, match="no data rows"):
        trace.read_trace(p)
    with pytest.raises(UserError, match="cannot read"):
        trace.read_trace(tmp_path / "missing.csv")
