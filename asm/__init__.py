"""The whole-number computer's assembler and disassembler (language: docs/assembly.md).

- :func:`assemble_text` / :func:`assemble_file`: source -> :class:`Image` (ROM words, symbols,
  I/O words, per-word source and role); errors are :class:`AsmError` (file:line:column).
- :func:`write_hex` / :func:`read_hex`: the ``$readmemh`` ROM file, symbols in comment lines.
- :func:`listing`: the assembly listing; :func:`disassemble`: image -> source that reassembles to
  the identical ROM.
"""

from alpha69.asm.wnc.assembler import (assemble_file, assemble_text, fix_quantize, join_constant,
                                       split_constant)
from alpha69.asm.wnc.disasm import disassemble
from alpha69.asm.wnc.hexfile import format_hex, parse_hex, read_hex, write_hex
from alpha69.asm.wnc.image import Image, SourceLoc, Symbol, WordInfo
from alpha69.asm.lexer import AsmError
from alpha69.asm.wnc.listing import listing

__all__ = ["assemble_text", "assemble_file", "AsmError", "Image", "Symbol", "WordInfo",
           "SourceLoc", "write_hex", "read_hex", "format_hex", "parse_hex", "listing",
           "disassemble", "split_constant", "join_constant", "fix_quantize"]
