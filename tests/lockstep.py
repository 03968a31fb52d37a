"""What the tests that run one program on two engines share (written once for both machines):
the engines of a session, and ``agree``: both runs must be the same in every record, the final
state and the D/A words (``Machine.first_difference``), or the failure shows the program.

A case is a dict of ``engine.run``'s arguments for the machine (WNC: ``rom``, ``scratch``,
``clocks``, ``io`` as (clock, address, word) triples, ...; DDA: ``program``, ``cycles``, ``ad``,
``reload``, ``upsets``); ``describe(case)`` is how a failure shows it.
"""

from __future__ import annotations

import functools

from alpha69.isa.wnc.golden import IOSchedule
from alpha69.sim.machines import machine

__all__ = ["engine_of", "agree", "run_case"]


@functools.lru_cache(maxsize=None)
def engine_of(machine_name: str, name: str, **options):
    """The session's engine ``name`` of ``machine_name``, built (or found) once."""
    engine = machine(machine_name).engine(name, **options)
    engine.prepare()
    return engine


def run_case(engine, case: dict, **extra):
    args = {k: v for k, v in case.items() if not k.startswith("_")}
    if engine.machine == "wnc" and "io" in args and not isinstance(args["io"], IOSchedule):
        args["io"] = IOSchedule(list(args["io"]))
    return engine.run(**args, **extra)


def agree(got_engine, case: dict, want_engine=None, describe=repr, **extra):
    """Run ``case`` on ``want_engine`` (default: the machine's golden model) and ``got_engine``
    and require the same run; ``describe(case)``: the program for the failure message."""
    m = machine(got_engine.machine)
    want_engine = want_engine or engine_of(m.name, "golden")
    want = run_case(want_engine, case, **extra)
    got = run_case(got_engine, case, **extra)
    diff = m.first_difference(want, got)
    if diff is not None:
        raise AssertionError(f"{diff}\n{describe(case)}")
    return want
