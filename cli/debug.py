"""``alpha69 debug``: the interactive debugger of either machine (report Section V) on any
engine that has a stepping session (``sim/debug``, docs/debug.md): ``alpha69 debug ROM.hex``,
``alpha69 debug --machine dda IMAGE``, ``-x SCRIPT`` for a script of commands.
"""

from __future__ import annotations

from alpha69.cli import options
from alpha69.progress import progress

__all__ = ["register", "cmd_debug"]


def register(sub) -> None:
    p = sub.add_parser(
        "debug", help="step a machine at the terminal: breakpoints, watches, upsets",
        description="An interactive debugger with the habits of gdb: break ADDR|LABEL, step "
                    "[N] (instructions; DDA: units of 20 clocks), stepi/clock [N], cont, "
                    "watch WORD, print, x, set, frame (to the next 20 ms interrupt), cycle, "
                    "upset SPEC (the --inject language), disasm with source lines, info, help. "
                    "Without a file: the built-in alpha program (WNC) or alpha patch (DDA).")
    p.add_argument("image", nargs="?", metavar="IMAGE",
                   help="WNC: a ROM file (.hex, its .s beside it gives the source lines) or an "
                        "assembler source (.s); DDA: an image or a patch source (.dda)")
    options.add_machine(p, "the machine to debug")
    options.add_engine(p, default="verilator")
    p.add_argument("-x", dest="script", metavar="SCRIPT",
                   help="run the commands of SCRIPT (one a line, # comments), echoed after the "
                        "prompt, then end: exit status 1 if one failed")
    p.set_defaults(func=cmd_debug)


def cmd_debug(args) -> int:
    # deferred: the debugger loads the simulators (the command line starts without them)
    from alpha69.sim.debug.shell import interact, open_debugger, run_script
    with progress(f"{args.engine} session") as bar:     # a first Verilator build: 30 s
        dbg = open_debugger(args.machine, args.image, args.engine, progress=bar.describe)
    if args.script:
        return run_script(dbg, args.script)
    return interact(dbg)
