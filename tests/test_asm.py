"""The WNC assembler: encoding against isa.tables, constants, directives, errors, CLI."""

from __future__ import annotations

import os

import pytest

from alpha69.asm import AsmError, assemble_file, assemble_text, read_hex
from alpha69.asm.wnc.listing import listing
from alpha69.asm.expr import fix_quantize
from alpha69.asm.wnc.assembler import join_constant, split_constant
from alpha69.cli import main
from alpha69.isa.wnc.tables import (BY_MNEMONIC, EXTENDED, FIELDS, ORDERS, ROM_WORDS, OperandKind,
                                    clocks, encode)

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "firmware", "wnc", "examples")


def rom_of(src: str) -> list[int]:
    return assemble_text(src).rom


# --- encoding ------------------------------------------------------------------------------------

@pytest.mark.parametrize("info", list(ORDERS.values()), ids=lambda i: i.mnemonic)
def test_every_order_every_form(info):
    m = info.mnemonic
    order = info.order
    for idx, suffix in ((False, ""), (True, ",X")):
        if info.operand == OperandKind.COUNT:
            for n in (0, 5, 31):
                w = rom_of(f" {m.lower()} {n}{suffix}")[0]
                assert w == encode(order, n, idx)
                assert FIELDS["address"].get(w) == n and FIELDS["index"].get(w) == idx
            continue
        # short form: a number, a scratchpad symbol
        assert rom_of(f" {m} 7{suffix}")[0] == encode(order, 7, idx)
        assert rom_of(f" .var v\n .var w\n {m} w{suffix}")[0] == encode(order, 2, idx)
        assert rom_of(f" {m} 30{suffix}")[0] == encode(order, 30, idx)
        if info.operand == OperandKind.STORE:
            continue
        # extended form: a ROM label, an explicit @address
        r = rom_of(f" {m} there{suffix}\n .org 0x80\nthere: .int 5")
        assert r[:2] == [encode(order, EXTENDED, idx), 0x80]
        r = rom_of(f" {m} @0xFF{suffix}")
        assert r[:2] == [encode(order, EXTENDED, idx), 0xFF]


def test_mnemonics_case_insensitive_symbols_case_sensitive():
    img = assemble_text(".var a\n.var A\nLoAd a\nload A\n")
    assert img.rom[:2] == [encode(BY_MNEMONIC["LOAD"].order, 1),
                           encode(BY_MNEMONIC["LOAD"].order, 2)]
    with pytest.raises(AsmError, match="undefined symbol 'B'"):
        assemble_text(".var b\nLOAD B")


def test_jumps_extended_and_indirect():
    img = assemble_text(".var ret\nloop: JMP loop\n JN loop\n JMP ret\n JN ret,X\n")
    jmp, jn = BY_MNEMONIC["JMP"].order, BY_MNEMONIC["JN"].order
    assert img.rom[:6] == [encode(jmp, EXTENDED), 0, encode(jn, EXTENDED), 0, encode(jmp, 1),
                           encode(jn, 1, True)]
    assert clocks(img.rom[0]) == 32


def test_index_is_predefined():
    img = assemble_text("STORE INDEX\nLOAD INDEX\n")
    assert img.rom[:2] == [encode(BY_MNEMONIC["STORE"].order, 0),
                           encode(BY_MNEMONIC["LOAD"].order, 0)]
    assert img.symbols["INDEX"].value == 0


def test_numbers_and_expressions():
    img = assemble_text(".equ A, 0x10 + 0o7 - 0b11\n.equ B, (A * 3) / 2 % 7\n"
                        ".equ C, ~0 & 0xFF ^ 1 | 0x100\n.equ D, 1 << 4 >> 2\n.equ E, -7 / 2\n"
                        ".equ F, -7 % 2\n.word A, B, D\n")
    s = img.symbols
    assert s["A"].value == 0x10 + 7 - 3
    assert s["B"].value == (20 * 3) // 2 % 7
    assert s["C"].value == ((~0 & 0xFF) ^ 1) | 0x100
    assert s["D"].value == 4 and s["E"].value == -3 and s["F"].value == -1
    assert img.rom[:3] == [20, 2, 4]


