"""The alpha program (firmware/wnc/alpha.s): it fits the machine, its coefficients are generated
from the aircraft, it meets its frame, and its alpha follows true alpha and its float twin."""


import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.firmware.wnc import INCLUDE
from alpha69.firmware.wnc.include import PITCH_INCLUDE, include_text, pitch_text
from alpha69.firmware.wnc.interface import build, from_words, to_words
from alpha69.firmware.wnc.model import run_float
from alpha69.firmware.wnc.timing import worst_case
from alpha69.firmware.wnc.words import X_SUB, X_SUP
from alpha69.isa.wnc.golden import IOSchedule, Machine, rom_constant
from alpha69.isa.wnc.tables import FRAME_CLOCKS, ROM_WORDS, SCRATCH_WORDS
from alpha69.sim.loop.fits import appendix_fit, fit_aircraft
from alpha69.sim.loop.flights import SAMPLE_S, FlightSpec, fly, frame_samples
from alpha69.sim.loop.metrics import SETTLE_S
from alpha69.sim.machines.wnc.fly import input_words


@pytest.fixture(scope="module")
def prog():
    return build()


def test_fits_the_machine(prog):
    img = prog.image
    assert img.rom_used <= ROM_WORDS and img.scratch_used <= SCRATCH_WORDS
    assert set(prog.inputs) == {"AZ", "AX", "VT", "HD", "MA", "QB", "DE", "DF", "TH"}
    assert set(prog.outputs) == {"ALPHA", "ALPHAI", "WT"}


def test_generated_include_is_current():
    # firmware/generated/appendix.inc is what `alpha69 fit` writes for the Appendix aircraft
    text = include_text(appendix_fit(), "(Appendix aircraft)")
    have = INCLUDE.read_text()
    strip = lambda t: [l for l in t.splitlines() if not l.startswith("; Generated")]
    assert strip(have) == strip(text), "run `alpha69 fit` to regenerate the include"
    # and beside it the pitch-rate include: no words for the Appendix aircraft (no C_z_q)
    pitch = (INCLUDE.parent / PITCH_INCLUDE).read_text()
    assert strip(pitch) == strip(pitch_text(appendix_fit(), "(Appendix aircraft)"))
    assert all(l.startswith(";") for l in pitch.splitlines())


def test_mach_tables_are_picked_by_the_index(prog):
    # the two sides' tables lie 32 ROM words apart, and the overlapping constants at XT are the
    # loop's two start values of X: equal mod 32 (the same scratchpad words), 32 apart mod 256
    sym, rom = prog.image.symbols, prog.image.rom
    for j in range(3):
        assert sym[f"CZ_P{j}"].value - sym[f"CZ_M{j}"].value == 32
    xt = int(sym["XT"].value)
    assert (rom_constant(rom, xt), rom_constant(rom, xt + 1)) == (X_SUB, X_SUP)
    assert X_SUB % 32 == X_SUP % 32 == 26 and (X_SUP - X_SUB) % 256 == 32
    # the model the twin and the machine use follows the fit's split: u < 0 below it
    f = appendix_fit()
    assert 0.9 < f.split < 1.1                          # the Appendix aircraft's transonic knee
    k_mc = rom_constant(rom, int(sym["K_MC"].value)) / 32768 * 8
    assert k_mc == pytest.approx(f.split, abs=1e-12)


def test_word_conversion_saturates_and_round_trips():
    w = to_words([0.5, -1.0, 2.0, -3.0, 1 / 3], 1.0)
    assert list(w) == [0x4000, 0x8000, 0x7FFF, 0x8000, 10923]
    assert np.allclose(from_words(w[:2], 8.0), [4.0, -8.0])


def test_static_worst_case_fits_the_frame(prog):
    wc = worst_case(prog.image, prog.idle)
    assert 0 < wc.clocks < FRAME_CLOCKS
    assert wc.counts["multiply"] >= 20 and wc.counts["divide"] >= 5


def _fly(fc, maneuver, seconds):
    return frame_samples(fly(FlightSpec(fc, maneuver, seconds)))


def _run_golden(prog, rec):
    words = input_words(prog, rec)
    m = Machine(prog.image.rom, prog.initial_scratchpad(words))
    frames, busy = [], []
    trace = m.run(frames=len(rec), io=IOSchedule(prog.schedule(words, FRAME_CLOCKS)),
                  frame_hook=lambda k, mach: k and frames.append([mach.read(a)
                                                                  for a in prog.readout]))
    frames.append([m.read(a) for a in prog.readout])
    for r in trace:
        if r.pc == prog.idle and r.kind == "retire" and (not busy or
                                                           busy[-1][0] != r.clock // FRAME_CLOCKS):
            busy.append((r.clock // FRAME_CLOCKS, r.clock % FRAME_CLOCKS))
    return prog.decode_outputs(frames), words, busy


@pytest.mark.parametrize("fc,maneuver,limit", [(8, "doublet", 0.2), (10, "gentle", 0.5),
                                               (7, "doublet", 0.2)])    # FC-7: u >= 0
def test_alpha_on_the_golden_model(prog, fc, maneuver, limit):
    rec = _fly(fc, maneuver, 3.0)
    out, words, busy = _run_golden(prog, rec)
    twin = run_float(prog, words)
    k0 = int(SETTLE_S / SAMPLE_S)
    err = np.degrees(out["ALPHA"][k0:] - rec["alpha"][k0:])
    fx = np.degrees(out["ALPHA"][k0:] - twin["ALPHA"][k0:])
    assert np.abs(err).max() < limit                 # Section IV.4 accuracy targets
    assert np.sqrt(np.mean(fx ** 2)) < 0.05          # fixed-point error against the twin
    # every frame reached the idle loop, never later than the static worst case
    assert len(busy) == len(rec)
    assert max(b for _, b in busy) <= worst_case(prog.image, prog.idle).clocks
    # alpha_i (Method II) and the weight stay sensible
    assert np.abs(np.degrees(out["ALPHAI"][k0:] - rec["alpha_i"][k0:])).max() < 1.5
    assert np.abs(out["WT"] / (rec["mass"] * 32.174) - 1).max() < 0.02


def test_small_az_holds_alpha_i_and_weight(prog):
    # in a push-over through zero g, alpha_i and the weight must not move while |Az| < 0.5 g
    rec = _fly(3, "pushover", 6.0)
    out, _, _ = _run_golden(prog, rec)
    small = np.abs(rec["az"] / 32.174) < 0.45
    assert small.any()
    k = np.flatnonzero(small)
    held = [i for i in k if i > 0 and small[i - 1]]
    assert held and all(out["WT"][i] == out["WT"][i - 1] for i in held)
    assert all(out["ALPHAI"][i] == out["ALPHAI"][i - 1] for i in held)


def test_bad_aircraft_file_is_a_user_error(tmp_path):
    p = tmp_path / "ac.toml"
    p.write_text("format = 1\nname = 'x'\n")
    with pytest.raises(UserError):
        build(fit_aircraft(str(p)))
