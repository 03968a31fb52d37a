"""``alpha69 prove``: the formal proofs that the bit-serial RTL computes what the word-parallel
specification says (``rtl/formal``, docs/formal.md).

    alpha69 prove [--machine wnc|dda] [--property NAME ...] [--list] [--long] [--cover]
                  [--fault NAME] [--drop NAME] [--timeout S]

One line per property: name, mode, verdict (PASS, FAIL, TIMEOUT, ERROR), seconds and, on a
failure, the counterexample's VCD (SymbiYosys's, with the RTL's signal names). Exit status 0 when
every verdict is PASS, 2 when one is not (docs/interpretations.md F-4), 1 for bad input. Without
the solver installed: one line saying how to install it.
"""

from __future__ import annotations

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.progress import progress

__all__ = ["register"]


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "prove", help="prove the RTL equal to its specification (SymbiYosys)",
        description="Formal proofs of a machine's bit-serial RTL against the word-parallel "
                    "specification of its semantics tables (docs/formal.md). Without "
                    "--property: every property of the machine except the long ones.")
    options.add_machine(p)
    p.add_argument("--property", action="append", metavar="NAME",
                   help="a property to prove (repeatable; see --list)")
    p.add_argument("--list", action="store_true", help="list the properties and exit")
    p.add_argument("--long", action="store_true",
                   help="include the long properties (multiply, divide: minutes each)")
    p.add_argument("--cover", action="store_true",
                   help="also run each property's Cover (non-vacuity: the checked end is reached)")
    p.add_argument("--fault", metavar="NAME",
                   help="prove a test-only faulty RTL variant instead (expect FAIL), e.g. carry")
    p.add_argument("--drop", metavar="NAME",
                   help="leave out the named assumption (expect FAIL: it is needed)")
    p.add_argument("--timeout", type=int, metavar="S",
                   help="seconds per property before TIMEOUT (default: the property's own)")
    p.set_defaults(func=_prove)


def _chosen(props: dict, args) -> list:
    if args.property:
        unknown = [n for n in args.property if n not in props]
        if unknown:
            raise UserError(f"no property {unknown[0]!r} on this machine (alpha69 prove --list "
                            f"shows {len(props)}: {', '.join(props)})")
        chosen = [props[n] for n in args.property]
    else:
        chosen = [p for p in props.values() if args.long or not p.long]
    if args.fault is not None:
        bad = [p.name for p in chosen if args.fault not in p.faults]
        if bad and args.property:
            raise UserError(f"property {bad[0]} refutes no fault {args.fault!r}")
        chosen = [p for p in chosen if args.fault in p.faults]
        if not chosen:
            raise UserError(f"no property of this machine refutes a fault {args.fault!r}")
    if args.drop is not None:
        chosen = [p for p in chosen if args.drop in p.assumptions]
        if not chosen:
            raise UserError(f"no chosen property has an assumption {args.drop!r}")
    return chosen


def _prove(args) -> int:
    if args.timeout is not None and args.timeout <= 0:
        raise UserError(f"--timeout must be a positive number of seconds, not {args.timeout}")
    # deferred: Amaranth and the harnesses are loaded when the command runs
    from alpha69.buildcache import exclusive, root
    from alpha69.rtl.formal import PROPERTIES
    from alpha69.rtl.formal.runner import INSTALL_HINT, run, solver_missing
    props = PROPERTIES[args.machine]
    if args.list:
        for p in props.values():
            extra = (" [long]" if p.long else "") + (
                f" [refutes: {', '.join(p.faults)}]" if p.faults else "")
            print(f"{p.name:<14} {p.summary}{extra}")
        return 0
    chosen = _chosen(props, args)
    missing = solver_missing()
    if missing is not None:
        raise UserError(f"the formal tools are not installed ({missing} not found): "
                        f"{INSTALL_HINT}")
    modes = ["bmc", "cover"] if args.cover else ["bmc"]
    ok = True
    with progress(f"prove {args.machine}", total=len(chosen) * len(modes)) as bar:
        for p in chosen:
            for mode in modes:
                bar.describe(f"prove {args.machine} {p.name} ({mode})")
                tag = "-".join(x for x in (p.name, mode, args.fault, args.drop) if x)
                workdir = root() / "formal" / args.machine / tag
                with exclusive(workdir):       # one run at a time in a folder
                    v = run(p, workdir, mode=mode, fault=args.fault, drop=args.drop,
                            timeout=args.timeout)
                print(v.line(), flush=True)          # the verdict stays; the bar goes
                ok = ok and v.status == "PASS"
                bar.advance()
    return 0 if ok else 2
