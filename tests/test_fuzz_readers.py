"""Fuzzing every reader of user files and option values: whatever the input, the only
exception is alpha69's UserError (one line, a location where there is one), and a command that
fails leaves an existing output file exactly as it was.

Inputs are mutations of real files (a key's value replaced by an odd TOML value, a key misspelt,
a line dropped, a character changed, the file cut short) and raw bytes (a BOM, bad UTF-8, NULs).
Examples per reader: a few hundred in the default ``ci`` profile, ``FUZZ_LONG`` (10,000) with
HYPOTHESIS_PROFILE=long (``make check-long``).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import example, given, settings, strategies as st

from alpha69 import cli
from alpha69.asm import assemble_text, format_hex
from alpha69.asm.wnc.assembler import assemble_file
from alpha69.asm.wnc.hexfile import read_hex
from alpha69.errors import UserError
from alpha69.sim.world import sensors, trace
from alpha69.sim.world.aircraft import DEFAULT_PATH, load_aircraft

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
FUZZ = settings(max_examples=10_000 if LONG else 300)
FUZZ_SLOW = settings(max_examples=10_000 if LONG else 100)     # each example runs the CLI

POLY = Path(__file__).parents[1] / "firmware" / "wnc" / "examples" / "poly.s"

# --- mutations of a text file -------------------------------------------------------------------

TOML_VALUES = st.sampled_from([
    "0", "-1", "1e12", "-1e12", "1e400", "-1e400", "inf", "-inf", "nan", "1" + "0" * 400,
    "0.0", "true", '"x"', '""', "[]", "[1]", "[1, 2, 3]", '["a"]', "[[1, 2], [3]]", "{}",
    "{a = 1}", "1979-05-27", "0x10", "1_000", "-0.0", "3.5", "[1e400, 2]", "[nan]", '"\\u00e9"'])
ODD_TEXT = st.sampled_from(["", "nan", "inf", "-inf", "1e400", "1" + "0" * 400, "x", " ", ",",
                            "\ufeff", "\x00", "0x10", "1e-400", "-0", "\u00e9", "#", "1,2"])


@st.composite
def mutated_toml(draw, text: str) -> bytes:
    lines = text.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(lines) - 1))
        line = lines[k]
        what = draw(st.sampled_from(["value", "value", "key", "drop", "dup", "char", "table"]))
        if what == "value" and "=" in line:
            key = line.split("=", 1)[0]
            lines[k] = f"{key}= {draw(TOML_VALUES)}"
        elif what == "key" and "=" in line:
            key, rest = line.split("=", 1)
            lines[k] = key.strip() + draw(st.sampled_from(["x", "_", "s", "2"])) + " =" + rest
        elif what == "drop":
            del lines[k]
            if not lines:
                lines = [""]
        elif what == "dup":
            lines.insert(k, line)
        elif what == "table":
            lines.insert(k, draw(st.sampled_from(["[constants]", "[[flight_condition]]", "[x]",
                                                  "[channels.zz]", "[defaults]", "[adc]"])))
        elif line:
            j = draw(st.integers(0, len(line) - 1))
            lines[k] = line[:j] + draw(st.characters(codec="utf-8")) + line[j + 1:]
    data = "\n".join(lines).encode("utf-8", "surrogatepass")
    if draw(st.booleans()):
        data = data[: draw(st.integers(0, len(data)))]
    return draw(st.sampled_from([b"", b"\xef\xbb\xbf", b"\xff"])) + data


def _only_user_errors(fn, *args):
    try:
        fn(*args)
    except UserError as exc:
        text = str(exc)
        assert "\n" not in text and "Traceback" not in text and "np.float64" not in text
        assert len(text) < 400, text          # no pasted megabyte, no 400 digits


# --- assembly source ----------------------------------------------------------------------------

POLY_TEXT = POLY.read_text()


@st.composite
def mutated_source(draw) -> bytes:
    lines = POLY_TEXT.split("\n")
    for _ in range(draw(st.integers(1, 5))):
        k = draw(st.integers(0, len(lines) - 1))
        choice = draw(st.sampled_from(["odd", "drop", "dup", "char"]))
        if choice == "odd":
            lines[k] = draw(st.sampled_from([".fix 1e400, 15", ".fix 1e300, 15", ".word 1e400",
                                             ".org 0", ".org 255", ".int 99999999999", "LOAD @",
                                             ".include \"/\"", ".include \"/dev/null\"",
                                             ".fix -1e308*10, 3", ".equ X, X", "\x00",
                                             ".word " + "9" * 400, "LOAD " + "7" * 300]))
        elif choice == "drop":
            del lines[k]
            lines = lines or [""]
        elif choice == "dup":
            lines.insert(k, lines[k])
        elif lines[k]:
            j = draw(st.integers(0, len(lines[k]) - 1))
            lines[k] = lines[k][:j] + draw(st.characters(codec="utf-8")) + lines[k][j + 1:]
    data = "\n".join(lines).encode("utf-8", "surrogatepass")
    return draw(st.sampled_from([b"", b"\xef\xbb\xbf", b"\xc3\x28"])) + data


@FUZZ
@given(st.one_of(mutated_source(), st.binary(max_size=200)))
@example(b"")
@example(b"\xef\xbb\xbf; only a comment\n")
@example(b"LOAD 1\n\xff\n")
def test_assembly_file(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("s") / "f.s"
    path.write_bytes(data)
    _only_user_errors(assemble_file, path)


# --- ROM hex ------------------------------------------------------------------------------------

HEX_TEXT = format_hex(assemble_text(POLY_TEXT, "poly.s"))


@st.composite
def mutated_hex(draw) -> bytes:
    lines = HEX_TEXT.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(lines) - 1))
        choice = draw(st.sampled_from(["drop", "char", "odd", "cut"]))
        if choice == "drop":
            del lines[k]
            lines = lines or [""]
        elif choice == "cut":
            lines = lines[:k] or [""]
        elif choice == "odd":
            lines[k] = draw(st.sampled_from(["// @words 0", "// @words 300", "// @words x",
                                             "@FFF", "@", "3FF 3FF", "// @sym a rom 1e400 1 -",
                                             "// @frac 1 1" + "0" * 50, "// @roles i"]))
        elif lines[k]:
            j = draw(st.integers(0, len(lines[k]) - 1))
            lines[k] = lines[k][:j] + draw(st.characters(codec="utf-8")) + lines[k][j + 1:]
    return "\n".join(lines).encode("utf-8", "surrogatepass")


@FUZZ
@given(st.one_of(mutated_hex(), st.binary(max_size=200)))
def test_rom_hex(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("h") / "r.hex"
    path.write_bytes(data)
    try:
        image = read_hex(path)
    except UserError as exc:
        assert "\n" not in str(exc)
        return
    assert len(image.rom) == 256


# --- sensor trace -------------------------------------------------------------------------------

def _small_trace() -> str:
    import numpy as np
    from alpha69.sim.world.channels import FlightRecord
    n = 6
    t = np.arange(n) * 0.02
    data = {"t": t, "ax": np.zeros(n), "ay": np.zeros(n), "az": np.full(n, -32.174),
            "theta": np.full(n, 0.05), "phi": np.zeros(n), "vt": np.full(n, 800.0),
            "hdot": np.zeros(n), "mach": np.full(n, 0.8), "rho": np.full(n, 0.002),
            "qbar": np.full(n, 640.0), "de": np.zeros(n), "df": np.zeros(n),
            "throttle": np.full(n, 0.5), "alpha": np.full(n, 0.05)}
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "t.csv"
        trace.write_trace(FlightRecord(data, {"fc": 3, "sensors": {"sample_rate_hz": 50.0}}), p)
        return p.read_text()


TRACE_TEXT = _small_trace()


@st.composite
def mutated_trace(draw) -> bytes:
    lines = TRACE_TEXT.split("\n")
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(lines) - 1))
        choice = draw(st.sampled_from(["field", "field", "drop", "dup", "char", "header"]))
        if choice == "field" and "," in lines[k]:
            fields = lines[k].split(",")
            j = draw(st.integers(0, len(fields) - 1))
            fields[j] = draw(st.one_of(ODD_TEXT, st.floats().map(repr)))
            lines[k] = ",".join(fields)
        elif choice == "drop":
            del lines[k]
            lines = lines or [""]
        elif choice == "dup":
            lines.insert(k, lines[k])
        elif choice == "header":
            lines.insert(k, draw(st.sampled_from(["# sensors.sample_rate_hz: 7",
                                                  "# sensors.sample_rate_hz: 0", "#", "t_s",
                                                  "t_ms,ax_g", "# lsb: az_g=x t_s=1e400"])))
        elif lines[k]:
            j = draw(st.integers(0, len(lines[k]) - 1))
            lines[k] = lines[k][:j] + draw(st.characters(codec="utf-8")) + lines[k][j + 1:]
    data = "\n".join(lines).encode("utf-8", "surrogatepass")
    return draw(st.sampled_from([b"", b"\xef\xbb\xbf", b"\xff"])) + data


@FUZZ
@given(st.one_of(mutated_trace(), st.binary(max_size=200)))
@example(b"\xef\xbb\xbf" + TRACE_TEXT.encode())
def test_sensor_trace(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("t") / "t.csv"
    path.write_bytes(data)
    _only_user_errors(trace.read_trace, path, None, lambda message: None)


# --- aircraft and sensor TOML -------------------------------------------------------------------

AIRCRAFT_TEXT = DEFAULT_PATH.read_text()
SENSORS_TEXT = sensors.ONE_PERCENT_CONFIG.read_text()


@FUZZ
@given(st.one_of(mutated_toml(AIRCRAFT_TEXT), st.binary(max_size=100)))
def test_aircraft_toml(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("a") / "a.toml"
    path.write_bytes(data)
    _only_user_errors(load_aircraft, path)


@FUZZ
@given(st.one_of(mutated_toml(SENSORS_TEXT), st.binary(max_size=100)))
def test_sensor_toml(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("s") / "s.toml"
    path.write_bytes(data)
    _only_user_errors(sensors.load_sensor_config, path)


# --- CLI option values --------------------------------------------------------------------------

OPTION_VALUE = st.one_of(ODD_TEXT, st.integers(-10, 10 ** 20).map(str),
                         st.floats().map(repr), st.text(max_size=8))


@FUZZ
@given(fc=OPTION_VALUE, maneuver=OPTION_VALUE, seconds=OPTION_VALUE, seed=OPTION_VALUE,
       frames=OPTION_VALUE, turbulence=OPTION_VALUE, engine=OPTION_VALUE)
def test_run_and_fly_option_values(fc, maneuver, seconds, seed, frames, turbulence, engine):
    """Parsing and the pre-work checks of run and fly (the work itself is not fuzzed)."""
    from alpha69.cli import world as sim_commands
    from alpha69.cli import run as run_commands
    parser = cli.build_parser()
    for argv in (["run", "--fc", fc, "--maneuver", maneuver, "--seconds", seconds, "--seed", seed,
                  "--vcd", "x.vcd", "--vcd-frames", frames, "--engine", engine],
                 ["run", "--input", "x.csv", "--seconds", seconds, "--turbulence", turbulence],
                 ["fly", "--fc", fc, "--maneuver", maneuver, "--seconds", seconds, "--seed", seed,
                  "--turbulence", turbulence, "-o", "x.csv"]):
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:
            assert exc.code == 1
            continue
        if args.command == "run":
            _only_user_errors(run_commands._check_run_options, args)
            if args.vcd:
                _only_user_errors(run_commands._vcd_window, args.vcd_frames)
        else:
            _only_user_errors(sim_commands._check_choices, args)


@FUZZ
@given(st.lists(OPTION_VALUE, min_size=1, max_size=3))
def test_exec_set_values(values):
    from alpha69.sim.machines.wnc.exec_image import initial_scratch as _initial_scratch
    image = assemble_text(POLY_TEXT, "poly.s")
    settings_ = [f"ALPHA={v}" for v in values] + list(values)
    for item in settings_:
        _only_user_errors(_initial_scratch, image, [item])


# --- a failed command leaves its output as it was -----------------------------------------------

@FUZZ_SLOW
@given(st.one_of(mutated_source(), st.binary(max_size=100)))
def test_failed_asm_keeps_output(tmp_path_factory, data):
    d = tmp_path_factory.mktemp("o")
    src, rom, lst = d / "f.s", d / "f.hex", d / "f.lst"
    src.write_bytes(data)
    rom.write_text("old rom\n")
    lst.write_text("old listing\n")
    rc = cli.main(["asm", str(src), "-o", str(rom), "--listing", str(lst)])
    if rc != 0:
        assert rom.read_text() == "old rom\n" and lst.read_text() == "old listing\n"
    else:
        assert rom.read_text() != "old rom\n" and lst.read_text() != "old listing\n"
    assert sorted(p.name for p in d.iterdir()) == ["f.hex", "f.lst", "f.s"]


@FUZZ_SLOW
@given(st.one_of(mutated_toml(SENSORS_TEXT), st.binary(max_size=60)))
def test_failed_fly_keeps_output(tmp_path_factory, data):
    """A bad sensor file fails before the flight and leaves the trace file alone."""
    d = tmp_path_factory.mktemp("f")
    cfg, out = d / "s.toml", d / "t.csv"
    cfg.write_bytes(data)
    out.write_text("old trace\n")
    try:
        sensors.load_sensor_config(cfg)
    except UserError:
        rc = cli.main(["fly", "--fc", "3", "--seconds", "0.1", "--sensor-errors", str(cfg),
                       "-o", str(out)])
        assert rc == 1 and out.read_text() == "old trace\n"


@pytest.mark.parametrize("argv", [
    ["disasm", "{d}/missing.hex", "-o", "{d}/out.s"],
    ["asm", "{d}/empty.s", "-o", "{d}/out.s"],
    ["exec", "{d}/empty.s", "--vcd", "{d}/out.s", "--engine", "verilator"],
])
def test_failed_command_keeps_output(tmp_path, argv):
    (tmp_path / "empty.s").write_text("; nothing\n")
    out = tmp_path / "out.s"
    out.write_text("precious\n")
    os.chmod(out, 0o640)
    assert cli.main([a.format(d=tmp_path) for a in argv]) == 1
    assert out.read_text() == "precious\n" and (os.stat(out).st_mode & 0o777) == 0o640
