"""Command-line subcommands for the RTL of the machines (report Section V.4, the whole-number
computer, and V.3, the DDA):

- ``alpha69 verilog [--machine wnc|dda] -o build/``: write the Verilog export of ``rtl.wnc.WNC``
  (``wnc.v``) or ``rtl.dda.DDA`` (``dda.v``);
- ``alpha69 verilator-build [--machine wnc|dda]``: build (or find in the cache) the Verilator
  shared library.

The ``exec`` subcommand (``cli/exec.py``) runs programs on any engine.
"""

from __future__ import annotations

import time

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import check_folder
from alpha69.progress import progress

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser("verilog", help="write a machine's Verilog",
                              description="Export a bit-serial machine (Amaranth RTL) as Verilog, "
                                          "module `top`: the whole-number computer (wnc.v) or "
                                          "the DDA (dda.v).")
    options.add_machine(p)
    p.add_argument("-o", "--output", metavar="DIR", default="build",
                   help="folder to write wnc.v or dda.v into (default: build)")
    p.set_defaults(func=_verilog)

    p = subparsers.add_parser("verilator-build",
                              help="build the Verilator simulator of a machine",
                              description="Build the Verilator shared library (cached under "
                                          "build/verilator/<machine>-<hash>/).")
    options.add_machine(p)
    p.add_argument("--trace", action="store_true", help="the variant that can write VCD")
    p.add_argument("-v", "--verbose", action="store_true", help="show Verilator's output")
    p.set_defaults(func=_build)


def _verilog(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.rtl.export import write_verilog
    from alpha69.sim.machines import machine
    t0 = time.perf_counter()
    check_folder(args.output)                   # before the export's seconds of work
    path = write_verilog(args.output, machine(args.machine).rtl)
    print(f"wrote {path} ({time.perf_counter() - t0:.1f} s)")
    return 0


def _build(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.engines.build import build
    from alpha69.sim.machines import machine
    m = machine(args.machine)
    t0 = time.perf_counter()
    try:
        with progress("Verilator build") as bar:
            lib = build(m.rtl, trace=args.trace, verbose=args.verbose, progress=bar.line,
                        fast_symbols=m.engine_class("verilator").fast_symbols)
    except RuntimeError as exc:
        raise UserError(str(exc)) from exc
    print(f"{lib} ({time.perf_counter() - t0:.1f} s)")
    return 0
