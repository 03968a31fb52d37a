"""The JSBSim fleet (docs/jsbsim.md, "The fleet"; sim/studies/fleet.py): which shipped models are
in it, and the fleet sweep run through the sweep runner on two small test aircraft
(tests/data/jsbsim: a 1,000 lb piston aircraft and one whose elevator property is positive
trailing edge up), on both machines, into the doc's table. Needs the `jsbsim` extra."""

import json
from pathlib import Path

import pytest

pytest.importorskip("jsbsim", reason="the jsbsim extra: pip install 'alpha69[jsbsim]'")

from alpha69.cli import main  # noqa: E402
from alpha69.sim.studies import fleet  # noqa: E402
from alpha69.sim.studies.jsbsim_report import (FLEET_BEGIN, FLEET_END, aircraft_met,  # noqa: E402
                                               fleet_markdown, write_fleet_doc)

DATA = Path(__file__).parent / "data" / "jsbsim"
LIGHT = str(DATA / "light" / "light.xml")
REVERSED = str(DATA / "reversed" / "reversed.xml")


def test_fleet_is_the_fixed_wing_powered_models():
    models, excluded = fleet.fleet_models()
    for m in ("737", "B747", "c172x", "f16", "f22", "T38", "J3Cub"):
        assert m in models
    # gliders, airships, a helicopter, a ball: out, each with its reason
    assert "engine" in excluded["SGS"]
    assert "lighter than air" in excluded["ZLT-NT"]
    assert "elevator" in excluded["ah1s"]
    assert "LIFT" in excluded["ball"]
    assert not set(models) & set(excluded)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("fleet") / "fleet.jsonl"
    pairs = [(LIGHT, "wnc"), (LIGHT, "dda"), (REVERSED, "wnc")]
    res = fleet.run_fleet(pairs, out, engine="golden", workers=2, seconds=1.5,
                          turbulence=("none",))
    return out, res


def test_fleet_sweep_two_aircraft(sweep):
    out, res = sweep
    assert set(res) == {(LIGHT, "wnc"), (LIGHT, "dda"), (REVERSED, "wnc")}
    # every result written to the sweep's file as it finished
    assert len(out.read_text().splitlines()) == 3
    light = res[(LIGHT, "wnc")]
    assert [c["maneuver"] for c in light["conditions"]] == ["doublet", "pullup"]
    for c in light["conditions"]:
        assert "why" not in c, c.get("why")
        assert c["W"] == pytest.approx(1000.0)                 # the 1,000 lb corner
        assert c["vt_kt"] < 200                                # a piston aircraft, low and slow
        (f,) = c["flights"]
        w = f["wnc"]
        assert w["rms"] < 0.2 and w["met"]                     # a linear lift: within target
        assert w["weight"][0] == pytest.approx(1000.0, rel=0.05)
        assert res[(LIGHT, "dda")]["conditions"][0]["flights"][0]["dda"]["rms"] < 0.5
    rev = res[(REVERSED, "wnc")]["conditions"][0]
    assert rev["convention"].startswith("de = -fcs/elevator-pos-rad")
    assert rev["flights"][0]["wnc"]["rms"] < 0.2


def test_fleet_table_and_doc(sweep, tmp_path):
    _, res = sweep
    models = [LIGHT, REVERSED]
    assert aircraft_met(res[(LIGHT, "wnc")], "wnc") is True
    text = fleet_markdown(res, {"SGS": "no engine"}, models, "golden", 1.5)
    assert "WNC: 2 of 2 aircraft meet the target (100 %)" in text
    assert "DDA:" in text and "- SGS: no engine" in text
    rows = [ln for ln in text.splitlines() if ln.startswith(f"| {LIGHT} |")]
    assert len(rows) == 2 and "1,000" in rows[0]
    doc = tmp_path / "doc.md"
    doc.write_text(f"# title\n\nbefore\n\n{FLEET_BEGIN}\nSTALE-TABLE\n{FLEET_END}\n\nafter\n")
    write_fleet_doc(doc, text)
    new = doc.read_text()
    assert "STALE-TABLE" not in new and "before" in new and "after" in new and text in new


def test_fleet_cli_refuses_in_one_line(tmp_path, capsys):
    assert main(["fleet", "--models", "SGS", "--results", str(tmp_path / "r.jsonl")]) == 1
    assert main(["fleet", "--models", "f16", "--dda-models", "c172x",
                 "--results", str(tmp_path / "r.jsonl")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "no engine" in err[0] and "--dda-models" in err[1]
    assert not (tmp_path / "r.jsonl").exists()


def test_results_are_json(sweep):
    out, _ = sweep
    for line in out.read_text().splitlines():
        row = json.loads(line)
        assert row["key"].endswith("|golden") and row["result"]["model"]


def test_fleet_doc_is_written_whole_in_one_replace(tmp_path, monkeypatch):
    # both tables land together, through the atomic writer: with two plain writes, an
    # interrupt between them (a Ctrl-C after the cross-check) could leave the doc half old
    from alpha69.sim.studies import jsbsim_report as jr
    doc = tmp_path / "doc.md"
    doc.write_text(f"# t\n\n{jr.CROSS_BEGIN}\nOLD-CROSS\n{jr.CROSS_END}\n\n"
                   f"{FLEET_BEGIN}\nOLD-FLEET\n{FLEET_END}\n")
    writes = []
    real = jr.write_text_atomic
    monkeypatch.setattr(jr, "write_text_atomic", lambda p, t: (writes.append(t), real(p, t)))
    write_fleet_doc(doc, "NEW-FLEET", "NEW-CROSS")
    new = doc.read_text()
    assert len(writes) == 1 and "NEW-FLEET" in new and "NEW-CROSS" in new
    assert "OLD" not in new