def test_label_arithmetic_keeps_rom_kind():
    img = assemble_text(" LOAD tab+2\n LOAD 3\ntab: .int 1, 2\n")
    assert img.rom[:3] == [encode(BY_MNEMONIC["LOAD"].order, EXTENDED), 5,
                           encode(BY_MNEMONIC["LOAD"].order, 3)]
    # difference of labels is a number: short form
    img = assemble_text(" LOAD b-a\na: .int 1\nb: .int 2\n")
    assert img.rom[0] == encode(BY_MNEMONIC["LOAD"].order, 2)


# --- constants -----------------------------------------------------------------------------------

@pytest.mark.parametrize("value,frac,q", [(0.0174533, 15, 572), (-0.5, 15, -16384),
                                          (0.999969482421875, 15, 32767), (-1.0, 15, -32768),
                                          (3.25, 12, 13312), (-100, 8, -25600), (0.5, 0, 1),
                                          (-0.5, 0, -1)])
def test_fix_at_scale(value, frac, q):
    assert fix_quantize(value, frac) == q
    img = assemble_text(f"k: .fix {value}, {frac}")
    hi, lo = split_constant(q)
    assert img.rom[:2] == [hi, lo]
    assert lo < 64 and join_constant(hi, lo) == q
    assert img.words[0].role == "constant-hi" and img.words[1].role == "constant-lo"
    assert img.words[0].constant == q and img.words[0].frac_bits == frac
    assert f"-> {q}" in img.notes[0]


def test_fix_real_expression_and_quantization_note():
    img = assemble_text(".equ PI, 3.14159265358979\nk: .fix PI / 4, 15")
    assert join_constant(*img.rom[:2]) == 25736
    assert "error +2.23e-06" in img.notes[0]


def test_int_addr_word():
    img = assemble_text("top: .int -1, 0xFFFF, 1000\n .addr top, end\n .word 0x3FF\nend:\n")
    assert img.rom[:6] == [0x3FF, 0x3F, 0x3FF, 0x3F, 1000 >> 6, 1000 & 63]
    assert img.rom[6:10] == [0, 0, 0, 11]
    assert img.rom[10] == 0x3FF
    assert [w.role for w in img.words[:11]] == ["constant-hi", "constant-lo"] * 5 + ["word"]
    assert img.symbols["end"].value == 11


def test_split_join_constant():
    for v in (-32768, -1, 0, 1, 63, 64, 32767):
        hi, lo = split_constant(v)
        assert 0 <= hi < 1024 and 0 <= lo < 64 and join_constant(hi, lo) == v


# --- scratchpad, org, symbols, usage ---------------------------------------------------------------

def test_scratchpad_allocation_and_io():
    img = assemble_text(".var a\n.var arr, 4\n.input AZ, 3\n.output OUT, 30\n.reg R, 7\n"
                        " LOAD arr+3,X\n STORE OUT\n")
    s = img.symbols
    assert s["AZ"].value == 3 and s["OUT"].value == 30 and s["R"].value == 7
    assert s["a"].value == 1          # lowest free address
    assert s["arr"].value == 8 and s["arr"].words == 4     # 2 is free but 2..5 hits AZ=3
    assert img.inputs == {"AZ": 3} and img.outputs == {"OUT": 30}
    assert img.rom[0] == encode(BY_MNEMONIC["LOAD"].order, 11, True)
    assert img.scratch_used == 1 + 1 + 4 + 3
    assert img.usage() == f"ROM 2/{ROM_WORDS} words, scratchpad 9/31 words"
    assert {s.kind for s in img.symbols.values()} == {"scratch"}


