"""``alpha69 compare``: the DDA measured against the whole-number computer (report Section
V.4.1), written to docs/dda-vs-wnc.md (``sim.studies.compare``)."""

from __future__ import annotations

from alpha69.cli import options
from alpha69.files import check_folder, check_writable

__all__ = ["register", "cmd_compare"]


def register(sub) -> None:
    p = sub.add_parser("compare", help="measure the DDA against the whole-number computer "
                                       "(writes docs/dda-vs-wnc.md)",
                       description="Fly both machines over the same flights and write the "
                                   "report's Section V.4.1 comparison, measured; its fault "
                                   "campaign section is read from the results files of the "
                                   "default campaigns of alpha69 upsets and alpha69 faults "
                                   "(run them first).")
    p.add_argument("--seconds", type=options.seconds, default=None,
                   help="seconds per accuracy flight, at most 3600 (default: each flight's own)")
    p.add_argument("--drift-seconds", type=options.seconds, default=600.0,
                   help="length of the oscillating flight for drift, at most 3600 (default: 600)")
    p.add_argument("--work", default="build/compare", metavar="DIR",
                   help="folder of the measurements; a section already measured there (with "
                        "the same options) is reused, so an interrupted compare resumes "
                        "(default: build/compare)")
    p.add_argument("-o", "--output", default="docs/dda-vs-wnc.md", metavar="FILE.md",
                   help="the Markdown page to write (default: docs/dda-vs-wnc.md)")
    p.set_defaults(func=cmd_compare)


def cmd_compare(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.sim.studies.compare import build_doc
    out = check_writable(args.output)
    work = check_folder(args.work)
    work.mkdir(parents=True, exist_ok=True)
    text = build_doc(args.seconds, args.drift_seconds, work)
    out.write_text(text)
    print(f"wrote {args.output}")
    return 0
