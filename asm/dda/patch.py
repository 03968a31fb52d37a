"""The DDA patch compiler: a patch diagram in text (report Section V.3, Figure 27: "a 'patch'
diagram showing the interconnection of computing elements") -> :class:`DDAProgram`, the contents
of the DDA's read-only memories (program, scale constants, initial conditions, D/A map).

- :func:`assemble_patch` / :func:`assemble_patch_file`: source -> :class:`CompiledPatch` (the
  program, every unit with its slot, every connection same-cycle or delayed and why); errors are
  :class:`AsmError` (file:line:column).
- ``patch_parse.py`` reads the text, ``patch_order.py`` chooses the slots, ``patch_listing.py``
  prints the listing, ``patch_image.py`` writes and reads the image file, ``patch_format.py``
  turns any program back into patch text. Language: ``docs/dda-patch.md``.

A variant of the machine (``assemble_patch(..., params=DDAParams(word_bits=24))``,
``isa.dda.params``) has its own limits: its integrators and servos, its word's range, and its
full scale for fractions (``q=0.25`` is 0.25 x 2^(word_bits - 1)); the program is for it
(``DDAProgram.params``). ``lift_bits``: a patch written for the report's 20-bit words placed on
a longer word (docs/interpretations.md W-3): its units' raw words (``q=#``, ``y=#``, ``r=#``)
shifted left by ``lift_bits``, the extra bits being fraction bits below the report's LSB, so
every register holds the value it held and every increment keeps its weight; an input's
whole word (``w=#``) is an A/D count and stays.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from alpha69.errors import describe_number
from alpha69.readers import read_text
from alpha69.isa.dda.tables import (CHANNELS, DA_CHANNELS, REPORT, WORD_BITS, DDAParams,
                                    DDAProgram, encode_program_word)

from alpha69.asm.expr import (Binary, Expr, MAX_DEPTH, Sym, Unary, Value as ExprValue, evaluate,
                              fix_quantize)
from alpha69.asm.lexer import AsmError
from alpha69.asm.dda.order import Conn, Node, assign_slots
from alpha69.asm.dda.parse import Decl, PatchText, Value, parse_patch

__all__ = ["assemble_patch", "assemble_patch_file", "CompiledPatch", "UnitInfo", "InputInfo",
           "OutputInfo", "AsmError", "FRAC_BITS", "word_fraction"]

FRAC_BITS = WORD_BITS - 1       # a value of 1.0 would be 2^19: full scale of a 20-bit word
_DY = ("dy1", "dy2", "dy3")


def word_fraction(word: int, params: DDAParams = REPORT) -> float:
    """A word as a fraction of full scale (what ``q=0.25`` means)."""
    return word / (1 << params.word_bits - 1)


@dataclass
class UnitInfo:
    slot: int
    kind: str
    name: str
    line: int
    trapezoidal: bool
    q: int
    y0: int
    r0: int
    conns: dict[str, Conn] = field(default_factory=dict)     # dx, dy1, dy2, dy3 -> connection


@dataclass
class InputInfo:
    channel: int
    name: str
    w0: int
    line: int


@dataclass
class OutputInfo:
    da: int
    name: str
    unit: str
    line: int


@dataclass
class CompiledPatch:
    file: str
    program: DDAProgram
    units: list[UnitInfo]              # in slot order
    inputs: list[InputInfo]            # in channel order
    outputs: list[OutputInfo]          # in D/A channel order
    lines: list[str] = field(default_factory=list)

    @property
    def delayed(self) -> list[tuple[UnitInfo, str, Conn]]:
        return [(u, f, c) for u in self.units for f, c in u.conns.items() if not c.same]

    def usage(self) -> str:
        n_int = sum(u.kind == "integrator" for u in self.units)
        p = self.program.params
        return (f"integrators {n_int}/{p.integrators}, servos {len(self.units) - n_int}/"
                f"{p.servos}, "
                f"channels {len(self.inputs)}/{CHANNELS}, D/A {len(self.outputs)}/{DA_CHANNELS}, "
                f"{len(self.delayed)} delayed connections")


class _Compiler:
    def __init__(self, patch: PatchText, params: DDAParams = REPORT, lift_bits: int = 0):
        self.patch, self.file = patch, patch.file
        self.params = params
        self.lift_bits = lift_bits
        self.equs = {e.name: e for e in patch.equs}
        self.decls = {d.name: d for d in patch.decls}
        self.cache: dict[str, ExprValue] = {}
        self.evaluating: list[str] = []
        self.pins: list[tuple[int, str]] = []         # (slot, unit) pinned so far

    def err(self, msg: str, line: int, col: int) -> AsmError:
        return AsmError(msg, file=self.file, line=line, column=col)

    # --- values ---------------------------------------------------------------------------------
    def lookup(self, line: int):
        def look(sym: Sym) -> ExprValue:
            e = self.equs.get(sym.name)
            if e is None:
                d = self.decls.get(sym.name)
                what = f"an {d.kind}, not a constant" if d else "undefined constant"
                raise self.err(f"{sym.name!r}: {what}" if d else f"{what} {sym.name!r}",
                               line, sym.col)
            if sym.name in self.cache:
                return self.cache[sym.name]
            if sym.name in self.evaluating:
                raise self.err(f"{sym.name!r} is defined in terms of itself", line, sym.col)
            if len(self.evaluating) >= MAX_DEPTH // 2:
                raise self.err("constant definitions nested too deep", line, sym.col)
            self.evaluating.append(sym.name)
            try:
                v = evaluate(e.expr, self.lookup(e.line), file=self.file, line=e.line)
            finally:
                self.evaluating.pop()
            self.cache[sym.name] = v
            return v
        return look

    def number(self, expr: Expr, line: int) -> int | float:
        return evaluate(expr, self.lookup(line), file=self.file, line=line).value

    def integer(self, expr: Expr, line: int, col: int, what: str, lo: int, hi: int) -> int:
        v = self.number(expr, line)
        if isinstance(v, float):
            raise self.err(f"{what} must be an integer, not {describe_number(v)}", line, col)
        if not lo <= v <= hi:
            raise self.err(f"{what} {describe_number(v)} out of range {lo}-{hi}", line, col)
        return v

    def word(self, key: str, v: Value | None) -> int:
        if v is None:
            return 0
        x = self.number(v.expr, v.line)
        shown = describe_number(x)          # a message quotes a short form of any value
        p = self.params
        WORD_MIN, WORD_MAX, FRAC_BITS = p.word_min, p.word_max, p.word_bits - 1
        if v.raw:
            if isinstance(x, float):
                raise self.err(f"{key}=#{shown}: a raw word (#) must be an integer", v.line,
                               v.col)
            if key != "w":                  # a unit's word lifted; an A/D count stays
                x <<= self.lift_bits
                shown = describe_number(x)
            if not WORD_MIN <= x <= WORD_MAX:
                raise self.err(f"{key}=#{shown} is outside the {p.word_bits}-bit word's range "
                               f"{WORD_MIN}..{WORD_MAX}", v.line, v.col)
            return x
        if isinstance(x, int) and _divides(v.expr):
            raise self.err(f"{key}= is a fraction, and integer division truncates it to {shown}: "
                           f"write a real (1.0/1024)", v.line, v.col)
        try:
            w = fix_quantize(x, FRAC_BITS)
        except OverflowError:               # x * 2^19 beyond a double: far outside the word
            w = None
        if w is None or not WORD_MIN <= w <= WORD_MAX:
            where = (f"is {describe_number(w)} (x 2^{FRAC_BITS}), outside {WORD_MIN}..{WORD_MAX}"
                     if w is not None else "is far outside the word")
            raise self.err(f"{key}={shown} {where} (fractions -1 to "
                           f"{word_fraction(WORD_MAX, p)!r}; #n gives a raw word)", v.line,
                           v.col)
        return w

    # --- the whole patch ------------------------------------------------------------------------
    def run(self) -> CompiledPatch:
        decls = self.patch.decls
        if not decls:
            raise AsmError("nothing to compile: no integrator, servo, input or output",
                           file=self.file, line=1, column=1)
        p = self.params
        limits = {"integrator": p.integrators, "servo": p.servos, "input": CHANNELS,
                  "output": DA_CHANNELS}
        counts = dict.fromkeys(limits, 0)
        for d in decls:
            counts[d.kind] += 1
            if counts[d.kind] > limits[d.kind]:
                what = {"input": "inputs (A/D channels)", "output": "outputs (D/A channels)"}
                raise self.err(f"more than {limits[d.kind]} "
                               f"{what.get(d.kind, d.kind + 's')}: the DDA has "
                               f"{limits[d.kind]}", d.line, d.col)
        for e in self.patch.equs:
            self.lookup(e.line)(Sym(e.name, e.col))
        inputs = self.inputs([d for d in decls if d.kind == "input"])
        channel_of = {i.name: i.channel for i in inputs}
        nodes, conns = [], []
        for d in decls:
            if d.kind in ("integrator", "servo"):
                nodes.append(self.node(d, len(nodes)))
                conns += self.connections(d, channel_of, len(conns))
        slots = assign_slots(nodes, conns, self.file, p)
        units = [self.unit(d, slots[d.name], conns) for d in decls
                 if d.kind in ("integrator", "servo")]
        units.sort(key=lambda u: u.slot)
        outputs = self.outputs([d for d in decls if d.kind == "output"], slots)
        prog = DDAProgram(params=p)
        for u in units:
            addr = {f: self.address(c, slots) for f, c in u.conns.items()}
            neg = {f: self.decls[u.name].inputs[f].negate for f in u.conns}
            src = {f: (addr[f], neg[f]) if f in addr else None for f in ("dx",) + _DY}
            if "check" in u.conns and neg["check"]:
                c = u.conns["check"]
                raise self.err("check= takes a source without a sign (the check point is the "
                               "source's initial value)", c.line, c.col - 1)
            prog.program[u.slot] = encode_program_word(src["dx"], [src[f] for f in _DY],
                                                       u.trapezoidal, addr.get("check"), p)
            prog.scale[u.slot], prog.y0[u.slot], prog.r0[u.slot] = u.q, u.y0, u.r0
            prog.unit_names[u.slot] = u.name
        for i in inputs:
            prog.w0[i.channel] = i.w0
            prog.channel_names[i.channel] = i.name
        for o in outputs:
            prog.da_map[o.da] = slots[o.unit]
            prog.da_names[o.da] = o.name
        prog.check()
        return CompiledPatch(self.file, prog, units, inputs, outputs, self.patch.lines)

    def inputs(self, decls: list[Decl]) -> list[InputInfo]:
        used: dict[int, Decl] = {}
        out = []
        for d in decls:
            if "ad" not in d.ints:
                raise self.err(f"input {d.name!r} needs ad= (its A/D channel, 0-{CHANNELS - 1})",
                               d.line, d.col)
            expr, col = d.ints["ad"]
            c = self.integer(expr, d.line, col, "A/D channel", 0, CHANNELS - 1)
            if c in used:
                raise self.err(f"A/D channel {c} is already input {used[c].name!r} (line "
                               f"{used[c].line})", d.line, col)
            used[c] = d
            out.append(InputInfo(c, d.name, self.word("w", d.values.get("w")), d.line))
        return sorted(out, key=lambda i: i.channel)

    def outputs(self, decls: list[Decl], slots: dict[str, int]) -> list[OutputInfo]:
        used: dict[int, Decl] = {}
        out = []
        for d in decls:
            for k in ("da", "show"):
                if k not in (d.ints if k == "da" else d.names):
                    raise self.err(f"output {d.name!r} needs {k}= "
                                   f"({'its D/A channel' if k == 'da' else 'the unit it shows'})",
                                   d.line, d.col)
            expr, col = d.ints["da"]
            j = self.integer(expr, d.line, col, "D/A channel", 0, DA_CHANNELS - 1)
            if j in used:
                raise self.err(f"D/A channel {j} is already output {used[j].name!r} (line "
                               f"{used[j].line})", d.line, col)
            used[j] = d
            unit, ucol = d.names["show"]
            if unit not in slots:
                target = self.decls.get(unit)
                what = (f"{unit!r} is an {target.kind}: a D/A channel shows a unit's Y register"
                        if target else f"undefined unit {unit!r}")
                raise self.err(what, d.line, ucol)
            out.append(OutputInfo(j, d.name, unit, d.line))
        return sorted(out, key=lambda o: o.da)

    def node(self, d: Decl, index: int) -> Node:
        pin = None
        if d.pin is not None:
            p = self.params
            lo, hi = ((0, p.integrators - 1) if d.kind == "integrator" else
                      (p.integrators, p.units - 1))
            pin = self.integer(d.pin, d.line, d.pin_col + 1, f"{d.kind} slot", lo, hi)
            for other in self.pins:
                if other[0] == pin:
                    raise self.err(f"slot {pin} is already pinned by {other[1]!r}", d.line,
                                   d.pin_col)
            self.pins.append((pin, d.name))
        return Node(d.name, d.kind, pin, index, d.line, d.col)

    def connections(self, d: Decl, channel_of: dict[str, int], start: int) -> list[Conn]:
        out = []
        for f in ("dx",) + _DY + ("check",):
            s = d.inputs.get(f)
            if s is None:
                continue
            if s.name == "dt" and f == "check":
                raise self.err("dt is never at a check point: check= names a unit or an input "
                               "(3.3, D18)", s.line, s.col)
            if s.name == "dt":
                src: str | int = "dt"
            elif s.name in channel_of:
                src = channel_of[s.name]
            elif s.name in self.decls and self.decls[s.name].kind in ("integrator", "servo"):
                src = s.name
            else:
                target = self.decls.get(s.name) or self.equs.get(s.name)
                what = ("a D/A output" if isinstance(target, Decl) else "a constant") \
                    if target else None
                raise self.err(f"{s.name!r} is {what}, not a source (a unit, an input or dt)"
                               if what else f"undefined source {s.name!r}", s.line, s.col)
            out.append(Conn(src, d.name, f, s.required, start + len(out), s.line, s.col, s.name))
        if any(f in d.inputs for f in _DY) and "q" not in d.values:
            raise self.err(f"{d.kind} {d.name!r} has dy inputs but no q= (the Y increment)",
                           d.line, d.col)
        return out

    def unit(self, d: Decl, slot: int, conns: list[Conn]) -> UnitInfo:
        rule = d.names.get("rule", (d.rule, 0))[0] if d.kind == "integrator" else "rectangular"
        u = UnitInfo(slot, d.kind, d.name, d.line, rule == "trapezoidal",
                     self.word("q", d.values.get("q")), self.word("y", d.values.get("y")),
                     self.word("r", d.values.get("r")))
        u.conns = {c.fld: c for c in conns if c.dst == d.name}
        return u

    def address(self, c: Conn, slots: dict[str, int]) -> int:
        if c.src == "dt":
            return self.params.dt_addr
        if isinstance(c.src, int):
            return self.params.channel_base + c.src
        return slots[c.src]


def _divides(e: Expr) -> bool:
    if isinstance(e, Binary):
        return e.op in ("/", "%") or _divides(e.left) or _divides(e.right)
    if isinstance(e, Unary):
        return _divides(e.operand)
    return False


def assemble_patch(text: str, filename: str = "<patch>", params: DDAParams = REPORT,
                   lift_bits: int = 0) -> CompiledPatch:
    """Compile patch source text for machine ``params`` (the report's by default);
    ``filename`` locates errors; ``lift_bits`` (see above): 0, or up to the extra bits of the
    variant's word."""
    if not 0 <= lift_bits <= params.word_bits - REPORT.word_bits:
        raise ValueError(f"lift_bits {lift_bits}: 0 to {params.word_bits - REPORT.word_bits} on "
                         f"{params.word_bits}-bit words")
    patch = parse_patch(text, filename)
    c = _Compiler(patch, params, lift_bits)
    try:
        return c.run()
    except RecursionError:
        raise AsmError("expressions or definitions nested too deep", file=filename) from None


def assemble_patch_file(path: str | os.PathLike) -> CompiledPatch:
    """Compile a patch file (UTF-8, a byte order mark allowed; a byte that is not UTF-8 is an
    error at its line and column)."""
    return assemble_patch(read_text(path, "patch"), os.fspath(path))