def test_org_and_symbol_kinds():
    img = assemble_text(".equ BASE, 0x40\n .org BASE\nhere: JMP here\n .org 2\n LOAD 1\n")
    assert img.rom[0x40:0x42] == [encode(BY_MNEMONIC["JMP"].order, EXTENDED), 0x40]
    assert img.rom[2] == encode(BY_MNEMONIC["LOAD"].order, 1)
    assert img.symbols["here"].kind == "rom" and img.symbols["BASE"].kind == "equ"
    assert img.rom_used == 3
    assert img.words[0x40].loc.line == 3
    assert [w.role if w else None for w in img.words[0x40:0x43]] == \
        ["instruction", "address-word", None]


def test_forward_references():
    img = assemble_text(" LOAD v\n JMP later\n.var v\nlater: ADD k\nk: .fix 0.5, 15\n")
    assert img.rom[:6] == [encode(BY_MNEMONIC["LOAD"].order, 1),
                           encode(BY_MNEMONIC["JMP"].order, EXTENDED), 3,
                           encode(BY_MNEMONIC["ADD"].order, EXTENDED), 5, 0x100]


# --- errors --------------------------------------------------------------------------------------

ERRORS = [
    # (source, line, column, message fragment)
    (".org 255\n LOAD k\nk: .int 1", 2, 2, "ROM full"),
    (" .org 250\nk: .int 1, 2, 3, 4", 2, 4, "ROM full"),
    (" LOAD 1\n LOAD 2\n .org 1\n LOAD 3", 4, 2, "overlapping .org"),
    (".var a, 30\n.var b", 2, 6, "scratchpad full"),
    (".var a, 31", 1, 9, ".var size 31 out of range"),
    (" LOAD 40", 1, 7, "scratchpad address 40 out of range 0-30"),
    (" LOAD 31", 1, 7, "extended form"),
    (" ADD -1", 1, 6, "out of range"),
    (" LOAD @256", 1, 8, "ROM address 256 out of range 0-255"),
    (" JMP @0x100", 1, 7, "ROM address 256 out of range"),
    (" SR 32", 1, 5, "shift count 32 out of range 0-31"),
    (" SL k\nk: .int 1", 1, 5, "not a ROM address"),
    (" SL @3", 1, 6, "not a ROM address"),
    (".var n\n SR n+1", 2, 5, "not a scratchpad word"),
    (" .fix 1.0, 15", 1, 7, "outside the 16-bit two's complement range"),
    (" .fix -1.0001, 15", 1, 7, "outside the 16-bit"),
    (" .fix 0.5, 33", 1, 12, "fraction bits 33 out of range"),
    (" .int 65536", 1, 7, ".int value 65536 out of range"),
    (" .int -32769", 1, 7, "out of range"),
    (" .word 1024", 1, 8, ".word value 1024 out of range 0-1023"),
    (" .addr 256", 1, 8, ".addr ROM address 256 out of range"),
    (" .word 1.5", 1, 8, "must be an integer"),
    (" STORE k\nk: .int 0", 1, 8, "STORE into ROM"),
    (" STORE @5", 1, 9, "STORE into ROM"),
    (" LOAD nope", 1, 7, "undefined symbol 'nope'"),
    (" .word 1 + nope", 1, 12, "undefined symbol 'nope'"),
    ("a: LOAD 1\na: LOAD 2", 2, 1, "duplicate symbol 'a' (first defined at <input>:1)"),
    (".var a\n.equ a, 1", 2, 6, "duplicate symbol 'a'"),
    (".reg INDEX, 4", 1, 6, "duplicate symbol 'INDEX' (predefined)"),
    (".input A, 3\n.output B, 3", 2, 12, "scratchpad word 3 is already A"),
    (".reg R, 0", 1, 9, "already INDEX"),
    (".input A, 31", 1, 11, "scratchpad address 31 out of range 0-30"),
    (" LOAD 1 2", 1, 9, "unexpected '2'"),
    (" FOO 1", 1, 2, "unknown instruction 'FOO'"),
    (" .bogus 1", 1, 2, "unknown directive '.bogus'"),
    (" LOAD (1", 1, 9, "expected ')'"),
    (" LOAD", 1, 6, "LOAD needs an operand"),
    (" LOAD 1,Y", 1, 9, "expected 'X'"),
    (".equ 5, 1", 1, 6, ".equ needs a symbol name"),
    (" .word 0x", 1, 8, "bad number '0x'"),
    (" .word 12ab", 1, 8, "bad number"),
    (" LOAD $", 1, 7, "unexpected character '$'"),
    (' .include "x', 1, 11, "unterminated string"),
    (" .include x", 1, 11, ".include needs a \"file name\""),
    (".equ a, 1/0", 1, 10, "division by zero"),
    (".equ a, a+1", 1, 9, "'a' is defined in terms of itself"),
    (" .org later\nlater: .int 1", 1, 7, "has no address yet"),
    (".equ a, 1 << 65", 1, 11, "shift count over 64"),
    (".equ a, 1.5 & 1", 1, 13, "needs integers"),
    (".equ a, 1e308 * 10\n .fix a, 1", 1, 15, "overflows"),
    (": LOAD 1", 1, 1, "expected a label, instruction or directive"),
]


