"""The fleet's measured cause of a missed flight (sim/studies/fleet_cause.py, docs/jsbsim.md "The
fleet"), on made-up runs whose error is built from one known cause each; and a fleet task that
raises is one line from the command line, its finished aircraft kept."""

from types import SimpleNamespace

import numpy as np
import pytest

from alpha69.sim.loop.metrics import settle_index
from alpha69.sim.studies.fleet_cause import FOLLOWS_R, cause

N = 400
T = np.arange(N) * 0.02
DEG = np.pi / 180


def _run(err_deg, alpha=None, band=(-2 * DEG, 8 * DEG), da=None):
    alpha = np.full(N, 2 * DEG) + 0.5 * DEG * np.sin(T) if alpha is None else alpha
    rng = np.random.default_rng(1)
    record = {"t": T, "alpha": alpha, "q": 0.01 * rng.standard_normal(N),
              "de": 0.01 * rng.standard_normal(N), "throttle": np.full(N, 0.7),
              "beta": 0.001 * rng.standard_normal(N)}
    run = SimpleNamespace(outputs={"ALPHA": alpha + np.radians(err_deg)}, record=record,
                          limits={"alpha_fit": band})
    da = np.zeros(4 * N) if da is None else da
    rec = SimpleNamespace(meta={"dt": 0.005, "extra": {"da": da}})
    return run, rec


def test_an_error_that_follows_the_aileron_is_named():
    # a lift the model makes from the aileron (the F-16's flaperons): the error is -5 x da,
    # anti-phase with it
    t200 = np.arange(4 * N) * 0.005
    da = 0.1 * np.sin(3 * t200) * (t200 > 3)
    run, rec = _run(-5 * np.interp(T, t200, da), da=da)
    assert cause(run, rec) == "the error follows the aileron (r -1.00)"


def test_an_error_that_follows_alpha_is_the_fit_shape():
    alpha = 2 * DEG + 3 * DEG * np.sin(0.8 * T)
    run, rec = _run(0.3 * np.degrees(alpha - 2 * DEG) / 3, alpha=alpha)
    assert cause(run, rec) == "the error follows the alpha (r +1.00)"


def test_a_steady_offset_and_alpha_outside_the_band():
    run, rec = _run(np.full(N, 0.4) + 0.01 * np.sin(7 * T))
    assert "a steady offset of +0.40 deg" in cause(run, rec)
    alpha = np.linspace(-6 * DEG, 6 * DEG, N)
    run, rec = _run(np.zeros(N) + 0.01 * np.sin(7 * T), alpha=alpha)
    text = cause(run, rec)
    outside = int(np.sum(alpha[settle_index():] < -2 * DEG))
    assert f"true alpha outside the fitted -2.0..8.0 deg in {outside} frames" in text


def test_no_cause_where_the_error_is_noise():
    rng = np.random.default_rng(7)
    run, rec = _run(0.05 * rng.standard_normal(N))
    assert cause(run, rec) == ""
    assert 0 < FOLLOWS_R < 1


def test_a_fleet_task_that_raises_is_one_line(tmp_path, capsys, monkeypatch):
    pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")
    from alpha69.cli import main
    from alpha69.sim.studies import fleet
    from alpha69.sim.studies.sweep import SweepError

    def broken(*args, **kwargs):
        raise SweepError("c172x|wnc|golden", ValueError("a defect"))
    monkeypatch.setattr(fleet, "run_fleet", broken)
    results = tmp_path / "r.jsonl"
    assert main(["fleet", "--models", "c172x", "--results", str(results)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "c172x|wnc|golden" in err[0] and "a rerun resumes" in err[0]
