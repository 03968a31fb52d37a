"""JSBSim as the world (docs/jsbsim.md): trim, signs and units, the Appendix
cross-check of our 6-DOF, extraction, the CLI's one-line failures. Needs the `jsbsim` extra
(`make test` installs it)."""

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")

from alpha69.cli import main  # noqa: E402
from alpha69.errors import UserError  # noqa: E402
from alpha69.sim.world import jsbsim_fly as jf  # noqa: E402
from alpha69.sim.world import jsbsim_model as jm  # noqa: E402
from alpha69.sim.world import jsbsim_trim as jt  # noqa: E402
from alpha69.sim.world.channels import G  # noqa: E402

DEG = math.pi / 180


@pytest.fixture(scope="module")
def f16_level():
    return jf.fly_jsbsim("f16", 20000.0, 0.7, "steady", seconds=2.0)


def test_trimmed_level_signs_and_units(f16_level):
    r = f16_level
    # Az is the body-z specific force: -1 g in level flight (channels.py, eq. 1-6); JSBSim's
    # round rotating Earth makes it 0.3-0.5 % less than our flat Earth's g
    assert r["az"] == pytest.approx(-G * np.cos(r["theta"]), rel=0.006)
    assert np.all(r["az"] < -0.99 * G)
    # level flight: theta = alpha, hdot = 0, wings level
    assert np.max(np.abs(r["theta"] - r["alpha"])) < 0.02 * DEG
    assert np.max(np.abs(r["hdot"])) < 1.0
    assert np.max(np.abs(r["phi"])) < 0.01 * DEG
    assert 0 < r["alpha"][0] < 5 * DEG
    # units: ft/s, slug/ft^3, lb/ft^2, Mach; qbar = rho V^2 / 2
    assert r["mach"][0] == pytest.approx(0.7, abs=1e-3)
    assert r["qbar"] == pytest.approx(0.5 * r["rho"] * r["vt"] ** 2, rel=1e-3)
    assert 0.001 < r["rho"][0] < 0.0014            # 20,000 ft
    # Ax = g sin(theta) - drag + thrust balance: small and of the attitude's sign
    assert r["ax"][0] == pytest.approx(G * math.sin(r["theta"][0]), abs=0.02 * G)
    # throttle normalised to 0..1 (the F-16's afterburner range is 1..2 in JSBSim)
    assert 0 < r["throttle"][0] < 0.6
    assert r.meta["trim"]["throttle"] > 0


def test_pullup_signs():
    r = jf.fly_jsbsim("F4N", 10000.0, 0.7, "pullup", seconds=4.0)
    k = int(np.argmax(-r["az"]))
    assert -r["az"][k] / G > 3.0                    # pulling g: Az strongly negative
    assert r["alpha"][k] > r["alpha"][0] + 3 * DEG  # ... at a larger alpha
    assert np.max(r["q"]) > 5 * DEG                 # nose-up pitch rate positive
    assert r["de"][k] < r["de"][0]                  # trailing edge up (negative) to pull


def test_jsbsim_turbulence_is_applied_and_seeded():
    a = jf.fly_jsbsim("F4N", 20000.0, 0.7, "steady", seconds=4.0, turbulence="moderate", seed=2)
    b = jf.fly_jsbsim("F4N", 20000.0, 0.7, "steady", seconds=4.0, turbulence="moderate", seed=2)
    c = jf.fly_jsbsim("F4N", 20000.0, 0.7, "steady", seconds=4.0, turbulence="moderate", seed=3)
    assert np.std(a["wg"]) > 1.0                      # ft/s: gusts reach the aircraft
    assert np.std(a["az"]) > 0.01 * G
    assert np.array_equal(a["wg"], b["wg"])            # reproducible from the seed
    assert not np.array_equal(a["wg"], c["wg"])


def test_unknown_model_trim_failure_envelope():
    with pytest.raises(UserError, match="unknown JSBSim model 'nosuch'"):
        jm.open_model("nosuch")
    with pytest.raises(UserError, match="no level-flight trim"):
        jt.trim("f16", 1000.0, 3.5)
    with pytest.raises(UserError, match="outside"):
        jt.trim("f16", 200000.0, 0.5)