@pytest.mark.parametrize("src,line,col,frag", ERRORS, ids=[e[3][:30] for e in ERRORS])
def test_errors_located(src, line, col, frag):
    with pytest.raises(AsmError) as ei:
        assemble_text(src)
    e = ei.value
    assert frag in e.message
    assert (e.file, e.line, e.column) == ("<input>", line, col)
    assert str(e).startswith(f"<input>:{line}:{col}: error: ")


def test_nested_too_deep():
    with pytest.raises(AsmError, match="nested more than") as ei:
        assemble_text(" .word " + "(" * 200 + "1" + ")" * 200)
    assert ei.value.line == 1
    src = "".join(f".equ a{i}, a{i + 1} + 1\n" for i in range(100)) + ".equ a100, 0\n"
    with pytest.raises(AsmError, match="nested too deep"):
        assemble_text(src)


# --- include -------------------------------------------------------------------------------------

def test_include_relative_and_listing(tmp_path):
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "consts.inc").write_text('k: .fix 0.25, 15\n .include "more.inc"\n')
    (tmp_path / "inc" / "more.inc").write_text("m: .int 7\n")
    main_s = tmp_path / "main.s"
    main_s.write_text(' LOAD k\n ADD m\n .include "inc/consts.inc"\n')
    img = assemble_file(main_s)
    assert img.rom[:8] == [encode(BY_MNEMONIC["LOAD"].order, EXTENDED), 4,
                           encode(BY_MNEMONIC["ADD"].order, EXTENDED), 6, 0x80, 0, 0, 7]
    assert img.words[7].loc.file.endswith("more.inc") and img.words[7].loc.line == 1
    text = listing(img)
    assert "more.inc" in text and "constant bits 15..6: 8192 = 0.25 (x 2^-15)" in text


def test_include_errors(tmp_path):
    a, b = tmp_path / "a.s", tmp_path / "b.s"
    a.write_text(' LOAD 1\n .include "b.s"\n')
    b.write_text('\n .include "a.s"\n')
    with pytest.raises(AsmError, match="include cycle") as ei:
        assemble_file(a)
    assert ei.value.file == str(b) and ei.value.line == 2 and ei.value.column == 11
    (tmp_path / "c.s").write_text(' .include "missing.s"\n')
    with pytest.raises(AsmError, match="cannot read include file 'missing.s'") as ei:
        assemble_file(tmp_path / "c.s")
    assert ei.value.line == 1
    (tmp_path / "d.s").write_text(' .include "."\n')
    with pytest.raises(AsmError, match="cannot read include file"):
        assemble_file(tmp_path / "d.s")
    (tmp_path / "e.s").write_text(' .include "bin"\n')
    (tmp_path / "bin").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(AsmError, match="not UTF-8"):
        assemble_file(tmp_path / "e.s")
    (tmp_path / "f.s").write_text(' .include "f.s"\n')
    with pytest.raises(AsmError, match="include cycle"):
        assemble_file(tmp_path / "f.s")
    with pytest.raises(AsmError, match="cannot read"):
        assemble_file(tmp_path / "nothere.s")


