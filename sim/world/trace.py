"""The sensor-trace CSV: one row per A/D sample of the sensors the report's methods read.

The file that passes a flight (``alpha69 fly -o trace.csv``) to the computers' runs and to
anyone's spreadsheet. The format is documented in ``docs/trace-format.md``:

* a few ``# key: value`` comment lines first (metadata: flight condition, maneuver, seed, sensor
  file, A/D sample rate, ...);
* a header row of column names ``<channel>_<unit>`` from ``channels.py`` (``Channel.column``,
  e.g. ``az_g``, ``theta_deg``);
* one row per A/D sample, values in the column's unit; time strictly increasing.

Required columns are the sensors of the three methods (Sections III-V); truth columns
(``alpha_deg``, ``mass_slug``, ...) and the rate gyros and side-slip vane are optional.
:func:`read_trace` converts back to Python units (radians, ft/s^2) and rejects a bad file with
:class:`UserError` naming the file, the line and the column. :func:`write_trace` writes to a
temporary file and renames it, so a failed write never leaves a partial trace behind.
"""

from __future__ import annotations

import math
import os
import sys
from array import array
from pathlib import Path

import numpy as np

from alpha69.errors import UserError, describe_number
from alpha69.files import write_text_atomic
from alpha69.sim.world.channels import CHANNELS, G, FlightRecord

__all__ = ["REQUIRED", "FORMAT", "LIMITS", "write_trace", "read_trace", "columns_of",
           "declared_spacing", "plausibility", "print_warning"]

FORMAT = "alpha69 sensor trace v1"
REQUIRED = ("t", "ax", "ay", "az", "theta", "phi", "vt", "hdot", "mach", "rho", "qbar", "de",
            "df", "throttle")

# Physical range of each channel, in Python units (closed interval; None = unbounded). A value
# outside it is a corrupt file, not a flight.
LIMITS: dict[str, tuple[float | None, float | None]] = {
    "ax": (-15 * G, 15 * G), "ay": (-15 * G, 15 * G), "az": (-15 * G, 15 * G),
    "theta": (-math.pi / 2, math.pi / 2), "phi": (-math.pi, math.pi),
    "vt": (0.0, 10000.0), "mach": (0.0, 10.0), "rho": (0.0, 0.01), "qbar": (0.0, 20000.0),
    "hdot": (-5000.0, 5000.0), "de": (-math.pi / 2, math.pi / 2),
    "df": (-math.pi / 2, math.pi / 2), "throttle": (-0.05, 1.05),
    "beta_vane": (-math.pi / 2, math.pi / 2), "alpha": (-math.pi, math.pi),
    "beta": (-math.pi / 2, math.pi / 2), "mass": (0.0, None), "h": (-2000.0, 100000.0),
}
_EXCLUSIVE_LOW = {"vt", "rho", "mass"}       # vt <= 0 etc. is impossible in flight

_BY_COLUMN = {c.column: n for n, c in CHANNELS.items()}


def columns_of(record: FlightRecord) -> list[str]:
    """Channel names of ``record`` in the file's column order (the CHANNELS table order)."""
    return [n for n in CHANNELS if n in record.data]


def _fmt(v: float) -> str:
    return repr(float(v)) if np.isfinite(v) else "nan"


def _meta_lines(meta: dict, prefix: str = "") -> list[str]:
    lines = []
    for key, value in meta.items():
        k = f"{prefix}{key}"
        if isinstance(value, dict):
            lines += _meta_lines(value, k + ".")
        elif isinstance(value, (np.ndarray, list, tuple)):
            continue            # time histories (e.g. meta["extra"]) are not metadata lines
        else:
            text = str(value).replace("\n", " ")
            lines.append(f"# {k}: {text}")
    return lines


def write_trace(record: FlightRecord, path: str | Path, name: str | None = None) -> Path:
    """Write ``record`` as a sensor-trace CSV (atomically: temp file + rename). ``name``: the
    path the user gave, for messages, when ``path`` is a staged temporary file."""
    path = Path(path)
    shown = name or str(path)
    missing = [n for n in REQUIRED if n not in record.data]
    if missing:
        raise UserError("cannot write a trace without channels " + ", ".join(missing),
                        file=shown)
    names = columns_of(record)
    n = len(record)
    cols = []
    for name in names:
        arr = np.asarray(record[name], dtype=float)
        if arr.shape != (n,):
            raise UserError(f"channel '{name}' has {arr.shape} samples, expected {n}",
                            file=shown)
        cols.append(arr * CHANNELS[name].csv_scale)
    meta = {k: v for k, v in record.meta.items() if k not in ("format", "lsb")}
    sens = dict(meta.pop("sensors", {}) or {})
    lsb = dict(sens.pop("lsb", {}) or {})
    lsb.update(record.meta.get("lsb", {}) or {})
    meta.update({f"sensors.{k}": v for k, v in sens.items()})
    lines = [f"# format: {FORMAT}"] + _meta_lines(meta)
    if lsb:   # A/D count of each quantized column, in the column's unit
        lines.append("# lsb: " + " ".join(f"{CHANNELS[n].column}={v * CHANNELS[n].csv_scale!r}"
                                          for n, v in lsb.items() if v))
    lines.append(",".join(CHANNELS[nm].column for nm in names))
    table = np.column_stack(cols) if cols else np.zeros((n, 0))
    lines += [",".join(_fmt(v) for v in row) for row in table]
    write_text_atomic(path, "\n".join(lines) + "\n")
    return path


