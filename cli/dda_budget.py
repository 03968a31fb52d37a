"""``alpha69 dda-budget``: the DDA's alpha error split by source (report Section V.3.5 against
IV.4's target; ``sim.studies.dda_budget``), one table per flight, written into the generated
section of docs/dda-alpha.md (or a page of its own)."""

from __future__ import annotations

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import check_writable

__all__ = ["register", "cmd_dda_budget", "COMMAND"]

COMMAND = "alpha69 dda-budget"
SECTION = "dda_budget"
FLIGHT_CONDITIONS = (1, 3, 7, 8, 10, 11)


def register(sub) -> None:
    p = sub.add_parser("dda-budget", help="the DDA's alpha error split by source "
                                          "(writes docs/dda-alpha.md's budget tables)",
                       description="Fly the default flights on the DDA's alpha patch with "
                                   "each source of error switched off in turn (the golden "
                                   "model's switchable twin; the float twin for the "
                                   "equations) and write one table per flight: each source's "
                                   "share, their sum, the measured total and the interaction "
                                   "term. A page with the generated section marker "
                                   f"'<!-- BEGIN GENERATED: {SECTION} -->' has that section "
                                   "rewritten; any other file is written whole.")
    p.add_argument("--fc", type=int, choices=FLIGHT_CONDITIONS, default=None,
                   help="only the default flights of this flight condition")
    p.add_argument("--seconds", type=options.seconds, default=None,
                   help="cut each flight to this many seconds, at least 1 (default: its own)")
    p.add_argument("--patch", choices=("current", "first"), default="current",
                   help="the patch measured: the current one, or the first patch (the "
                        "report's 0.025 deg increment, the quartic's Taylor quadratics, the "
                        "coarse counts; written into the section dda_budget_first)")
    p.add_argument("--alone", action="store_true",
                   help="also measure each source switched on alone in the ideal machine "
                        "(twice the copies: about twice the time)")
    p.add_argument("-o", "--output", default="docs/dda-alpha.md", metavar="FILE.md",
                   help="the page to write (default: docs/dda-alpha.md)")
    p.set_defaults(func=cmd_dda_budget)


def cmd_dda_budget(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from pathlib import Path
    from alpha69.isa.docgen import render as render_sections
    from alpha69.progress import progress
    from alpha69.sim.loop.fits import appendix_fit
    from alpha69.sim.studies.dda_budget import FIRST_PATCH, budget, quick_specs, render
    if args.seconds is not None and args.seconds < 1.0:
        raise UserError(f"--seconds {args.seconds:g}: a flight must last at least 1 s (its "
                        "first 0.5 s are not counted)")
    out = check_writable(args.output)
    page = Path(args.output)
    section = SECTION + ("_first" if args.patch == "first" else "")
    marker = f"<!-- BEGIN GENERATED: {section} -->"
    words = [COMMAND] + ([f"--fc {args.fc}"] if args.fc else []) + (
        [f"--seconds {args.seconds:g}"] if args.seconds else []) + (
        ["--patch first"] if args.patch == "first" else []) + (
        ["--alone"] if args.alone else [])
    specs = quick_specs(args.seconds, args.fc)
    options = FIRST_PATCH if args.patch == "first" else {}
    with progress("error budget (all flights in one batch)", total=1.0) as bar:
        results = budget(appendix_fit(), specs, options=options, progress=bar.advance,
                         alone=args.alone)
    tables = render(results, " ".join(words))
    old = page.read_text() if page.is_file() else ""      # read now: the run is long
    if marker in old:
        text = render_sections(old, {name: (lambda: tables) if name == section else
                                     _keep(old, name) for name in _sections(old)})
    else:
        text = "# The DDA's alpha error by source\n\n" + tables + "\n"
    out.write_text(text)
    print(f"wrote {args.output}")
    return 0


def _sections(text: str) -> list[str]:
    import re   # deferred: only when a page with generated sections is rewritten
    return re.findall(r"<!-- BEGIN GENERATED: (\w+) -->", text)


def _keep(text: str, name: str):
    """The section ``name`` of ``text`` as it is (another run's tables)."""
    start = text.index(f"<!-- BEGIN GENERATED: {name} -->\n") + len(
        f"<!-- BEGIN GENERATED: {name} -->\n")
    body = text[start:text.index("<!-- END GENERATED -->", start)]
    return lambda: body.rstrip("\n")
