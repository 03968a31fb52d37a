"""The machines, one descriptor each (``sim.machines.base.Machine``): the one place that says
which machines there are. Everything that works on "a machine" (the closed loop, timing, faults
and campaigns, sweeps, the comparison, the command line) takes a descriptor from here and asks
it; docs/machines.md says how to add a third.

``machine("wnc")`` is the whole-number computer (Section V.4), ``machine("dda")`` the DDA
(Section V.3). ``NAMES`` lists them without importing them (the command line's ``--machine``
choices cost nothing at start-up); ``ENGINE_NAMES`` the engines any of them has.
"""

from __future__ import annotations

import importlib

__all__ = ["NAMES", "TITLES", "ENGINE_NAMES", "machine", "machines", "get_engine"]

# name -> (the module whose MACHINE is its descriptor, what it is, for the help texts)
_TABLE = {"wnc": ("alpha69.sim.machines.wnc", "the whole-number computer"),
          "dda": ("alpha69.sim.machines.dda", "the DDA")}
NAMES = tuple(_TABLE)
TITLES = {name: title for name, (_, title) in _TABLE.items()}
ENGINE_NAMES = ("verilator", "amaranth", "golden", "gates")   # tests check every machine's


def _descriptor(name: str):
    if name not in _TABLE:
        raise ValueError(f"unknown machine {name!r}; choose one of {', '.join(NAMES)}")
    # deferred: a descriptor imports its firmware, engines and the world (start-up time)
    return importlib.import_module(_TABLE[name][0]).MACHINE


def machine(name: str):
    """The descriptor of machine ``name`` (ValueError for an unknown one)."""
    return _descriptor(name)


def machines() -> list:
    return [_descriptor(n) for n in NAMES]


def get_engine(name: str, machine: str = "wnc", **options):
    """Engine ``name`` of ``machine`` (``machine(m).engine(name, **options)``)."""
    return _descriptor(machine).engine(name, **options)
