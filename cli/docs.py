"""``alpha69 docs``: regenerate the generated tables of the documentation from each machine's
definition (``isa/wnc/tables.py`` for docs/isa.md, ``isa/dda/tables.py`` and the measured classic
programs for docs/dda.md), between their BEGIN/END markers; the text around them is left alone.
"""

from __future__ import annotations

from pathlib import Path

from alpha69.errors import UserError

__all__ = ["register", "cmd_docs", "doc_sections"]


def register(sub) -> None:
    p = sub.add_parser("docs", help="regenerate the generated tables in docs/",
                       description="Regenerate the tables of docs/isa.md and docs/dda.md that "
                                   "are generated from the machines' tables (isa/wnc/tables.py: "
                                   "instruction fields, orders and clocks, phases; "
                                   "isa/dda/tables.py), between their BEGIN/END markers; the "
                                   "text around them is left alone.")
    p.add_argument("--root", default=".", help="repository root (default: current directory)")
    p.set_defaults(func=cmd_docs)


def doc_sections() -> dict:
    """Each generated document (a file of docs/) and its sections, from every machine."""
    from alpha69.sim.machines import machines   # deferred: start-up time
    out: dict = {}
    for m in machines():
        for name, sections in m.doc_sections.items():
            out.setdefault(name, {}).update(sections)
    return out


def cmd_docs(args) -> int:
    from alpha69.isa.docgen import update       # deferred: start-up time
    for name, sections in doc_sections().items():
        path = Path(args.root) / "docs" / name
        if not path.exists():
            raise UserError(f"{path}: no such file (run from the repository root or give --root)")
        print(f"{path}: {'updated' if update(path, sections) else 'up to date'}")
    return 0
