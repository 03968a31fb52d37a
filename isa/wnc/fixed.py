"""Number formats of the whole-number computer: 16-bit two's-complement words (Table II).

A word is an integer 0..0xFFFF as stored; ``signed()`` gives its two's-complement value. A
fixed-point quantity is a word with a chosen number of fraction bits ("Q format"): with 15 fraction
bits a word is a fraction in [-1, 1), the machine's natural scale for Multiply and Divide.
"""

from __future__ import annotations

from alpha69.isa.wnc.tables import WORD_BITS

MASK = (1 << WORD_BITS) - 1
SIGN = 1 << (WORD_BITS - 1)
MIN = -SIGN
MAX = SIGN - 1


def word(value: int) -> int:
    """The stored word (two's complement, wrapped) of an integer."""
    return value & MASK


def signed(w: int) -> int:
    """The two's-complement value of a stored word."""
    w &= MASK
    return w - (1 << WORD_BITS) if w & SIGN else w


def negative(w: int) -> bool:
    return bool(w & SIGN)


def to_fixed(value: float, frac_bits: int) -> int:
    """Round a real number to the signed integer of a word with ``frac_bits`` fraction bits.

    Raises ValueError when it does not fit in a 16-bit two's-complement word.
    """
    n = round(value * (1 << frac_bits)) if frac_bits >= 0 else round(value / (1 << -frac_bits))
    if not MIN <= n <= MAX:
        raise ValueError(f"{value!r} at {frac_bits} fraction bits is {n}, outside {MIN}..{MAX}")
    return n


def from_fixed(w: int, frac_bits: int) -> float:
    """The real value of a stored word with ``frac_bits`` fraction bits."""
    return signed(w) / (1 << frac_bits) if frac_bits >= 0 else signed(w) * (1 << -frac_bits)
