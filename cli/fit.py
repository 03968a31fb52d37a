"""The programs for an aircraft (report Section V.1.3): ``alpha69 fit`` writes the whole-number
program's C_z include, ``alpha69 dda-alpha`` the DDA's alpha patch, both from the same fit.

A user's output goes to the working folder (``build/fit/``, ``build/dda-alpha/``) or ``-o``; the
packaged files (``firmware/wnc/generated/appendix.inc``, ``firmware/dda/alpha.dda``) are
regenerated only with ``--update-firmware``, for the Appendix aircraft (the maintainer's step).
"""

from __future__ import annotations

import math
from pathlib import Path

from alpha69.cli import options
from alpha69.errors import UserError
from alpha69.files import OutputSet

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("fit", help="fit C_z(alpha, Mach) and thrust for the firmware",
                       description="Fit the alpha program's C_z and thrust polynomials to an "
                                   "aircraft file and write the assembler include.")
    p.add_argument("aircraft", nargs="?", help="aircraft TOML (default: the Appendix aircraft)")
    options.add_fit_options(p)
    p.add_argument("-o", "--output", default=None,
                   help="include file to write (default: build/fit/<name>.inc, <name> "
                        "'appendix' for the Appendix aircraft)")
    p.add_argument("--update-firmware", action="store_true",
                   help="regenerate the packaged include firmware/wnc/generated/appendix.inc "
                        "(the Appendix aircraft only; a maintainer's step)")
    p.set_defaults(func=cmd_fit)

    p = sub.add_parser("dda-alpha", help="write the DDA's alpha patch from the C_z fit",
                       description="Generate the DDA alpha patch (firmware/dda/alpha.py) for "
                                   "an aircraft, initialised at a flight condition's trim.")
    p.add_argument("aircraft", nargs="?", help="aircraft TOML (default: the Appendix aircraft)")
    p.add_argument("--fc", type=int, default=3, help="reset point: this flight condition's "
                                                       "trim (default: 3)")
    p.add_argument("-o", "--output", default=None,
                   help="patch to write (default: build/dda-alpha/<name>.dda, <name> 'alpha' "
                        "for the Appendix aircraft)")
    p.add_argument("--update-firmware", action="store_true",
                   help="regenerate the packaged patch firmware/dda/alpha.dda (the Appendix "
                        "aircraft only; a maintainer's step)")
    p.add_argument("--check-points", action="store_true",
                   help="with the check points of 3.3 (D18)")
    p.add_argument("--method3-only", action="store_true",
                   help="Method III alone with the aircraft's weight (no Method II, no weight "
                        "loop; quartic Mach polynomials)")
    p.set_defaults(func=cmd_dda_alpha)


def _output(args, packaged: Path, folder: str, stem: str, suffix: str) -> Path:
    if args.update_firmware:
        if args.aircraft:
            raise UserError("--update-firmware regenerates the packaged file of the Appendix "
                            "aircraft; for an aircraft file give -o")
        if args.output:
            raise UserError("--update-firmware writes the packaged file: leave out -o")
        return packaged
    if args.output:
        return Path(args.output)
    return Path(folder) / f"{Path(args.aircraft).stem if args.aircraft else stem}{suffix}"


