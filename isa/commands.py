"""CLI subcommands of the machine itself: `exec` (run a ROM image) and `docs` (regenerate the
generated tables of the docs)."""

from __future__ import annotations

import argparse
from pathlib import Path

from alpha69 import argtypes
from alpha69.errors import UserError

from . import fixed
from .tables import FRAME_CLOCKS, INDEX_ADDR, SCRATCH_WORDS

ENGINES = ("golden", "amaranth", "verilator", "gates")


def register(sub) -> None:
    p = sub.add_parser("exec", help="run a ROM image on the golden model or the RTL",
                       description="Run a ROM image ($readmemh hex, as `alpha69 asm` writes it) "
                                   "from reset and print the final state.")
    p.add_argument("rom", help="ROM image (.hex)")
    lim = p.add_mutually_exclusive_group()
    lim.add_argument("--clocks", type=argtypes.count,
                     help="clocks to run, at least 1 (default: one 20 ms frame)")
    lim.add_argument("--frames", type=argtypes.count, help="20 ms frames to run, at least 1")
    lim.add_argument("--instructions", type=argtypes.count,
                     help="instructions to retire, at least 1")
    p.add_argument("--engine", choices=ENGINES, default="golden",
                   help=argtypes.ENGINE_HELP + " (default: golden)")
    p.add_argument("--trace", action="store_true", help="print every retired instruction")
    p.add_argument("--set", action="append", default=[], metavar="WORD=VALUE",
                   help="initial scratchpad word (address or symbol) = integer; repeatable")
    p.add_argument("--vcd", metavar="FILE.vcd",
                   help="write a waveform (RTL engines only; 500 ns a clock, report names; the "
                        "DDA 200 ns)")
    p.add_argument("--machine", choices=("wnc", "dda"), default="wnc",
                   help="wnc: ROM image of the whole-number computer (default); dda: DDA image "
                        "(alpha69 patch output), run from power-up")
    p.add_argument("--cycles", type=argtypes.count,
                   help="DDA: computing cycles after the power-up cycle (default 100)")
    p.set_defaults(func=cmd_exec)

    p = sub.add_parser("demo", help="assemble and run the embedded example program",
                       description="Assemble an example from firmware/examples (default "
                                   "poly.s), print its listing, run it for one 20 ms frame on "
                                   "the golden model and print the final state and clocks.")
    p.add_argument("--example", default="poly.s", help="example file name (default poly.s)")
    p.add_argument("--engine", choices=ENGINES, default="golden",
                   help=argtypes.ENGINE_HELP + " (default: golden)")
    p.add_argument("--set", action="append", default=None, metavar="WORD=VALUE",
                   help="initial scratchpad word (default for poly.s: ALPHA=0.5 in Q15)")
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("docs", help="regenerate the generated tables in docs/",
                       description="Regenerate the tables of docs/isa.md that are generated from "
                                   "isa/tables.py (instruction fields, orders and clocks, phases), "
                                   "between their BEGIN/END markers; the text around them is "
                                   "left alone.")
    p.add_argument("--root", default=".", help="repository root (default: current directory)")
    p.set_defaults(func=cmd_docs)


def _initial_scratch(image, settings: list[str]) -> list[int]:
    from alpha69.files import clip, describe_number
    scratch = [0] * SCRATCH_WORDS
    symbols = {n: s for n, s in image.symbols.items() if s.kind == "scratch"}
    for item in settings:
        name, sep, value = item.partition("=")
        shown = repr(clip(item))
        if not sep:
            raise UserError(f"--set {shown}: expected WORD=VALUE")
        try:
            addr = int(name, 0)
        except ValueError:
            if name not in symbols:
                raise UserError(f"--set {shown}: no scratchpad symbol {clip(name)!r} in the "
                                "image")
            addr = int(symbols[name].value)
        try:
            v = int(value, 0)
        except ValueError:
            raise UserError(f"--set {shown}: {clip(value)!r} is not an integer")
        if not 0 <= addr < SCRATCH_WORDS:
            raise UserError(f"--set {shown}: address {describe_number(addr)} is not a "
                            "scratchpad word (0..30)")
        if not fixed.MIN <= v <= fixed.MASK:
            raise UserError(f"--set {shown}: {describe_number(v)} does not fit in a 16-bit word")
        scratch[addr] = v & fixed.MASK
    return scratch


def _run(engine: str, rom, scratch, limits: dict, vcd: str | None):
    if engine == "golden" and vcd is None:
        from .golden import Machine
        m = Machine(rom, scratch)
        trace = m.run(**limits)
        return trace, m.state()
    if engine == "golden":
        raise UserError("--vcd needs an RTL engine (--engine amaranth or verilator)")
    try:
        from alpha69.sim.engines import get_engine
    except ImportError as exc:
        raise UserError(f"engine {engine!r} is not available: {exc}")
    if engine == "verilator":              # the first build takes a while: show it
        from alpha69.progress import progress
        from alpha69.sim.engines.wnc_verilator import build
        try:
            with progress("Verilator build") as bar:
                build(trace=vcd is not None, progress=bar.line)
        except RuntimeError as exc:
            raise UserError(str(exc)) from None
    if engine == "gates":                  # synthesis and build, each cached, take a while too
        from alpha69.progress import progress
        from alpha69.sim.engines.gates import gates_library
        try:
            with progress("gate-level build") as bar:
                gates_library("wnc", trace=vcd is not None, progress=bar.line)
        except RuntimeError as exc:
            raise UserError(str(exc)) from None
    result = get_engine(engine).run(rom, scratch, vcd=vcd, **limits)
    return result.trace, result.state


