"""Instruction-word fields as Amaranth slices, taken from ``isa.tables.FIELDS`` (report 4.3.1).

The RTL never re-types a field position: ``field(word, "order")`` is ``word[5:9]`` because the
table says so.
"""

from amaranth import Value

from alpha69.isa.wnc.tables import EXTENDED, FIELDS, Order

__all__ = ["field", "order_of", "names_rom", "EXTENDED"]


def field(word: Value, name: str) -> Value:
    f = FIELDS[name]
    return word[f.lsb:f.lsb + f.width]


def order_of(word: Value):
    """The order field as an ``Order`` enum view (undefined codes compare unequal to every order)."""
    return Order(field(word, "order"))


def names_rom(word: Value) -> Value:
    """The address field is the reserved value 31 (extended form, for the orders that have one)."""
    return field(word, "address") == EXTENDED