def cmd_fit(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.firmware.wnc import INCLUDE
    from alpha69.firmware.wnc.include import PITCH_INCLUDE, include_text, pitch_text
    from alpha69.sim.loop.fits import fit_aircraft, fit_options
    from alpha69.sim.world.aircraft import load_aircraft
    out_path = _output(args, INCLUDE, "build/fit", "appendix", ".inc")
    if args.update_firmware and args.pitch_rate is not None:
        raise UserError("--update-firmware regenerates the Appendix aircraft's packaged "
                        "include, which has no pitch-rate term: leave out --pitch-rate")
    if args.chord is not None and args.pitch_rate is None:
        raise UserError("--chord is the chord of the pitch-rate term: give --pitch-rate too")
    outputs = OutputSet(inputs=[args.aircraft] if args.aircraft else [])
    out = outputs.add(out_path, ".inc", folder=out_path.parent)
    # the packaged build reads generated/pitch.inc; a user's fit writes it with --pitch-rate
    pitch = (outputs.add(out_path.parent / PITCH_INCLUDE, ".inc", folder=out_path.parent)
             if args.update_firmware or args.pitch_rate is not None else None)
    ac = load_aircraft(args.aircraft)
    f = fit_aircraft(args.aircraft, ac,
                     **fit_options(args.alpha_range, args.mach_range, args.weighting,
                                   args.pitch_rate, args.chord, args.fit_norm))
    source = args.aircraft or "(Appendix aircraft)"
    with outputs:
        out.stage().write_text(include_text(f, source))
        if pitch is not None:
            pitch.stage().write_text(pitch_text(f, source))
    r = f.report
    print(f"{out_path}: C_z(alpha, Mach) fit over Mach {f.mach_range[0]:.3f}.."
          f"{f.mach_range[1]:.3f}: alpha error rms {r['alpha_error_deg_rms']:.3f} deg, max "
          f"{r['alpha_error_deg_max']:.3f} deg"
          + (" (least peak error: --fit-norm peak)" if r.get("norm") == "peak" else ""))
    for fc, (mx, rms) in sorted(r["per_fc"].items()):
        print(f"  near FC-{fc}: rms {rms:.3f} deg, max {mx:.3f} deg")
    print(f"  thrust polynomial: max Z-thrust error {r['zt_error_lb_max']:.0f} lb over the "
          "flight conditions (throttle only, V.1.3)")
    sc = f.scales
    print(f"  scales: weight/{sc.wt_fs:g} lb, C_z/{sc.cz_fs:g}, numerator shift {sc.q_shift}, "
          f"flap/{math.degrees(sc.df_fs):.1f} deg; alpha fitted over "
          f"{math.degrees(f.alpha_range[0]):.1f}..{math.degrees(f.alpha_range[1]):.1f} deg")
    worst = max(r["alpha_steps"], key=lambda p: p["total"] / p["limit"])
    print(f"  weight {f.weight:,.0f} lb on {f.wing_area:,.1f} ft^2: the words' steps, at most "
          f"{worst['total']:.3f} deg of alpha (at q = {worst['q']:.4g} lb/ft^2; limit "
          f"{worst['limit']:g})")
    if f.kq is not None:
        print(f"  pitch-rate term: C_z_q {f.czq:g} per rad, chord {f.chord:g} ft (Kq "
              f"{f.kq:.4g} ft); rate gyro full scale {sc.qr_fs:.4g} rad/s, shift "
              f"{sc.qr_shift}: {out_path.parent / PITCH_INCLUDE}")
    return 0


def cmd_dda_alpha(args) -> int:
    # deferred: the simulation is imported when a command runs, not when the parser is built
    from alpha69.firmware.dda import ALPHA_PATCH
    from alpha69.firmware.dda.alpha import ResetPoint
    from alpha69.sim.loop.fits import fit_aircraft
    from alpha69.sim.machines import machine
    from alpha69.sim.world.aircraft import load_aircraft
    out_path = _output(args, ALPHA_PATCH, "build/dda-alpha", "alpha", ".dda")
    outputs = OutputSet(inputs=[args.aircraft] if args.aircraft else [])
    out = outputs.add(out_path, ".dda", folder=out_path.parent)
    ac = load_aircraft(args.aircraft)
    if args.fc not in ac.flight_conditions:
        raise UserError(f"--fc {args.fc}: the aircraft has flight conditions "
                        f"{', '.join(map(str, ac.flight_conditions))}")
    c = ac.flight_conditions[args.fc]
    # level trim: theta = alpha, so Ax = g sin(alpha0) (A1), hdot = 0
    reset = ResetPoint(-math.cos(c.alpha0), c.q, c.mach, c.de0, c.df, 0.0,
                       math.sin(c.alpha0), c.va, 0.0)
    program = machine("dda").program(fit_aircraft(args.aircraft, ac),
                                     check_points=args.check_points,
                                     method2=not args.method3_only)
    patch, cp = program.patch(reset)
    with outputs:
        out.stage().write_text(patch.text)
    kinds = [u.kind for u in cp.units]
    print(f"{out_path}: integrators {kinds.count('integrator')}/32, servos "
          f"{kinds.count('servo')}/16, reset point FC-{args.fc} trim")
    return 0