def _parse_meta_value(text: str):
    for conv in (int, float):
        try:
            return conv(text)
        except ValueError:
            pass
    return text


def read_trace(path: str | Path, progress=None, warn=None) -> FlightRecord:
    """Read a sensor-trace CSV into a :class:`FlightRecord` in Python units.

    Every problem is a :class:`UserError` with file, line (1-based) and column (1-based; the
    message names the column). The file is streamed, row by row into a flat array of doubles
    (8 bytes a value), never held whole. ``progress``: a :class:`alpha69.progress.Bar` advanced
    in bytes. ``warn``: called with a one-line message for a trace that parses but is implausible
    (default: printed to stderr).
    """
    file = str(path)
    try:
        fh = open(path, "rb")
        size = os.fstat(fh.fileno()).st_size
    except IsADirectoryError:
        raise UserError("cannot read trace: is a directory", file=file) from None
    except OSError as exc:
        raise UserError(f"cannot read trace: {exc.strerror}", file=file) from None
    with fh:
        if progress is not None:
            progress.total(size or None)
        return _read(fh, file, progress, warn or print_warning)


def print_warning(message: str) -> None:
    print(f"alpha69: {message}", file=sys.stderr)


def _lines(fh, file: str, progress):
    """(line number, text) of each line, decoded, BOM dropped."""
    done = 0
    for lineno, raw in enumerate(fh, start=1):
        done += len(raw)
        if progress is not None and lineno % 4096 == 0:
            progress.set(done)
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise UserError("not UTF-8 text", file=file, line=lineno) from None
        if lineno == 1:
            text = text.removeprefix("\ufeff")
        if "\0" in text:
            raise UserError("not a text file (NUL byte)", file=file, line=lineno)
        yield lineno, text.rstrip("\r\n")


def _read(fh, file: str, progress, warn) -> FlightRecord:
    meta: dict = {}
    lines = _lines(fh, file, progress)
    header_line, header_text = None, None
    last = 0
    for lineno, text in lines:
        last = lineno
        if text.startswith("#") or not text.strip():
            _meta_line(text, meta)
            continue
        header_line, header_text = lineno, text
        break
    if header_line is None:
        raise UserError("empty trace: no header row", file=file, line=max(last, 1))
    header = [h.strip() for h in header_text.split(",")]
    names = _header_names(header, file, header_line)
    flat = array("d")
    line_nos = array("q")
    ncol = len(header)
    for lineno, text in lines:
        if not text.strip() or text.startswith("#"):
            continue
        fields = text.split(",")
        if len(fields) != ncol:
            raise UserError(f"{len(fields)} fields, expected {ncol} (one per column)",
                            file=file, line=lineno)
        for j, f in enumerate(fields, start=1):
            try:
                v = float(f)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise UserError(f"column '{header[j - 1]}': '{_short(f.strip())}' is not a "
                                "number", file=file, line=lineno, column=j)
            flat.append(v)
        line_nos.append(lineno)
    if not line_nos:
        raise UserError("empty trace: no data rows", file=file, line=header_line)
    table = np.frombuffer(flat, dtype=float).reshape(len(line_nos), ncol)
    data: dict[str, np.ndarray] = {}
    with np.errstate(over="ignore"):      # 1e308 g is inf ft/s^2: out of range, below
        for j, name in enumerate(names):
            data[name] = table[:, j] / CHANNELS[name].csv_scale
    _check_values(data, table, names, line_nos, file)
    record = FlightRecord(data, meta)
    for message in plausibility(record):
        warn(f"{file}: warning: {message}")
    return record


def _short(text: str, n: int = 40) -> str:
    return text if len(text) <= n else text[:n] + "..."


