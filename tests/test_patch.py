"""The DDA patch language (docs/dda-patch.md): the classic patches compile and compute what their
headers claim, every error is one located line, slot order and delays, the `alpha69 dda-asm`
command (the image file and format_patch: tests/test_dda_image.py)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from alpha69.asm.dda.patch import assemble_patch, assemble_patch_file
from alpha69.asm.dda.format import format_patch
from alpha69.asm.dda.image import read_image, write_image
from alpha69.asm.dda.listing import patch_listing
from alpha69.cli import main
from alpha69.errors import UserError
from alpha69.isa.dda.golden import DDA, ADSchedule
from alpha69.isa.dda.tables import CYCLE_CLOCKS, DT_ADDR, WORD_MAX, DDAProgram, decode_program_word

PATCHES = Path(__file__).resolve().parent.parent / "firmware" / "dda"
EXAMPLES = ("circle", "multiply", "exp", "divide", "ramp")
MEMORIES = ("program", "scale", "y0", "r0", "w0", "da_map")


def compile_example(name: str):
    return assemble_patch_file(PATCHES / f"{name}.dda")


def run(prog: DDAProgram, cycles: int, ad: dict[int, dict[int, int]] | None = None):
    """Y of every unit after each of ``cycles`` computing cycles on the golden model; ``ad``:
    {cycle: {channel: A/D word}}, due at the start of that computing cycle (0 = the first)."""
    events = [((n + 1) * CYCLE_CLOCKS, c, v) for n, chans in (ad or {}).items()
              for c, v in chans.items()]
    out: list[list[int]] = []
    DDA(prog).run(cycles + 1, ADSchedule(events), records=False,
                  on_cycle=lambda d: out.append(list(d.y)))
    return out[1:]                       # after the power-up load cycle


def unit_y(cp, history, name):
    slot = next(u.slot for u in cp.units if u.name == name)
    return [row[slot] for row in history]


# --- the classic patches --------------------------------------------------------------------

@pytest.mark.parametrize("name", EXAMPLES)
def test_examples_compile_and_round_trip(name, tmp_path):
    cp = compile_example(name)
    assert cp.program.check() is cp.program
    again = assemble_patch(format_patch(cp.program), "<formatted>")
    assert again.program == cp.program                   # names included
    write_image(cp.program, tmp_path / "x.img")
    assert read_image(tmp_path / "x.img") == cp.program
    assert f"; alpha69 DDA patch listing of {PATCHES / name}.dda" in patch_listing(cp)


def test_circle_sine_and_cosine():
    cp = compile_example("circle")
    h = run(cp.program, 6434)
    s, c = unit_y(cp, h, "sin"), unit_y(cp, h, "cos")
    a = 0.5 * 2 ** 19
    assert max(abs(s[n - 1] - a * math.sin(n / 1024)) for n in range(1, 6435)) < 0.005 * a
    assert s[1607] == 262144 and abs(c[6433] - a) <= 1024 * 1.01
    assert [(x.src, x.dst, x.same) for u in cp.units for x in u.conns.values()
            if x.src != "dt"] == [("sin", "cos", False), ("cos", "sin", True)]


def test_multiply_product():
    cp = compile_example("multiply")
    h = run(cp.program, 400, {0: {0: 300, 1: -200}})
    assert unit_y(cp, h, "u_int")[-1] == 153600 and unit_y(cp, h, "v_int")[-1] == -102400
    assert abs(unit_y(cp, h, "product")[-1] - 300 * -200 / 4) <= 512
    assert not cp.delayed


def test_exp_decays():
    cp = compile_example("exp")
    y = unit_y(cp, run(cp.program, 4096), "exp")
    assert max(abs(y[n - 1] - 2 ** 18 * math.exp(-n / 1024)) for n in range(1, 4097)) < 1311
    [(u, f, c)] = cp.delayed
    assert (u.name, f, c.reason) == ("exp", "dy1", "the unit's own output")


def test_divide_quotient():
    cp = compile_example("divide")
    q = unit_y(cp, run(cp.program, 2000, {0: {0: 100, 1: 800}, 1000: {1: 400}}), "quot")
    assert all(abs(v - 131072) <= 2048 for v in q[900:1000])
    assert all(abs(v - 262144) <= 2048 for v in q[1900:2000])
    assert sorted(f"{u.name}.{f}" for u, f, _ in cp.delayed) == ["den.dx", "quot.dy1"]


def test_ramp_rate_limit():
    cp = compile_example("ramp")
    h = run(cp.program, 800, {0: {0: 500}})
    level, echo = unit_y(cp, h, "level"), unit_y(cp, h, "echo")
    assert all(level[n - 1] == 512 * min(n, 500) for n in range(1, 800))
    assert all(echo[n - 1] == 512 * min(n - 1, 500) for n in range(1, 800))


# --- errors: one line, located ----------------------------------------------------------------

ERRORS = [
    ("integrator a dx=dt dy=b q=0.1", "undefined source 'b'", 1, 23),
    ("integrator a dx=dt\nservo a dy=a q=#1", "duplicate name 'a' (first defined at line 1)", 2, 7),
    ("input a ad=1\nintegrator a", "duplicate name 'a'", 2, 12),
    ("\n".join(f"integrator i{k}" for k in range(33)), "more than 32 integrators", 33, 12),
    ("\n".join(f"servo s{k}" for k in range(17)), "more than 16 servos", 17, 7),
    ("\n".join(f"input c{k} ad={k}" for k in range(16)), "more than 15 inputs", 16, 7),
    ("input a ad=15", "A/D channel 15 out of range 0-14", 1, 12),
    ("input a ad=3\ninput b ad=3", "A/D channel 3 is already input 'a' (line 1)", 2, 12),
    ("input a w=0", "input 'a' needs ad=", 1, 7),
    ("integrator a dy3=dt q=0.1", "an integrator has two dy inputs (dy1, dy2)", 1, 14),
    ("integrator a dy=dt,dt,dt q=0.1", "has 3 dy inputs; the program word gives an integrator 2",
     1, 23),
    ("servo a dy=dt,dt,dt,dt q=#1", "has 4 dy inputs; the program word gives a servo 3", 1, 21),
    ("integrator a dx=dt,dt", "dx= takes one source", 1, 20),
    ("integrator a dy=dt dy1=dt q=0.1", "dy1= given twice", 1, 20),
    ("integrator a q=0.1 q=0.2", "q= given twice", 1, 20),
    ("integrator a dx=dt q=1", "q=1 is 524288 (x 2^19), outside -524288..524287", 1, 22),
    ("integrator a y=-1.5", "y=-1.5 is -786432 (x 2^19), outside", 1, 16),
    ("integrator a dx=dt q=#600000", "q=#600000 is outside the 20-bit word's range "
                                     "-524288..524287", 1, 22),
    ("input a ad=0 w=#-524289", "w=#-524289 is outside", 1, 16),
    ("integrator a q=#0.5", "a raw word (#) must be an integer", 1, 16),
    # numbers at a double's edge: one short line, never an OverflowError or 300 digits
    ("integrator a dx=dt q=1e400", "real value overflows (beyond 1.8e308)", 1, 22),
    ("integrator a q=-1e400", "real value overflows", 1, 17),
    ("integrator a q=#1e400", "real value overflows", 1, 17),
    ("integrator a y=1e308", "y=1e+308 is far outside the word", 1, 16),
    ("input a ad=0 w=1e308", "w=1e+308 is far outside the word", 1, 16),
    ("integrator a q=1e300", "q=1e+300 is 5.24288e+305 (x 2^19), outside", 1, 16),
    ("integrator a q=#" + "9" * 40, "integer 9.99999e+39 is too large (beyond 2^64)", 1, 17),
    ("input a ad=" + "9" * 19, "A/D channel 9.99999e+18 out of range", 1, 12),
    ("input a ad=" + "9" * 30, "integer 9.99999e+29 is too large", 1, 12),
    ("integrator a dy=a q=1/1024", "integer division truncates it to 0", 1, 21),
    ("integrator a dx=dt dy=b! q=0.1\nintegrator b dx=dt dy=c! q=0.1\nintegrator c dy=a! q=0.1",
     "a loop the hardware cannot sequence: a -> c -> b -> a", 3, 17),
    ("integrator a dx=dt dy=a! q=0.1", "a loop the hardware cannot sequence: a -> a", 1, 23),
    ("servo s dy=dt q=#1\nintegrator a dx=s!", "s! cannot be same-cycle into integrator 'a': "
                                               "servos (slots 32-47) run after", 2, 17),
    ("integrator a @5 dx=dt\nintegrator b @2 dy=a! q=0.1",
     "a! cannot be same-cycle: 'a' runs in slot 5, not before 'b' (slot 2", 2, 20),
    ("input x ad=7\nintegrator a @5 dy=x! q=0.1", "x! cannot be same-cycle: channel 7", 2, 20),
    ("servo s dy=dt q=#1 rule=trapezoidal", "a servo does not integrate", 1, 20),
    ("integ a", "unknown statement 'integ'", 1, 1),
    (".org 5", "unknown directive '.org'", 1, 1),
    ("integrator a qq=1", "unknown key 'qq' for an integrator", 1, 14),
    ("integrator a rule=simpson", "unknown rule 'simpson'", 1, 19),
    ("integrator a q=0x1g", "bad number '0x1g'", 1, 16),
    ("integrator a dx=dt q=12abc", "bad number '12abc'", 1, 22),
    ("integrator a dx=dt q=0.1 $", "unexpected character '$'", 1, 26),
    ("integrator a dx=dt 5", "expected key=value, found '5'", 1, 20),
    ("integrator a\noutput o da=8 show=a", "D/A channel 8 out of range 0-7", 2, 13),
    ("integrator a\noutput o da=1 show=a\noutput p da=1 show=a",
     "D/A channel 1 is already output 'o' (line 2)", 3, 13),
    ("input x ad=0\noutput o da=0 show=x", "'x' is an input: a D/A channel shows a unit", 2, 20),
    ("integrator a\noutput o da=0 show=a\nintegrator b dx=o", "'o' is a D/A output, not a source",
     3, 17),
    ("integrator a @32", "integrator slot 32 out of range 0-31", 1, 15),
    ("servo a @31", "servo slot 31 out of range 32-47", 1, 10),
    ("integrator a @3\nintegrator b @3", "slot 3 is already pinned by 'a'", 2, 14),
    ("integrator a dy=dt", "integrator 'a' has dy inputs but no q=", 1, 12),
    ("integrator dt", "'dt' is the constant increment", 1, 12),
    ("integrator a q=K", "undefined constant 'K'", 1, 16),
    (".equ K, K+1\nintegrator a q=K", "'K' is defined in terms of itself", 1, 9),
    ("integrator a q=b\nintegrator b", "'b': an integrator, not a constant", 1, 16),
    ("; only a comment\n\n", "nothing to compile", 1, 1),
    ("", "nothing to compile", 1, 1),
]


@pytest.mark.parametrize("source,fragment,line,col", ERRORS)
def test_errors_are_located(source, fragment, line, col):
    with pytest.raises(UserError) as e:
        assemble_patch(source, "t.dda")
    assert fragment in str(e.value)
    assert str(e.value).startswith(f"t.dda:{line}:{col}: error: ")
    assert "\n" not in str(e.value) and len(str(e.value)) < 200


def test_byte_order_mark_is_allowed(tmp_path):
    p = tmp_path / "bom.dda"
    p.write_bytes(b"\xef\xbb\xbfintegrator a dx=dt\n")
    assert assemble_patch_file(p).program.unit_names == {0: "a"}


def test_non_utf8_is_located(tmp_path):
    p = tmp_path / "bad.dda"
    p.write_bytes(b"integrator a dx=dt\ninput b ad=\xff1\n")
    with pytest.raises(UserError, match=r"bad\.dda:2:12: error: not UTF-8 text \(byte 0xff\)"):
        assemble_patch_file(p)


# --- language and slot order -----------------------------------------------------------------

def test_values_constants_and_rules():
    cp = assemble_patch(".equ H, 0.5\n.equ N, 3\nintegrator a dx=-dt dy=b, -b q=H/2 y=-H r=#N*2\n"
                        ".rule trapezoidal\nintegrator b dx=dt rule=rectangular\n"
                        "integrator c dx=dt\ninput x ad=4 w=#-7", "t.dda")
    p = cp.program
    a, b, c = (next(u for u in cp.units if u.name == n) for n in "abc")
    assert (p.scale[a.slot], p.y0[a.slot], p.r0[a.slot]) == (131072, -262144, 6)
    d = decode_program_word(p.program[a.slot])
    assert d["dx"] == (DT_ADDR, True) and d["dy1"] == (b.slot, False) == (d["dy2"][0], False)
    assert d["dy2"][1] and not d["trapezoidal"]
    assert not decode_program_word(p.program[b.slot])["trapezoidal"]
    assert decode_program_word(p.program[c.slot])["trapezoidal"]
    assert p.w0[4] == -7 and p.channel_names == {4: "x"}


def test_short_output_form():
    cp = assemble_patch("integrator sin dx=dt\noutput da3 = sin", "t.dda")
    assert cp.program.da_map[3] == 0 and cp.program.da_names == {3: "da3"}
    with pytest.raises(UserError, match=r"t\.dda:2:12: error: 'output foo = UNIT' needs a name"):
        assemble_patch("integrator sin\noutput foo = sin", "t.dda")


def test_rounding_ties_away_from_zero():
    cp = assemble_patch("integrator a y=1.5/524288 r=-1.5/524288 q=0.999998", "t.dda")
    assert (cp.program.y0[0], cp.program.r0[0], cp.program.scale[0]) == (2, -2, WORD_MAX)


def test_slots_follow_the_same_cycle_graph():
    # declared against the flow: the compiler still orders c, b, a so all are same-cycle
    cp = assemble_patch("integrator a dx=dt dy=b q=0.1\nintegrator b dx=dt dy=c q=0.1\n"
                        "integrator c dx=dt\nservo s dy=a, c q=#1\nservo t dy=s q=#1\n"
                        "servo u dy=t, s q=#1", "t.dda")
    slot = {u.name: u.slot for u in cp.units}
    assert slot["c"] < slot["b"] < slot["a"] < 32 <= slot["s"] < slot["t"] < slot["u"]
    assert not cp.delayed


def test_loop_is_broken_at_the_last_declared_connection_and_bang_moves_it():
    free = assemble_patch("integrator sin dx=dt dy=cos q=0.01\n"
                          "integrator cos dx=dt dy=-sin q=0.01 y=0.5", "t.dda")
    [(u, f, c)] = free.delayed
    assert (u.name, f, c.reason) == ("cos", "dy1", "closes the loop sin -> cos -> sin")
    forced = assemble_patch("integrator sin dx=dt dy=cos q=0.01\n"
                            "integrator cos dx=dt dy=-sin! q=0.01 y=0.5", "t.dda")
    [(u, f, c)] = forced.delayed
    assert (u.name, c.reason) == ("sin", "closes the loop cos -> sin -> cos")
    assert "delayed one cycle: closes the loop cos -> sin -> cos" in patch_listing(forced)


def test_channel_readers_are_placed_after_their_channel():
    cp = assemble_patch("input x ad=9\nintegrator a dy=x q=#1\nintegrator b dx=dt", "t.dda")
    slot = {u.name: u.slot for u in cp.units}
    assert slot["a"] == 10 and slot["b"] == 0 and not cp.delayed
    pinned = assemble_patch("input x ad=9\nintegrator a @3 dy=x q=#1", "t.dda")
    [(u, f, c)] = pinned.delayed
    assert c.reason == "channel 9 is served in word time 9, after slot 3"


def test_channel_readers_beyond_the_slots_above_the_channel():
    many = "input x ad=14\n" + "\n".join(f"integrator i{k} dy=x q=#1" for k in range(20))
    cp = assemble_patch(many, "t.dda")
    assert [u.slot for u in cp.units] == list(range(12, 32))    # 17 above channel 14: 3 late
    assert [u.name for u, _, _ in cp.delayed] == ["i0", "i1", "i2"]
    required = many.replace("dy=x", "dy=x!").rsplit("\n", 2)[0]  # 18 need the 17 slots
    with pytest.raises(UserError, match=r"t\.dda:2:12: error: no slot order meets the "
                                        r"same-cycle requirements: 'i0' must run after slot 14"):
        assemble_patch(required, "t.dda")


def test_pins_and_servo_to_integrator_delay():
    cp = assemble_patch("integrator a @7 dx=s\nintegrator b dy=a q=#1\nservo s @40 dy=b q=#1",
                        "t.dda")
    slot = {u.name: u.slot for u in cp.units}
    assert slot["a"] == 7 and slot["s"] == 40 and slot["b"] == 8
    [(u, f, c)] = cp.delayed
    assert (u.name, c.reason) == ("a", "servos run after the integrators")
    assert cp.program.unit_names == {7: "a", 8: "b", 40: "s"}


def test_listing_shows_units_values_and_usage():
    text = patch_listing(compile_example("circle"))
    assert "integrators 2/32, servos 0/16, channels 0/15, D/A 2/8, 1 delayed" in text
    assert "q    #1024 (0.001953125)" in text and "y0   #262144 (0.5)" in text
    assert "dy1  -sin (slot 1)" in text and ";   da 0  sin_out" in text
    assert ";   sin -> cos.dy1 (line 21): closes the loop sin -> cos -> sin" in text


# --- the command line -------------------------------------------------------------------------

def test_cli_dda_asm(tmp_path, capsys):
    img, lst = tmp_path / "c.img", tmp_path / "c.lst"
    assert main(["dda-asm", str(PATCHES / "circle.dda"), "-o", str(img), "--listing",
                 str(lst)]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out == [f"{img}: integrators 2/32, servos 0/16, channels 0/15, D/A 2/8, "
                   f"1 delayed connections"]
    assert read_image(img) == compile_example("circle").program
    assert "closes the loop sin -> cos -> sin" in lst.read_text()


def test_cli_bad_patch_is_one_line(tmp_path, capsys):
    src = tmp_path / "bad.dda"
    src.write_text("integrator a dx=dt\nintegrator b dy=nope q=0.1\n")
    img = tmp_path / "out.img"
    assert main(["dda-asm", str(src), "-o", str(img)]) == 1
    err = capsys.readouterr().err
    assert err == f"alpha69: {src}:2:17: error: undefined source 'nope'\n"
    assert not img.exists()


def test_cli_no_traceback(tmp_path):
    src = tmp_path / "bad.dda"
    src.write_bytes(b"\xfe\xff")
    r = subprocess.run([sys.executable, "-m", "alpha69", "dda-asm", str(src), "-o",
                        str(tmp_path / "x.img")], capture_output=True, text=True)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert r.stderr.strip() == f"alpha69: {src}:1:1: error: not UTF-8 text (byte 0xfe)"
