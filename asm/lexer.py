"""Tokens of one line of WNC assembly source.

A line is split into tokens with their 1-based column; ``;`` starts a comment. Identifiers are
ASCII (``[A-Za-z_][A-Za-z0-9_]*``), directives are ``.`` followed by an identifier (lower-cased),
numbers are decimal, ``0x``, ``0o``, ``0b`` integers or decimal reals (``0.25``, ``1e-3``), strings
are ``"..."`` without escapes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from alpha69.errors import UserError

__all__ = ["AsmError", "Token", "tokenize", "MAX_LINE"]

MAX_LINE = 1000   # characters; longer lines are an error (keeps every expression small)


class AsmError(UserError):
    """An error in assembly source (or a ROM file), located as file:line:column when known."""


@dataclass(frozen=True)
class Token:
    kind: str        # "ident", "directive", "int", "real", "str", "op", "end"
    text: str
    value: object    # int for "int", float for "real", str for "str"/"ident"/"directive"
    col: int         # 1-based column of the first character


_TOKEN = re.compile(r"""
    (?P<ws>[ \t\f\v\r]+)
  | (?P<comment>;.*)
  | (?P<hex>0[xX][0-9A-Za-z_]*)
  | (?P<oct>0[oO][0-9A-Za-z_]*)
  | (?P<bin>0[bB][0-9A-Za-z_]*)
  | (?P<real>(?:[0-9]+\.[0-9]*(?:[eE][+-]?[0-9]+)?|\.[0-9]+(?:[eE][+-]?[0-9]+)?|[0-9]+[eE][+-]?[0-9]+))
  | (?P<dec>[0-9][0-9A-Za-z_]*)
  | (?P<directive>\.[A-Za-z_][A-Za-z0-9_]*)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<str>"[^"]*"?)
  | (?P<op><<|>>|[-+*/%&|^~(),:@\[\]])
""", re.VERBOSE | re.ASCII)

_BASES = {"hex": (16, "0123456789abcdef"), "oct": (8, "01234567"), "bin": (2, "01"),
          "dec": (10, "0123456789")}


def _integer(kind: str, text: str, col: int, file: str | None, line: int) -> int:
    base, digits = _BASES[kind]
    body = text[2:] if kind != "dec" else text
    body = body.lower()
    if not body or any(c not in digits for c in body):
        raise AsmError(f"bad number {text!r}", file=file, line=line, column=col)
    return int(body, base)


def tokenize(text: str, file: str | None = None, line: int = 0) -> list[Token]:
    """Split one source line into tokens, ending with an ``end`` token."""
    if len(text) > MAX_LINE:
        raise AsmError(f"line longer than {MAX_LINE} characters", file=file, line=line, column=1)
    tokens: list[Token] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            ch = text[pos]
            shown = repr(ch) if ch.isprintable() else f"U+{ord(ch):04X}"
            raise AsmError(f"unexpected character {shown}", file=file, line=line, column=pos + 1)
        kind = m.lastgroup
        tok = m.group()
        col = pos + 1
        pos = m.end()
        if kind in ("ws", "comment"):
            continue
        if kind in _BASES:
            tokens.append(Token("int", tok, _integer(kind, tok, col, file, line), col))
        elif kind == "real":
            tokens.append(Token("real", tok, float(tok), col))
        elif kind == "directive":
            tokens.append(Token("directive", tok.lower(), tok[1:].lower(), col))
        elif kind == "ident":
            tokens.append(Token("ident", tok, tok, col))
        elif kind == "str":
            if len(tok) < 2 or not tok.endswith('"'):
                raise AsmError("unterminated string", file=file, line=line, column=col)
            tokens.append(Token("str", tok, tok[1:-1], col))
        else:
            tokens.append(Token("op", tok, tok, col))
    tokens.append(Token("end", "", None, len(text) + 1))
    return tokens
