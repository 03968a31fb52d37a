"""The ``alpha69`` command line: one entry point, the top layer of the package (nothing below it
imports it, nor argparse). One module per command family, each in ``_COMMAND_MODULES``, defines
``register(subparsers)``, adding its subcommands with
``parser.set_defaults(func=handler)``; a handler takes the parsed arguments and returns an exit
status. A :class:`alpha69.errors.UserError` becomes one line on stderr and exit status 1; so does
a usage error (argparse's own status would be 2; the README promises 1 for every input error).
Ctrl-C at any point, even while the subcommands are still being imported, is one line and 130.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from alpha69 import __version__
from alpha69.errors import UserError

_COMMAND_MODULES = [
    "alpha69.cli.asm",        # asm, disasm, dda-asm
    "alpha69.cli.exec",       # exec, demo
    "alpha69.cli.docs",       # docs
    "alpha69.cli.world",      # fly, reproduce
    "alpha69.cli.rtl",        # verilog, verilator-build
    "alpha69.cli.run",        # run
    "alpha69.cli.fit",        # fit, dda-alpha
    "alpha69.cli.timing",     # timing
    "alpha69.cli.accuracy",   # accuracy
    "alpha69.cli.compare",    # compare
    "alpha69.cli.dda_budget",  # dda-budget
    "alpha69.cli.gates",      # gates, faults
    "alpha69.cli.upsets",     # upsets, fault-report
    "alpha69.cli.jsbsim",     # jsbsim-fly, jsbsim-aircraft, aircraft, jsbsim-run
    "alpha69.cli.prove",      # prove
    "alpha69.cli.panel",      # panel
    "alpha69.cli.fleet",      # fleet
    "alpha69.cli.debug",      # debug
]


class _Parser(argparse.ArgumentParser):
    """argparse with the project's exit status for a usage error (1, README "Command line")."""

    def error(self, message: str):
        # one line, like every other input error; the usage is one --help away
        self.exit(1, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="alpha69",
        description="Cycle-accurate simulator of the 1969 angle-of-attack computers "
                    "(AFFDL-TR-69-93).")
    parser.add_argument("--version", action="version", version=f"alpha69 {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        # deferred: imported inside main(), so that Ctrl-C while they load is one line too
        importlib.import_module(name).register(sub)
    return parser


# options whose value is a range "LO:HI" that may start with a minus sign, which argparse
# would take for an option: "--vcd-cycles -1:2" is read as "--vcd-cycles=-1:2"
RANGE_OPTIONS = ("--vcd-frames", "--vcd-cycles", "--alpha-range", "--mach-range")
_RANGE = re.compile(r"-[\d.]*[:,]")


def _glue_ranges(argv: list[str]) -> list[str]:
    out: list[str] = []
    for a in argv:
        if out and out[-1] in RANGE_OPTIONS and _RANGE.match(a):
            out[-1] = f"{out[-1]}={a}"
        else:
            out.append(a)
    return out


def main(argv: list[str] | None = None) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(_glue_ranges(list(sys.argv[1:] if argv is None else argv)))
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 1
        return int(args.func(args) or 0)
    except SystemExit as exc:            # argparse: --help (0) or a usage error (1)
        return exc.code if isinstance(exc.code, int) else int(exc.code is not None)
    except UserError as exc:
        print(f"alpha69: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("alpha69: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:                 # `alpha69 ... | head`: the reader has gone
        sys.stderr.close()
        return 0
