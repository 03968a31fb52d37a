"""The alpha program on any aircraft: the fit's scales at the corners of the accepted
range, no wrap of any state word (for flights and for arbitrary A/D words), the machine equal
to its float twin on turbulent, long and corner flights, and one-line refusals."""

import json
import math
import re
import warnings

import numpy as np
import pytest

from alpha69.cli import main
from alpha69.errors import UserError
from alpha69.firmware.fit import fit
from alpha69.firmware.wnc import model
from alpha69.firmware.wnc.include import include_text
from alpha69.firmware.wnc.interface import build
from alpha69.firmware.wnc.model import STATE_BOUNDS, TwinError, run_float
from alpha69.isa.wnc.golden import IOSchedule
from alpha69.isa.wnc.tables import FRAME_CLOCKS
from alpha69.sim.loop.fits import fit_aircraft
from alpha69.sim.loop.flights import FlightSpec, fly, frame_samples
from alpha69.sim.loop.metrics import errors
from alpha69.sim.machines import machine
from alpha69.sim.machines.wnc.fly import input_words
from alpha69.sim.world.aero import AeroModel
from alpha69.sim.world.aircraft import DEFAULT_PATH, load_aircraft

WNC = machine("wnc")

APPENDIX_W, APPENDIX_S = 21889.0, 375.0


def scaled_aircraft(tmp_path, weight, area, cz_table=None):
    """The Appendix aircraft at another size: weight, mass, thrust in proportion to ``weight``,
    spans as the square root of ``area``, inertias as both (the same flying qualities)."""
    t = DEFAULT_PATH.read_text()
    k, L = weight / APPENDIX_W, math.sqrt(area / APPENDIX_S)

    def sub(key, val):
        nonlocal t
        t, n = re.subn(rf"^{key} = [-0-9.e]+", f"{key} = {val!r}", t, flags=re.M)
        assert n == 1, key
    sub("S_ft2", area)
    sub("b_ft", 38.7 * L)
    sub("c_ft", 10.8 * L)
    sub("W_lb", weight)
    sub("mass_slug", 680.0 * k)
    for key, v in (("Ix_slugft2", 13635.0), ("Iy_slugft2", 58966.0), ("Iz_slugft2", 67560.0),
                   ("Ixz_slugft2", 2933.0)):
        sub(key, v * k * L * L)
    sub("tmax_sl_lb", 30000.0 * k)
    if cz_table is not None:
        t = re.sub(r"^\[cz\]\n(.*\n)*?\n", cz_table + "\n", t, count=1, flags=re.M)
    p = tmp_path / f"ac_{int(weight)}_{int(area)}.toml"
    p.write_text(t)
    return str(p)


def stall_table() -> str:
    """The reconstructed C_z as a table that stalls: clamped beyond 15 deg (a flat top)."""
    am = AeroModel()
    mach = [0.15, 0.25, 0.6, 0.9, 1.1, 1.6, 2.5, 2.8]
    alpha = list(range(-10, 31, 2))
    rows = []
    for m in mach:
        peak = am.cz_basic(math.radians(15), m)[0]
        rows.append([round(max(am.cz_basic(math.radians(a), m)[0], peak), 6) for a in alpha])
    body = ",\n".join(f"  {r}" for r in rows)
    return (f'[cz]\nmodel = "table"\nmach = {mach}\nalpha_deg = {alpha}\ncz = [\n{body}\n]\n')


def run_with_states(prog, words, engine):
    """Outputs and the state words at every frame's end (fractions)."""
    names = list(STATE_BOUNDS)
    addrs = [int(prog.image.symbols[n].value) for n in names]
    n = len(next(iter(words.values())))
    res = engine.run(prog.image.rom, prog.initial_scratchpad(words), frames=n + 1,
                     io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)), readout=addrs,
                     trace=False, watch_pc=prog.idle)
    arr = np.array(res.da, dtype=np.int64)
    frac = np.where(arr >= 0x8000, arr - 0x10000, arr) / 32768.0
    return {nm: frac[:, i] for i, nm in enumerate(names)}, res


def assert_in_bounds(states):
    for name, (lo, hi) in STATE_BOUNDS.items():
        v = states[name]
        assert lo - 1e-9 <= v.min() and v.max() <= hi + 1e-9, (name, v.min(), v.max())


@pytest.mark.parametrize("weight,area", [(5000.0, 100.0), (100000.0, 2000.0),
                                         (5000.0, 2000.0), (100000.0, 100.0)])
