"""The generated parts of the documentation, shared by both machines: a document's sections
between ``<!-- BEGIN GENERATED: name -->`` and ``<!-- END GENERATED -->`` are rewritten from the
machine's tables (``isa.wnc.docgen``, ``isa.dda.docgen``), the text around them left alone."""

from __future__ import annotations

import re
from pathlib import Path

from alpha69.files import write_text_atomic

__all__ = ["render", "update"]

_MARK = re.compile(r"(<!-- BEGIN GENERATED: (\w+) -->\n)(.*?)(<!-- END GENERATED -->)", re.S)


def render(text: str, sections: dict) -> str:
    """Replace every generated section of a document with fresh tables (``sections``: name ->
    function giving the text)."""

    def sub(m):
        return m.group(1) + sections[m.group(2)]() + "\n" + m.group(4)
    return _MARK.sub(sub, text)


def update(path: Path, sections: dict) -> bool:
    """Rewrite the generated sections of ``path``; return True if it changed."""
    old = path.read_text()
    new = render(old, sections)
    if new != old:
        write_text_atomic(path, new)
    return new != old

