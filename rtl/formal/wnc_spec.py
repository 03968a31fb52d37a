"""The whole-number computer's orders as word-parallel logic (report 4.3, Table III): the
specification the bit-serial RTL (``rtl/wnc``) is proved against.

One combinational step from the architectural state at an instruction boundary (accumulator A,
M-Q register, extension flip-flop E, program counter, index register X = scratchpad word 0) and
the instruction's words to the state at the next boundary. Nothing here is bit-serial: an add
is one 16-bit ``+``, a multiply the 16 word-level steps of the golden model's ``_p_mul_step``
unrolled, a divide the nonrestoring steps of ``_p_div_*`` unrolled (docs/interpretations.md W7,
W8). Which orders exist, their operand kinds and clock counts come from ``isa.wnc.tables``
(``ORDERS``, ``clocks``): ``SEMANTICS`` must name every order of the table (checked at import).
``tests/test_formal.py`` checks this model against ``alpha69.isa.wnc.golden`` by hypothesis.

Inputs the harness supplies: ``mem_ea``, the scratchpad word at the effective address ``ea``
(an output of this model), and ``rom_const``, the ROM constant at ``ea`` (two words, W5).
"""

from __future__ import annotations

from amaranth import Cat, Const, Elaboratable, Module, Mux, Signal

from alpha69.isa.wnc.tables import (ADDR_FIELD_BITS, EXTENDED, FIELDS, INSTR_BITS, ORDER_FIELD_BITS,
                                    ORDERS, ROM_ADDR_BITS, WORD_BITS, OperandKind, Order, clocks)

__all__ = ["WncSpec", "SEMANTICS", "form_word", "FORMS", "mul_step", "div_tail"]

_SIGN = WORD_BITS - 1


def form_word(order: Order | None, extended: bool) -> int:
    """A representative instruction word of a form (address 31 or 1): its clock count is the
    form's (``tables.clocks`` depends only on the order code and whether the field is 31)."""
    code = 0 if order is None else int(order.value)
    return FIELDS["order"].put(code) | FIELDS["address"].put(EXTENDED if extended else 1)


# every (order, extended) form of the table, with its clock count; None: an undefined code
FORMS = {(o, ext): clocks(form_word(o, ext)) for o, info in ORDERS.items()
         for ext in ((False, True) if info.extendable else (False,))}
FORMS[(None, False)] = clocks(form_word(None, False))


def _wire(m, value, name):
    """A named signal for an intermediate word (each unrolled step is built once, not copied
    into every expression that uses it)."""
    sig = Signal(len(value), name=name)
    m.d.comb += sig.eq(value)
    return sig


def mul_step(m, a, e, mq, mul, last: bool, step: int):
    """One MUL_STEP word time (golden ``_p_mul_step``, W7) on words: the partial product
    T = {E, A[15:1]} plus (minus, on the last step: the multiplier's sign bit weighs -2^15) the
    multiplicand when MQ[0] is one; A, E <- the 17-bit sum; MQ shifts right taking its bit 0.
    Returns (A, E, MQ)."""
    t = Cat(a[1:], e, e).as_signed()                     # {E, A[15:1]}, 17 bits signed
    total = _wire(m, Mux(mq[0], (t - mul) if last else (t + mul), t)[:WORD_BITS + 1],
                  f"mul_sum{step}")
    return total[:WORD_BITS], total[WORD_BITS], _wire(m, Cat(mq[1:], total[0]), f"mul_mq{step}")


def _mul(m, s, op):
    """MUL_TRANSFER then 16 MUL_STEPs (golden ``_p_mul_*``, W7)."""
    a, mq, e = Const(0, WORD_BITS), s["a"], Const(0, 1)
    mul = _wire(m, op, "mul_m").as_signed()
    for step in range(WORD_BITS):
        a, e, mq = mul_step(m, a, e, mq, mul, step == WORD_BITS - 1, step)
    return {"a": a, "mq": mq, "e": e}


