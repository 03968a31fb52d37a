"""The compilers, one folder per machine beside what they share (the lexer, the expression
evaluator): ``asm.wnc``, the whole-number computer's assembler and disassembler (language:
docs/assembly.md); ``asm.dda``, the DDA's patch compiler (docs/dda-patch.md). This package
re-exports the assembler's API:

- :func:`assemble_text` / :func:`assemble_file`: source -> :class:`Image` (ROM words, symbols,
  I/O words, per-word source and role); errors are :class:`AsmError` (file:line:column).
- :func:`write_hex` / :func:`read_hex`: the ``$readmemh`` ROM file, symbols in comment lines.
- :func:`listing`: the assembly listing; :func:`disassemble`: image -> source that reassembles to
  the identical ROM.
"""

from alpha69.asm.expr import fix_quantize
from alpha69.asm.lexer import AsmError
from alpha69.asm.wnc.assembler import assemble_file, assemble_text, join_constant, split_constant
from alpha69.asm.wnc.disasm import disassemble
from alpha69.asm.wnc.hexfile import format_hex, parse_hex, read_hex, write_hex
from alpha69.asm.wnc.image import Image, SourceLoc, Symbol, WordInfo
from alpha69.asm.wnc.listing import listing

__all__ = ["assemble_text", "assemble_file", "AsmError", "Image", "Symbol", "WordInfo",
           "SourceLoc", "write_hex", "read_hex", "format_hex", "parse_hex", "listing",
           "disassemble", "split_constant", "join_constant", "fix_quantize"]