def test_fit_chooses_scales_at_the_corners(tmp_path, weight, area):
    ac = load_aircraft(scaled_aircraft(tmp_path, weight, area))
    with warnings.catch_warnings():
        warnings.simplefilter("error")            # no RuntimeWarning anywhere in the fit
        f = fit(AeroModel(ac))
    sc = f.scales
    assert sc.wt_fs >= 2.5 * weight and sc.wt_fs < 5 * weight     # room for the estimate
    assert weight / sc.wt_fs <= 0.4 and sc.c_qs < 0.49           # W Az and CZW in range
    assert sc.wt_fs * 2 ** sc.q_shift / (32 * area) >= 2.0        # |C_z| 2 unsaturated
    text = include_text(f, "corner")
    assert f".equ    WT_FS, {sc.wt_fs:.1f}" in text and f".equ    CZ_FS, {sc.cz_fs:.1f}" in text


@pytest.mark.parametrize("weight,area,fc,maneuver", [(5000.0, 100.0, 3, "pullup"),
                                                      (100000.0, 2000.0, 10, "gentle")])
def test_corner_aircraft_in_heavy_turbulence(tmp_path, verilator_engine, weight, area, fc,
                                             maneuver):
    path = scaled_aircraft(tmp_path, weight, area)
    prog = build(fit_aircraft(path))
    raw = fly(FlightSpec(fc, maneuver, 3.0), "heavy", aircraft=load_aircraft(path))
    states, _ = run_with_states(prog, input_words(prog, frame_samples(raw)), verilator_engine)
    assert_in_bounds(states)
    run = WNC.fly(prog, raw, verilator_engine)
    e = errors(run)
    assert e["vs_float"][0] < 0.05                       # machine = twin
    assert e["vs_true"][1] < 0.5                          # bounded where the fit is good
    assert abs(run.outputs["WT"][-1] / weight - 1) < 0.02


