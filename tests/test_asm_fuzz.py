"""Random text into the assembler: an Image or an AsmError with a line number, nothing else."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, given, settings, strategies as st

from alpha69.asm import AsmError, assemble_text, parse_hex
from alpha69.asm.wnc.image import Image

_SCALE = 10 if os.environ.get("HYPOTHESIS_PROFILE") == "long" else 1
SETTINGS = settings(deadline=None, max_examples=_SCALE * 300,
                    suppress_health_check=[HealthCheck.too_slow])

TOKENS = ["LOAD", "store", "ADD", "SUB", "MUL", "DIV", "JMP", "JN", "SR", "SL", "x", "X", ",",
          ":", "@", "(", ")", "+", "-", "*", "/", "%", "<<", ">>", "&", "|", "^", "~", ";",
          "0", "1", "31", "30", "255", "256", "0x3FF", "0b101", "0o17", "1.5", "1e400", "-0.5",
          "a", "b", "lab", "INDEX", ".equ", ".var", ".reg", ".input", ".output", ".org",
          ".word", ".int", ".fix", ".addr", '.include "nope.s"', ".include", '"', "a:", "b:",
          "lab:", "\n", "\n", "\n", " ", "\t", "$", "é", "\r", "0x", "15"]


def check(text: str) -> None:
    try:
        img = assemble_text(text)
    except AsmError as e:
        assert e.line is not None and e.line >= 1, str(e)
        assert e.file == "<input>" or e.file.endswith("nope.s")
        return
    assert isinstance(img, Image) and len(img.rom) == 256
    assert all(0 <= w < 1024 for w in img.rom)


@SETTINGS
@given(st.text(max_size=300))
def test_random_text(text):
    check(text)


@SETTINGS
@given(st.lists(st.sampled_from(TOKENS), max_size=80))
def test_token_soup(tokens):
    check(" ".join(tokens))


@SETTINGS
@given(st.lists(st.sampled_from(TOKENS), max_size=60))
def test_token_soup_no_spaces(tokens):
    check("".join(tokens))


@SETTINGS
@given(st.text(max_size=300))
def test_random_hex_text(text):
    try:
        img = parse_hex(text, "r.hex")
    except AsmError as e:
        assert e.line is not None
        return
    assert len(img.rom) == 256
