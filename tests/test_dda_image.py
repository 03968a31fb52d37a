"""The DDA image file (``asm/dda/image.py``, docs/dda.md "The image file") and the patch
formatter: a bad image line is one located error, a truncated image names the short memory, and
random programs round-trip through ``format_patch`` (the same program compiled back) and through
the image file."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from alpha69.asm.dda.format import format_patch
from alpha69.asm.dda.image import format_image, parse_image, read_image
from alpha69.asm.dda.patch import assemble_patch
from alpha69.errors import UserError
from alpha69.isa.dda.tables import (CHANNELS, DA_CHANNELS, INC_ADDRS, UNITS, WORD_MAX, WORD_MIN,
                                    DDAProgram, encode_program_word, is_servo)

from test_patch import MEMORIES, compile_example


# --- the image file ---------------------------------------------------------------------------

def _image_lines() -> list[str]:
    return format_image(compile_example("divide").program).split("\n")


@pytest.mark.parametrize("edit,fragment,line", [
    (lambda ls: ls[:20], "memory 'program' (line ", 21),
    (lambda ls: ls[:10] + ls[16:], "memory 'program' (line 9) ends after 42 of 48 words", 52),
    (lambda ls: ["// something else"] + ls[1:], "not a DDA image", 1),
    (lambda ls: [x.replace("@scale 48 20", "@scale 47 20") for x in ls], "is 48 words of 20 bits",
     None),
    (lambda ls: [x.replace("@w0 15 20", "@w1 15 20") for x in ls], "bad memory header", None),
    (lambda ls: ls[:9] + ["XYZ"] + ls[9:], "bad program word 'XYZ'", 10),
    (lambda ls: ls[:9] + ["20000000000"] + ls[9:], "expected 40 bits", 10),
    (lambda ls: ls[:3] + ["// @unit 99 a"] + ls[3:], "bad name line", 4),
    (lambda ls: ls[:3] + ["// @bogus 1 a"] + ls[3:], "unknown name line", 4),
    (lambda ls: ls[:ls.index("@da 8 7") + 1] + ["7F"] * 8, "unit 63 is not 0-47", None),
    (lambda ls: ls[:ls.index("@da 8 7") + 1] + ["3F"] * 8, "not enabled (bit 6)", None),
    (lambda ls: ls + ["00"], "memory 'da' has 8 words; this is one more", None),
    (lambda ls: ls[:ls.index("@da 8 7")], "no @da memory", None),
    (lambda ls: ls + ["@w0 15 20"], "memory 'w0' given twice", None),
])
def test_bad_image_lines(tmp_path, edit, fragment, line):
    lines = edit(_image_lines())
    p = tmp_path / "bad.img"
    p.write_text("\n".join(lines))
    with pytest.raises(UserError) as e:
        read_image(p)
    assert fragment in str(e.value) and str(e.value).startswith(f"{p}:")
    if line is not None:
        assert str(e.value).startswith(f"{p}:{line}: error: ")


def test_truncated_image_names_the_short_memory(tmp_path):
    text = format_image(compile_example("ramp").program)
    p = tmp_path / "t.img"
    p.write_text(text[:text.index("\n@da 8 7")] + "\n@da 8 7\n00\n")
    with pytest.raises(UserError, match=r"memory 'da' \(line \d+\) ends after 1 of 8 words"):
        read_image(p)


# --- random programs: format_patch and the image round trip ---------------------------------

_ADDR = st.integers(0, INC_ADDRS - 1)
_INPUT = st.none() | st.tuples(_ADDR, st.booleans())
_WORD = st.integers(WORD_MIN, WORD_MAX)
_SMALL = st.sampled_from([0, 0, 0, 1, -1, WORD_MIN, WORD_MAX]) | _WORD
_NAME = st.from_regex(r"[a-z_][a-z0-9_]{0,5}", fullmatch=True)


@st.composite
def programs(draw) -> DDAProgram:
    """A valid program, made with tables.py's encodings: integrators use dx, dy1, dy2; servos
    dx, dy1-dy3 and no rule; many units empty, as in a real patch."""
    prog = DDAProgram()
    for u in draw(st.lists(st.integers(0, UNITS - 1), max_size=12, unique=True)):
        dys = [draw(_INPUT) for _ in range(3 if is_servo(u) else 2)]
        prog.program[u] = encode_program_word(draw(_INPUT), dys,
                                              not is_servo(u) and draw(st.booleans()))
        prog.scale[u], prog.y0[u], prog.r0[u] = draw(_SMALL), draw(_SMALL), draw(_SMALL)
    prog.w0 = draw(st.lists(_SMALL, min_size=CHANNELS, max_size=CHANNELS))
    prog.da_map = draw(st.lists(st.just(-1) | st.integers(0, UNITS - 1), min_size=DA_CHANNELS,
                                max_size=DA_CHANNELS))
    prog.unit_names = draw(st.dictionaries(st.integers(0, UNITS - 1), _NAME, max_size=4))
    prog.channel_names = draw(st.dictionaries(st.integers(0, CHANNELS - 1), _NAME, max_size=2))
    return prog.check()


@settings(max_examples=300)
@given(programs())
def test_format_patch_compiles_to_the_identical_program(prog):
    text = format_patch(prog)
    again = assemble_patch(text, "<formatted>").program
    assert [getattr(again, m) for m in MEMORIES] == [getattr(prog, m) for m in MEMORIES], text


@settings(max_examples=100)
@given(programs())
def test_image_round_trip(prog):
    assert parse_image(format_image(prog)) == prog


def test_format_patch_refuses_what_the_language_cannot_say():
    prog = DDAProgram()
    prog.program[40] = encode_program_word(None, [(63, False)], trapezoidal=True)
    with pytest.raises(ValueError, match="servo with the trapezoidal bit"):
        format_patch(prog)
    prog = DDAProgram()
    prog.program[3] = encode_program_word(None, [None, None, (63, False)])
    with pytest.raises(ValueError, match="integrator with a dy3 input"):
        format_patch(prog)
