"""One cache for everything alpha69 builds from its sources: Verilator libraries
(``sim.engines.build``), gate-level syntheses (``rtl.synth``) and the lane engine's compiled
netlists. An entry is a folder named by a hash of every input that went into it, so a changed
input is a new entry and an old entry is never reused for it.

``root()`` is ``$ALPHA69_BUILD`` if set, else ``build/`` in the source tree (an editable install),
else ``~/.cache/alpha69``. ``entry(kind, name, parts)`` is the entry's final path;
``building(final)`` is a private temporary folder beside it that becomes ``final`` by one rename
when the ``with`` block ends without an error (two processes building the same entry at once both
succeed: the later rename loses, harmlessly), and is removed otherwise. ``exclusive(final)``
makes a second process that wants the same entry wait for the first and then find it built,
instead of building it again (the tests' two workers start by asking for the same builds).
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterable

__all__ = ["root", "key", "entry", "building", "exclusive"]


def root() -> Path:
    if os.environ.get("ALPHA69_BUILD"):
        return Path(os.environ["ALPHA69_BUILD"])
    tree = Path(__file__).resolve().parent
    if (tree / "pyproject.toml").exists() and os.access(tree, os.W_OK):
        return tree / "build"
    return Path.home() / ".cache" / "alpha69"


def key(parts: Iterable[str | bytes], length: int = 16) -> str:
    """The hash of ``parts`` (each separated from the next, so ("ab", "c") != ("a", "bc"))."""
    h = hashlib.sha256()
    for part in parts:
        h.update(part if isinstance(part, bytes) else part.encode())
        h.update(b"\0")
    return h.hexdigest()[:length]


def entry(kind: str, name: str, parts: Iterable[str | bytes]) -> Path:
    """``<root>/<kind>/<name>-<hash of parts>``."""
    return root() / kind / f"{name}-{key(parts)}"


@contextmanager
def exclusive(final: Path):
    """Held while ``final`` is built; whoever holds it next should look whether it exists."""
    final.parent.mkdir(parents=True, exist_ok=True)
    with open(final.parent / f".{final.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)        # released when the file closes
        yield


@contextmanager
def building(final: Path):
    """A temporary folder that becomes ``final`` when the block succeeds (see the docstring)."""
    final.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f"{final.name}.tmp.", dir=final.parent))
    try:
        yield work
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    try:
        os.rename(work, final)          # atomic; loses if another process got there first
    except OSError:
        shutil.rmtree(work, ignore_errors=True)
