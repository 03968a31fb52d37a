"""The compilers' commands: ``alpha69 asm`` and ``alpha69 disasm`` (the whole-number computer's
assembler, docs/assembly.md) and ``alpha69 dda-asm`` (the DDA's patch compiler,
docs/dda-patch.md). No output may be one of the command's inputs or another of its outputs."""

from __future__ import annotations

import argparse
import sys

from alpha69.files import OutputSet, check_writable

__all__ = ["register"]


def _asm(args: argparse.Namespace) -> int:
    # deferred: the compilers are imported when a command runs, not when the parser is built
    from alpha69.asm.wnc.assembler import assemble_file
    from alpha69.asm.wnc.hexfile import format_hex
    from alpha69.asm.wnc.listing import describe_word, listing
    outputs = OutputSet(inputs=[args.source])   # both checked first; both written, or neither
    rom = outputs.add(args.output)
    lst = outputs.add(args.listing) if args.listing else None
    image = assemble_file(args.source)
    comments = {a: describe_word(image, a).strip() for a in range(len(image.rom))
                if image.words[a] is not None}
    with outputs:
        _stage_text(rom, format_hex(image, comments))
        if lst is not None:
            _stage_text(lst, listing(image))
    print(f"{args.output}: {image.usage()}")
    if args.verbose:
        for note in image.notes:
            print(note)
    return 0


def _stage_text(out, text: str) -> None:
    with open(out.stage(), "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def _disasm(args: argparse.Namespace) -> int:
    # deferred: as in _asm
    from alpha69.asm.wnc.disasm import disassemble
    from alpha69.asm.wnc.hexfile import read_hex
    out = check_writable(args.output, inputs=[args.rom]) if args.output else None
    image = read_hex(args.rom)
    text = disassemble(image, hints=not args.no_hints, title=f"disassembled by alpha69 from "
                                                           f"{args.rom}")
    if out is not None:
        out.write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def _dda_asm(args: argparse.Namespace) -> int:
    # deferred: as in _asm
    from alpha69.asm.dda.image import format_image
    from alpha69.asm.dda.listing import patch_listing
    from alpha69.asm.dda.patch import assemble_patch_file
    outputs = OutputSet(inputs=[args.patch])    # both checked first; both written, or neither
    img = outputs.add(args.output)
    lst = outputs.add(args.listing) if args.listing else None
    compiled = assemble_patch_file(args.patch)
    with outputs:
        _stage_text(img, format_image(compiled.program))
        if lst is not None:
            _stage_text(lst, patch_listing(compiled))
    print(f"{args.output}: {compiled.usage()}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser("asm", help="assemble whole-number computer source into a ROM file",
                              description="Assemble WNC source (docs/assembly.md) into a "
                                          "$readmemh ROM file that also carries the symbols.")
    p.add_argument("source", metavar="SOURCE", help="assembly source file (.s)")
    p.add_argument("-o", "--output", metavar="ROM.hex", required=True, help="ROM file to write")
    p.add_argument("--listing", metavar="FILE", help="also write a listing")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="also print the quantization of every .fix constant")
    p.set_defaults(func=_asm)

    p = subparsers.add_parser("disasm", help="disassemble a ROM file into source",
                              description="Disassemble a ROM file into source that reassembles "
                                          "to the identical ROM.")
    p.add_argument("rom", metavar="ROM.hex", help="ROM file ($readmemh format)")
    p.add_argument("-o", "--output", metavar="FILE", help="write the source here (default stdout)")
    p.add_argument("--no-hints", action="store_true",
                   help="ignore the symbols and word roles the ROM file carries")
    p.set_defaults(func=_disasm)

    p = subparsers.add_parser("dda-asm", help="compile a DDA patch into a DDA image file",
                              description="Compile a DDA patch (docs/dda-patch.md) into an image "
                                          "file holding the DDA's program, scale constants, "
                                          "initial conditions and D/A map.")
    p.add_argument("patch", metavar="PATCH", help="patch source file (.dda)")
    p.add_argument("-o", "--output", metavar="IMAGE", required=True, help="image file to write")
    p.add_argument("--listing", metavar="FILE", help="also write a listing")
    p.set_defaults(func=_dda_asm)
