"""Any aircraft's size (issue 19, item 1) and the pitch-rate term (item 3, beyond the report) on
the whole-number computer: `alpha69 fit` takes 1,000 to 1,000,000 lb and 50 to 10,000 ft^2 with
no window, chooses the scales from the wing loading and the envelope's dynamic pressures, and
refuses only what a word cannot hold (naming the measured number); the program with the q term
still fits the 256-word ROM and the 31-word scratchpad.

An aircraft scaled in weight, mass, wing area, inertias and thrust by one factor flies exactly
the Appendix aircraft's flight (every force and moment over its mass or inertia is unchanged),
so the same A/D words feed programs whose scales differ by up to 2^10."""

import dataclasses

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.firmware.wnc.interface import build
from alpha69.firmware.wnc.model import run_float
from alpha69.firmware.wnc.words import scales
from alpha69.isa.wnc.golden import IOSchedule, Machine
from alpha69.isa.wnc.tables import FRAME_CLOCKS, ROM_WORDS, SCRATCH_WORDS
from alpha69.sim.loop.fits import fit_aircraft
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly, frame_samples
from alpha69.sim.loop.metrics import SETTLE_S
from alpha69.sim.machines.wnc.fly import INPUT_CHANNELS
from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import load_aircraft
from alpha69.sim.world.channels import G
from cli_helpers import one_line_error

from alpha69 import cli

APPENDIX_W, APPENDIX_S = 21889.0, 375.0
SPLIT = 0.98     # the Appendix aircraft's split Mach (docs/firmware.md), given: no search


def scaled(k_weight, k_area=None):
    """The Appendix aircraft with weight, mass, inertias and thrust times ``k_weight`` and the
    wing area times ``k_area`` (default the same: the same wing loading, the same flight)."""
    ac = load_aircraft(None)
    k_area = k_weight if k_area is None else k_area
    k = k_weight
    thrust = dict(ac.thrust, tmax_sl=ac.thrust["tmax_sl"] * k)
    return dataclasses.replace(ac, name=f"{ac.W * k:.0f} lb", W=ac.W * k, mass=ac.mass * k,
                               S=ac.S * k_area, Ix=ac.Ix * k, Iy=ac.Iy * k, Iz=ac.Iz * k,
                               Ixz=ac.Ixz * k, thrust=thrust)


def words_of(prog, rec):
    values = {name: rec[ch] * f for name, (ch, f) in INPUT_CHANNELS.items()}
    if "QR" in prog.inputs:
        values["QR"] = rec["q"]                 # rad/s, the rate gyro
    return prog.input_words(values)


def golden(prog, words):
    n = len(words["AZ"])
    m = Machine(prog.image.rom, prog.initial_scratchpad(words))
    frames = []
    m.run(frames=n, io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)), trace=False,
          frame_hook=lambda k, mach: k and frames.append([mach.read(a) for a in prog.readout]))
    frames.append([m.read(a) for a in prog.readout])
    return prog.decode_outputs(frames)


@pytest.fixture(scope="module")
def fc10():
    # the slowest condition (102 kt, 35 psf): where the q word's and the numerator's steps
    # cost the most alpha
    return frame_samples(fly(FlightSpec(10, "gentle", 1.5)))


def test_a_scaled_aircraft_flies_the_same_flight():
    a = frame_samples(fly(FlightSpec(10, "gentle", 0.6)))
    b = frame_samples(fly(FlightSpec(10, "gentle", 0.6), aircraft=scaled(1e6 / APPENDIX_W)))
    assert np.abs(np.degrees(a["alpha"] - b["alpha"])).max() < 1e-9
    assert np.allclose(a["az"], b["az"], rtol=0, atol=1e-9)
    assert b["mass"][0] * G == pytest.approx(1e6, rel=1e-3)


@pytest.mark.parametrize("weight,area", [(1000.0, None), (None, 50.0), (None, 10000.0),
                                         (1e6, None)])
