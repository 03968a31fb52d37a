"""The DDA's error budget (sim/studies/dda_budget.py, docs/dda-alpha.md; issue 20): the
switchable twin of the golden model is the golden model when nothing is switched off, each
switch changes what it says, and the sources sum to the measured total within the interaction
term the page states."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from alpha69.firmware.dda.alpha import ALPHA_INC_DEG
from alpha69.sim.engines.dda.golden import DDAGoldenEngine
from alpha69.sim.loop.fits import appendix_fit
from alpha69.sim.loop.flights import FlightSpec, fly
from alpha69.sim.machines import machine
from alpha69.sim.studies import dda_budget as B

# FC-3 'gentle' moves from t = 0 (the others hold trim for a second): 1 s, 5,200 cycles
SPEC = FlightSpec(3, "gentle", 1.0)


@functools.lru_cache(maxsize=1)
def _budget():
    rec = fly(SPEC)
    return rec, B.budget(appendix_fit(), [SPEC], records=[rec])[0]


def test_nothing_switched_off_is_the_golden_model():
    rec, b = _budget()
    m = machine("dda")
    run = m.fly(m.program(appendix_fit()), rec, DDAGoldenEngine())
    assert np.array_equal(run.outputs["ALPHA"], b.alpha_none)
    assert not b.overflow


def test_the_sources_sum_to_the_total_within_the_interaction_term():
    _, b = _budget()
    total = b.series["total"]
    assert np.allclose(b.series["sum"] + b.series["interaction"], total)
    assert set(B.SOURCES) <= set(b.series)
    # the stated bound (docs/dda-alpha.md): rms of total - sum
    assert b.stats("interaction")[0] <= B.INTERACTION_RMS_DEG
    # and the budget explains something: the sum follows the total
    assert b.stats("sum")[0] > 0.5 * b.stats("total")[0]


def test_the_switches_change_what_they_say():
    _, b = _budget()
    # the machine sources are measured on a machine that computes: a source switched on alone
    # moves alpha by at least one of its increments somewhere
    inc = ALPHA_INC_DEG
    moved = [k for k in B.MACHINE_SOURCES if b.stats(f"alone:{k}")[1] >= inc * 0.99]
    assert "products" in moved and "divider" in moved
    # the weight loop is slow (tau 1800 s): a second of it moves nothing
    assert b.stats("weight") == (0.0, 0.0)
    # the equations' shares come from the float twin, not from the machine
    assert b.stats("fit")[0] > 0


@pytest.mark.parametrize("key", ["products", "followers", "divider", "servo", "weight", "ad",
                                 "word"])
def test_each_source_has_a_switch(key):
    prog = machine("dda").program(appendix_fit())
    patch, cp = prog.patch(None)
    slots = {u.name: u.slot for u in cp.units}
    sw = B._switches(f"off:{key}", slots, patch)
    assert sw.exact or sw.prop or sw.off or sw.exact_channels or sw.y0
    # "only:" switches off every other source and leaves this one on
    rest = B._switches(f"only:{key}", slots, patch)
    assert not (sw.exact & rest.exact) and not (set(sw.prop) & set(rest.prop))


def test_cli_refuses_a_flight_too_short_to_count(capsys):
    # deferred: the command line only for this test
    from alpha69.cli import main
    assert main(["dda-budget", "--seconds", "0.5", "-o", "unused.md"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--seconds 0.5" in err[0]
