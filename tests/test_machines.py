"""Scenarios written once against the machine interface (sim/machines/base.py) and run on every
machine: a flight through a manoeuvre is the same, word for word, on the golden model and on
the Verilated RTL; an upset reads back from its text and changes the flight the same way on
every engine that takes upsets, and an engine that takes none refuses with the ones that do;
the capabilities an engine declares are what ``require`` enforces; the campaigns find their lane
engine and lane flights in every descriptor."""

from __future__ import annotations

import importlib
import random

import numpy as np
import pytest

from alpha69.errors import UserError
from alpha69.sim.engines.base import CAPABILITIES
from alpha69.sim.loop.flights import FlightSpec, fly
from alpha69.sim.machines import NAMES, machine
from alpha69.sim.world.channels import FlightRecord
from lockstep import engine_of

PULL_UP_S = 1.0           # FC-3 pullup: the stick input starts here (sim/world/maneuvers.py)
FRAMES = 40               # 0.8 s of the pull-up: alpha from about 2 to 5 deg
UPSET_FRAMES = 15         # the upsets' flights: 0.3 s, an upset at 0.1 s


@pytest.fixture(scope="module")
def pull_up():
    """FC-3 pullup from the moment the stick moves: the machine powers up into the
    manoeuvre, so the window measured is the manoeuvre (not the level flight before it)."""
    raw = fly(FlightSpec(3, "pullup", PULL_UP_S + FRAMES * 0.02 + 0.1))
    keep = raw["t"] >= PULL_UP_S - 1e-9
    data = {k: v[keep] for k, v in raw.data.items() if np.ndim(v) == 1}
    data["t"] = data["t"] - data["t"][0]
    rec = FlightRecord(data, dict(raw.meta))
    alpha = np.degrees(rec["alpha"][rec["t"] <= FRAMES * 0.02])
    assert alpha.max() - alpha.min() > 2.0                 # the window holds the manoeuvre
    return rec


@pytest.fixture(scope="module", params=NAMES)
def subject(request):
    m = machine(request.param)
    return m, m.program()


def _flight(m, prog, record, engine, frames=FRAMES, **options):
    return m.fly(prog, record, engine, frames=frames, fc=3, maneuver="pullup", **options)


def test_flight_is_the_same_on_golden_and_verilator(subject, pull_up):
    m, prog = subject
    g, v = (_flight(m, prog, pull_up, engine_of(m.name, e)) for e in ("golden", "verilator"))
    assert g.outputs.keys() == v.outputs.keys()
    for k in g.outputs:
        assert np.array_equal(g.outputs[k], v.outputs[k]), k      # sample by sample, every bit
    assert list(m.alpha_words(g)) == list(m.alpha_words(v))
    assert g.busy == v.busy
    if m.deadline:                                             # each frame done within it
        assert None not in g.busy and max(g.busy) <= m.step_clocks
    alpha = np.degrees(g.outputs["ALPHA"])
    assert alpha.max() - alpha.min() > 1.0                    # and alpha followed the pull-up


def test_an_upset_reads_back_from_its_text_and_acts_alike_on_every_engine(subject, pull_up):
    m, prog = subject
    rng = random.Random(3)
    able = m.engines_that("upsets")
    assert "golden" in able
    specs = []
    for _ in range(200):                                  # the text of every draw reads back
        spec = {**m.random_upset(rng, prog), "t_fault": 0.1}
        text = m.upset_text(spec)
        u = m.parse_upset(text, prog)
        assert u.text == text and m.parse_upset(u.text, prog) == u
        specs.append(spec)
    golden = engine_of(m.name, "golden")
    clean = _flight(m, prog, pull_up, golden, UPSET_FRAMES)
    # six draws at a high bit, flown: the same on every engine that takes upsets, and some
    # change alpha (an upset of an input word, or of one the program rewrites before reading
    # it, changes nothing: the report's "corrected the next cycle", V.4.1)
    strong = []
    for spec in specs[:6]:
        text = m.upset_text({**spec, "bit": m.word_bits - 2})
        strong.append(m.parse_upset(text, prog))
    want = [_flight(m, prog, pull_up, golden, UPSET_FRAMES, upsets=[u]) for u in strong]
    assert any(not np.array_equal(w.outputs["ALPHA"], clean.outputs["ALPHA"]) for w in want)
    eng = engine_of(m.name, "verilator")
    if "verilator" not in able:
        with pytest.raises(UserError, match="--inject needs an engine that"):
            m.require(eng, "upsets", "--inject")
        return
    for u, w in zip(strong, want):
        got = _flight(m, prog, pull_up, eng, UPSET_FRAMES, upsets=[u])
        assert np.array_equal(got.outputs["ALPHA"], w.outputs["ALPHA"]), u.text


@pytest.mark.parametrize("name", NAMES)
def test_require_is_what_each_engine_declares(name):
    m = machine(name)
    for engine in m.engines:
        cls = m.engine_class(engine)
        assert cls.name == engine
        for cap in CAPABILITIES:
            able = m.engines_that(cap)
            assert (engine in able) == bool(cls.can(cap))
            if cls.can(cap):
                m.require(engine, cap, "--option")
            else:
                with pytest.raises(UserError) as err:
                    m.require(engine, cap, "--option")
                msg = str(err.value)
                assert f"(not {engine})" in msg and CAPABILITIES[cap] in msg
                assert all(f"--engine {a}" in msg for a in able)
                assert able or "has none" in msg
    with pytest.raises(UserError, match="has no 'abacus' engine"):
        m.engine_class("abacus")


@pytest.mark.parametrize("name", NAMES)
def test_the_campaigns_find_what_they_need_in_the_descriptor(name):
    """``alpha69 faults`` and ``upsets`` run on the descriptor's lane engine (``lane_engine``,
    "module:Class" of this machine's) and its flight module's ``fly_lanes`` and ``end_clock``
    (docs/machines.md, "The fault campaigns")."""
    m = machine(name)
    module, cls = m.lane_engine.split(":")
    engine = getattr(importlib.import_module(module), cls)
    assert engine.machine == name
    assert callable(m.flight.fly_lanes) and callable(m.flight.end_clock)
    assert m.upset_help.startswith(f"{m.short}: ")       # alpha69 run --inject's help joins them
