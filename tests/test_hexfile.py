"""ROM files: $readmemh words plus the symbol table in comments; atomic writes; bad lines."""

from __future__ import annotations

import os

import pytest

from alpha69.errors import UserError

from alpha69.asm import AsmError, assemble_text, format_hex, parse_hex, read_hex, write_hex
from alpha69.asm.wnc.image import Image

SRC = """
        .input  AZ, 1
        .output OUT, 2
        .var    t, 3
        .equ    GAIN, 0.75
        .equ    N, 5
start:  LOAD    AZ
        MUL     k
        STORE   OUT
        JMP     start
k:      .fix    GAIN, 15
        .int    -3
        .word   0x155
"""


def test_round_trip_words_symbols_roles(tmp_path):
    img = assemble_text(SRC)
    path = tmp_path / "rom.hex"
    write_hex(img, path)
    text = path.read_text()
    lines = [line for line in text.splitlines() if line and not line.startswith(("//", "@"))]
    assert len(lines) == 256 and all(len(line.split()[0]) == 3 for line in lines)
    assert "// @input AZ 1" in text and "// @output OUT 2" in text
    assert "// @sym t scratch 3 3 var" in text
    back = read_hex(path)
    assert back.rom == img.rom
    assert back.inputs == img.inputs and back.outputs == img.outputs
    for name, s in img.symbols.items():
        b = back.symbols[name]
        assert (b.kind, b.value, b.words, b.io) == (s.kind, s.value, s.words, s.io)
    assert [w.role if w else None for w in back.words] == \
        [w.role if w else None for w in img.words]
    k = img.symbols["k"].value
    assert back.words[k].frac_bits == 15 and back.words[k].constant == 24576
    assert back.usage() == img.usage()
    assert not [n for n in os.listdir(tmp_path) if n != "rom.hex"]


def test_plain_readmemh_and_at_lines():
    img = parse_hex("// a comment\n// @words 4\n@10\n3FF 001 // trailing\n\n@0\n 2a\n@0000FF\n1\n")
    assert img.rom[0x10:0x12] == [0x3FF, 1] and img.rom[0] == 0x2A and img.rom[255] == 1
    assert img.words[0x10].role == "word" and img.words[1] is None
    assert img.rom_used == 4


@pytest.mark.parametrize("text,line,frag", [
    ("000\n400\n", 2, "bad word '400'"),
    ("000\nxyz\n", 2, "bad word"),
    ("@100\n", 1, "bad address '@100'"),
    ("@zz\n", 1, "bad address"),
    ("@FF\n000\n000\n", 3, "more than 256 words"),
    ("@1\n000\n@1\n001\n", 4, "given twice"),
    ("// @sym a nope 1 1 -\n", 1, "bad @sym line"),
    ("// @sym a rom 999 1 -\n", 1, "out of range"),
    ("// @sym a scratch x 1 -\n", 1, "bad @sym value"),
    ("// @sym a equ nan 1 -\n", 1, "bad @sym value"),
    ("// @input A\n", 1, "bad @input line"),
    ("// @roles iii\n", 1, "bad @roles line"),
    ("// @frac 1 99\n", 1, "bad @frac line"),
    ("/* block */\n", 1, "bad word"),
])
def test_bad_lines(text, line, frag):
    with pytest.raises(AsmError) as ei:
        parse_hex(text, "f.hex")
    assert frag in ei.value.message
    assert str(ei.value).startswith(f"f.hex:{line}: error: ")


@pytest.mark.parametrize("text,frag", [
    ("", "no '// @words N' line"),
    ("000\n001\n", "no '// @words N' line"),
    ("// @words 3\n000\n001\n", r"2 words, but the @words line \(line 1\) says 3"),
    ("// @words 0\n", "bad @words line"),
    ("// @words 1\n// @words 1\n000\n", "bad @words line"),
])
def test_word_count_required(text, frag):
    """A truncated or empty ROM file was once a ROM of no-ops."""
    with pytest.raises(AsmError, match=frag):
        parse_hex(text, "f.hex")


def test_truncated_written_file_is_refused(tmp_path):
    img = assemble_text("LOAD 1\nADD 2\n")
    text = format_hex(img)
    assert parse_hex(text).rom == img.rom
    with pytest.raises(AsmError, match="truncated"):
        parse_hex(text[: len(text) // 2].rsplit("\n", 1)[0] + "\n", "t.hex")


def test_read_errors(tmp_path):
    with pytest.raises(AsmError, match="cannot read"):
        read_hex(tmp_path / "missing.hex")
    (tmp_path / "bin.hex").write_bytes(b"\xff\x00\xfe")
    with pytest.raises(AsmError, match="not a text file"):
        read_hex(tmp_path / "bin.hex")


def test_write_is_atomic(tmp_path):
    img = Image()
    path = tmp_path / "rom.hex"
    path.write_text("old contents\n")
    with pytest.raises(UserError, match="cannot write"):
        write_hex(img, tmp_path / "nodir" / "rom.hex")
    write_hex(img, path)
    assert parse_hex(path.read_text()).rom == [0] * 256
    assert os.listdir(tmp_path) == ["rom.hex"]


def test_format_hex_comments_are_ignored_by_reader():
    img = assemble_text(" LOAD 1\n")
    text = format_hex(img, {0: "LOAD 1"})
    assert "021  // 000 LOAD 1" in text
    assert parse_hex(text).rom == img.rom
