"""Errors a user can cause (bad source, bad file, bad option), reported as one line by the CLI,
and the helpers that keep a message one short line (``clip``, ``describe_number``) and say
how much memory a refused run would have had (``memory_bytes``)."""

from __future__ import annotations

import os


class UserError(Exception):
    """An error in the user's input. ``str()`` is the whole message, location first when known.

    The CLI prints it as one line and exits with status 1; nothing else is caught, so a Python
    traceback from the CLI always means a bug in alpha69.
    """

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 column: int | None = None):
        self.file, self.line, self.column, self.message = file, line, column, message
        where = ""
        if file is not None:
            where = str(file)
            if line is not None:
                where += f":{line}"
                if column is not None:
                    where += f":{column}"
            where += ": "
        super().__init__(f"{where}error: {message}")


def clip(text: str, n: int = 40) -> str:
    """A user's text quoted in a message: at most ``n`` characters (a pasted megabyte stays
    out of a one-line error)."""
    text = str(text)
    return text if len(text) <= n else text[: n - 3] + "..."


def describe_number(v) -> str:
    """A number for a message: a plain float or int (never ``np.float64(...)``), and no integer
    of hundreds of digits."""
    try:
        if isinstance(v, bool):
            return str(v)
        if isinstance(v, int) or (hasattr(v, "dtype") and v.dtype.kind in "iu"):
            v = int(v)
            if abs(v) < 10 ** 15:
                return str(v)
            digits = str(abs(v))                    # also beyond a double's range
            return f"{'-' if v < 0 else ''}{digits[0]}.{digits[1:6]}e+{len(digits) - 1}"
        return f"{float(v):.6g}"
    except (TypeError, ValueError, OverflowError):
        return str(v)


def memory_bytes() -> int:
    """This computer's physical memory (a run refused as too large says how much there is)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 1 << 34
