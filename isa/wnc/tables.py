"""The whole-number computer's instruction set, defined once (report Section V.4.3, Tables II-III).

Everything that the assembler, the disassembler, the golden model, the RTL sequencer and the docs
generator need to know about the machine's instructions lives in this module: word layout, order
codes, the sequence of word times ("phases") each instruction form steps through, and therefore its
clock count. Nothing else in alpha69 may re-type an opcode, a field position or a clock count.

The report's words and the choices made where it is silent are in ``docs/interpretations.md``;
section numbers in comments below refer to AFFDL-TR-69-93.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from amaranth.lib import enum

__all__ = [
    "CLOCK_HZ", "WORD_BITS", "BIT_TIMES", "INSTR_BITS", "ADDR_FIELD_BITS", "ORDER_FIELD_BITS",
    "ROM_WORDS", "ROM_ADDR_BITS", "SCRATCH_WORDS", "EXTENDED", "INDEX_ADDR", "RESTART_PC",
    "FRAME_CLOCKS", "FRAME_WORD_TIMES", "Order", "Phase", "OperandKind", "OrderInfo", "ORDERS",
    "BY_MNEMONIC", "Field", "FIELDS", "encode", "decode", "phases", "clocks", "is_extended",
    "UNDEFINED_PHASES",
]

# --- Machine constants (Section V.4.3, Table II) -------------------------------------------------

CLOCK_HZ = 2_000_000          # "a basic clock rate of 2 MHz"
WORD_BITS = 16                # "16-bit words", serial binary 2's complement
BIT_TIMES = WORD_BITS         # one word time = 16 clocks = 8 us; every phase lasts one word time
INSTR_BITS = 10               # "An instruction word consists of 10 bits" (4.3.1)
ADDR_FIELD_BITS = 5           # bits 1-5: data memory location
ORDER_FIELD_BITS = 4          # bits 6-9: the order
ROM_WORDS = 256               # "256 Words, 10-Bit, Read-Only"
ROM_ADDR_BITS = 8             # ROM addresses actually decoded (of the 10 an address word carries)
SCRATCH_WORDS = 31            # "31 Words, 16-Bit, Scratchpad"
EXTENDED = 31                 # the one data address "reserved for use when addressing the program
                              # memory": the next program word is the operand's ROM address (4.3.2)
INDEX_ADDR = 0                # the index register is scratchpad word 0 (an "addressable arithmetic
                              # register", 4.3.4); see docs/interpretations.md
RESTART_PC = 0                # "return to the beginning of the computation cycle" (4.3.2)
FRAME_CLOCKS = 40_000         # the real-time clock interrupts "once every 20 milliseconds"
FRAME_WORD_TIMES = FRAME_CLOCKS // BIT_TIMES
assert FRAME_WORD_TIMES * BIT_TIMES == FRAME_CLOCKS


# --- Instruction word layout (4.3.1) -------------------------------------------------------------
# The report numbers the bits 1..10; report bit n is bit n-1 of the word, bit 1 the least
# significant, because a serial machine sends the least significant bit first.

@dataclass(frozen=True)
class Field:
    name: str
    lsb: int
    width: int
    report_bits: str

    @property
    def mask(self) -> int:
        return (1 << self.width) - 1

    def get(self, word: int) -> int:
        return (word >> self.lsb) & self.mask

    def put(self, value: int) -> int:
        if not 0 <= value <= self.mask:
            raise ValueError(f"{self.name} field value {value} does not fit in {self.width} bits")
        return value << self.lsb


FIELDS = {
    "address": Field("address", 0, ADDR_FIELD_BITS, "1-5"),
    "order": Field("order", ADDR_FIELD_BITS, ORDER_FIELD_BITS, "6-9"),
    "index": Field("index", ADDR_FIELD_BITS + ORDER_FIELD_BITS, 1, "10"),
}
assert sum(f.width for f in FIELDS.values()) == INSTR_BITS


class Order(enum.Enum, shape=ORDER_FIELD_BITS):
    """Order codes: the numbering of Table III (1 = Load ... 10 = Shift Left).

    Codes 0 and 11-15 are not orders; the machine executes them as a one-word-time no-operation.
    """
    LOAD = 1
    STORE = 2
    ADD = 3
    SUB = 4
    MUL = 5
    DIV = 6
    JMP = 7
    JN = 8
    SR = 9
    SL = 10


class Phase(enum.Enum, shape=5):
    """The word times the sequencer steps through. Every phase lasts exactly one word time."""
    FETCH = 0         # read the instruction word, PC+1; index adder adds the index register
    ADDRESS = 1       # read the extended address word (ROM), PC+1; index adder; a JMP/JN ends here
    LOAD = 2          # accumulator <- operand
    STORE = 3         # scratchpad word <- accumulator
    ADD = 4           # accumulator <- accumulator + operand
    SUB = 5           # accumulator <- accumulator - operand
    JUMP = 6          # PC <- scratchpad word (low 8 bits), for JMP, or JN with a negative accumulator
    SHIFT_R = 7       # accumulator shifted right n places, sign extended, end off
    SHIFT_L = 8       # accumulator rotated left n places
    MUL_TRANSFER = 9  # M-Q register <- accumulator (the multiplier); accumulator <- 0
    MUL_STEP = 10     # one multiplier bit: add the multiplicand or not, shift right one place
    DIV_CLEAR = 11    # M-Q register <- 0; latch the divisor's and dividend's signs
    DIV_TRIAL = 12    # trial subtraction of the divisor: overflow (quotient out of range) check
    DIV_SHIFT = 13    # partial remainder shifted left; last quotient digit into the M-Q register
    DIV_STEP = 14     # partial remainder +/- divisor (nonrestoring step)
    DIV_CHECK = 15    # trial correction of the final remainder (sign and zero detection)
    DIV_CORRECT = 16  # correction of the final remainder, when the check asked for it
    DIV_EXCHANGE = 17 # accumulator <- quotient (+/- 1), M-Q register <- remainder


class OperandKind(IntEnum):
    """What the 5-bit address field of an order names."""
    DATA = 0     # an operand word: scratchpad (0-30) or, with address 31, ROM via the next word
    STORE = 1    # a destination word: scratchpad only (a store into ROM writes nothing)
    TARGET = 2   # a jump target: ROM address via the next word, or a scratchpad word holding it
    COUNT = 3    # a shift count 0-31 (never extended)


@dataclass(frozen=True)
class OrderInfo:
    order: Order
    mnemonic: str
    name: str                  # the report's name (Table III)
    operand: OperandKind
    body: tuple[Phase, ...]    # phases after FETCH (and ADDRESS, when extended)
    summary: str

    @property
    def extendable(self) -> bool:
        return self.operand != OperandKind.COUNT


_P = Phase
ORDERS: dict[Order, OrderInfo] = {o.order: o for o in [
    OrderInfo(Order.LOAD, "LOAD", "Load", OperandKind.DATA, (_P.LOAD,),
              "A <- M[ea]"),
    OrderInfo(Order.STORE, "STORE", "Store", OperandKind.STORE, (_P.STORE,),
              "M[ea] <- A"),
    OrderInfo(Order.ADD, "ADD", "Add", OperandKind.DATA, (_P.ADD,),
              "A <- A + M[ea] (mod 2^16)"),
    OrderInfo(Order.SUB, "SUB", "Subtract", OperandKind.DATA, (_P.SUB,),
              "A <- A - M[ea] (mod 2^16)"),
    OrderInfo(Order.MUL, "MUL", "Multiply", OperandKind.DATA,
              (_P.MUL_TRANSFER,) + (_P.MUL_STEP,) * WORD_BITS,
              "A <- bits 30..15 of A*M[ea], MQ <- bits 15..0"),
    OrderInfo(Order.DIV, "DIV", "Divide", OperandKind.DATA,
              (_P.DIV_CLEAR, _P.DIV_TRIAL) + (_P.DIV_SHIFT, _P.DIV_STEP) * (WORD_BITS - 1)
              + (_P.DIV_CHECK, _P.DIV_CORRECT, _P.DIV_EXCHANGE),
              "A <- trunc(A*2^15 / M[ea]) (saturated), MQ <- remainder"),
    OrderInfo(Order.JMP, "JMP", "Jump", OperandKind.TARGET, (_P.JUMP,),
              "PC <- target"),
    OrderInfo(Order.JN, "JN", "Jump on Negative", OperandKind.TARGET, (_P.JUMP,),
              "if A < 0: PC <- target"),
    OrderInfo(Order.SR, "SR", "Shift Right (sign extend, end off)", OperandKind.COUNT,
              (_P.SHIFT_R,), "A <- A >> n (arithmetic), n = count + index"),
    OrderInfo(Order.SL, "SL", "Shift Left (circularly)", OperandKind.COUNT,
              (_P.SHIFT_L,), "A <- A rotated left n mod 16 places"),
]}
BY_MNEMONIC: dict[str, OrderInfo] = {info.mnemonic: info for info in ORDERS.values()}

# An undefined order code is a no-operation: the fetch word time only.
UNDEFINED_PHASES: tuple[Phase, ...] = (Phase.FETCH,)


def is_extended(word: int) -> bool:
    """Does this instruction word take the next program word as its (ROM) address?"""
    code = FIELDS["order"].get(word)
    if code not in Order._value2member_map_:
        return False
    info = ORDERS[Order(code)]
    return info.extendable and FIELDS["address"].get(word) == EXTENDED


def phases(word: int) -> tuple[Phase, ...]:
    """The word times the sequencer steps through for this instruction word, in order.

    A JMP or JN in the extended form completes in its ADDRESS word time (its target is the address
    word itself), so it has no JUMP phase.
    """
    code = FIELDS["order"].get(word)
    if code not in Order._value2member_map_:
        return UNDEFINED_PHASES
    info = ORDERS[Order(code)]
    if is_extended(word):
        if info.operand == OperandKind.TARGET:
            return (Phase.FETCH, Phase.ADDRESS)
        return (Phase.FETCH, Phase.ADDRESS) + info.body
    return (Phase.FETCH,) + info.body


def clocks(word: int) -> int:
    """Clock count of an instruction word (independent of operand values and of the condition)."""
    return len(phases(word)) * BIT_TIMES


def encode(order: Order, address: int, index: bool = False) -> int:
    return (FIELDS["order"].put(int(order.value)) | FIELDS["address"].put(address)
            | FIELDS["index"].put(int(index)))


@dataclass(frozen=True)
class Decoded:
    code: int
    order: Order | None
    address: int
    index: bool

    @property
    def info(self) -> OrderInfo | None:
        return ORDERS[self.order] if self.order is not None else None


def decode(word: int) -> Decoded:
    if not 0 <= word < (1 << INSTR_BITS):
        raise ValueError(f"instruction word {word} is not a {INSTR_BITS}-bit value")
    code = FIELDS["order"].get(word)
    order = Order(code) if code in Order._value2member_map_ else None
    return Decoded(code, order, FIELDS["address"].get(word), bool(FIELDS["index"].get(word)))


# The report's own timing claims, asserted here so that a change to the phase lists above that
# breaks them fails at import (Table II and Section 4.3: add 16 us, multiply 144 us, divide 288 us).
assert clocks(encode(Order.ADD, 1)) == 32
assert clocks(encode(Order.MUL, 1)) == 288
assert clocks(encode(Order.DIV, 1)) == 576


def format_instruction(word: int, ext: int | None = None) -> str:
    """A one-line assembler rendering of an instruction (numeric operands), for traces."""
    d = decode(word)
    if d.info is None:
        return f".word 0o{word:04o}"
    suffix = ",X" if d.index else ""
    if is_extended(word):
        operand = "@?" if ext is None else f"@0o{ext:03o}"
    else:
        operand = str(d.address)
    return f"{d.info.mnemonic} {operand}{suffix}"
