"""The two-pass WNC assembler: source text -> :class:`~alpha69.asm.wnc.image.Image`.

Pass 0 (``source.py``) reads the source (following ``.include``) into statements and collects
every symbol's definition and kind. The scratchpad is then laid out (pinned words first, ``.var`` words after,
lowest free address first). Pass 1 places ROM labels (an operand's size follows from its kind, so
it never needs a value), pass 2 evaluates and encodes. The language is described in
``docs/assembly.md``.
"""

from __future__ import annotations

import os

from alpha69.asm.expr import MAX_DEPTH, Expr, Sym, Value, evaluate, fix_quantize
from alpha69.asm.lexer import AsmError
from alpha69.asm.wnc.image import Image, SourceLoc, Symbol, WordInfo
from alpha69.asm.wnc.source import (CONST_LO_BITS, COUNT_MAX, DATA_DIRECTIVES, INSTR_WORD_MAX,
                                    MAX_INCLUDE_DEPTH, ROM_ADDR_MAX, SCRATCH_DIRECTIVES,
                                    SCRATCH_MAX, SourceReader, Stmt, decode_source)
from alpha69.errors import UserError, describe_number
from alpha69.isa.wnc.tables import (EXTENDED, INDEX_ADDR, ROM_WORDS, SCRATCH_WORDS, WORD_BITS,
                                    OperandKind, encode)
from alpha69.readers import read_bytes

__all__ = ["assemble_text", "assemble_file", "AsmError", "split_constant", "join_constant",
           "CONST_LO_BITS", "MAX_INCLUDE_DEPTH"]


def split_constant(value: int) -> tuple[int, int]:
    """16-bit constant (signed or unsigned) -> (first word, second word), W5."""
    v = value & ((1 << WORD_BITS) - 1)
    return v >> CONST_LO_BITS, v & ((1 << CONST_LO_BITS) - 1)


def join_constant(hi: int, lo: int) -> int:
    """Two ROM words -> the signed 16-bit constant the machine reads (top bits of lo ignored)."""
    v = ((hi & INSTR_WORD_MAX) << CONST_LO_BITS) | (lo & ((1 << CONST_LO_BITS) - 1))
    return v - (1 << WORD_BITS) if v >> (WORD_BITS - 1) else v


class _Assembler(SourceReader):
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
    def size_of(self, st: Stmt) -> int:
        if st.op == ".fix":
            return 2
        if st.op in DATA_DIRECTIVES:
            return DATA_DIRECTIVES[st.op] * len(st.args)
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

    def err(self, st: Stmt, e: Expr | None, msg: str) -> AsmError:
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
    def put(self, st: Stmt, addr: int, word: int, info: WordInfo) -> None:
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
            if st.op is None or st.op == ".org" or st.op in SCRATCH_DIRECTIVES:
                continue
            self.current = st
            if st.info is not None:
                self.emit_instruction(st)
            else:
                self.emit_data(st)

    def emit_instruction(self, st: Stmt) -> None:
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

    def emit_data(self, st: Stmt) -> None:
        loc, addr = st.loc, st.addr
        if st.op == ".word":
            for e in st.args:
                w = self.integer(e, loc, 0, INSTR_WORD_MAX, ".word value")
                self.put(st, addr, w, WordInfo("word", loc))
                addr += 1
            return
        if st.op == ".fix":
            ve, fe = st.args
            frac = self.integer(fe, loc, 0, 2 * WORD_BITS, "fraction bits")
            v = self.value(ve, loc).value
            lo, hi = -(1 << (WORD_BITS - 1)), (1 << (WORD_BITS - 1)) - 1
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

    def put_constant(self, st: Stmt, addr: int, q: int, frac: int) -> None:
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


def assemble_file(path: str | os.PathLike) -> Image:
    """Assemble a source file (UTF-8, a byte order mark allowed). A file that places nothing in
    the ROM (empty, or only comments) is an error: there is no program to write."""
    path = os.fspath(path)
    try:
        data = read_bytes(path, "source")
    except UserError as exc:
        raise AsmError(exc.message, file=path) from None
    image = assemble_text(decode_source(data, path), path)
    if not any(w is not None for w in image.words):
        raise AsmError("nothing to assemble: no instruction or data in the file", file=path,
                       line=1)
    return image
