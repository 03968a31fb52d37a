"""Command-line subcommands for the RTL of the whole-number computer (report Section V.4):

- ``alpha69 verilog -o build/``: write the Verilog export of ``rtl.wnc.WNC`` (``wnc.v``);
- ``alpha69 verilator-build``: build (or find in the cache) the Verilator shared library.

The ``exec`` subcommand (isa/commands.py) runs ROM files on any engine through
``sim.engines.get_engine``.
"""

from __future__ import annotations

import time

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser("verilog", help="write the whole-number computer's Verilog",
                              description="Export the bit-serial whole-number computer (Amaranth "
                                          "RTL) as Verilog, module `top`.")
    p.add_argument("-o", "--output", metavar="DIR", default="build",
                   help="folder to write wnc.v into (default: build)")
    p.set_defaults(func=_verilog)

    p = subparsers.add_parser("verilator-build",
                              help="build the Verilator simulator of the whole-number computer",
                              description="Build the Verilator shared library (cached under "
                                          "build/verilator/<hash>/).")
    p.add_argument("--trace", action="store_true", help="the variant that can write VCD")
    p.add_argument("-v", "--verbose", action="store_true", help="show Verilator's output")
    p.set_defaults(func=_build)


def _verilog(args) -> int:
    from alpha69.files import check_folder
    from alpha69.rtl.export import write_verilog
    t0 = time.perf_counter()
    check_folder(args.output)                   # before the export's seconds of work
    path = write_verilog(args.output)
    print(f"wrote {path} ({time.perf_counter() - t0:.1f} s)")
    return 0


def _build(args) -> int:
    from alpha69.errors import UserError
    from alpha69.sim.engines.wnc_verilator import build
    t0 = time.perf_counter()
    from alpha69.progress import progress
    try:
        with progress("Verilator build") as bar:
            lib = build(trace=args.trace, verbose=args.verbose, progress=bar.line)
    except RuntimeError as exc:
        raise UserError(str(exc)) from exc
    print(f"{lib} ({time.perf_counter() - t0:.1f} s)")
    return 0