def _div(m, s, op):
    """DIV_CLEAR, DIV_TRIAL, 15 x (DIV_SHIFT, DIV_STEP), DIV_CHECK, DIV_CORRECT, DIV_EXCHANGE
    (golden ``_p_div_*``, W8): the nonrestoring divide with its overflow and final correction."""
    a, e = s["a"], s["e"]
    mq = Const(0, WORD_BITS)
    sd, sa = op[_SIGN], a[_SIGN]
    same = _wire(m, sa == sd, "div_same")
    d = _wire(m, op, "div_d").as_signed()
    trial = Mux(same, a.as_signed() - d, a.as_signed() + d)[:WORD_BITS]
    ovf = _wire(m, Mux(trial == 0, same, trial[_SIGN] == sa), "div_ovf")
    for i in range(WORD_BITS - 1):
        digit = Mux(ovf, same, a[_SIGN] == sd)
        e = _wire(m, Mux(ovf, e, a[_SIGN]), f"div_e{i}")
        a2 = Mux(ovf, a, Cat(Const(0, 1), a[:-1]))
        mq = _wire(m, Cat(digit, mq[:-1]), f"div_mq{i}")
        r2 = Cat(a2, e).as_signed()                      # 2R with E as the 17th bit
        a = _wire(m, Mux(ovf, a2, Mux(mq[0], r2 - d, r2 + d)[:WORD_BITS]), f"div_r{i}")
    q, rem = div_tail(m, a, mq, op, sa, sd, ovf)
    return {"a": q, "mq": rem, "e": e}


def div_tail(m, a, mq, op, sa, sd, ovf):
    """DIV_CHECK, DIV_CORRECT, DIV_EXCHANGE (golden ``_p_div_check`` ...): the remainder's
    correction (wrong sign, or exactly -/+D) and the quotient from the nonrestoring digits.
    ``sa``, ``sd``: the dividend's and divisor's signs; ``ovf``: the quotient overflowed.
    Returns (A, M-Q) = (quotient, remainder)."""
    d = op.as_signed()
    r = a.as_signed()
    sr = a[_SIGN]
    s_pos = _wire(m, sr == sd, "div_s")                 # correction subtracts the divisor
    t = _wire(m, Mux(s_pos, r - d, r + d)[:WORD_BITS], "div_t")
    correct = _wire(m, ~ovf & (((r != 0) & (sr != sa)) | (t == 0)), "div_correct")
    rem = _wire(m, Mux(correct, t, a), "div_rem")
    adj = Mux(ovf, Mux(sa == sd, 0, -1), Mux(correct, Mux(s_pos, 1, -1), 0))
    q = (Cat(Const(1, 1), mq[:-1]) ^ (1 << _SIGN)).as_signed() + adj
    return q[:WORD_BITS], rem


# order -> (module, state, operand, context) -> the state it changes; the context has the
# form (ext), the effective address (ea), the next PC (pc) and the jump target
SEMANTICS = {
    Order.LOAD: lambda m, s, op, c: {"a": op},
    Order.STORE: lambda m, s, op, c: {"store": ~c["ext"] & (c["ea"][:ADDR_FIELD_BITS] != EXTENDED)},
    Order.ADD: lambda m, s, op, c: {"a": (s["a"] + op)[:WORD_BITS]},
    Order.SUB: lambda m, s, op, c: {"a": (s["a"] - op)[:WORD_BITS]},
    Order.MUL: lambda m, s, op, c: _mul(m, s, op),
    Order.DIV: lambda m, s, op, c: _div(m, s, op),
    Order.JMP: lambda m, s, op, c: {"pc": c["target"]},
    Order.JN: lambda m, s, op, c: {"pc": Mux(s["a"][_SIGN], c["target"], c["pc"])},
    Order.SR: lambda m, s, op, c: {"a": (s["a"].as_signed() >> Mux(c["ea"] > WORD_BITS, WORD_BITS,
                                                                   c["ea"]))[:WORD_BITS]},
    Order.SL: lambda m, s, op, c: {"a": (Cat(s["a"], s["a"]) << c["ea"][:4])[WORD_BITS:]},
}
assert set(SEMANTICS) == set(ORDERS), "every order of isa/wnc/tables.py needs its semantics"


