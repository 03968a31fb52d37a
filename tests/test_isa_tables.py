"""The ISA tables are the one source of truth: encodings round-trip and the docs are generated
from them (docs/isa.md must be current)."""

from pathlib import Path


from alpha69.isa import docgen as shared_docgen
from alpha69.isa.wnc import docgen
from alpha69.isa.wnc.tables import (EXTENDED, FIELDS, ORDERS, Order, decode, encode,
                                    format_instruction, is_extended, phases)

ROOT = Path(__file__).resolve().parents[1]


def test_every_word_decodes_and_reencodes():
    for word in range(1024):
        d = decode(word)
        if d.order is not None:
            assert encode(d.order, d.address, d.index) == word
        assert FIELDS["address"].get(word) == d.address


def test_table_iii_numbering():
    names = [info.name for info in sorted(ORDERS.values(), key=lambda i: i.order.value)]
    assert [o.value for o in Order] == list(range(1, 11))
    assert names[0] == "Load" and names[5] == "Divide" and names[9].startswith("Shift Left")


def test_extended_rule():
    assert is_extended(encode(Order.LOAD, EXTENDED))
    assert is_extended(encode(Order.JN, EXTENDED, True))
    assert not is_extended(encode(Order.SR, EXTENDED))        # a shift count of 31
    assert not is_extended(encode(Order.LOAD, 30, True))      # decided by the field, not ea
    assert phases(encode(Order.JMP, EXTENDED))[-1].name == "ADDRESS"


def test_format_instruction():
    assert format_instruction(encode(Order.ADD, 5, True)) == "ADD 5,X"
    assert format_instruction(encode(Order.MUL, EXTENDED), 0o123) == "MUL @0o123"
    assert format_instruction(0) == ".word 0o0000"


def test_docs_isa_tables_are_current():
    text = (ROOT / "docs" / "isa.md").read_text()
    assert shared_docgen.render(text, docgen.SECTIONS) == text, \
        "docs/isa.md is stale: run `alpha69 docs`"
    for name in docgen.SECTIONS:
        assert f"BEGIN GENERATED: {name}" in text


def test_docs_generated_numbers_come_from_tables():
    table = docgen.instruction_table()
    assert "| `MUL` | Multiply | operand address | 288 clocks, 144 us" in table
    assert "| `DIV` | Divide | operand address | 576 clocks, 288 us" in table
