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
from pathlib import Path

import numpy as np

from alpha69.errors import UserError
from alpha69.files import write_text_atomic
from alpha69.sim.world.channels import CHANNELS, G, FlightRecord

__all__ = ["REQUIRED", "FORMAT", "LIMITS", "write_trace", "read_trace", "columns_of"]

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


def write_trace(record: FlightRecord, path: str | Path) -> Path:
    """Write ``record`` as a sensor-trace CSV (atomically: temp file + rename)."""
    path = Path(path)
    missing = [n for n in REQUIRED if n not in record.data]
    if missing:
        raise UserError("cannot write a trace without channels " + ", ".join(missing),
                        file=str(path))
    names = columns_of(record)
    n = len(record)
    cols = []
    for name in names:
        arr = np.asarray(record[name], dtype=float)
        if arr.shape != (n,):
            raise UserError(f"channel '{name}' has {arr.shape} samples, expected {n}",
                            file=str(path))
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


def read_trace(path: str | Path) -> FlightRecord:
    """Read a sensor-trace CSV into a :class:`FlightRecord` in Python units.

    Every problem is a :class:`UserError` with file, line (1-based) and column (1-based; the
    message names the column).
    """
    file = str(path)
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            lines = fh.read().splitlines()
    except OSError as exc:
        raise UserError(f"cannot read trace: {exc.strerror}", file=file) from None
    except UnicodeDecodeError:
        raise UserError("not a text file", file=file) from None
    meta: dict = {}
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        body = lines[i].lstrip("#").strip()
        if ":" in body:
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
        i += 1
    if i >= len(lines):
        raise UserError("empty trace: no header row", file=file, line=max(len(lines), 1))
    header_line = i + 1
    header = [h.strip() for h in lines[i].split(",")]
    names: list[str] = []
    for j, col in enumerate(header, start=1):
        if col in _BY_COLUMN:
            name = _BY_COLUMN[col]
        else:
            stem = next((n for n in sorted(CHANNELS, key=len, reverse=True)
                         if col.startswith(n + "_")), None)
            if stem is not None:
                raise UserError(f"column '{col}': unknown unit '{col[len(stem) + 1:]}' for "
                                f"{stem} (expected '{CHANNELS[stem].column}')",
                                file=file, line=header_line, column=j)
            raise UserError(f"unknown column '{col}'", file=file, line=header_line, column=j)
        if name in names:
            raise UserError(f"column '{col}' appears twice", file=file, line=header_line,
                            column=j)
        names.append(name)
    missing = [CHANNELS[n].column for n in REQUIRED if n not in names]
    if missing:
        raise UserError("missing required column(s) " + ", ".join(missing), file=file,
                        line=header_line)
    rows: list[list[float]] = []
    line_nos: list[int] = []
    for k in range(i + 1, len(lines)):
        text = lines[k]
        if not text.strip() or text.startswith("#"):
            continue
        fields = text.split(",")
        if len(fields) != len(header):
            raise UserError(f"{len(fields)} fields, expected {len(header)} (one per column)",
                            file=file, line=k + 1)
        row = []
        for j, (f, name) in enumerate(zip(fields, names), start=1):
            try:
                v = float(f)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise UserError(f"column '{header[j - 1]}': '{f.strip()}' is not a number",
                                file=file, line=k + 1, column=j)
            row.append(v)
        rows.append(row)
        line_nos.append(k + 1)
    if not rows:
        raise UserError("empty trace: no data rows", file=file, line=header_line)
    table = np.array(rows, dtype=float)
    data: dict[str, np.ndarray] = {}
    for j, name in enumerate(names):
        data[name] = table[:, j] / CHANNELS[name].csv_scale
    # time strictly increasing
    bad = np.nonzero(np.diff(data["t"]) <= 0)[0]
    if bad.size:
        r = bad[0] + 1
        raise UserError(f"column '{CHANNELS['t'].column}': time {table[r, names.index('t')]!r} "
                        "is not after the previous row's", file=file, line=line_nos[r],
                        column=names.index("t") + 1)
    for j, name in enumerate(names):
        lo, hi = LIMITS.get(name, (None, None))
        v = data[name]
        low_bad = (v <= lo) if name in _EXCLUSIVE_LOW else (v < lo) if lo is not None else None
        ok = np.ones(len(v), dtype=bool)
        if lo is not None:
            ok &= ~low_bad
        if hi is not None:
            ok &= v <= hi
        if not ok.all():
            r = int(np.nonzero(~ok)[0][0])
            ch = CHANNELS[name]
            lo_s = "-inf" if lo is None else f"{lo * ch.csv_scale:g}"
            hi_s = "inf" if hi is None else f"{hi * ch.csv_scale:g}"
            op = "<" if name in _EXCLUSIVE_LOW else "<="
            raise UserError(f"column '{ch.column}': value {table[r, j]!r} out of range "
                            f"({lo_s} {op} {name} <= {hi_s} {ch.csv_unit})",
                            file=file, line=line_nos[r], column=j + 1)
    return FlightRecord(data, meta)