class WncSpec(Elaboratable):
    """Inputs: ``word``, ``ext`` (the address word, extended form), ``a``, ``mq``, ``e``, ``pc``,
    ``x``, ``mem_ea``, ``rom_const``. Outputs: ``ea`` (effective address, ROM address or shift
    count), ``reads_mem`` (the result depends on ``mem_ea``), ``a_out``, ``mq_out``, ``e_out``,
    ``pc_out``, ``store`` (scratchpad word ``ea`` <- A), ``clocks`` (from ``tables.clocks``).
    ``orders``: elaborate only these orders (a proof of one order need not carry the others)."""

    def __init__(self, orders=None):
        self.orders = ORDERS if orders is None else {o: ORDERS[o] for o in orders}
        self.word = Signal(INSTR_BITS)
        self.ext = Signal(INSTR_BITS)
        self.a, self.mq, self.x = Signal(WORD_BITS), Signal(WORD_BITS), Signal(WORD_BITS)
        self.e = Signal()
        self.pc = Signal(ROM_ADDR_BITS)
        self.mem_ea = Signal(WORD_BITS)
        self.rom_const = Signal(WORD_BITS)
        self.ea = Signal(ROM_ADDR_BITS)
        self.reads_mem = Signal()
        self.a_out, self.mq_out = Signal(WORD_BITS), Signal(WORD_BITS)
        self.e_out = Signal()
        self.pc_out = Signal(ROM_ADDR_BITS)
        self.store = Signal()
        self.clocks = Signal(range(max(FORMS.values()) + 1))

    def elaborate(self, platform):
        m = Module()
        w = self.word
        code = w[FIELDS["order"].lsb:][:ORDER_FIELD_BITS]
        field = w[:ADDR_FIELD_BITS]
        indexed = w[FIELDS["index"].lsb]
        x = Mux(indexed, self.x, 0)
        m.d.comb += [self.a_out.eq(self.a), self.mq_out.eq(self.mq), self.e_out.eq(self.e),
                     self.pc_out.eq(self.pc + 1), self.store.eq(0), self.reads_mem.eq(0),
                     self.clocks.eq(FORMS[(None, False)]), self.ea.eq((field + x)[:5])]
        state = {"a": self.a, "mq": self.mq, "e": self.e}
        with m.Switch(code):
            for order, info in self.orders.items():      # (a harness elaborates its own)
                with m.Case(order.value):
                    forms = [False] + ([True] if info.extendable else [])
                    ext_form = field == EXTENDED if info.extendable else Const(0, 1)
                    for ext in forms:
                        with m.If(ext_form == ext):
                            self._form(m, order, info, ext, state, x)
        return m

    def _form(self, m, order, info, ext, state, x):
        c = {"ext": Const(int(ext), 1)}
        if ext:
            ea = (self.ext + x)[:ROM_ADDR_BITS]
            c["pc"] = (self.pc + 2)[:ROM_ADDR_BITS]
            c["target"] = ea
            op = self.rom_const
        else:
            ea = self.ea                       # (field + X) mod 32, assigned above
            c["pc"] = (self.pc + 1)[:ROM_ADDR_BITS]
            missing = ea[:ADDR_FIELD_BITS] == EXTENDED          # no scratchpad word 31
            op = Mux(missing, 0, self.mem_ea)
            c["target"] = op[:ROM_ADDR_BITS]
            reads = info.operand in (OperandKind.DATA, OperandKind.TARGET)
            m.d.comb += self.reads_mem.eq(int(reads) & ~missing)
        c["ea"] = ea
        if ext:
            m.d.comb += self.ea.eq(ea)
        out = {"pc": c["pc"], **SEMANTICS[order](m, state, op, c)}
        m.d.comb += [self.clocks.eq(FORMS[(order, ext)]), self.pc_out.eq(out["pc"])]
        for key, sig in (("a", self.a_out), ("mq", self.mq_out), ("e", self.e_out),
                         ("store", self.store)):
            if key in out:
                m.d.comb += sig.eq(out[key])
