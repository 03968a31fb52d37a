"""Shared test set-up: hypothesis profiles and the engines of the whole-number computer.

Profiles: ``ci`` (default; derandomized, so a CI run is reproducible) and ``long`` (ten times the
examples, random); choose with the environment variable HYPOTHESIS_PROFILE. The Verilator engine is
built once per test session (and cached on disk between sessions, ``sim/engines/wnc_verilator.py``).
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

_COMMON = dict(deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("ci", derandomize=True, **_COMMON)
settings.register_profile("long", max_examples=1000, **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))



@pytest.fixture(scope="session")
def verilator_engine():
    from alpha69.sim.engines import get_engine
    from alpha69.sim.engines.wnc.verilator import build
    build()                      # build (or find) once per session, before any test times out
    return get_engine("verilator")


@pytest.fixture(scope="session")
def amaranth_engine():
    from alpha69.sim.engines import get_engine
    return get_engine("amaranth")


@pytest.fixture(scope="session", params=["amaranth", "verilator"])
def rtl_engine(request):
    """The scenario tests run once on each RTL engine."""
    return request.getfixturevalue(f"{request.param}_engine")
