"""Shared test set-up: hypothesis profiles and the engines of both machines, one fixture per
machine x engine.

Profiles: ``ci`` (default; derandomized, so a CI run is reproducible) and ``long`` (ten times the
examples, random); choose with the environment variable HYPOTHESIS_PROFILE. An engine that
builds (Verilator, gates) is built once per test session before any example's time counts (and
cached on disk between sessions, ``alpha69.buildcache``).
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, settings

from lockstep import engine_of

_COMMON = dict(deadline=None, print_blob=True,
               suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("ci", derandomize=True, **_COMMON)
settings.register_profile("long", max_examples=1000, **_COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

RTL = ("amaranth", "verilator")


@pytest.fixture(scope="session")
def verilator_engine():
    return engine_of("wnc", "verilator")


@pytest.fixture(scope="session")
def amaranth_engine():
    return engine_of("wnc", "amaranth")


@pytest.fixture(scope="session")
def dda_verilator():
    return engine_of("dda", "verilator")


@pytest.fixture(scope="session", params=RTL)
def rtl_engine(request):
    """The WNC's scenarios run once on each RTL engine."""
    return engine_of("wnc", request.param)


@pytest.fixture(scope="session", params=RTL)
def dda_rtl_engine(request):
    """The DDA's scenarios run once on each RTL engine."""
    return engine_of("dda", request.param)


@pytest.fixture
def fifo(tmp_path):
    p = tmp_path / "fifo"
    os.mkfifo(p)
    return p
