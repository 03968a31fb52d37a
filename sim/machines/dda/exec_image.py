"""``alpha69 exec --machine dda IMAGE`` (report Section V.3): a DDA image (``alpha69 dda-asm``'s
output) run from power-up: the power-up load cycle plus ``--cycles`` computing cycles (192 us
each), with the A/D words and reload cycles of an ``--events`` file, and the unit records and
final state as text.

The events file (docs/dda.md, "Running an image"), one event a line, ``#`` to the end of a line a
comment::

    ad CLOCK CHANNEL WORD    # A/D channel 0..14 holds WORD (a signed 20-bit count) from the
                             # first word boundary at or after CLOCK
    reload CYCLE             # CYCLE (1 or later) is a load cycle: every register set again

Without an ``ad`` event a channel's A/D register holds 0 (D20).
"""

from __future__ import annotations

from alpha69.asm.dda.image import MAGIC, read_image
from alpha69.errors import UserError, clip
from alpha69.readers import read_text
from alpha69.isa.dda.tables import (CHANNEL_BASE, CHANNELS, CLOCK_HZ, CYCLE_CLOCKS, DA_NONE,
                                    UNITS, WORD_MAX, WORD_MIN, DDAProgram, decode_program_word,
                                    is_servo)

__all__ = ["OPTIONS", "MAGIC", "DEFAULT_CYCLES", "footprint", "load_image", "read_events", "run_arguments",
           "format_records", "format_state"]

DEFAULT_CYCLES = 100          # 19.2 ms of machine time
# what a run keeps in memory a cycle (measured on alpha.dda: 270 B of D/A words; 9.8 kB more
# with --trace, a record a unit)
CYCLE_BYTES = 512
TRACE_CYCLE_BYTES = 12_288
OPTIONS = {"cycles": "--cycles", "events": "--events"}


def load_image(path: str) -> DDAProgram:
    return read_image(path)


def read_events(path: str, cycles: int) -> tuple[list[tuple[int, int, int]], set[int]]:
    """The ``ad`` and ``reload`` events of an events file (see the module docstring)."""
    ad, reload = [], set()
    for n, raw in enumerate(read_text(path, "events file").splitlines(), 1):
        line = raw.split("#", 1)[0].split()
        if not line:
            continue
        err = lambda msg: UserError(msg, file=path, line=n)
        kind, fields = line[0], line[1:]
        try:
            nums = [int(x, 0) for x in fields]
        except ValueError:
            raise err(f"{clip(raw.strip())!r}: the fields of an event are integers") from None
        if kind == "ad":
            if len(nums) != 3:
                raise err("expected 'ad CLOCK CHANNEL WORD'")
            clock, ch, word = nums
            if clock < 0:
                raise err(f"clock {clock} is negative")
            if not 0 <= ch < CHANNELS:
                raise err(f"channel {ch} is not an A/D channel (0..{CHANNELS - 1})")
            if not WORD_MIN <= word <= WORD_MAX:
                raise err(f"word {word} does not fit 20 bits ({WORD_MIN}..{WORD_MAX})")
            ad.append((clock, ch, word))
        elif kind == "reload":
            if len(nums) != 1:
                raise err("expected 'reload CYCLE'")
            if not 1 <= nums[0] <= cycles:
                raise err(f"reload cycle {nums[0]} is not one of the run's computing cycles "
                          f"(1..{cycles})")
            reload.add(nums[0])
        else:
            raise err(f"unknown event {clip(kind)!r} (expected ad or reload)")
    return sorted(ad, key=lambda e: e[0]), reload


def run_arguments(args, program) -> dict:
    cycles = DEFAULT_CYCLES if args.cycles is None else args.cycles
    ad, reload = read_events(args.events, cycles) if args.events else ([], set())
    return {"program": program, "cycles": cycles, "ad": ad, "reload": reload,
            "records": bool(args.trace)}


def footprint(run_args: dict) -> tuple[int, str]:
    """About how many bytes the run keeps, and what it keeps them for."""
    per = TRACE_CYCLE_BYTES if run_args["records"] else CYCLE_BYTES
    what = "its D/A words and trace" if run_args["records"] else "its D/A words"
    return (run_args["cycles"] + 1) * per, f"{what} (about {per} B a cycle)"


def format_records(records, program) -> str:
    """One line a unit record: cycle, unit, Y, R, its increment, its flags (``load``: a load
    cycle's word; ``overflow``: Y overflowed, the alarm; ``checked``: the unit's check point
    set Y to y0; ``cp``: its check-point flag; ``lost``: see D8), and for an A/D channel's word
    its whole word W and increment."""
    lines = ["cycle unit        Y        R  dz  flags"]
    for r in records:
        flags = " ".join(n for n, on in (("load", r.load), ("overflow", r.y_overflow),
                                         ("lost", r.lost), ("checked", r.checked),
                                         ("cp", r.cp)) if on)
        ch = f"  ch{r.unit} W={r.w} inc={r.ch_dz:+d}" if r.unit < CHANNELS and not r.load \
            else ""
        lines.append(f"{r.cycle:5d} {program.name_of(r.unit):>4s} {r.y:8d} {r.r:8d} "
                     f"{r.dz:+3d}  {flags}{ch}")
    return "\n".join(lines)


def format_state(state: dict, program: DDAProgram, records=None) -> str:
    clock = state["clock"]
    lines = [f"clock {clock} ({clock / CLOCK_HZ * 1e3:.3f} ms), {state['cycle']} cycles "
             f"({clock // CYCLE_CLOCKS - 1} computing), alarm: "
             f"{'YES' if state['alarm'] else 'no'}"]
    for j, u in enumerate(program.da_map):
        if u != DA_NONE:
            name = program.da_names.get(j, f"da{j}")
            lines.append(f"  {name:>8s} = {state['da'][j]:8d}   (shows {program.name_of(u)})")
    used = set()
    for u, word in enumerate(program.program):
        d = decode_program_word(word)
        for src in d.values():
            if isinstance(src, tuple):
                used.add(src[0])
        if d["check"] is not None:
            used.add(d["check"])
        if word or program.y0[u] or program.r0[u] or program.scale[u]:
            used.add(u)
    used |= {u for u in program.da_map if u != DA_NONE}
    lines.append("    unit          Y          R  dz")
    for u in sorted(a for a in used if a < UNITS):
        kind = "servo" if is_servo(u) else ""
        lines.append(f"{program.name_of(u):>8s} {state['y'][u]:10d} {state['r'][u]:10d} "
                     f"{state['inc'][u]:+3d}  {kind}".rstrip())
    for c in range(CHANNELS):
        if CHANNEL_BASE + c in used or program.w0[c]:
            lines.append(f"{program.name_of(CHANNEL_BASE + c):>8s} W = {state['w'][c]:d}, "
                         f"last increment {state['inc'][CHANNEL_BASE + c]:+d}")
    return "\n".join(lines)