def test_a_table_with_a_stall(tmp_path, verilator_engine):
    path = scaled_aircraft(tmp_path, APPENDIX_W, APPENDIX_S, cz_table=stall_table())
    ac = load_aircraft(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = fit(AeroModel(ac))
    assert f.alpha_range[1] <= math.radians(15.0)          # the attached flow, not the stall
    prog = build(fit_aircraft(path))
    e = errors(WNC.fly(prog, fly(FlightSpec(8, "doublet", 3.0), aircraft=ac), verilator_engine))
    assert e["vs_float"][0] < 0.05 and e["vs_true"][1] < 0.3


def test_long_turbulent_flight_no_wrap_twin_finite(verilator_engine):
    prog = build()
    rec = frame_samples(fly(FlightSpec(10, "gentle", 40.0), "heavy", seed=3))
    words = input_words(prog, rec)
    states, _ = run_with_states(prog, words, verilator_engine)
    assert_in_bounds(states)
    twin = run_float(prog, words)
    assert all(np.isfinite(v).all() for v in twin.values())
    d = np.degrees(states["ALPHA"] * 0.5 - twin["ALPHA"])[25:]
    assert np.sqrt(np.mean(d ** 2)) < 0.05
    w = states["WT"] * prog.outputs["WT"][1]
    assert np.abs(w / (rec["mass"] * 32.174) - 1).max() < 0.08     # measured: 5.3 % peak


@pytest.mark.parametrize("kind", ["uniform", "extremes", "walk"])
def test_arbitrary_ad_words_never_wrap_a_state(verilator_engine, kind):
    prog = build()
    rng = np.random.default_rng(11)
    n = 300
    if kind == "uniform":
        words = {k: rng.integers(0, 65536, n) for k in prog.inputs}
    elif kind == "extremes":
        words = {k: rng.choice([0x7FFF, 0x8000, 0, 1, 0xFFFF], n) for k in prog.inputs}
    else:
        words = {k: np.cumsum(rng.integers(-3000, 3000, n)) & 0xFFFF for k in prog.inputs}
    states, res = run_with_states(prog, words, verilator_engine)
    assert_in_bounds(states)
    assert None not in res.busy[:n]                         # every frame reached the idle loop


def test_refusals_are_one_line_with_the_file(tmp_path):
    # no window on weight or wing area (issue 19): the refusal left is a measured one, 1 g at
    # 20,000 lb/ft^2 needs more dynamic pressure than the q word holds
    heavy = scaled_aircraft(tmp_path, 1e6, 50.0)
    with pytest.raises(UserError) as exc:
        fit(AeroModel(load_aircraft(heavy)))
    msg = str(exc.value)
    assert heavy in msg and "beyond the q word's full scale 4096" in msg and "\n" not in msg
    with pytest.raises(UserError, match="Mach range"):
        fit(AeroModel(), mach_range=(0.2, 3.5))
    with pytest.raises(UserError, match="alpha range"):
        fit(AeroModel(), alpha_range=(math.radians(2), math.radians(10)))


def test_a_non_finite_twin_is_an_error(monkeypatch):
    prog = build()
    rec = frame_samples(fly(FlightSpec(8, "steady", 0.2)))
    monkeypatch.setattr(model, "_horner", lambda coefs, x: float("nan"))
    with pytest.raises(TwinError):
        run_float(prog, input_words(prog, rec))


def test_firmware_aircraft_file(tmp_path):
    p = tmp_path / "fw.toml"
    base = """format = 1
name = "firmware only"
[constants]
S_ft2 = 530.0
W_lb = 41000.0
[cz]
model = "table"
mach = [0.2, 0.95]
alpha_deg = [-10.0, 0.0, 10.0, 15.0, 20.0, 30.0]
cz = [[0.45, -0.05, -0.65, -0.9, -0.95, -0.85], [0.52, -0.05, -0.75, -1.0, -1.02, -0.9]]
[elevator]
C_z_de = -0.5
"""
    p.write_text(base)
    ac = load_aircraft(p)
    assert not ac.can_fly
    f = fit(AeroModel(ac))
    assert f.scales.wt_fs == 131072.0 and f.alpha_range[1] <= math.radians(15)
    with pytest.raises(UserError, match="flying it needs"):
        ac.require_flight()
    p.write_text(base.replace("W_lb", "W_lbs"))
    with pytest.raises(UserError, match="unknown key.*W_lb"):
        load_aircraft(p)
    p.write_text(base.replace("C_z_de = -0.5", "C_z_de = 0.5"))
    with pytest.raises(UserError, match="must be negative"):
        load_aircraft(p)


def test_run_json_summary(tmp_path):
    out = tmp_path / "s.json"
    assert main(["run", "--fc", "8", "--maneuver", "doublet", "--seconds", "1.5",
                 "--json", str(out), "-o", str(tmp_path / "r")]) == 0
    s = json.loads(out.read_text())
    f = s["flights"][0]
    assert f["flight"] == "FC-8 doublet" and f["verdict"] in ("met", "missed")
    assert f["peak_deg"] <= f["target_deg"] == 0.2 and f["twin_rms_deg"] < 0.05
    assert 0 < f["worst_clocks"] <= 25000 and f["lag_s"] < 0.075
    assert set(f["saturation_events"]) == {"alpha_at_full_scale", "alpha_i_at_full_scale",
                                           "weight_at_clamp", "alpha_beyond_fit"}


@pytest.mark.parametrize("rows,mach,ok", [
    ([[0.1, 0.1, 0.1], [0.1, 0.1, 0.1]], [0.2, 0.9], "no slope"),
    ([[-0.5, 0.0, 0.5], [-0.5, 0.0, 0.5]], [0.2, 0.9], "rises with alpha"),
    ([[0.8, 0.0, -0.8]], [0.5], None),                       # one Mach: every Mach alike
    ([[0.8, 0.0, -0.8], [0.8, 0.0, -0.8]], [0.2, 0.9], None),       # a straight line
    # a slope of 0.00046 per rad: 1 g needs q = 833,333 lb/ft^2, beyond the q word
    ([[8e-5, 0.0, -8e-5], [8e-5, 0.0, -8e-5]], [0.2, 0.9], "beyond the q word's full scale"),
])
def test_odd_tables_fit_or_refuse_in_one_line(tmp_path, rows, mach, ok):
    p = tmp_path / "odd.toml"
    p.write_text(f"""format = 1
[constants]
S_ft2 = 300.0
W_lb = 20000.0
[cz]
model = "table"
mach = {mach}
alpha_deg = [-10.0, 0.0, 10.0]
cz = {rows}
[elevator]
C_z_de = -0.5
""")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        if ok is None:
            f = fit(AeroModel(load_aircraft(p)))
            assert "CZ_S2" in include_text(f, "odd")
        else:
            with pytest.raises(UserError, match=ok) as exc:
                fit(AeroModel(load_aircraft(p)))
            assert str(p) in str(exc.value) and "\n" not in str(exc.value)
