"""Writing output files so that a failure never leaves a partial or corrupt file behind."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

from alpha69.errors import UserError


@contextmanager
def atomic_path(path: str | os.PathLike, suffix: str = ""):
    """Yield a temporary path in the destination's folder; on success rename it onto ``path``,
    on any failure remove it. OS errors become a UserError naming the file."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix + ".tmp", dir=folder)
        os.close(fd)
    except OSError as exc:
        raise UserError(f"cannot write: {exc.strerror or exc}", file=str(path)) from None
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except OSError as exc:
        _remove(tmp)
        raise UserError(f"cannot write: {exc.strerror or exc}", file=str(path)) from None
    except BaseException:
        _remove(tmp)
        raise


def write_text_atomic(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` via a temporary file in the same folder and a rename."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)


def _remove(tmp) -> None:
    try:
        os.unlink(tmp)
    except OSError:
        pass
