"""``alpha69 exec`` (run a program image on any engine of any machine from power-up and print its
final state) and ``alpha69 demo`` (assemble and run an example of the whole-number computer).

A machine's own options (the WNC's ``--clocks``/``--frames``/``--instructions``/``--set``, the
DDA's ``--cycles``/``--events``) are refused on another; an image of the other machine is
refused with the ``--machine`` that runs it.
"""

from __future__ import annotations

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import check_writable
from alpha69.progress import progress
from alpha69.sim.machines import NAMES, machine as descriptor

__all__ = ["register", "cmd_exec", "cmd_demo"]


def register(sub) -> None:
    p = sub.add_parser("exec", help="run a program image on the golden model or the RTL",
                       description="Run a program image from power-up and print the final "
                                   "state: a ROM file of the whole-number computer ($readmemh "
                                   "hex, as `alpha69 asm` writes it), or with --machine dda a DDA "
                                   "image (as `alpha69 dda-asm` writes it).")
    p.add_argument("rom", metavar="IMAGE", help="ROM file (.hex) or, with --machine dda, DDA image")
    lim = p.add_mutually_exclusive_group()
    lim.add_argument("--clocks", type=options.count,
                     help="WNC: clocks to run, at least 1 (default: one 20 ms frame)")
    lim.add_argument("--frames", type=options.count,
                     help="WNC: 20 ms frames to run, at least 1")
    lim.add_argument("--instructions", type=options.count,
                     help="WNC: instructions to retire, at least 1")
    options.add_engine(p, default="golden")
    p.add_argument("--trace", action="store_true",
                   help="print every record first: on the WNC every retired instruction (clock, "
                        "clocks it took, PC, word, the registers after it); on the DDA every "
                        "unit's word time (cycle, unit, Y, R, its increment and flags: load, "
                        "overflow, checked, cp; an A/D channel's whole word; docs/dda.md)")
    p.add_argument("--set", action="append", default=[], metavar="WORD=VALUE",
                   help="WNC: initial scratchpad word (address or symbol) = integer; repeatable")
    p.add_argument("--vcd", metavar="FILE.vcd",
                   help="write a waveform (RTL engines only; real time: 500 ns a WNC clock, "
                        "200 ns a DDA clock; the report's names)")
    options.add_machine(p, "the machine the image is for")
    p.add_argument("--cycles", type=options.count,
                   help="DDA: computing cycles after the power-up cycle (default 100)")
    p.add_argument("--events", metavar="FILE",
                   help="DDA: A/D words and reload cycles, one a line: 'ad CLOCK CHANNEL WORD', "
                        "'reload CYCLE' (docs/dda.md, 'Running an image')")
    p.set_defaults(func=cmd_exec)

    p = sub.add_parser("demo", help="assemble and run the embedded example program",
                       description="Assemble an example from firmware/wnc/examples (default "
                                   "poly.s), print its listing, run it for one 20 ms frame on "
                                   "the golden model and print the final state and clocks.")
    p.add_argument("--example", default="poly.s", help="example file name (default poly.s)")
    options.add_engine(p, default="golden")
    p.add_argument("--set", action="append", default=None, metavar="WORD=VALUE",
                   help="initial scratchpad word (default for poly.s: ALPHA=0.5 in Q15)")
    p.set_defaults(func=cmd_demo)


def _given(args, dest) -> bool:
    return getattr(args, dest, None) not in (None, [], False)


def _check_options(args, machine) -> None:
    for other in (descriptor(n) for n in NAMES if n != machine.name):
        for dest, flag in other.exec_options.items():
            if dest not in machine.exec_options and _given(args, dest):
                raise UserError(f"{flag} is for {other.title} (--machine {other.name}); "
                                f"{machine.title} runs {', '.join(machine.exec_options.values())}")


def _load(machine, path: str):
    """The image, or, for another machine's image, the hint to say which machine."""
    try:
        return machine.load_image(path)
    except UserError:
        for other in (descriptor(n) for n in NAMES if n != machine.name):
            if other.recognises(path):
                raise UserError(f"this is a {other.image_kind}, for {other.title}; "
                                f"{machine.title} runs a {machine.image_kind}: pass --machine "
                                f"{other.name}", file=path) from None
        raise


def _prepare(engine, trace: bool) -> None:
    try:
        with progress(f"{engine.name} build") as bar:       # the first build takes a while
            engine.prepare(progress=bar.line, trace=trace)
    except RuntimeError as exc:                 # Verilator or Yosys missing or failing
        raise UserError(str(exc)) from None


def cmd_exec(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    machine = descriptor(args.machine)
    _check_options(args, machine)
    engine = machine.engine(args.engine)
    if args.vcd:
        machine.require(engine, "vcd", "--vcd")
        vcd_out = check_writable(args.vcd, ".vcd", inputs=[args.rom])   # before the run
    image = _load(machine, args.rom)
    run_args = machine.run_arguments(args, image)
    _prepare(engine, bool(args.vcd))
    if args.vcd:
        with vcd_out.writing() as tmp:
            result = engine.run(**run_args, vcd=str(tmp))
    else:
        result = engine.run(**run_args)
    if args.trace:
        print(machine.format_records(result.records, image))
    print(machine.format_state(result.state, image, result.records))
    return 0


def cmd_demo(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.asm.wnc.assembler import assemble_file
    from alpha69.asm.wnc.listing import listing
    from alpha69.firmware.wnc import examples, source
    from alpha69.sim.machines.wnc.exec_image import initial_scratch, is_idle
    wnc = descriptor("wnc")
    try:
        path = source(f"examples/{args.example}")
    except FileNotFoundError as exc:
        names = ", ".join(p.name for p in examples())
        raise UserError(f"{exc}; examples: {names}")
    image = assemble_file(path)
    print(listing(image))
    print(image.usage())
    settings = args.set if args.set is not None else (
        ["ALPHA=16384"] if args.example == "poly.s" else [])
    engine = wnc.engine(args.engine)
    _prepare(engine, False)
    result = engine.run(image.rom, initial_scratch(image, settings), frames=1)
    retired = [r for r in result.records if r.kind == "retire"]
    busy = next((r.clock for r in retired if is_idle(r)), None)
    print()
    print(wnc.format_state(result.state, image, result.records))
    if busy is not None:
        print(f"work done by clock {busy} ({busy / 2000:.3f} ms of the 20 ms frame), "
              "then the idle loop")
    return 0