def test_1000_to_1000000_lb_and_50_to_10000_ft2(fc10, weight, area):
    k = weight / APPENDIX_W if weight else area / APPENDIX_S
    ac = scaled(k)
    f = fit_aircraft(None, ac, split=SPLIT)
    sc = f.scales
    assert sc.wt_fs >= 2.5 * ac.W and sc.wt_fs < 5 * ac.W       # the weight word follows W
    prog = build(f)
    assert prog.image.rom_used <= ROM_WORDS and prog.image.scratch_used <= SCRATCH_WORDS
    assert prog.w_init == pytest.approx(ac.W, abs=0.1)        # preset in pounds
    words = words_of(prog, fc10)
    out, twin = golden(prog, words), run_float(prog, words)
    k0 = int(SETTLE_S / SAMPLE_S)
    err = np.degrees(out["ALPHA"][k0:] - fc10["alpha"][k0:])
    fx = np.degrees(out["ALPHA"][k0:] - twin["ALPHA"][k0:])
    assert np.abs(err).max() < 0.5                              # IV.4, below 125 kt
    assert np.sqrt(np.mean(fx ** 2)) < 0.05                     # fixed-point error
    # the weight estimate, read from the D/A word in pounds, is the aircraft's
    assert np.abs(out["WT"] / ac.W - 1).max() < 0.02


@pytest.fixture(scope="module")
def heavy():
    # twice the Appendix mass on its wing (117 lb/ft^2): the quotient's scale would force a
    # coarser C_z word, so the fit shifts the numerator one place less (Q_SHIFT = -1)
    ac = scaled(2.0, 1.0)
    f = fit_aircraft(None, ac, split=SPLIT)
    return ac, f, build(f)


@pytest.mark.parametrize("fc,maneuver", [(3, "pullup"), (8, "doublet")])   # q > and < 256
def test_a_high_wing_loading_shifts_the_numerator_less(heavy, fc, maneuver):
    ac, f, prog = heavy
    assert f.scales.q_shift < 0 and f.scales.cz_fs == 16
    rec = frame_samples(fly(FlightSpec(fc, maneuver, 1.2), aircraft=ac))
    words = words_of(prog, rec)
    out, twin = golden(prog, words), run_float(prog, words)
    k0 = int(SETTLE_S / SAMPLE_S)
    err = np.degrees(out["ALPHA"][k0:] - rec["alpha"][k0:])
    fx = np.degrees(out["ALPHA"][k0:] - twin["ALPHA"][k0:])
    assert np.abs(err).max() < 0.2 and np.sqrt(np.mean(fx ** 2)) < 0.05


FIRMWARE = """format = 1
name = "corner"
[constants]
S_ft2 = {S}
W_lb = {W}
[cz]
model = "table"
mach = [0.2, 0.6, 0.95]
alpha_deg = [-10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
cz = [[0.45, 0.2, -0.05, -0.35, -0.65, -0.9, -0.95, -0.9, -0.85],
      [0.47, 0.21, -0.05, -0.37, -0.68, -0.93, -0.97, -0.92, -0.87],
      [0.52, 0.24, -0.05, -0.41, -0.75, -1.0, -1.02, -0.95, -0.9]]
[elevator]
C_z_de = -0.5
"""


def _file(tmp_path, W, S):
    p = tmp_path / f"w{W:g}_s{S:g}.toml"
    p.write_text(FIRMWARE.format(W=float(W), S=float(S)))
    return p


@pytest.mark.parametrize("W,S", [(1000, 50), (1e6, 10000), (1000, 10000)])
def test_fit_takes_the_corners(tmp_path, capsys, W, S):
    p = _file(tmp_path, W, S)
    assert cli.main(["fit", str(p), "-o", str(tmp_path / "x.inc")]) == 0
    out = capsys.readouterr().out
    assert f"weight {W:,.0f} lb on {S:,.1f} ft^2" in out
    assert f"WT_FS, {fit_aircraft(str(p)).scales.wt_fs:.1f}" in (tmp_path / "x.inc").read_text()