def _meta_line(text: str, meta: dict) -> None:
    body = text.lstrip("#").strip()
    if ":" not in body:
        return
    k, v = body.split(":", 1)
    k, v = k.strip(), v.strip()
    if k == "lsb":   # "az_g=0.00048828125 ..." -> {"az": ft/s^2 per count}
        lsb = {}
        for item in v.split():
            col, _, val = item.partition("=")
            if col in _BY_COLUMN and isinstance(_parse_meta_value(val), float):
                lsb[_BY_COLUMN[col]] = float(val) / CHANNELS[_BY_COLUMN[col]].csv_scale
        meta["lsb"] = lsb
    else:
        meta[k] = _parse_meta_value(v)


def _header_names(header: list[str], file: str, header_line: int) -> list[str]:
    names: list[str] = []
    for j, col in enumerate(header, start=1):
        if col in _BY_COLUMN:
            name = _BY_COLUMN[col]
        else:
            stem = next((n for n in sorted(CHANNELS, key=len, reverse=True)
                         if col.startswith(n + "_")), None)
            if stem is not None:
                raise UserError(f"column '{_short(col)}': unknown unit "
                                f"'{_short(col[len(stem) + 1:])}' for {stem} (expected "
                                f"'{CHANNELS[stem].column}')", file=file, line=header_line,
                                column=j)
            raise UserError(f"unknown column '{_short(col)}'", file=file, line=header_line,
                            column=j)
        if name in names:
            raise UserError(f"column '{col}' appears twice", file=file, line=header_line,
                            column=j)
        names.append(name)
    missing = [CHANNELS[n].column for n in REQUIRED if n not in names]
    if missing:
        raise UserError("missing required column(s) " + ", ".join(missing), file=file,
                        line=header_line)
    return names


def _check_values(data, table, names, line_nos, file) -> None:
    """Time strictly increasing; every channel inside its physical range."""
    bad = np.nonzero(np.diff(data["t"]) <= 0)[0]
    if bad.size:
        r = int(bad[0]) + 1
        raise UserError(f"column '{CHANNELS['t'].column}': time "
                        f"{describe_number(table[r, names.index('t')])} is not after the "
                        "previous row's", file=file, line=int(line_nos[r]),
                        column=names.index("t") + 1)
    for j, name in enumerate(names):
        lo, hi = LIMITS.get(name, (None, None))
        v = data[name]
        ok = np.ones(len(v), dtype=bool)
        if lo is not None:
            ok &= (v > lo) if name in _EXCLUSIVE_LOW else (v >= lo)
        if hi is not None:
            ok &= v <= hi
        if not ok.all():
            r = int(np.nonzero(~ok)[0][0])
            ch = CHANNELS[name]
            lo_s = "-inf" if lo is None else describe_number(lo * ch.csv_scale)
            hi_s = "inf" if hi is None else describe_number(hi * ch.csv_scale)
            op = "<" if name in _EXCLUSIVE_LOW else "<="
            unit = f" {ch.csv_unit}" if ch.csv_unit and ch.csv_unit != "1" else ""
            raise UserError(f"column '{ch.column}': value {describe_number(table[r, j])} out of "
                            f"range ({lo_s} {op} {ch.column} <= {hi_s}{unit})",
                            file=file, line=int(line_nos[r]), column=j + 1)


# a 20 ms frame: the rate the machine samples at; traces far from it are probably mislabelled
_MAX_PLAUSIBLE_S = 3600.0


def plausibility(record: FlightRecord) -> list[str]:
    """Warnings for a trace that parses but looks wrong: times that span more than an hour
    (milliseconds in the seconds column?), or a sample spacing far from the declared A/D rate."""
    t = record["t"]
    out = []
    span = float(t[-1] - t[0])
    if span > _MAX_PLAUSIBLE_S:
        out.append(f"the trace spans {describe_number(span)} s ({describe_number(span / 3600)} h) "
                   "of flight: are the "
                   "times in seconds (column t_s), not milliseconds?")
    spacing = declared_spacing(record)
    if spacing is not None and not 0.5 <= spacing["ratio"] <= 2.0:
        dt, rate = spacing["dt"], spacing["rate"]
        out.append(f"samples are {dt * 1000:.4g} ms apart, but the trace declares "
                   f"{describe_number(rate)} Hz ({1000 / rate:.4g} ms): "
                   f"{spacing['ratio']:.3g} times the declared spacing")
    return out


def declared_spacing(record: FlightRecord) -> dict | None:
    """The median sample spacing ``dt`` (s), the A/D ``rate`` (Hz) the trace's header declares
    and their product ``ratio`` (1: as declared); None without a declared rate."""
    t = record["t"]
    rate = record.meta.get("sensors.sample_rate_hz", record.meta.get("sample_rate_hz"))
    if len(t) < 2 or not isinstance(rate, (int, float)) or isinstance(rate, bool) or rate <= 0:
        return None
    dt = float(np.median(np.diff(t)))
    return {"dt": dt, "rate": float(rate), "ratio": dt * rate}
