"""``alpha69 exec --machine dda IMAGE``: run a DDA image (``asm.patch_image``, what ``alpha69
patch`` writes) from power-up on any engine and print the final state (report Section V.3).

The run is the power-up load cycle plus ``--cycles`` computing cycles (192 us each). The summary
shows the D/A words, then every unit the program uses (Y, R, its last increment) and every A/D
channel's whole word; ``--trace`` prints every unit record first (load cycles included).
"""

from __future__ import annotations

import argparse

from alpha69.errors import UserError

from .tables import (CHANNEL_BASE, CHANNELS, CLOCK_HZ, CYCLE_CLOCKS, DA_NONE, UNITS, DDAProgram,
                     decode_program_word, is_servo)

__all__ = ["exec_dda", "format_dda_state", "DEFAULT_CYCLES"]

DEFAULT_CYCLES = 100          # 19.2 ms of machine time


def exec_dda(args: argparse.Namespace) -> int:
    from alpha69.asm.patch_image import read_image
    for flag in ("clocks", "frames", "instructions"):
        if getattr(args, flag, None) is not None:
            raise UserError(f"--{flag} is for the whole-number computer; the DDA runs --cycles")
    if getattr(args, "set", None):
        raise UserError("--set is for the whole-number computer's scratchpad")
    if args.vcd and args.engine == "golden":
        raise UserError("--vcd needs an RTL engine (--engine amaranth or verilator)")
    if args.vcd:
        from alpha69.files import check_writable
        check_writable(args.vcd)                # before the run
    program = read_image(args.rom)
    cycles = DEFAULT_CYCLES if args.cycles is None else args.cycles
    from alpha69.sim.engines import get_engine
    if args.engine == "verilator":              # the first build takes a while: show it
        from alpha69.progress import progress
        from alpha69.sim.engines.dda_verilator import build
        try:
            with progress("Verilator build") as bar:
                build(trace=args.vcd is not None, progress=bar.line)
        except RuntimeError as exc:
            raise UserError(str(exc)) from None
    result = get_engine(args.engine, machine="dda").run(program, cycles=cycles,
                                                         records=args.trace, vcd=args.vcd)
    if args.trace:
        print("cycle unit        Y        R  dz  flags")
        for r in result.records:
            flags = " ".join(n for n, on in (("load", r.load), ("overflow", r.y_overflow),
                                             ("lost", r.lost)) if on)
            ch = f"  ch{r.unit} W={r.w} inc={r.ch_dz:+d}" if r.unit < CHANNELS and not r.load \
                else ""
            print(f"{r.cycle:5d} {program.name_of(r.unit):>4s} {r.y:8d} {r.r:8d} {r.dz:+3d}  "
                  f"{flags}{ch}")
    print(format_dda_state(result.state, program))
    return 0


def format_dda_state(state: dict, program: DDAProgram) -> str:
    clock = state["clock"]
    lines = [f"clock {clock} ({clock / CLOCK_HZ * 1e3:.3f} ms), {state['cycle']} cycles "
             f"({clock // CYCLE_CLOCKS - 1} computing), alarm: {'YES' if state['alarm'] else 'no'}"]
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
