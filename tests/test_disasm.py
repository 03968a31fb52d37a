"""Disassembly round trip: assemble -> disassemble -> reassemble gives the identical ROM."""

from __future__ import annotations

import os

from hypothesis import HealthCheck, given, settings, strategies as st

from alpha69.asm import assemble_file, assemble_text, disassemble, format_hex, parse_hex
from alpha69.asm.wnc.image import Image
from alpha69.isa.wnc.tables import BY_MNEMONIC, ROM_WORDS, OperandKind

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "firmware", "wnc", "examples")
_SCALE = 10 if os.environ.get("HYPOTHESIS_PROFILE") == "long" else 1
SETTINGS = settings(deadline=None, max_examples=_SCALE * 150,
                    suppress_health_check=[HealthCheck.too_slow])
MNEMONICS = sorted(BY_MNEMONIC)


def round_trips(img: Image) -> None:
    for hints in (True, False):
        text = disassemble(img, hints=hints)
        again = assemble_text(text, "<disasm>")
        assert again.rom == img.rom, text
    via_file = parse_hex(format_hex(img))
    assert assemble_text(disassemble(via_file)).rom == img.rom


@st.composite
def programs(draw):
    """A random valid program: scratchpad declarations, instructions of every form, labels,
    constants of every kind, and one .org."""
    nvars = draw(st.integers(0, 4))
    lines = [".input AIN, 29", ".output AOUT, 30"]
    scratch = ["AIN", "AOUT", "INDEX"]
    for i in range(nvars):
        size = draw(st.integers(1, 3))
        lines.append(f".var v{i}, {size}" if size > 1 else f".var v{i}")
        scratch.append(f"v{i}")
    nlabels = draw(st.integers(1, 6))
    labels = [f"L{i}" for i in range(nlabels)]

    def statement():
        kind = draw(st.sampled_from(["ins", "ins", "ins", "ins", "fix", "int", "word", "addr"]))
        if kind == "fix":
            frac = draw(st.integers(0, 15))
            q = draw(st.integers(-32768, 32767))
            return f" .fix {q / (1 << frac)!r}, {frac}"
        if kind == "int":
            return f" .int {draw(st.integers(-32768, 65535))}"
        if kind == "word":
            return f" .word {draw(st.integers(0, 1023))}"
        if kind == "addr":
            return f" .addr {draw(st.sampled_from(labels))}"
        m = draw(st.sampled_from(MNEMONICS))
        info = BY_MNEMONIC[m]
        x = ",X" if draw(st.booleans()) else ""
        if info.operand == OperandKind.COUNT:
            return f" {m} {draw(st.integers(0, 31))}{x}"
        forms = ["num", "sym"] + ([] if info.operand == OperandKind.STORE else ["rom", "at"])
        form = draw(st.sampled_from(forms))
        if form == "num":
            return f" {m} {draw(st.integers(0, 30))}{x}"
        if form == "sym":
            return f" {m} {draw(st.sampled_from(scratch))}{x}"
        if form == "rom":
            return f" {m} {draw(st.sampled_from(labels))}{x}"
        return f" {m} @{draw(st.integers(0, 255))}{x}"

    first = [statement() for _ in range(draw(st.integers(0, 45)))]
    second = [statement() for _ in range(draw(st.integers(0, 20)))]
    body = first + [" .org 200"] + second
    for lab in labels:
        pos = draw(st.integers(0, len(body)))
        if pos < len(body) and body[pos] == " .org 200":
            pos += 1
        body.insert(pos, f"{lab}:")
    return "\n".join(lines + body) + "\n"


@SETTINGS
@given(programs())
def test_random_programs_round_trip(src):
    img = assemble_text(src)
    round_trips(img)


@SETTINGS
@given(st.lists(st.integers(0, 1023), min_size=ROM_WORDS, max_size=ROM_WORDS))
def test_random_images_round_trip(rom):
    img = Image()
    img.rom = list(rom)
    text = disassemble(img)
    assert assemble_text(text).rom == img.rom, text


@SETTINGS
@given(st.lists(st.sampled_from([0, 0, 0, 0x3F, 0x7F, 0xFF, 0x25F, 0x2FF, 0x3FF, 0x100, 0x1E1,
                                 0x21F, 0x11F, 0x5, 0x40, 0x3E0, 0x15F]) | st.integers(0, 1023),
                min_size=ROM_WORDS, max_size=ROM_WORDS))
def test_code_like_images_round_trip(rom):
    # mostly extended orders and small addresses: many jumps, constants, overlaps
    img = Image()
    img.rom = list(rom)
    text = disassemble(img)
    assert assemble_text(text).rom == img.rom, text


def test_examples_round_trip():
    for name in ("poly", "fracdiv", "idle"):
        img = assemble_file(os.path.join(EXAMPLES, f"{name}.s"))
        round_trips(img)
        text = disassemble(img)
        assert "coef" in text or name != "poly"


def test_disassembly_reads_well():
    img = assemble_text(".var acc\nstart: LOAD k\n ADD tab,X\n STORE acc\n JN start\n JMP acc\n"
                        "k: .fix 0.5, 15\ntab: .int 1, 2\n")
    text = disassemble(img, hints=False)
    assert "LOAD  K" in text and ".int 16384" in text and "JN    L00" in text
    assert "JMP   1" in text
    named = disassemble(img)
    assert "start:" in named and ".fix 0.5, 15" in named and "STORE acc" in named


def test_edge_words_become_dot_word():
    img = Image()
    # undefined order; extended LOAD at the last word; address word with top bits set;
    # a STORE into ROM (field 31)
    img.rom[0] = 0x000 | (11 << 5)
    img.rom[1] = (1 << 5) | 31
    img.rom[2] = 0x300
    img.rom[3] = (2 << 5) | 31
    img.rom[4] = 7
    img.rom[255] = (1 << 5) | 31
    text = disassemble(img)
    assert assemble_text(text).rom == img.rom
    assert text.count(".word") >= 5
