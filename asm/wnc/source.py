"""Pass 0 of the WNC assembler (docs/assembly.md): the source text, following ``.include``, read
into statements (labels, an instruction or a directive and its operands as expressions), and
every symbol's definition and kind collected. The passes that lay out, place and encode are
``assembler.py``'s.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from alpha69.asm.expr import Expr, Parser, Value, describe
from alpha69.asm.lexer import AsmError, Token, tokenize
from alpha69.errors import UserError
from alpha69.asm.wnc.image import Image, SourceLine, SourceLoc
from alpha69.isa.wnc.tables import (BY_MNEMONIC, EXTENDED, INDEX_ADDR, ROM_ADDR_BITS,
                                    SCRATCH_WORDS, WORD_BITS, OrderInfo)
from alpha69.readers import decode_utf8

__all__ = ["SourceReader", "Stmt", "Def", "INSTR_WORD_BITS", "CONST_LO_BITS", "ROM_ADDR_MAX",
           "SCRATCH_MAX", "COUNT_MAX", "MAX_INCLUDE_DEPTH", "DATA_DIRECTIVES",
           "SCRATCH_DIRECTIVES", "INSTR_WORD_MAX", "decode_source"]

# W5: a 16-bit ROM constant = word (bits 15..6) followed by word (bits 5..0 in its low six bits).
INSTR_WORD_BITS = 10
CONST_LO_BITS = WORD_BITS - INSTR_WORD_BITS          # 6
ROM_ADDR_MAX = (1 << ROM_ADDR_BITS) - 1              # 255: an address word's top bits must be 0
SCRATCH_MAX = SCRATCH_WORDS - 1                      # 30: 31 is the extended form
COUNT_MAX = EXTENDED                                 # a shift count is the whole 5-bit field
MAX_INCLUDE_DEPTH = 16
INSTR_WORD_MAX = (1 << INSTR_WORD_BITS) - 1


@dataclass
class Stmt:
    loc: SourceLoc                     # of the keyword
    line: SourceLine
    labels: list[tuple[str, int]]      # (name, column)
    op: str | None = None              # mnemonic (upper case) or directive (".org")
    info: OrderInfo | None = None
    args: list = field(default_factory=list)
    at: bool = False                   # "@expr" operand
    indexed: bool = False
    addr: int = 0
    size: int = 0


@dataclass
class Def:
    kind: str                          # "rom", "scratch", "equ"
    loc: SourceLoc | None
    expr: Expr | None = None           # equ value, pinned address, or .var size
    io: str | None = None              # scratch: "input", "output", "reg", "var"


DATA_DIRECTIVES = {".word": 1, ".int": 2, ".addr": 2, ".fix": 2}
SCRATCH_DIRECTIVES = {".var": "var", ".reg": "reg", ".input": "input", ".output": "output"}


class SourceReader:
    """The statements and definitions of a source (pass 0)."""

    def __init__(self) -> None:
        self.stmts: list[Stmt] = []
        self.lines: list[SourceLine] = []
        self.defs: dict[str, Def] = {"INDEX": Def("scratch", None, None, None)}
        self.order: list[str] = ["INDEX"]            # definition order (for equ evaluation)
        self.label_val: dict[str, int] = {}
        self.scratch_addr: dict[str, int] = {"INDEX": INDEX_ADDR}
        self.scratch_words: dict[str, int] = {"INDEX": 1}
        self.cache: dict[tuple[str, bool], Value] = {}
        self.evaluating: list[str] = []
        self.image = Image()
        self.current: Stmt | None = None

    # --- reading ---------------------------------------------------------------------------------
    def read(self, text: str, filename: str, stack: tuple[str, ...]) -> None:
        for lineno, raw in enumerate(text.split("\n"), start=1):
            raw = raw.rstrip("\r")
            loc = SourceLoc(filename, lineno)
            sline = SourceLine(loc, raw)
            self.lines.append(sline)
            st = self.parse_line(raw, filename, lineno, sline)
            if st is None:
                continue
            self.stmts.append(st)
            if st.op == ".include":
                path_tok: Token = st.args[0]
                st.op = None
                self.include(path_tok, filename, lineno, stack)

    def include(self, tok: Token, filename: str, lineno: int, stack: tuple[str, ...]) -> None:
        def err(msg: str) -> AsmError:
            return AsmError(msg, file=filename, line=lineno, column=tok.col)

        name = tok.value
        if not name:
            raise err("empty include file name")
        base = os.path.dirname(filename) if not filename.startswith("<") else os.getcwd()
        path = os.path.normpath(os.path.join(base, name))
        real = os.path.realpath(path)
        if real in stack:
            raise err(f"include cycle: {name!r} is already being included")
        if len(stack) >= MAX_INCLUDE_DEPTH:
            raise err(f"includes nested more than {MAX_INCLUDE_DEPTH} deep")
        if os.path.exists(path) and not os.path.isfile(path):
            raise err(f"cannot read include file {name!r}: not a regular file")
        try:
            with open(path, "rb") as f:
                data = f.read()
        except (OSError, ValueError) as exc:
            reason = getattr(exc, "strerror", None) or str(exc)
            raise err(f"cannot read include file {name!r}: {reason}") from None
        text = decode_source(data, path)                  # a bad byte: named by its own file and line
        self.read(text, path, stack + (real,))

    def parse_line(self, raw: str, filename: str, lineno: int, sline: SourceLine) -> Stmt | None:
        tokens = tokenize(raw, filename, lineno)
        p = Parser(tokens, filename, lineno)
        labels: list[tuple[str, int]] = []
        while (p.tok.kind == "ident" and p.tokens[p.pos + 1].kind == "op"
               and p.tokens[p.pos + 1].text == ":"):
            labels.append((p.tok.text, p.tok.col))
            self.define(p.tok.text, Def("rom", SourceLoc(filename, lineno, p.tok.col)))
            p.pos += 2
        if p.at_end():
            if not labels:
                return None
            return Stmt(SourceLoc(filename, lineno, labels[0][1]), sline, labels)
        tok = p.tok
        st = Stmt(SourceLoc(filename, lineno, tok.col), sline, labels)
        p.pos += 1
        if tok.kind == "directive":
            st.op = tok.text
            self.parse_directive(st, p, tok)
        elif tok.kind == "ident" and tok.text.upper() in BY_MNEMONIC:
            st.op = tok.text.upper()
            st.info = BY_MNEMONIC[st.op]
            self.parse_operand(st, p, tok)
        elif tok.kind == "ident":
            raise p.error(f"unknown instruction {tok.text!r}", tok)
        else:
            raise p.error(f"expected a label, instruction or directive, found {describe(tok)}",
                          tok)
        p.expect_end()
        return st

    def parse_operand(self, st: Stmt, p: Parser, mnemonic: Token) -> None:
        if p.at_end():
            raise p.error(f"{st.op} needs an operand")
        if p.at_op("@"):
            st.at = True
            p.pos += 1
        st.args = [p.expr()]
        if p.at_op(","):
            p.pos += 1
            if not (p.tok.kind == "ident" and p.tok.text.upper() == "X"):
                raise p.error(f"expected 'X' (indexed) after ',', found {describe(p.tok)}")
            p.pos += 1
            st.indexed = True

    def parse_directive(self, st: Stmt, p: Parser, tok: Token) -> None:
        d = st.op
        loc = st.loc

        def name() -> Token:
            if p.tok.kind != "ident":
                raise p.error(f"{d} needs a symbol name, found {describe(p.tok)}")
            t = p.tok
            p.pos += 1
            return t

        def exprs() -> list[Expr]:
            out = [p.expr()]
            while p.at_op(","):
                p.pos += 1
                out.append(p.expr())
            return out

        if d == ".equ":
            n = name()
            p.expect_op(",", "','")
            e = p.expr()
            self.define(n.text, Def("equ", SourceLoc(loc.file, loc.line, n.col), e))
        elif d in SCRATCH_DIRECTIVES:
            n = name()
            e = None
            if d == ".var":
                if p.at_op(","):
                    p.pos += 1
                    e = p.expr()
            else:
                p.expect_op(",", "',' and an address")
                e = p.expr()
            st.args = [n]
            self.define(n.text, Def("scratch", SourceLoc(loc.file, loc.line, n.col), e,
                                     SCRATCH_DIRECTIVES[d]))
        elif d == ".org":
            st.args = [p.expr()]
        elif d in (".word", ".int", ".addr"):
            if p.at_end():
                raise p.error(f"{d} needs a value")
            st.args = exprs()
        elif d == ".fix":
            if p.at_end():
                raise p.error(".fix needs a value and a number of fraction bits")
            v = p.expr()
            p.expect_op(",", "',' and the number of fraction bits")
            st.args = [v, p.expr()]
        elif d == ".include":
            if p.tok.kind != "str":
                raise p.error(f".include needs a \"file name\", found {describe(p.tok)}")
            st.args = [p.tok]
            p.pos += 1
        else:
            raise p.error(f"unknown directive {tok.text!r}", tok)

    def define(self, name: str, d: Def) -> None:
        old = self.defs.get(name)
        if old is not None:
            where = f" (first defined at {old.loc})" if old.loc else " (predefined)"
            raise AsmError(f"duplicate symbol {name!r}{where}", file=d.loc.file,
                           line=d.loc.line, column=d.loc.column)
        self.defs[name] = d
        self.order.append(name)

    # --- evaluation ------------------------------------------------------------------------------


def decode_source(data: bytes, path: str) -> str:
    """A source file's bytes as text; not UTF-8 is an assembler error at its line."""
    try:
        return decode_utf8(data, path)
    except UserError as exc:
        raise AsmError(exc.message, file=exc.file, line=exc.line, column=exc.column) from None
