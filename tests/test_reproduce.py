"""Reproduction of the report (sim/world/reproduce/) and its command (cli/world.py)."""

import numpy as np
import pytest

from alpha69 import cli
from alpha69.sim.world import reproduce as R, sensors, trace
from alpha69.sim.world.reproduce import studies as RS


@pytest.fixture(scope="module")
def table():
    return R.table_i()


def test_table_i_method_i_theta_within_5_percent(table):
    for fc in R.FCS:
        ref = R.REPORT_TABLE_I[fc]["I"]["theta"]
        assert table[(fc, "I", "theta")] == pytest.approx(ref, rel=0.05), fc


def test_table_i_method_ii_ax_within_5_percent(table):
    for fc in R.FCS:
        ref = R.REPORT_TABLE_I[fc]["II"]["ax"]
        assert table[(fc, "II", "ax")] == pytest.approx(ref, rel=0.05), fc


# cells whose difference docs/reproduction.md explains (report inconsistent with eq. 36, or the
# thrust model the report does not print)
EXPLAINED = {("III", "tz"), ("III", "q"), ("III", "m")}


def test_table_i_other_cells_within_20_percent_or_explained(table):
    for fc in R.FCS:
        for method, col in R.TABLE_I_COLUMNS:
            if (method, col) in EXPLAINED:
                continue
            ref = R.REPORT_TABLE_I[fc][method][col]
            assert table[(fc, method, col)] == pytest.approx(ref, rel=0.20), (fc, method, col)


def test_table_i_placement_cross_check_eq57():
    # the report's own FC-3 Method III cells give its 0.034 only with Az = 0.028
    cells = dict(R.REPORT_TABLE_I[3]["III"])
    assert R.eq57_from_cells(cells) == pytest.approx(0.034, abs=0.0005)
    cells["az"] = 0.100
    assert R.eq57_from_cells(cells) == pytest.approx(0.039, abs=0.0005)
    assert R.eq57_from_cells(R.REPORT_TABLE_I[1]["III"]) == pytest.approx(0.20, abs=0.002)


def test_eq57_fc1_close_to_report():
    assert R.eq57()[1] == pytest.approx(R.REPORT_EQ57[1], rel=0.10)


@pytest.mark.parametrize("fc, maneuver", [(1, "pullup"), (3, "bank-sideslip")])
def test_method3_recovers_true_alpha_on_a_flight(fc, maneuver):
    rows = R.method3_recovery([maneuver], fcs=(fc,), seconds=8.0)
    assert rows[0]["err"] < 0.01
    assert rows[0]["err_quantized"] < 0.05           # 16-bit A/D words
    assert rows[0]["err_fig23"] < 0.1                # mass estimated through Method II


def test_method3_stays_on_alpha_in_turbulence_methods_i_ii_do_not():
    rec = RS._perfect(RS._fly(1, "steady", 10.0, "slight", 3))
    ae = RS._Aero(None, 1)
    e1 = np.degrees(RS._m1(rec) - rec["alpha"])
    e3 = np.degrees(RS._m3(rec, ae) - rec["alpha"])
    assert np.sqrt(np.mean(e3 ** 2)) < 0.001
    assert np.sqrt(np.mean(e1 ** 2)) > 0.1
    # Method I is the inertial alpha: its error is alpha_i - alpha
    # (up to the V_a-for-V_i substitution and the air-mass beta of eq. 25-27)
    np.testing.assert_allclose(e1, np.degrees(rec["alpha_i"] - rec["alpha"]), atol=0.15)


def test_sideslip_errors_figure6():
    rows = {r["phi"]: r for r in R.sideslip_errors()}
    assert 0.5 < rows[5.0]["e45"] < 1.5
    assert 8.0 <= rows[40.0]["e45"] <= 10.0
    assert all(abs(r["e43"]) < 0.05 for r in rows.values())


def test_cli_fly_writes_trace(tmp_path, capsys):
    out = tmp_path / "trace.csv"
    png = tmp_path / "r.png"
    rc = cli.main(["fly", "--fc", "3", "--maneuver", "pullup", "--seconds", "2", "-o", str(out),
                   "--sensor-errors", str(sensors.ONE_PERCENT_CONFIG), "--plot", str(png)])
    assert rc == 0
    rec = trace.read_trace(out)
    assert len(rec) == 101 and rec.meta["fc"] == 3 and rec.meta["maneuver"] == "pullup"
    assert "alpha" in rec and png.stat().st_size > 1000


@pytest.mark.parametrize("args, words", [
    (["--fc", "2"], "unknown flight condition 2"),
    (["--fc", "3", "--maneuver", "loop"], "invalid choice: 'loop'"),
    (["--fc", "3", "--turbulence", "awful"], "invalid choice: 'awful'"),
    (["--fc", "3", "--seconds", "-1"], "--seconds"),
    (["--fc", "3", "--sensor-errors", "/nonexistent.toml"], "cannot read"),
])
def test_cli_fly_bad_options_one_line(tmp_path, capsys, args, words):
    out = tmp_path / "t.csv"
    rc = cli.main(["fly", *args, "-o", str(out)])
    err = capsys.readouterr().err
    assert rc == 1 and words in err and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err and not out.exists()


def test_cli_fly_bad_fc_text_is_usage_error(capsys):
    rc = cli.main(["fly", "--fc", "x", "-o", "t.csv"])
    err = capsys.readouterr().err
    assert rc == 1 and "flight condition must be a number" in err and len(err.splitlines()) == 1


def test_build_report_short(tmp_path):
    text = R.build_report(progress=False, seconds=3.0, turbulence_seconds=4.0,
                          plots=tmp_path / "plots")
    assert "## Table I" in text and "[x] Table I Method I theta column" in text
    assert "run time" not in text           # the tracked page changes only with a result
    assert "[x] Table I Method II Ax column" in text
    assert len(list((tmp_path / "plots").glob("fig1*_*.png"))) == 8
