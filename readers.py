"""Reading the files a user names: every way a named file can be unreadable (missing, a folder,
not UTF-8, not TOML) is a one-line :class:`alpha69.errors.UserError` naming the file (and the
line and column where there is one); a UTF-8 byte order mark is dropped."""

from __future__ import annotations

import os
import tomllib

from alpha69.errors import UserError

__all__ = ["read_bytes", "decode_utf8", "read_text", "read_toml"]


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def read_bytes(path: str | os.PathLike, what: str = "file") -> bytes:
    file = str(path)
    try:
        with open(path, "rb") as f:
            return f.read()
    except IsADirectoryError:
        raise UserError(f"cannot read {what}: is a directory", file=file) from None
    except FileNotFoundError:
        raise UserError(f"cannot read {what}: not found", file=file) from None
    except OSError as exc:
        raise UserError(f"cannot read {what}: {_reason(exc)}", file=file) from None


def decode_utf8(data: bytes, file: str) -> str:
    """UTF-8 text without a byte order mark; a bad byte is an error naming its line."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise UserError(f"not UTF-8 text (byte 0x{data[exc.start]:02x})", file=file, line=line,
                        column=col) from None
    return text.removeprefix("\ufeff")


def read_text(path: str | os.PathLike, what: str = "file") -> str:
    """A UTF-8 text file, its BOM dropped; every failure a one-line :class:`UserError`."""
    return decode_utf8(read_bytes(path, what), str(path))


def read_toml(path: str | os.PathLike, what: str = "TOML file") -> dict:
    """A TOML file as a dict; unreadable, not UTF-8 or not TOML is a one-line UserError with the
    line and column where tomllib gives them."""
    text = read_text(path, what)
    file = str(path)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        line = col = None
        # tomllib: "Invalid value (at line 3, column 7)"
        if msg.endswith(")") and "(at line " in msg:
            head, _, where = msg.rpartition(" (at line ")
            try:
                ln, _, c = where[:-1].partition(", column ")
                line, col, msg = int(ln), int(c), head
            except ValueError:
                pass
        elif msg.endswith("(at end of document)"):
            msg = msg.removesuffix(" (at end of document)") + " at the end of the file"
        raise UserError(f"not valid TOML: {msg}", file=file, line=line, column=col) from None
    except (ValueError, OverflowError, RecursionError) as exc:   # e.g. a 10^6-deep array
        raise UserError(f"not valid TOML: {exc.__class__.__name__}", file=file) from None
