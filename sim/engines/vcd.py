"""Waveforms a user can open: the VCD an engine writes, rewritten to the machine's real time and
to names any reader accepts (report Section V: a 2 MHz clock, 500 ns, for the whole-number
computer; 200 ns for the DDA).

The engines' own VCDs are not that. Verilator stamps each half clock as one tick of its default
1 ps, so a 20 ms frame shows as 80 ns; Amaranth's simulator stamps what its bench clock says.
Both carry compiler temporaries named ``$1`` (a name readers such as pyvcd refuse, since ``$``
starts a keyword) and disambiguated copies such as ``accumulator$121``.

:func:`rewrite_vcd` streams the raw file (it can be large) into the output, with

* ``$timescale 1 ns`` and every time stamp scaled by ``tick_s`` (seconds per raw tick);
* temporaries (``$N``) dropped with their value changes, ``name$N`` renamed ``name_N``;
* optionally a string variable ``phase_name`` beside ``phase``, carrying the report's phase
  names, so a viewer needs no translate-filter file.

The output is written through :mod:`alpha69.files` (all or nothing, any output path).
"""

from __future__ import annotations

import re
from pathlib import Path

from alpha69.files import atomic_path

__all__ = ["rewrite_vcd", "TIMESCALE_NS"]

TIMESCALE_NS = 1
_SUFFIX = re.compile(r"\$(\d+)")
_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "ps": 1e-12, "fs": 1e-15}


def _tokens(f):
    for line in f:
        yield from line.split()


def declared_tick(path: str | Path) -> float:
    """Seconds per time unit that the file's ``$timescale`` declares."""
    with open(path, encoding="utf-8", errors="replace") as f:
        toks = _tokens(f)
        for tok in toks:
            if tok == "$timescale":
                text = ""
                for t in toks:
                    if t == "$end":
                        break
                    text += t
                m = re.fullmatch(r"(\d+)\s*([munpf]?s)", text)
                if not m:
                    raise ValueError(f"unknown timescale {text!r}")
                return int(m.group(1)) * _UNITS[m.group(2)]
            if tok == "$enddefinitions":
                break
    return 1e-12              # the VCD standard leaves it to the tool; Verilator's default


def _fresh_id(used: set[str]) -> str:
    n = 0
    while True:
        code, k = "", n
        while True:
            code = chr(33 + k % 94) + code
            k //= 94
            if not k:
                break
        code = "~" + code
        if code not in used:
            return code
        n += 1


def rewrite_vcd(raw: str | Path, dest: str | Path, *, tick_s: float | None = None,
                phase_names: dict[int, str] | None = None) -> None:
    """Rewrite the engine's VCD ``raw`` into ``dest`` (see the module docstring).

    ``tick_s``: seconds per raw time unit (default: the raw file's own ``$timescale``).
    ``phase_names``: value -> name of the ``phase`` signal, for a ``phase_name`` string signal.
    """
    tick = declared_tick(raw) if tick_s is None else tick_s
    scale = tick / (TIMESCALE_NS * 1e-9)
    with open(raw, encoding="utf-8", errors="replace") as src, \
            atomic_path(dest, ".vcd") as tmp, open(tmp, "w", encoding="utf-8") as out:
        toks = _tokens(src)
        # --- the header: declarations, one statement at a time
        stmts: list[list[str]] = []
        for tok in toks:
            stmt = [tok]
            if tok.startswith("$"):
                for t in toks:
                    stmt.append(t)
                    if t == "$end":
                        break
            stmts.append(stmt)
            if tok == "$enddefinitions":
                break
        used = {s[3] for s in stmts if s[0] == "$var" and len(s) > 4}
        keep: set[str] = set()
        phase_id = name_id = None
        lines = []
        for s in stmts:
            key = s[0]
            if key == "$timescale":
                lines.append(f"$timescale {TIMESCALE_NS} ns $end")
            elif key == "$var" and len(s) >= 6:
                kind, size, ident, ref = s[1:5]
                if ref.startswith("$"):
                    continue                        # a compiler temporary
                ref = _SUFFIX.sub(r"_\1", ref)
                keep.add(ident)
                lines.append(" ".join(["$var", kind, size, ident, ref] + s[5:]))
                if phase_names and ref == "phase" and phase_id is None:
                    phase_id, name_id = ident, _fresh_id(used)
                    lines.append(f"$var string 1 {name_id} phase_name $end")
            elif key in ("$comment", "$date", "$version"):
                lines.append(" ".join(s))
            else:
                lines.append(" ".join(s))
        out.write("\n".join(lines) + "\n")
        # --- the value changes
        last_t = None
        for tok in toks:
            c = tok[0]
            if c == "#":
                t = round(int(tok[1:]) * scale)
                if t != last_t:
                    out.write(f"#{t}\n")
                    last_t = t
            elif c in "01xzXZ":
                ident = tok[1:]
                if ident in keep:
                    out.write(tok + "\n")
            elif c in "bBrRsS":
                ident = next(toks, None)
                if ident is None:
                    break
                if ident in keep:
                    out.write(f"{tok} {ident}\n")
                    if ident == phase_id and c in "bB":
                        value = int(tok[1:], 2) if set(tok[1:]) <= {"0", "1"} else None
                        name = phase_names.get(value, "?") if value is not None else "?"
                        out.write(f"s{name} {name_id}\n")
            elif tok == "$comment":
                for t in toks:
                    if t == "$end":
                        break
            elif tok.startswith("$"):
                out.write(tok + "\n")               # $dumpvars, $end, $dumpon ...
