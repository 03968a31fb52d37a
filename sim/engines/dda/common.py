"""What the DDA's engines share (report Section V.3): the run result, the load image of a
program, the A/D schedule and the comparison of two runs.

``engine.run(program, cycles=N, ad=[(clock, channel, value), ...], reload={cycle, ...},
records=True, vcd=None)`` runs power-up (cycle 0, the load cycle) plus ``N`` computing cycles on
any engine and returns an :class:`alpha69.sim.engines.base.RunResult` with the same meaning
everywhere:

- ``records``: one ``isa.dda.golden.UnitRecord`` per word time (load cycles included), what the
  RTL's check port shows at the end of each unit's 20 clocks;
- ``state``: ``{"clock", "cycle", "y"[48], "r"[48], "w"[15], "inc"[64], "cp"[64], "da"[8],
  "alarm"}`` at the end (as ``golden.DDA.state()``; ``inc`` decoded to -1/0/+1, ``cp`` the
  check-point flags, the words signed);
- ``da``: at every cycle end, the 8 D/A words (signed);
- ``clocks_per_second``: simulated clocks per second of wall time.

A/D words are written at the first word boundary at or after their clock (``golden.ADSchedule``;
a negative clock is never due), the machine held one clock per word. ``reload``: cycles (numbered
from 0, the power-up cycle) that are load cycles too.

``upsets`` (the engines that declare ``upsets``) mixes two kinds: ``(clock, kind)``, the RTL's
upset inputs (``isa.dda.golden`` "Upsets": kind "y", "r" or "inc"), and ``(clock, target, word,
bit)``, flips of the RTL's state (``rtl.upset_names``' engine form: bit ``bit`` of word ``word``
of ``target``, a ``rtl.state`` target, inverted right after the clock edge that ends clock
``clock``, -1 before the first; a shift register's bit by its position in the register).
Everything that reads the machine after that edge sees the flip: the check port's record of
the word that edge ends (its Y, R and whole word are the shift registers' tails), the D/A words
read at a cycle end; the A/D words written at that boundary replace it.

A variant of the machine (``isa.dda.params.DDAParams``: a longer word, more units) is the
program's (``DDAProgram.params``): every engine runs the machine its program is for, the RTL
engines on the variant's RTL (``rtl.dda.machine_for``), its own build.
"""

from __future__ import annotations

import os
import re
import shutil

import functools

from alpha69.isa.dda.golden import ADSchedule, UnitRecord, check_upsets
from alpha69.isa.dda.tables import (DA_NONE, REPORT, DDAParams, DDAProgram, decode_increment,
                                    signed, unsigned)
from alpha69.rtl.dda import machine_for
from alpha69.rtl.state import targets
from alpha69.sim.engines.base import RunResult, check_flips

__all__ = ["load_image", "schedule", "first_difference", "check_cycles", "ROM_SELECT",
           "record_from_fields", "CYCLE_LOADS", "rename_dollar_vars", "split_upsets",
           "upset_targets"]

# load_sel values of the RTL's load port (rtl/dda/memory.py ROMS)
ROM_SELECT = {"program": 0, "scale": 1, "y0": 2, "r0": 3, "w0": 4, "da_map": 5}
CYCLE_LOADS = 1           # the power-up load cycle before the ``cycles`` computing ones


@functools.lru_cache(maxsize=None)
def upset_targets(params: DDAParams = REPORT) -> dict:
    """The registers and memories of the DDA's RTL a flip can invert, by name."""
    return {t.name: t for t in targets(machine_for(params))}


def split_upsets(upsets, params: DDAParams = REPORT
                 ) -> tuple[list[tuple[int, str]], list[tuple[int, str, int, int]]]:
    """``upsets`` (see the module docstring) as (the upset inputs, sorted and checked; the
    flips, checked and sorted by clock)."""
    upsets = list(upsets)
    flips = [u for u in upsets if len(u) != 2]
    return (check_upsets((u for u in upsets if len(u) == 2), params),
            check_flips(upset_targets(params), flips) if flips else [])


def check_cycles(cycles) -> int:
    if cycles is None or int(cycles) < 0:
        raise ValueError("give cycles >= 0 (computing cycles after the power-up load cycle)")
    return int(cycles)


def load_image(program: DDAProgram) -> list[tuple[int, int, int]]:
    """``(load_sel, address, data)`` writes that load ``program`` through the load port."""
    program.check()
    p = program.params
    out = []
    for name in ("program", "scale", "y0", "r0", "w0"):
        sel = ROM_SELECT[name]
        out += [(sel, a, unsigned(v, p) if name != "program" else v)
                for a, v in enumerate(getattr(program, name))]
    for j, u in enumerate(program.da_map):
        out.append((ROM_SELECT["da_map"], j, 0 if u == DA_NONE else 1 << p.inc_addr_bits | u))
    return out


def schedule(ad, params: DDAParams = REPORT) -> ADSchedule:
    return ad if isinstance(ad, ADSchedule) else ADSchedule(ad or [], params)


def record_from_fields(cycle, unit, y, r, dz, y_overflow, lost, w, ch_dz, load, checked, cp,
                       ch_cp, params: DDAParams = REPORT) -> UnitRecord:
    """A UnitRecord from the check port's raw fields (unsigned words, two-bit codes)."""
    p = params
    return UnitRecord(cycle, unit, signed(y, p), signed(r, p), decode_increment(dz),
                      bool(y_overflow), bool(lost), signed(w, p), decode_increment(ch_dz),
                      bool(load), bool(checked), bool(cp), bool(ch_cp))


def rename_dollar_vars(path: str) -> None:
    """Amaranth's generated names (``$1``, ``first$3``) reach both simulators' VCDs; a name
    starting with ``$`` is rejected by pyvcd and some viewers: rename those ``_1`` in the header
    (the value changes are copied unchanged)."""
    tmp = path + ".tmp"
    with open(path, "rb") as src, open(tmp, "wb") as dst:
        while True:
            line = src.readline()
            if not line:
                break
            dst.write(re.sub(rb"^(\s*\$var \S+ \d+ \S+ )\$", rb"\1_", line))
            if line.startswith(b"$enddefinitions"):
                shutil.copyfileobj(src, dst, 1 << 20)
                break
    os.replace(tmp, path)


def first_difference(expected: RunResult, got: RunResult) -> str | None:
    """None when records, final states and D/A words agree; else the first difference."""
    for i, (e, g) in enumerate(zip(expected.records, got.records)):
        if e != g:
            return f"record {i} differs:\n  {expected.engine}: {e}\n  {got.engine}: {g}"
    if len(expected.records) != len(got.records):
        return f"record counts differ ({len(expected.records)} vs {len(got.records)})"
    if expected.state != got.state:
        keys = [k for k in expected.state if expected.state[k] != got.state.get(k)]
        return "final state differs in " + ", ".join(
            f"{k}:\n  {expected.engine}: {expected.state[k]}\n  {got.engine}: {got.state.get(k)}"
            for k in keys)
    if expected.da != got.da:
        k = next(i for i, (a, b) in enumerate(zip(expected.da + [None], got.da + [None]))
                 if a != b)
        return f"D/A words differ at cycle end {k}: {expected.da[k:k + 1]} vs {got.da[k:k + 1]}"
    return None
