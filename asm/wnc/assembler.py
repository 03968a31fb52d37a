"""The two-pass WNC assembler: source text -> :class:`~alpha69.asm.wnc.image.Image`.

Pass 0 reads the source (following ``.include``) into statements and collects every symbol's
definition and kind. The scratchpad is then laid out (pinned words first, ``.var`` words after,
lowest free address first). Pass 1 places ROM labels (an operand's size follows from its kind, so
it never needs a value), pass 2 evaluates and encodes. The language is described in
``docs/assembly.md``.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from alpha69.errors import UserError
from alpha69.files import decode_utf8, describe_number, read_bytes
from alpha69.isa.wnc.tables import (BY_MNEMONIC, EXTENDED, INDEX_ADDR, ROM_ADDR_BITS, ROM_WORDS,
                                    SCRATCH_WORDS, WORD_BITS, OperandKind, OrderInfo, encode)

from alpha69.asm.expr import MAX_DEPTH, Expr, Parser, Sym, Value, describe, evaluate
from alpha69.asm.wnc.image import Image, SourceLine, SourceLoc, Symbol, WordInfo
from alpha69.asm.lexer import AsmError, Token, tokenize

__all__ = ["assemble_text", "assemble_file", "AsmError", "split_constant", "join_constant",
           "CONST_LO_BITS", "fix_quantize", "MAX_INCLUDE_DEPTH"]

# W5: a 16-bit ROM constant = word (bits 15..6) followed by word (bits 5..0 in its low six bits).
INSTR_WORD_BITS = 10
CONST_LO_BITS = WORD_BITS - INSTR_WORD_BITS          # 6
ROM_ADDR_MAX = (1 << ROM_ADDR_BITS) - 1              # 255: an address word's top bits must be 0
SCRATCH_MAX = SCRATCH_WORDS - 1                      # 30: 31 is the extended form
COUNT_MAX = EXTENDED                                 # a shift count is the whole 5-bit field
MAX_INCLUDE_DEPTH = 16
_WORD_MAX = (1 << INSTR_WORD_BITS) - 1


def split_constant(value: int) -> tuple[int, int]:
    """16-bit constant (signed or unsigned) -> (first word, second word), W5."""
    v = value & ((1 << WORD_BITS) - 1)
    return v >> CONST_LO_BITS, v & ((1 << CONST_LO_BITS) - 1)


def join_constant(hi: int, lo: int) -> int:
    """Two ROM words -> the signed 16-bit constant the machine reads (top bits of lo ignored)."""
    v = ((hi & _WORD_MAX) << CONST_LO_BITS) | (lo & ((1 << CONST_LO_BITS) - 1))
    return v - (1 << WORD_BITS) if v >> (WORD_BITS - 1) else v


def fix_quantize(value: float, frac_bits: int) -> int:
    """round(value * 2**frac_bits), to nearest, ties away from zero."""
    x = value * (1 << frac_bits)
    q = math.floor(abs(x) + 0.5)
    return -q if x < 0 else q


@dataclass
class _Stmt:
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
class _Def:
    kind: str                          # "rom", "scratch", "equ"
    loc: SourceLoc | None
    expr: Expr | None = None           # equ value, pinned address, or .var size
    io: str | None = None              # scratch: "input", "output", "reg", "var"


_DATA_DIRECTIVES = {".word": 1, ".int": 2, ".addr": 2, ".fix": 2}
_SCRATCH_DIRECTIVES = {".var": "var", ".reg": "reg", ".input": "input", ".output": "output"}


class _Assembler:
    def __init__(self) -> None:
        self.stmts: list[_Stmt] = []
        self.lines: list[SourceLine] = []
        self.defs: dict[str, _Def] = {"INDEX": _Def("scratch", None, None, None)}
        self.order: list[str] = ["INDEX"]            # definition order (for equ evaluation)
        self.label_val: dict[str, int] = {}
        self.scratch_addr: dict[str, int] = {"INDEX": INDEX_ADDR}
        self.scratch_words: dict[str, int] = {"INDEX": 1}
        self.cache: dict[tuple[str, bool], Value] = {}
        self.evaluating: list[str] = []
        self.image = Image()
        self.current: _Stmt | None = None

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
        text = _decode(data, path)                  # a bad byte: named by its own file and line
        self.read(text, path, stack + (real,))

    def parse_line(self, raw: str, filename: str, lineno: int, sline: SourceLine) -> _Stmt | None:
        tokens = tokenize(raw, filename, lineno)
        p = Parser(tokens, filename, lineno)
        labels: list[tuple[str, int]] = []
        while (p.tok.kind == "ident" and p.tokens[p.pos + 1].kind == "op"
               and p.tokens[p.pos + 1].text == ":"):
            labels.append((p.tok.text, p.tok.col))
            self.define(p.tok.text, _Def("rom", SourceLoc(filename, lineno, p.tok.col)))
            p.pos += 2
        if p.at_end():
            if not labels:
                return None
            return _Stmt(SourceLoc(filename, lineno, labels[0][1]), sline, labels)
        tok = p.tok
        st = _Stmt(SourceLoc(filename, lineno, tok.col), sline, labels)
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

    def parse_operand(self, st: _Stmt, p: Parser, mnemonic: Token) -> None:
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

    def parse_directive(self, st: _Stmt, p: Parser, tok: Token) -> None:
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
            self.define(n.text, _Def("equ", SourceLoc(loc.file, loc.line, n.col), e))
        elif d in _SCRATCH_DIRECTIVES:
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
            self.define(n.text, _Def("scratch", SourceLoc(loc.file, loc.line, n.col), e,
                                     _SCRATCH_DIRECTIVES[d]))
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

    def define(self, name: str, d: _Def) -> None:
        old = self.defs.get(name)
        if old is not None:
            where = f" (first defined at {old.loc})" if old.loc else " (predefined)"
            raise AsmError(f"duplicate symbol {name!r}{where}", file=d.loc.file,
                           line=d.loc.line, column=d.loc.column)
        self.defs[name] = d
        self.order.append(name)

    # --- evaluation ------------------------------------------------------------------------------
    def lookup(self, values: bool, loc: SourceLoc):
        def look(sym: Sym) -> Value:
            def err(msg: str) -> AsmError:
                return AsmError(msg, file=loc.file, line=loc.line, column=sym.col)

            d = self.defs.get(sym.name)
            if d is None:
                raise err(f"undefined symbol {sym.name!r}")
            if d.kind == "rom":
                if not values:
                    return Value(None, "rom")
                if sym.name not in self.label_val:
                    raise err(f"ROM label {sym.name!r} has no address yet (this value must be "
                              f"known when the line is reached)")
                return Value(self.label_val[sym.name], "rom")
            if d.kind == "scratch":
                if not values:
                    return Value(None, "scratch")
                if sym.name not in self.scratch_addr:
                    raise err(f"scratchpad symbol {sym.name!r} has no address yet "
                              f"(pinned addresses and .var sizes must be constants)")
                return Value(self.scratch_addr[sym.name], "scratch")
            key = (sym.name, values)
            if key in self.cache:
                return self.cache[key]
            if sym.name in self.evaluating:
                raise err(f"{sym.name!r} is defined in terms of itself")
            if len(self.evaluating) >= MAX_DEPTH // 2:
                raise err("symbol definitions nested too deep")
            self.evaluating.append(sym.name)
            try:
                v = evaluate(d.expr, self.lookup(values, d.loc), values=values,
                             file=d.loc.file, line=d.loc.line)
            finally:
                self.evaluating.pop()
            self.cache[key] = v
            return v
        return look

    def value(self, e: Expr, loc: SourceLoc, *, values: bool = True) -> Value:
        return evaluate(e, self.lookup(values, loc), values=values, file=loc.file, line=loc.line)

    def integer(self, e: Expr, loc: SourceLoc, lo: int, hi: int, what: str) -> int:
        v = self.value(e, loc).value
        col = _col(e)
        if isinstance(v, float):
            raise AsmError(f"{what} must be an integer, not {describe_number(v)}", file=loc.file,
                           line=loc.line, column=col)
        if not lo <= v <= hi:
            raise AsmError(f"{what} {describe_number(v)} out of range {lo}-{hi}", file=loc.file,
                           line=loc.line, column=col)
        return v

    # --- scratchpad ------------------------------------------------------------------------------
    def allocate_scratch(self) -> None:
        owner: dict[int, str] = {INDEX_ADDR: "INDEX"}
        pinned = [n for n in self.order if self.defs[n].kind == "scratch"
                  and self.defs[n].io not in ("var", None)]
        variables = [n for n in self.order if self.defs[n].io == "var"]
        for n in pinned:
            d = self.defs[n]
            a = self.integer(d.expr, d.loc, 0, SCRATCH_MAX, "scratchpad address")
            if a in owner:
                od = self.defs[owner[a]]
                where = f" (defined at {od.loc})" if od.loc else " (the index register)"
                raise AsmError(f"scratchpad word {a} is already {owner[a]}{where}",
                               file=d.loc.file, line=d.loc.line, column=_col(d.expr))
            owner[a] = n
            self.scratch_addr[n] = a
            self.scratch_words[n] = 1
        for n in variables:
            d = self.defs[n]
            size = 1
            if d.expr is not None:
                size = self.integer(d.expr, d.loc, 1, SCRATCH_MAX, ".var size")
            for a in range(1, SCRATCH_WORDS - size + 1):
                if all(b not in owner for b in range(a, a + size)):
                    break
            else:
                used = len(owner)
                raise AsmError(f"scratchpad full: {n!r} needs {size} consecutive free "
                               f"word{'s' if size > 1 else ''}, {used} of {SCRATCH_WORDS} "
                               f"already used", file=d.loc.file, line=d.loc.line,
                               column=d.loc.column)
            for b in range(a, a + size):
                owner[b] = n
            self.scratch_addr[n] = a
            self.scratch_words[n] = size
        self.image.scratch_map = {a: n for a, n in owner.items() if n != "INDEX"}

    # --- pass 1: layout --------------------------------------------------------------------------
    def size_of(self, st: _Stmt) -> int:
        if st.op == ".fix":
            return 2
        if st.op in _DATA_DIRECTIVES:
            return _DATA_DIRECTIVES[st.op] * len(st.args)
        info = st.info
        if info is None:
            return 0
        kind = "rom" if st.at else self.value(st.args[0], st.loc, values=False).kind
        e = st.args[0]
        if info.operand == OperandKind.COUNT:
            if kind == "rom":
                raise self.err(st, e, f"{st.op} takes a shift count 0-{COUNT_MAX}, "
                                      f"not a ROM address")
            if kind == "scratch":
                raise self.err(st, e, f"{st.op} takes a shift count 0-{COUNT_MAX}, not a "
                                      f"scratchpad word (the count is the address field itself)")
            return 1
        if info.operand == OperandKind.STORE and kind == "rom":
            raise self.err(st, e, "STORE into ROM: the program memory is read-only")
        return 2 if kind == "rom" else 1

    def err(self, st: _Stmt, e: Expr | None, msg: str) -> AsmError:
        col = _col(e) if e is not None else st.loc.column
        return AsmError(msg, file=st.loc.file, line=st.loc.line, column=col)

    def layout(self) -> None:
        pc = 0
        for st in self.stmts:
            self.current = st
            for name, _ in st.labels:
                self.label_val[name] = pc
            if st.op == ".org":
                pc = self.integer(st.args[0], st.loc, 0, ROM_WORDS, ".org address")
                continue
            st.size = self.size_of(st)
            st.addr = pc
            if pc + st.size > ROM_WORDS:
                raise AsmError(f"ROM full: this needs word {pc + st.size - 1}, the ROM has "
                               f"{ROM_WORDS} words (0-{ROM_WORDS - 1})", file=st.loc.file,
                               line=st.loc.line, column=st.loc.column)
            pc += st.size

    # --- pass 2: emit ----------------------------------------------------------------------------
    def put(self, st: _Stmt, addr: int, word: int, info: WordInfo) -> None:
        old = self.image.words[addr]
        if old is not None:
            role = old.role.replace("-", " ")
            article = "an" if role[0] in "aeiou" else "a"
            raise AsmError(f"ROM word {addr} (0o{addr:03o}) already holds {article} {role} from "
                           f"{old.loc} (overlapping .org)", file=st.loc.file, line=st.loc.line,
                           column=st.loc.column)
        self.image.rom[addr] = word
        self.image.words[addr] = info
        st.line.addresses.append(addr)

    def emit(self) -> None:
        for st in self.stmts:
            if st.op is None or st.op == ".org" or st.op in _SCRATCH_DIRECTIVES:
                continue
            self.current = st
            if st.info is not None:
                self.emit_instruction(st)
            else:
                self.emit_data(st)

    def emit_instruction(self, st: _Stmt) -> None:
        info, e, loc = st.info, st.args[0], st.loc
        wi = WordInfo("instruction", loc)
        if st.size == 2:
            target = self.integer(e, loc, 0, ROM_ADDR_MAX, "ROM address")
            self.put(st, st.addr, encode(info.order, EXTENDED, st.indexed), wi)
            self.put(st, st.addr + 1, target, WordInfo("address-word", loc))
            return
        if info.operand == OperandKind.COUNT:
            field_value = self.integer(e, loc, 0, COUNT_MAX, "shift count")
        else:
            v = self.value(e, loc).value
            if isinstance(v, int) and v == EXTENDED:
                raise self.err(st, e, f"scratchpad address {EXTENDED} is the extended form "
                                      f"(there are {SCRATCH_WORDS} words, 0-{SCRATCH_MAX}); "
                                      f"write @{EXTENDED} for ROM word {EXTENDED}")
            field_value = self.integer(e, loc, 0, SCRATCH_MAX, "scratchpad address")
        self.put(st, st.addr, encode(info.order, field_value, st.indexed), wi)

    def emit_data(self, st: _Stmt) -> None:
        loc, addr = st.loc, st.addr
        if st.op == ".word":
            for e in st.args:
                w = self.integer(e, loc, 0, _WORD_MAX, ".word value")
                self.put(st, addr, w, WordInfo("word", loc))
                addr += 1
            return
        if st.op == ".fix":
            ve, fe = st.args
            frac = self.integer(fe, loc, 0, 2 * WORD_BITS, "fraction bits")
            v = self.value(ve, loc).value
            lo, hi = -(1 << (WORD_BITS - 1)), (1 << (WORD_BITS - 1)) - 1
            if isinstance(v, float) and not math.isfinite(v):
                raise self.err(st, ve, f".fix value {v!r} is not a finite number (too large "
                                       "for a double?)")
            if abs(v) > 1 << 40 or abs(v) * (1 << frac) > 1 << 40:   # no point in the digits
                raise self.err(st, ve, f"{describe_number(v)} at {frac} fraction bits is far "
                                       f"outside the 16-bit two's complement range {lo}..{hi} "
                                       f"({lo / (1 << frac):g} to {hi / (1 << frac):g})")
            q = fix_quantize(v, frac)
            if not lo <= q <= hi:
                raise self.err(st, ve, f"{v!r} at {frac} fraction bits is {q}, outside the 16-bit "
                                       f"two's complement range {lo}..{hi} "
                                       f"({lo / (1 << frac):g} to {hi / (1 << frac):g})")
            actual = q / (1 << frac)
            self.image.notes.append(f"{loc}: .fix {v!r}, {frac} -> {q} (0x{q & 0xFFFF:04X}) "
                                    f"= {actual!r}, error {actual - v:+.3g}")
            self.put_constant(st, addr, q, frac)
            return
        for e in st.args:
            if st.op == ".int":
                q = self.integer(e, loc, -(1 << (WORD_BITS - 1)), (1 << WORD_BITS) - 1,
                                 ".int value")
            else:
                q = self.integer(e, loc, 0, ROM_ADDR_MAX, ".addr ROM address")
            self.put_constant(st, addr, q, 0)
            addr += 2

    def put_constant(self, st: _Stmt, addr: int, q: int, frac: int) -> None:
        hi, lo = split_constant(q)
        signed = join_constant(hi, lo)
        self.put(st, addr, hi, WordInfo("constant-hi", st.loc, signed, frac))
        self.put(st, addr + 1, lo, WordInfo("constant-lo", st.loc, signed, frac))

    # --- symbols ---------------------------------------------------------------------------------
    def finish(self) -> Image:
        img = self.image
        img.lines = self.lines
        for n in self.order:
            d = self.defs[n]
            if d.kind == "rom":
                img.symbols[n] = Symbol(n, "rom", self.label_val[n], 1, d.loc)
            elif d.kind == "scratch":
                img.symbols[n] = Symbol(n, "scratch", self.scratch_addr[n],
                                        self.scratch_words[n], d.loc, d.io)
                if d.io == "input":
                    img.inputs[n] = self.scratch_addr[n]
                elif d.io == "output":
                    img.outputs[n] = self.scratch_addr[n]
            else:
                img.symbols[n] = Symbol(n, "equ", self.value(d.expr, d.loc).value, 1, d.loc)
        return img

    def run(self, text: str, filename: str) -> Image:
        self.read(text, filename, (os.path.realpath(filename),)
                  if not filename.startswith("<") else ())
        self.allocate_scratch()
        self.layout()
        self.emit()
        return self.finish()


def _col(e: Expr | None) -> int:
    """Column of an expression: its leftmost token."""
    while e is not None and hasattr(e, "left"):
        e = e.left
    return getattr(e, "col", 1)


def assemble_text(text: str, filename: str = "<input>") -> Image:
    """Assemble source text. ``filename`` locates errors and anchors relative ``.include`` paths
    (a name in angle brackets, like the default, means the current directory)."""
    asm = _Assembler()
    try:
        return asm.run(text, filename)
    except RecursionError:
        line = asm.lines[-1].loc if asm.lines else SourceLoc(filename, 1)
        st = asm.current
        loc = st.loc if st is not None else line
        raise AsmError("expressions or definitions nested too deep", file=loc.file,
                       line=loc.line) from None


def _decode(data: bytes, path: str) -> str:
    try:
        return decode_utf8(data, path)
    except UserError as exc:
        raise AsmError(exc.message, file=exc.file, line=exc.line, column=exc.column) from None


def assemble_file(path: str | os.PathLike) -> Image:
    """Assemble a source file (UTF-8, a byte order mark allowed). A file that places nothing in
    the ROM (empty, or only comments) is an error: there is no program to write."""
    path = os.fspath(path)
    try:
        data = read_bytes(path, "source")
    except UserError as exc:
        raise AsmError(exc.message, file=path) from None
    image = assemble_text(_decode(data, path), path)
    if not any(w is not None for w in image.words):
        raise AsmError("nothing to assemble: no instruction or data in the file", file=path,
                       line=1)
    return image