def test_bad_xml_and_unflyable_models_one_line(tmp_path, capsys):
    from alpha69.sim.world.jsbsim_appendix import write_appendix_xml
    bad = tmp_path / "bad.xml"
    bad.write_text("<fdm_config")
    no_fcs = write_appendix_xml(tmp_path, 3)       # no engine, no flight control system
    out = str(tmp_path / "t.csv")
    assert main(["jsbsim-fly", str(bad), "--fc", "3", "-o", out]) == 1
    assert main(["jsbsim-aircraft", str(bad), "-o", str(tmp_path / "a.toml")]) == 1
    assert main(["jsbsim-fly", str(no_fcs), "--fc", "3", "-o", out]) == 1
    assert main(["jsbsim-aircraft", str(no_fcs), "-o", str(tmp_path / "a.toml")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 4 and all(e.startswith("alpha69: error: JSBSim '") for e in err)
    assert "XML parse error" in err[0]


def test_envelope_check_is_one_line():
    row = dict(t=1.0, alpha=40 * DEG, az=-G, vt=500.0, h=1000.0)
    with pytest.raises(UserError, match="left the flight envelope at t = 1.00 s"):
        jf._check_envelope(row, "x")


def test_cli_failures_one_line(tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["jsbsim-fly", "nosuch", "--mach", "0.8", "-o", str(out)]) == 1
    assert main(["jsbsim-fly", "f16", "--fc", "10", "-o", str(out)]) == 1   # Mach 0.15 at SL
    assert main(["jsbsim-fly", "f16", "-o", str(out)]) == 1                 # no condition
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("alpha69: error:") for line in err)
    assert not out.exists()


def test_cli_writes_trace(tmp_path):
    from alpha69.sim.world.trace import read_trace
    out = tmp_path / "f15.csv"
    png = tmp_path / "f15.png"
    assert main(["jsbsim-fly", "f15", "--altitude", "15000", "--mach", "0.8", "--maneuver",
                 "doublet", "--seconds", "3", "-o", str(out), "--plot", str(png)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    rec = read_trace(out)
    assert len(rec) == 151                           # 50 Hz A/D samples over 3 s
    assert rec.meta["jsbsim_model"] == "f15"
    assert rec["az"][0] == pytest.approx(-G, rel=0.01)


def test_fly_jsbsim_option_at_a_sea_level_condition(tmp_path):
    from alpha69.sim.world.trace import read_trace
    out = tmp_path / "f4.csv"
    # FC-3 is Mach 0.9 at h = 0: flown clear of JSBSim's terrain (TERRAIN_FT)
    assert main(["fly", "--jsbsim", "F4N", "--fc", "3", "--maneuver", "pullup", "--seconds",
                 "4", "-o", str(out)]) == 0
    rec = read_trace(out)
    assert rec["mach"][0] == pytest.approx(0.9, abs=2e-3)
    assert np.min(rec["az"]) < -3.5 * G
    assert main(["fly", "-o", str(out)]) == 1                  # neither --fc nor --jsbsim
    assert main(["fly", "--mach", "0.5", "-o", str(out)]) == 1  # --mach without --jsbsim


def test_without_jsbsim_one_line():
    code = ("import sys; sys.modules['jsbsim'] = None\n"
            "from alpha69.cli import main\n"
            "sys.exit(main(['jsbsim-fly', 'f16', '--mach', '0.8', '-o', 'x.csv']))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 1
    lines = p.stderr.strip().splitlines()
    assert lines == ["alpha69: error: " + jm.HINT]


# --- the Appendix aircraft on JSBSim vs our 6-DOF (docs/jsbsim.md, "Cross-check") ------------

# stated tolerances: max |JSBSim - ours| over the flight
# (FC-11's q and Az differences are the replay's step: a quarter with a quarter of the step)
TOLERANCE = dict(alpha=0.1 * DEG, q=2.0 * DEG, theta=0.15 * DEG, az=0.1 * G, vt=1.0)
# (the other sign of Ixz in the generated model gives 9 deg of bank difference in bank-sideslip)
LATERAL_TOLERANCE = dict(phi=0.5 * DEG, beta=0.1 * DEG, p=1.0 * DEG, r=0.5 * DEG)


@pytest.mark.parametrize("fc,maneuver", [(3, "pullup"), (3, "pushover"), (1, "bank-sideslip"),
                                         (11, "doublet")])
def test_appendix_crosscheck(fc, maneuver):
    from alpha69.sim.world.jsbsim_appendix import crosscheck
    r = crosscheck(fc, maneuver, seconds=8.0)
    for k, tol in TOLERANCE.items():
        assert r["max_diff"][k] < tol, (k, r["max_diff"][k])
    for k, tol in LATERAL_TOLERANCE.items():      # the lateral model and the sign of Ixz
        assert r["max_diff"][k] < tol, (k, r["max_diff"][k])
    # and the flight did something: the comparison is not of two level flights
    assert np.ptp(r["ours"]["alpha"]) > 0.5 * DEG


def test_appendix_xml_is_generated_from_the_toml(tmp_path):
    from alpha69.sim.world.aircraft import default_aircraft
    from alpha69.sim.world.jsbsim_appendix import write_appendix_xml
    p = write_appendix_xml(tmp_path, 3)
    text = p.read_text()
    ac = default_aircraft()
    assert f"<wingarea unit=\"FT2\">{ac.S}</wingarea>" in text
    assert f"{ac.fc(3).d['C_m_q']:.10g}" in text
    fdm = jm.open_model(str(p))
    assert fdm["metrics/Sw-sqft"] == pytest.approx(ac.S)


# --- extraction -------------------------------------------------------------------------------

def test_extract_f4n_full(tmp_path):
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.aircraft import load_aircraft
    out = tmp_path / "F4N.toml"
    assert main(["jsbsim-aircraft", "F4N", "--full", "-o", str(out)]) == 0
    ac = load_aircraft(out)
    assert ac.S == 530 and ac.W == pytest.approx(41000) and ac.can_fly
    am = AeroModel(ac)
    # the table reproduces JSBSim's own body-z force at a trim: C_z + C_z_de de = -W/(qS) cos a
    fc = ac.fc(2)
    cz = am.cz(fc.alpha0, fc.mach, fc.de0)
    assert cz * fc.q * ac.S == pytest.approx(-ac.W * math.cos(fc.alpha0), rel=0.03)
    assert am.dcz_dalpha(2 * DEG, 0.6) < -2.0      # lift slope per rad, Z down: negative
    assert fc.C_m_alpha < 0 and fc.C_m_q < 0 and fc.C_m_de < 0   # a stable aircraft's signs


def test_extract_firmware_file_fits(tmp_path):
    from alpha69.firmware.fit import fit
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.aircraft import load_aircraft
    out = tmp_path / "f15.toml"
    # = jsbsim-aircraft; no band given: the Mach bands of the model's two fleet conditions
    assert main(["aircraft", "--jsbsim", "f15", "-o", str(out)]) == 0
    ac = load_aircraft(out)
    assert not ac.can_fly and ac.S == 608
    # sampled at most 1 deg of alpha and 0.025 of Mach apart over the band flown
    assert np.max(np.diff(ac.cz.alpha)) <= 1 * DEG + 1e-9
    assert np.max(np.diff(ac.cz.mach)) <= 0.025 + 1e-9
    assert 0.4 < ac.cz.mach[0] < ac.cz.mach[-1] < 0.75
    am = AeroModel(ac)
    assert am.cz_de(0.6) < 0
    f = fit(am)                                    # the fit takes the table's band
    assert f.mach_range == pytest.approx((ac.cz.mach[0], ac.cz.mach[-1]))
    assert f.report["alpha_error_deg_rms"] < 0.5
    assert "elevator convention: de = +fcs/elevator-pos-rad" in out.read_text()


def test_extract_f16_by_its_pitching_moment(tmp_path):
    # the JSBSim F-16's CLDh table: its lift falls with a trailing-edge-down tail while its
    # pitching moment says nose down; the file holds C_z_de < 0 in the nose-up sense
    from alpha69.sim.world.aircraft import load_aircraft
    out = tmp_path / "f16.toml"
    assert main(["aircraft", "--jsbsim", "f16", "--altitude", "20000", "--mach", "0.7",
                 "-o", str(out)]) == 0
    text = out.read_text()
    assert "de = -fcs/elevator-pos-rad" in text and "positive nose up" in text
    ac = load_aircraft(out)
    assert all(v < 0 for v in ac.elevator[1])
    # the trace uses the same convention: trimmed level, the F-16's tail is trailing edge up
    # (negative fcs/elevator-pos-rad), so the trace's de is positive
    r = jf.fly_jsbsim("f16", 20000.0, 0.7, "steady", seconds=0.5)
    assert r.meta["elevator"].startswith("de = -fcs/elevator-pos-rad")
    fdm, tp = jt.trim("f16", 20000.0, 0.7)
    assert r["de"][0] == pytest.approx(-fdm["fcs/elevator-pos-rad"], abs=1e-6)


DATA = Path(__file__).parent / "data" / "jsbsim"


def _xml(name):
    return str(DATA / name / f"{name}.xml")


def _extract(name, **kw):
    from alpha69.sim.world.jsbsim_aircraft import extract
    return extract(_xml(name), mach_range=(0.3, 0.4), altitudes=[10000.0], **kw)


def test_extract_corners_fit(tmp_path):
    # 1,000 lb and 1,000,000 lb: extracted with their weights, and the fit takes both
    from alpha69.firmware.fit import fit
    from alpha69.sim.world.aero import AeroModel
    from alpha69.sim.world.aircraft import load_aircraft
    from alpha69.sim.world.jsbsim_aircraft import format_toml
    for name, w in (("light", 1000.0), ("heavy", 1_000_000.0)):
        d = _extract(name)
        assert d["W"] == pytest.approx(w)
        p = tmp_path / f"{name}.toml"
        p.write_text(format_toml(d))
        f = fit(AeroModel(load_aircraft(p)))
        assert f.report["alpha_error_deg_rms"] < 0.1        # a linear lift curve


def test_extract_elevator_forms_and_signs():
    # the test aircraft all have dC_z/d(de) = -0.4 and dC_m/d(de) = -1.2 per rad of a
    # trailing-edge-down elevator, however their XML keeps it
    for name, conv in (("light", "de = +fcs/elevator-pos-rad (radians)"),
                       ("normelev", "de = +fcs/elevator-pos-norm (normalised; -20.05..20.05 "
                                    "deg from the aerosurface_scale to fcs/elevator-pos-rad)"),
                       ("reversed", "de = -fcs/elevator-pos-rad (radians)"),
                       ("fbw", "de = +fcs/elevator-pos-rad (radians)")):
        d = _extract(name)
        assert d["convention"].startswith(conv), name
        assert "positive trailing edge down, nose down (C_m_de -1.2 per rad)" in d["convention"]
        assert d["cz_de"] == pytest.approx([-0.4] * len(d["mach"]), abs=0.005), name
        # the table is the lift at zero elevator: C_L = 0.1 + 4.5 alpha (to the stall)
        a = np.radians(d["alpha_deg"])
        row = np.array(d["cz"][0])
        lin = np.abs(a) < 0.25
        assert row[lin] == pytest.approx(-(0.1 + 4.5 * a[lin]) * np.cos(a[lin])
                                         - (0.02 + 0.8 * a[lin] ** 2) * np.sin(a[lin]),
                                         abs=2e-3), name


def test_fbw_elevator_is_driven_past_its_flight_control_system():
    # the fbw aircraft's surface integrates the stick: a static command does not move it, so
    # only driving the surface position itself finds the elevator's lift
    s = __import__("alpha69.sim.world.jsbsim_aircraft", fromlist=["Sampler"]).Sampler(_xml("fbw"))
    base = s.sample(10000.0, 0.3, 2 * DEG)
    cmd = s.sample(10000.0, 0.3, 2 * DEG, cmds={"elevator-cmd-norm": 0.5})
    assert cmd["cz"] == pytest.approx(base["cz"], abs=1e-9)      # commands do nothing here
    up = s.sample(10000.0, 0.3, 2 * DEG, de=0.05)
    assert (up["cz"] - base["cz"]) / 0.05 == pytest.approx(-0.4, abs=1e-3)
    assert up["de"] == pytest.approx(0.05)


def test_flight_trace_uses_the_files_convention():
    # a pull-up on the reversed-sign aircraft: its property goes positive (trailing edge up),
    # the trace's de negative, as on a conventional aircraft (Table IV's sign)
    r = jf.fly_jsbsim(_xml("reversed"), 12000.0, 0.464, "pullup", seconds=2.5)
    k = int(np.argmax(-r["az"]))
    assert -r["az"][k] / G > 2.0
    assert r["de"][k] < r["de"][0]
    n = jf.fly_jsbsim(_xml("normelev"), 12000.0, 0.464, "steady", seconds=0.2)
    # trimmed: de = -(C_m0 + C_m_a alpha) / C_m_de, in radians (norm x 0.35)
    a = n["alpha"][0]
    assert n["de"][0] == pytest.approx((0.03 - 0.8 * a) / 1.2, abs=2e-3)


@pytest.mark.parametrize("name,what", [
    ("badtable", "table of aero/coefficient/CLalpha (aero/alpha-rad): breakpoints of its rows "
                 "do not increase"),
    ("noprop", "it reads the property aero/no-such-coefficient"),
])
def test_bad_aircraft_data_one_line(name, what, tmp_path, capsys):
    out = tmp_path / "a.toml"
    assert main(["aircraft", "--jsbsim", _xml(name), "--altitude", "10000", "--mach", "0.3",
                 "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"JSBSim '{_xml(name)}'" in err[0] and what in err[0]
    assert not out.exists()


def test_nan_and_no_lift_one_line(tmp_path, capsys):
    text = Path(_xml("light")).read_text()
    cases = {"nan": text.replace("0.000 0.1000", "0.000 nan"),
             "nolift": re.sub(r'<axis name="LIFT">.*?</axis>', "", text, count=1, flags=re.S)}
    for name, t in cases.items():
        d = tmp_path / name
        d.mkdir()
        (d / f"{name}.xml").write_text(t)
        assert main(["aircraft", "--jsbsim", str(d / f"{name}.xml"), "--altitude", "5000",
                     "--mach", "0.2", "-o", str(tmp_path / f"{name}.toml")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2
    assert "nan.xml': table of aero/coefficient/CLalpha has a NaN" in err[0]
    assert "nolift.xml'" in err[1] and "LIFT" in err[1]


def test_closed_loop_wnc_on_jsbsim(tmp_path):
    import json
    js = tmp_path / "run.json"
    assert main(["jsbsim-run", "f15", "--altitude", "20000", "--mach", "0.7", "--maneuver",
                 "doublet", "--seconds", "3", "-o", str(tmp_path / "run"), "--json",
                 str(js)]) == 0
    assert (tmp_path / "run" / "frames.csv").is_file()
    (flight,) = json.loads(js.read_text())["flights"]
    assert flight["frames"] == 151
    # the WNC follows JSBSim's alpha to a few tenths (its C_z fit of the F-15 table is the error)
    assert flight["rms_deg"] < 0.4 and flight["peak_deg"] < 0.6
    assert flight["twin_rms_deg"] < 0.05           # and its float twin to rounding


def test_run_jsbsim_option(tmp_path, capsys):
    import json
    js = tmp_path / "run.json"
    assert main(["run", "--jsbsim", "f15", "--fc", "8", "--maneuver", "gentle", "--seconds", "2",
                 "--engine", "golden", "-o", str(tmp_path / "r"), "--json", str(js)]) == 0
    (flight,) = json.loads(js.read_text())["flights"]
    # the C_z fit of the F-15 table is most of it (alpha69 fit: 0.34 deg r.m.s. near Mach 0.6)
    assert flight["frames"] == 101 and flight["rms_deg"] < 0.6 and flight["twin_rms_deg"] < 0.05
    capsys.readouterr()
    assert main(["run", "--jsbsim", "f15", "--mach", "0.7", "--aircraft", "a.toml"]) == 1
    assert main(["run", "--mach", "0.7"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("alpha69: error:") for e in err)
