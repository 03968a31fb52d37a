"""Reading a DDA patch (report Section V.3: "a 'patch' diagram showing the interconnection of
computing elements") from text into declarations; language: ``docs/dda-patch.md``.

A line is one statement (or a comment from ``;``)::

    .equ NAME, expr                       a named constant (the WNC expression evaluator)
    .rule rectangular|trapezoidal         default rule of the integrators declared after it
    integrator NAME [@slot] key=value ... keys dx dy dy1 dy2 q y r rule check
    servo      NAME [@slot] key=value ... keys dx dy dy1 dy2 dy3 q y r check
    input      NAME ad=CHANNEL [w=value]
    output     NAME da=CHANNEL show=UNIT   (or: output daN = UNIT)

Sources are ``[+|-]name[!]`` (``!``: must be same-cycle), ``dy=`` takes a comma list;
``check=SOURCE`` names the unit's check-point source (3.3, D18). Values are
fractions of full scale (``0.25``) or raw words after ``#`` (``#-12``). This module only parses;
``patch.py`` resolves names and values, ``patch_order.py`` chooses the slots.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

from alpha69.asm.expr import Expr, Num, Parser, describe
from alpha69.asm.lexer import MAX_LINE, AsmError, Token, tokenize

__all__ = ["Source", "Value", "Decl", "Equ", "PatchText", "parse_patch", "KEYS", "KINDS",
           "RULES"]

KINDS = ("integrator", "servo", "input", "output")
RULES = ("rectangular", "trapezoidal")
# The keys each kind of statement takes; "source" keys name units/inputs, "value" keys are words.
KEYS = {
    "integrator": ("dx", "dy", "dy1", "dy2", "q", "y", "r", "rule", "check"),
    "servo": ("dx", "dy", "dy1", "dy2", "dy3", "q", "y", "r", "check"),
    "input": ("ad", "w"),
    "output": ("da", "show"),
}
_SOURCE_KEYS = ("dx", "dy", "dy1", "dy2", "dy3", "check")
_WORD_KEYS = ("q", "y", "r", "w")
_INT_KEYS = ("ad", "da")
_NAME_KEYS = ("rule", "show")
_PUNCT = re.compile(r"[=!#]")     # the patch's own punctuation, beside the WNC lexer's


@dataclass(frozen=True)
class Source:
    """One input connection as written: ``-cos!`` is Source("cos", True, True, ...)."""
    name: str
    negate: bool
    required: bool        # "!": the connection must be same-cycle
    line: int
    col: int              # of the name


@dataclass(frozen=True)
class Value:
    """A word as written: a fraction of full scale, or (``#``) a raw integer."""
    expr: Expr
    raw: bool
    line: int
    col: int


@dataclass
class Decl:
    kind: str                         # one of KINDS
    name: str
    line: int
    col: int                          # of the name
    pin: Expr | None = None           # "@slot"
    pin_col: int = 0
    inputs: dict[str, Source] = field(default_factory=dict)     # dx, dy1, dy2, dy3
    values: dict[str, Value] = field(default_factory=dict)      # q y r w
    ints: dict[str, tuple[Expr, int]] = field(default_factory=dict)   # ad da: (expr, col)
    names: dict[str, tuple[str, int]] = field(default_factory=dict)   # rule show: (text, col)
    rule: str = "rectangular"         # the .rule in force, for integrators without rule=
    key_cols: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class Equ:
    name: str
    expr: Expr
    line: int
    col: int


@dataclass
class PatchText:
    file: str
    decls: list[Decl] = field(default_factory=list)
    equs: list[Equ] = field(default_factory=list)
    lines: list[str] = field(default_factory=list)


def tokenize_patch(text: str, file: str, line: int) -> list[Token]:
    """The WNC lexer's tokens, with ``=``, ``!`` and ``#`` as operators of their own."""
    if len(text) > MAX_LINE:
        raise AsmError(f"line longer than {MAX_LINE} characters", file=file, line=line, column=1)
    cut = text.find(";")
    body = text if cut < 0 else text[:cut]
    out: list[Token] = []
    start = 0
    for m in list(_PUNCT.finditer(body)) + [None]:
        end = m.start() if m else len(body)
        try:
            toks = tokenize(body[start:end], file, line)[:-1]
        except AsmError as exc:       # columns relative to the segment: shift them back
            raise AsmError(exc.message, file=file, line=line,
                           column=(exc.column or 1) + start) from None
        out += [replace(t, col=t.col + start) for t in toks]
        if m:
            out.append(Token("op", m.group(), m.group(), m.start() + 1))
            start = m.end()
    out.append(Token("end", "", None, len(body) + 1))
    return out


def parse_patch(text: str, file: str) -> PatchText:
    """Every statement of ``text`` (already decoded), located as ``file:line:col``."""
    patch = PatchText(file, lines=text.split("\n"))
    rule = "rectangular"
    names: dict[str, int] = {}
    for lineno, raw in enumerate(patch.lines, start=1):
        raw = raw.rstrip("\r")
        p = Parser(tokenize_patch(raw, file, lineno), file, lineno)
        if p.at_end():
            continue
        tok = p.tok
        if tok.kind == "directive":
            p.pos += 1
            if tok.value == "equ":
                n = _ident(p, ".equ needs a name")
                p.expect_op(",", "','")
                patch.equs.append(Equ(n.text, p.expr(), lineno, n.col))
                _define(names, n, file, lineno)
            elif tok.value == "rule":
                rule = _rule(p, _ident(p, f".rule needs one of {', '.join(RULES)}"))
            else:
                raise p.error(f"unknown directive {tok.text!r} (expected .equ or .rule)", tok)
            p.expect_end()
            continue
        if tok.kind != "ident" or tok.text.lower() not in KINDS:
            raise p.error(f"unknown statement {describe(tok)} (expected "
                          f"{', '.join(KINDS)}, .equ or .rule)")
        p.pos += 1
        kind = tok.text.lower()
        n = _ident(p, f"{kind} needs a name")
        if n.text == "dt":
            raise p.error("'dt' is the constant increment (+1 per cycle), not a name to declare",
                          n)
        _define(names, n, file, lineno)
        d = Decl(kind, n.text, lineno, n.col, rule=rule)
        if p.at_op("@"):
            at = p.tok
            p.pos += 1
            if kind not in ("integrator", "servo"):
                raise p.error(f"an {kind} has no slot to pin (use ad= / da=)", at)
            d.pin, d.pin_col = p.expr(), at.col
        if kind == "output" and p.at_op("="):
            _short_output(p, d, n)
        while not p.at_end():
            _field(p, d)
        patch.decls.append(d)
    return patch


def _short_output(p: Parser, d: Decl, n: Token) -> None:
    """``output da3 = UNIT``: the name gives the D/A channel."""
    m = re.fullmatch(r"da([0-9]{1,3})", n.text)
    if m is None:
        raise p.error(f"'output {n.text} = UNIT' needs a name daN (the D/A channel), or write "
                      f"'output {n.text} da=N show=UNIT'")
    p.pos += 1
    t = _ident(p, "expected the unit the D/A channel shows")
    d.ints["da"] = (Num(int(m.group(1)), n.col + 2), n.col + 2)
    d.names["show"] = (t.text, t.col)
    d.key_cols.update(da=n.col, show=t.col)


def _ident(p: Parser, what: str) -> Token:
    if p.tok.kind != "ident":
        raise p.error(f"{what}, found {describe(p.tok)}")
    t = p.tok
    p.pos += 1
    return t


def _define(names: dict[str, int], n: Token, file: str, line: int) -> None:
    if n.text in names:
        raise AsmError(f"duplicate name {n.text!r} (first defined at line {names[n.text]})",
                       file=file, line=line, column=n.col)
    names[n.text] = line


def _rule(p: Parser, t: Token) -> str:
    if t.text.lower() not in RULES:
        raise p.error(f"unknown rule {t.text!r} (expected {' or '.join(RULES)})", t)
    return t.text.lower()


def _field(p: Parser, d: Decl) -> None:
    key = _ident(p, "expected key=value")
    k = key.text.lower()
    if k not in KEYS[d.kind]:
        if d.kind == "integrator" and k == "dy3":
            raise p.error("an integrator has two dy inputs (dy1, dy2): dy3 is a servo's", key)
        if d.kind == "servo" and k == "rule":
            raise p.error("a servo does not integrate: rule= (trapezoidal) is for integrators",
                          key)
        raise p.error(f"unknown key {key.text!r} for an {d.kind} "
                      f"(expected {', '.join(KEYS[d.kind])})", key)
    p.expect_op("=", f"'=' after {key.text}")
    if k in d.key_cols or (k == "dy" and any(f in d.key_cols for f in ("dy1", "dy2", "dy3"))) \
            or (k.startswith("dy") and k != "dy" and "dy" in d.key_cols):
        raise p.error(f"{key.text}= given twice (dy= fills dy1, dy2, ... in order)"
                      if k.startswith("dy") else f"{key.text}= given twice", key)
    d.key_cols[k] = key.col
    if k in _SOURCE_KEYS:
        sources = [_source(p)]
        while p.at_op(","):
            p.pos += 1
            sources.append(_source(p))
        if k == "dy":
            limit = 2 if d.kind == "integrator" else 3
            if len(sources) > limit:
                s = sources[limit]
                fields = "dy1, dy2" + (", dy3" if limit == 3 else "")
                raise AsmError(f"{d.kind} {d.name!r} has {len(sources)} dy inputs; the program "
                               f"word gives {'an' if limit == 2 else 'a'} {d.kind} {limit} "
                               f"({fields})",
                               file=p.file, line=p.line, column=s.col)
            for i, s in enumerate(sources, start=1):
                d.inputs[f"dy{i}"] = s
        else:
            if len(sources) > 1:
                raise AsmError(f"{key.text}= takes one source (the program word has one "
                               f"{key.text} field)", file=p.file, line=p.line,
                               column=sources[1].col)
            d.inputs[k] = sources[0]
    elif k in _WORD_KEYS:
        raw = p.at_op("#")
        col = p.tok.col
        if raw:
            p.pos += 1
        d.values[k] = Value(p.expr(), raw, p.line, col)
    elif k in _INT_KEYS:
        col = p.tok.col
        d.ints[k] = (p.expr(), col)
    else:
        t = _ident(p, f"{key.text}= needs a name")
        d.names[k] = (_rule(p, t) if k == "rule" else t.text, t.col)


def _source(p: Parser) -> Source:
    negate = False
    if p.at_op("+", "-"):
        negate = p.tok.text == "-"
        p.pos += 1
    t = _ident(p, "expected a source (a unit, an input or dt)")
    required = p.at_op("!")
    if required:
        p.pos += 1
    return Source(t.text, negate, required, p.line, t.col)