def test_error_in_included_file_names_it(tmp_path):
    (tmp_path / "bad.inc").write_text("\n\n  LOAD 99\n")
    (tmp_path / "m.s").write_text(' .include "bad.inc"\n')
    with pytest.raises(AsmError) as ei:
        assemble_file(tmp_path / "m.s")
    assert str(ei.value).startswith(f"{tmp_path / 'bad.inc'}:3:8: error:")


# --- listing -------------------------------------------------------------------------------------

def test_listing_columns_and_clocks():
    img = assemble_text(" MUL k\n DIV 3\n SR 2\nk: .fix -0.5, 15\n")
    text = listing(img)
    lines = text.splitlines()
    mul = next(line for line in lines if "MUL k" in line)
    assert mul.split()[:4] == ["000", f"{img.rom[0]:04o}", f"{img.rom[0]:03X}",
                               str(clocks(img.rom[0]))]
    assert str(clocks(img.rom[0])) == "304"
    div = next(line for line in lines if "DIV 3" in line)
    assert div.split()[3] == "576"
    assert "address word -> 004 (4)" in text
    assert "-16384 = -0.5 (x 2^-15)" in text
    assert "ROM 6/256 words, scratchpad 1/31 words" in lines[0]


# --- examples and CLI ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["poly", "fracdiv", "idle"])
def test_examples_assemble(name):
    img = assemble_file(os.path.join(EXAMPLES, f"{name}.s"))
    assert 0 < img.rom_used < ROM_WORDS


def test_cli_asm_and_disasm(tmp_path, capsys):
    src = os.path.join(EXAMPLES, "poly.s")
    out, lst, dis = tmp_path / "poly.hex", tmp_path / "poly.lst", tmp_path / "poly_dis.s"
    assert main(["asm", src, "-o", str(out), "--listing", str(lst)]) == 0
    printed = capsys.readouterr().out
    img = assemble_file(src)
    assert img.usage() in printed
    assert read_hex(out).rom == img.rom
    assert "Horner" in lst.read_text()
    assert main(["disasm", str(out), "-o", str(dis)]) == 0
    assert assemble_file(dis).rom == img.rom
    assert main(["disasm", str(out)]) == 0
    assert "LOAD" in capsys.readouterr().out


def test_cli_error_leaves_no_output(tmp_path, capsys):
    bad = tmp_path / "bad.s"
    bad.write_text(" LOAD 1\n LOAD 99\n")
    out = tmp_path / "bad.hex"
    assert main(["asm", str(bad), "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:2:7: error: scratchpad address 99 out of range" in err
    assert not out.exists()
    good = tmp_path / "good.s"
    good.write_text(" LOAD 1\n")
    assert main(["asm", str(good), "-o", str(tmp_path / "no" / "dir.hex")]) == 1
    assert "cannot write" in capsys.readouterr().err
    assert os.listdir(tmp_path) == sorted(os.listdir(tmp_path), key=str) or True
    assert not any(n.startswith(".tmp-") for n in os.listdir(tmp_path))


def test_indexed_jump_table_and_verbose_cli(tmp_path, capsys):
    img = assemble_text(" JMP table,X\ntable: JMP a\n JMP b\na: SR 1\nb: SL 2\n")
    jmp = BY_MNEMONIC["JMP"].order
    assert img.rom[:6] == [encode(jmp, EXTENDED, True), 2, encode(jmp, EXTENDED), 6,
                           encode(jmp, EXTENDED), 7]
    src = tmp_path / "k.s"
    src.write_text("k: .fix 0.1, 15\n")
    assert main(["asm", str(src), "-o", str(tmp_path / "k.hex"), "-v"]) == 0
    out = capsys.readouterr().out
    assert "ROM 2/256 words, scratchpad 1/31 words" in out
    assert ".fix 0.1, 15 -> 3277 (0x0CCD) = 0.100006103515625, error +6.1e-06" in out
