"""Command-line subcommands for the RTL of the machines (report Section V.4, the whole-number
computer, and V.3, the DDA):

- ``alpha69 verilog [--machine wnc|dda] -o build/``: write the Verilog export of ``rtl.wnc.WNC``
  (``wnc.v``) or ``rtl.dda.DDA`` (``dda.v``);
- ``alpha69 verilator-build [--machine wnc|dda]``: build (or find in the cache) the Verilator
  shared library.

The ``exec`` subcommand (isa/commands.py) runs ROM files on any engine through
``sim.engines.get_engine``.
"""

from __future__ import annotations

import time

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser("verilog", help="write a machine's Verilog",
                              description="Export a bit-serial machine (Amaranth RTL) as Verilog, "
                                          "module `top`: the whole-number computer (wnc.v) or "
                                          "the DDA (dda.v).")
    _machine(p)
    p.add_argument("-o", "--output", metavar="DIR", default="build",
                   help="folder to write wnc.v or dda.v into (default: build)")
    p.set_defaults(func=_verilog)

    p = subparsers.add_parser("verilator-build",
                              help="build the Verilator simulator of a machine",
                              description="Build the Verilator shared library (cached under "
                                          "build/verilator/<machine>-<hash>/).")
    _machine(p)
    p.add_argument("--trace", action="store_true", help="the variant that can write VCD")
    p.add_argument("-v", "--verbose", action="store_true", help="show Verilator's output")
    p.set_defaults(func=_build)


def _machine(p) -> None:
    p.add_argument("--machine", choices=("wnc", "dda"), default="wnc",
                   help="wnc: the whole-number computer (default); dda: the DDA")


def _verilog(args) -> int:
    from alpha69.files import check_folder
    from alpha69.rtl.export import write_verilog
    t0 = time.perf_counter()
    check_folder(args.output)                   # before the export's seconds of work
    path = write_verilog(args.output, machine=getattr(args, "machine", "wnc"))
    print(f"wrote {path} ({time.perf_counter() - t0:.1f} s)")
    return 0


def _build(args) -> int:
    from alpha69.errors import UserError
    from alpha69.sim.engines.build import build
    t0 = time.perf_counter()
    from alpha69.progress import progress
    try:
        with progress("Verilator build") as bar:
            lib = build(getattr(args, "machine", "wnc"), trace=args.trace, verbose=args.verbose,
                        progress=bar.line)
    except RuntimeError as exc:
        raise UserError(str(exc)) from exc
    print(f"{lib} ({time.perf_counter() - t0:.1f} s)")
    return 0
