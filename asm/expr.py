"""Expressions: parsing (precedence climbing) and evaluation with symbol kinds.

Grammar, loosest first (C precedence): ``|``, ``^``, ``&``, ``<< >>``, ``+ -``, ``* / %``, unary
``- + ~``, then numbers, symbols and parentheses. Integers are exact; a real-number literal makes
the expression real (only ``.fix`` accepts a real value). ``/`` and ``%`` on integers truncate
toward zero (as in C).

Every value has a *kind*: ``"rom"`` (a ROM label, or label +/- a number), ``"scratch"`` (a
scratchpad symbol +/- a number) or ``"abs"`` (a plain number). The assembler chooses the short or
the extended form of an operand from its kind alone, so it knows every instruction's size before
any label has a value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from alpha69.errors import describe_number
from alpha69.asm.lexer import AsmError, Token

__all__ = ["Num", "Sym", "Unary", "Binary", "Expr", "Value", "Parser", "evaluate", "fix_quantize",
           "symbols_in", "MAX_DEPTH", "LIMIT"]

MAX_DEPTH = 64          # nesting of parentheses / unary operators / symbol definitions
LIMIT = 1 << 64         # any intermediate integer beyond this is an error


@dataclass(frozen=True)
class Num:
    value: int | float
    col: int


@dataclass(frozen=True)
class Sym:
    name: str
    col: int


@dataclass(frozen=True)
class Unary:
    op: str
    operand: "Expr"
    col: int


@dataclass(frozen=True)
class Binary:
    op: str
    left: "Expr"
    right: "Expr"
    col: int


Expr = Num | Sym | Unary | Binary


@dataclass(frozen=True)
class Value:
    value: int | float | None     # None when only the kind was asked for
    kind: str                     # "rom", "scratch", "abs"


_BINARY = [("|",), ("^",), ("&",), ("<<", ">>"), ("+", "-"), ("*", "/", "%")]


class Parser:
    """Parses expressions from a token list, keeping the position (``self.pos``)."""

    def __init__(self, tokens: list[Token], file: str | None, line: int):
        self.tokens, self.file, self.line, self.pos = tokens, file, line, 0

    # --- helpers ---------------------------------------------------------------------------------
    @property
    def tok(self) -> Token:
        return self.tokens[self.pos]

    def error(self, message: str, tok: Token | None = None) -> AsmError:
        tok = tok or self.tok
        return AsmError(message, file=self.file, line=self.line, column=tok.col)

    def at_op(self, *ops: str) -> bool:
        return self.tok.kind == "op" and self.tok.text in ops

    def expect_op(self, op: str, what: str | None = None) -> Token:
        if not self.at_op(op):
            raise self.error(f"expected {what or repr(op)}, found {describe(self.tok)}")
        tok = self.tok
        self.pos += 1
        return tok

    def at_end(self) -> bool:
        return self.tok.kind == "end"

    def expect_end(self) -> None:
        if not self.at_end():
            raise self.error(f"unexpected {describe(self.tok)}")

    # --- expressions -----------------------------------------------------------------------------
    def expr(self) -> Expr:
        return self._binary(0, 0)

    def _binary(self, level: int, depth: int) -> Expr:
        if level == len(_BINARY):
            return self._unary(depth)
        left = self._binary(level + 1, depth)
        while self.tok.kind == "op" and self.tok.text in _BINARY[level]:
            op = self.tok
            self.pos += 1
            right = self._binary(level + 1, depth)
            left = Binary(op.text, left, right, op.col)
        return left

    def _unary(self, depth: int) -> Expr:
        if depth > MAX_DEPTH:
            raise self.error(f"expression nested more than {MAX_DEPTH} deep")
        tok = self.tok
        if self.at_op("-", "+", "~"):
            self.pos += 1
            return Unary(tok.text, self._unary(depth + 1), tok.col)
        if self.at_op("("):
            self.pos += 1
            inner = self._binary(0, depth + 1)
            self.expect_op(")", "')'")
            return inner
        if tok.kind in ("int", "real"):
            self.pos += 1
            return Num(tok.value, tok.col)
        if tok.kind == "ident":
            self.pos += 1
            return Sym(tok.text, tok.col)
        raise self.error(f"expected an expression, found {describe(tok)}")


def describe(tok: Token) -> str:
    if tok.kind == "end":
        return "end of line"
    return repr(tok.text)


def symbols_in(expr: Expr) -> list[Sym]:
    if isinstance(expr, Sym):
        return [expr]
    if isinstance(expr, Unary):
        return symbols_in(expr.operand)
    if isinstance(expr, Binary):
        return symbols_in(expr.left) + symbols_in(expr.right)
    return []


def _plus_kind(a: str, b: str) -> str:
    if a == "abs":
        return b
    if b == "abs":
        return a
    return "abs"


def _minus_kind(a: str, b: str) -> str:
    return a if b == "abs" else "abs"


def evaluate(expr: Expr, lookup: Callable[[Sym], Value], *, values: bool = True,
             file: str | None = None, line: int = 0) -> Value:
    """Evaluate ``expr``; ``lookup`` resolves a symbol (and raises AsmError if it cannot).

    With ``values=False`` only the kind is computed (symbols' values may be unknown).
    """

    def err(message: str, col: int) -> AsmError:
        return AsmError(message, file=file, line=line, column=col)

    def check(v: int | float, col: int) -> int | float:
        if isinstance(v, float):
            if not math.isfinite(v):
                raise err("real value overflows (beyond 1.8e308)", col)
        elif not -LIMIT <= v <= LIMIT:
            raise err(f"integer {describe_number(v)} is too large (beyond 2^64)", col)
        return v

    def ev(e: Expr) -> Value:
        if isinstance(e, Num):                   # 1e400 reads as inf: refused here
            return Value(check(e.value, e.col) if values else None, "abs")
        if isinstance(e, Sym):
            return lookup(e)
        if isinstance(e, Unary):
            a = ev(e.operand)
            if not values:
                return Value(None, "abs")
            v = a.value
            if e.op == "-":
                return Value(check(-v, e.col), "abs")
            if e.op == "+":
                return Value(v, "abs")
            if isinstance(v, float):
                raise err("'~' needs an integer", e.col)
            return Value(~v, "abs")
        assert isinstance(e, Binary)
        a, b = ev(e.left), ev(e.right)
        op = e.op
        kind = (_plus_kind(a.kind, b.kind) if op == "+" else
                _minus_kind(a.kind, b.kind) if op == "-" else "abs")
        if not values:
            return Value(None, kind)
        x, y = a.value, b.value
        real = isinstance(x, float) or isinstance(y, float)
        if op == "+":
            r = x + y
        elif op == "-":
            r = x - y
        elif op == "*":
            r = x * y
        elif op in ("/", "%"):
            if y == 0:
                raise err("division by zero", e.col)
            if real:
                if op == "%":
                    raise err("'%' needs integers", e.col)
                r = x / y
            else:
                q = abs(x) // abs(y)
                q = q if (x >= 0) == (y >= 0) else -q
                r = q if op == "/" else x - q * y
        else:
            if real:
                raise err(f"{op!r} needs integers", e.col)
            if op in ("<<", ">>"):
                if y < 0:
                    raise err("negative shift count", e.col)
                if y > 64:
                    raise err("shift count over 64", e.col)
                r = x << y if op == "<<" else x >> y
            elif op == "&":
                r = x & y
            elif op == "|":
                r = x | y
            else:
                r = x ^ y
        return Value(check(r, e.col), kind)

    return ev(expr)


def fix_quantize(value: float, frac_bits: int) -> int:
    """round(value * 2**frac_bits), to nearest, ties away from zero."""
    x = value * (1 << frac_bits)
    q = math.floor(abs(x) + 0.5)
    return -q if x < 0 else q
