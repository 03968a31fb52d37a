"""Stepping sessions: either machine of report Section V loaded with a program, stopped at a
clock and advanced by clock, by step (a WNC instruction, a DDA unit), by cycle (the WNC's 20 ms
frame, the DDA's 960-clock cycle) or by 20 ms, its state read and written, A/D words fed as it
goes and upsets made in the ``--inject`` language: what the debugger (``sim/debug``,
``alpha69 debug``) and the front panel (``sim/panel``, ``alpha69 panel``) run on.

``open_session(machine, engine, program, ...)`` makes one (``machine`` "wnc" or "dda"; engine
"golden", "amaranth" or "verilator"; the gate engine is refused with the engines that can);
``alpha.AlphaLink`` drives one with a flight's samples (the alpha program's A/D words in, alpha
out). The API is in ``base.Session``; docs/debug.md describes both.
"""

from __future__ import annotations

import importlib

from alpha69.errors import UserError, clip

__all__ = ["open_session", "ENGINES", "engines_of"]

# machine -> engine -> "module:Class" (the module under alpha69.sim.session)
ENGINES = {"wnc": {"golden": "wnc:GoldenWNC", "amaranth": "wnc_amaranth:AmaranthWNC",
                   "verilator": "wnc_verilator:VerilatorWNC"},
           "dda": {"golden": "dda:GoldenDDA", "amaranth": "dda_amaranth:AmaranthDDA",
                   "verilator": "dda_verilator:VerilatorDDA"}}
# why the gate-level engine has no session
GATES = ("the gate netlist runs whole flights on the lane engine and has no stepping session "
         "(its registers are cells of a netlist, not the design's named registers)")


def engines_of(machine: str) -> list[str]:
    """The engines that have a session on ``machine``."""
    return list(ENGINES.get(machine, {}))


def session_class(machine: str, engine: str):
    if machine not in ENGINES:
        raise UserError(f"no machine {clip(machine)!r}: {' or '.join(ENGINES)}")
    table = ENGINES[machine]
    if engine not in table:
        can = ", ".join(f"--engine {e}" for e in table)
        why = GATES if engine == "gates" else f"no engine {clip(engine)!r}"
        raise UserError(f"a {machine.upper()} session runs on {can}: {why}")
    module, cls = table[engine].split(":")
    # deferred: an engine's session imports its simulator (Amaranth, the Verilator build)
    return getattr(importlib.import_module(f"alpha69.sim.session.{module}"), cls)


def open_session(machine: str, engine: str, program, scratch=None, image=None,
                 progress=None):
    """A session of ``machine`` on ``engine`` at clock 0 with ``program`` loaded: the WNC's ROM
    words (``image``: its ``asm.wnc.image.Image``, for the names of words; ``scratch``: the
    scratchpad at power-up), the DDA's ``isa.dda.tables.DDAProgram``. ``progress``: one line
    per build step (a first Verilator build takes half a minute)."""
    cls = session_class(machine, engine)
    kwargs = {"progress": progress} if engine == "verilator" else {}
    if machine == "wnc":
        return cls(program, scratch, image, **kwargs)
    return cls(program, **kwargs)