def cmd_exec(args: argparse.Namespace) -> int:
    if getattr(args, "machine", "wnc") == "dda":
        from .dda.commands import exec_dda
        return exec_dda(args)
    if getattr(args, "cycles", None) is not None:
        raise UserError("--cycles is for the DDA (--machine dda)")
    from alpha69.asm.hexfile import read_hex
    if args.vcd and args.engine == "golden":
        raise UserError("--vcd needs an RTL engine (--engine amaranth or verilator)")
    if args.vcd:
        from alpha69.files import check_writable
        check_writable(args.vcd)                # before the run
    image = read_hex(args.rom)
    scratch = _initial_scratch(image, args.set)
    limits = {"clocks": args.clocks, "frames": args.frames, "instructions": args.instructions}
    limits = {k: v for k, v in limits.items() if v is not None} or {"clocks": FRAME_CLOCKS}
    trace, state = _run(args.engine, image.rom, scratch, limits, args.vcd)
    if args.trace:
        print("    clock +clk  pc  word  instruction      registers afterwards")
        for rec in trace:
            print(rec.line())
    print(format_state(state, image, len([r for r in trace if r.kind == "retire"])))
    return 0


def format_state(state: dict, image=None, retired: int | None = None) -> str:
    names = {}
    if image is not None:
        for n, s in image.symbols.items():
            if s.kind == "scratch":
                names.setdefault(int(s.value), n)
    names.setdefault(INDEX_ADDR, "INDEX")
    a, mq = state["a"], state["mq"]
    lines = [f"clock {state['clock']} ({state['clock'] / 2000:.3f} ms)"
             + (f", {retired} instructions retired" if retired is not None else ""),
             f"PC  {state['pc']:03o} (octal)",
             f"A   {a:04x}  {fixed.signed(a):>6}  {fixed.from_fixed(a, 15):+.6f} (Q15)",
             f"MQ  {mq:04x}  {fixed.signed(mq):>6}",
             "scratchpad (nonzero words):"]
    for addr, w in enumerate(state["mem"]):
        if w or addr == INDEX_ADDR:
            label = names.get(addr, "")
            lines.append(f"  {addr:>2} {label:<10} {w:04x}  {fixed.signed(w):>6}  "
                         f"{fixed.from_fixed(w, 15):+.6f}")
    return "\n".join(lines)


def doc_sections() -> dict:
    """Each generated document and its sections: the machines' reference tables and the DDA's
    measured classic programs."""
    from alpha69.firmware.classic import measured_markdown
    from .dda.docgen import SECTIONS as DDA_SECTIONS
    from .docgen import SECTIONS
    return {"isa.md": SECTIONS, "dda.md": {**DDA_SECTIONS, "dda_measured": measured_markdown}}


def cmd_docs(args: argparse.Namespace) -> int:
    from .docgen import update
    for name, sections in doc_sections().items():
        path = Path(args.root) / "docs" / name
        if not path.exists():
            raise UserError(f"{path}: no such file (run from the repository root or give --root)")
        print(f"{path}: {'updated' if update(path, sections) else 'up to date'}")
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from alpha69 import firmware
    from alpha69.asm.assembler import assemble_file
    from alpha69.asm.listing import listing
    try:
        path = firmware.source(f"examples/{args.example}")
    except FileNotFoundError as exc:
        names = ", ".join(p.name for p in firmware.examples())
        raise UserError(f"{exc}; examples: {names}")
    image = assemble_file(path)
    print(listing(image))
    print(image.usage())
    settings = args.set if args.set is not None else (
        ["ALPHA=16384"] if args.example == "poly.s" else [])
    scratch = _initial_scratch(image, settings)
    trace, state = _run(args.engine, image.rom, scratch, {"frames": 1}, None)
    retired = [r for r in trace if r.kind == "retire"]
    busy = next((r.clock for r in retired if _is_idle(r)), None)
    print()
    print(format_state(state, image, len(retired)))
    if busy is not None:
        print(f"work done by clock {busy} ({busy / 2000:.3f} ms of the 20 ms frame), "
              "then the idle loop")
    return 0


def _is_idle(rec) -> bool:
    """A jump to itself: the idle loop that waits for the real-time interrupt."""
    from .tables import Order, decode, is_extended
    d = decode(rec.word)
    return d.order == Order.JMP and is_extended(rec.word) and rec.ext == rec.pc and not d.index