def test_a_remaining_limit_is_a_measured_one(tmp_path, capsys):
    # 20,000 lb/ft^2 needs more q for 1 g than the q word holds
    err = one_line_error(capsys, ["fit", _file(tmp_path, 1e6, 50), "-o", tmp_path / "x.inc"])
    assert "flies 1 g at q = 20000 lb/ft^2" in err and "full scale 4096" in err
    # a flight at 2 lb/ft^2 and |C_z| 1: the q word's step (0.125 lb/ft^2) alone is 0.9 deg
    f = fit_aircraft(str(_file(tmp_path, 1000, 500)))
    f.report["points"] = [(2.0, 1.0, 4.0, 70.0)]
    with pytest.raises(UserError, match=r"at q = 2 lb/ft\^2 .* steps add up to 1\.01 deg .* "
                                        r"q word 0\.895\), more than 0\.5 deg"):
        scales(f)
    # 17 times the Appendix weight on its wing cannot fly the Appendix conditions below 1,000
    # lb/ft^2 (FC-1 would need C_z 10.7) nor FC-11: they are not judged, FC-3 and FC-7 are
    f = fit_aircraft(None, scaled(17.0, 1.0), split=SPLIT)
    assert {round(p[0]) for p in f.report["points"]} == {1200, 1010}      # FC-3, FC-7


# --- the pitch-rate term (beyond the report) ------------------------------------------------
CZQ = -30.0      # per rad of q c/(2V): the JSBSim F-16's C_L_q (about 29-31 at 0-15 deg)


@pytest.fixture(scope="module")
def pullup():
    return frame_samples(fly(FlightSpec(3, "pullup", 1.5)))


@pytest.fixture(scope="module")
def pitch_fit():
    return fit_aircraft(None, None, pitch_rate=CZQ, split=SPLIT)   # the file's chord, 10.8 ft


def test_the_q_term_fits_the_machine_and_takes_kq_q_over_v(pullup, pitch_fit):
    f = pitch_fit
    assert f.kq == pytest.approx(CZQ * 10.8 / 2)
    prog, base = build(f), build(fit_aircraft(None, None, split=SPLIT))
    assert prog.image.rom_used <= ROM_WORDS and prog.image.scratch_used <= SCRATCH_WORDS
    assert prog.image.rom_used == base.image.rom_used + 5 and "QR" in prog.inputs
    words = words_of(prog, pullup)
    out, twin = golden(prog, words), run_float(prog, words)
    k0 = int(SETTLE_S / SAMPLE_S)
    fx = np.degrees(out["ALPHA"][k0:] - twin["ALPHA"][k0:])
    assert np.sqrt(np.mean(fx ** 2)) < 0.05
    # the Appendix world has no C_z_q, so the term moves alpha by Kq q/V over the lift slope
    # (less alpha while pitching up): the machine's difference is that, within 15 %
    ref = golden(base, words_of(base, pullup))
    am = AeroModel(load_aircraft(None))
    r = pullup
    slope = np.array([am.dcz_dalpha(a, m, d) for a, m, d in zip(r["alpha"], r["mach"], r["de"])])
    want = f.kq * r["q"] / r["vt"] / np.abs(slope)
    got = out["ALPHA"] - ref["ALPHA"]
    big = np.abs(want) > 0.25 * np.abs(want).max()
    assert big.sum() > 10
    assert np.allclose(got[big], want[big], rtol=0.15, atol=np.radians(0.01))


def test_the_q_term_needs_a_chord_and_the_rate(tmp_path, capsys, pitch_fit):
    err = one_line_error(capsys, ["fit", _file(tmp_path, 20000, 300), "--pitch-rate=-30",
                                  "-o", tmp_path / "x.inc"])
    assert "--chord" in err
    assert cli.main(["fit", str(_file(tmp_path, 20000, 300)), "--pitch-rate=-30", "--chord",
                     "11.32", "-o", str(tmp_path / "x.inc")]) == 0
    assert "DIV     VT" in (tmp_path / "pitch.inc").read_text()
    prog = build(pitch_fit)
    values = {n: np.zeros(3) for n in INPUT_CHANNELS if n != "QR"}   # a flight without q
    with pytest.raises(UserError, match="QR"):
        prog.input_words(values)
