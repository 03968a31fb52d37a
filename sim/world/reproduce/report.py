"""``docs/reproduction.md``: the report's numbers and ours side by side (``alpha69 reproduce``),
with the notes that say where a difference comes from; every figure on our side from a run of
``reproduce.studies``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from alpha69.files import OutputSet, check_folder
from alpha69.progress import progress as bar_of
from alpha69.sim.world import turbulence as tu
from alpha69.sim.world.aero import model
from alpha69.sim.world.reproduce.data import (COLUMN_LABEL, DEG as _DEG, FCS, REPORT_EQ57,
                                              REPORT_TABLE_I, TABLE_I_COLUMNS, TABLE_I_PLACEMENT)
from alpha69.sim.world.reproduce.plots import make_plots, maneuvers, study_maneuver
from alpha69.sim.world.reproduce.studies import (STUDY_INPUTS, TrimSensors, eq57,
                                                 eq57_from_cells, method3_recovery,
                                                 sensor_error_study, sideslip_errors,
                                                 sideslip_maneuver, table_i, trim_sensors,
                                                 turbulence_table)

__all__ = ["build_report", "run"]


def _turbulence_levels() -> dict[str, str]:
    """Map the report's words to sim.turbulence's level names."""
    names = None
    for attr in ("INTENSITY_FPS", "LEVELS", "INTENSITIES"):
        v = getattr(tu, attr, None)
        if v is not None:
            names = list(v)
            break
    if not names:
        return {}
    out = {}
    for word in ("slight", "very heavy"):
        cands = [n for n in names if n.replace("_", " ").replace("-", " ") == word]
        if not cands and word == "very heavy":
            cands = [n for n in names if "very" in n] or [n for n in names if "heavy" in n]
        if not cands and word == "slight":
            cands = [n for n in names if n in ("light", "slight", "low")]
        if cands:
            out[word] = cands[0]
    return out


def _rel(ours: float, ref: float) -> float:
    return (ours - ref) / ref if ref else float("nan")


def _table_i_note(fc: int, method: str, col: str, ours: float, ref: float, s: TrimSensors
                  ) -> str:
    rel = _rel(ours, ref)
    if abs(rel) <= 0.05:
        if method == "III" and col in ("de", "czde"):
            return "matches by construction: C_z_alpha was reconstructed from this column"
        return ""
    if method == "II" and col == "az":
        low = (math.atan(math.tan(s.alpha) / 0.95) - s.alpha) * _DEG
        return ("eq. (48) with Az 5 % high gives alpha - atan(tan alpha/1.05) = "
                f"{ours:.3f} (5 % low: {low:.3f}); the report's {ref:.3f} is smaller than "
                "either, i.e. not a 5 % Az error in eq. (48) or (33); it is close to the "
                f"report's Method III m cell here ({REPORT_TABLE_I[fc]['III']['m']:.3f})")
    if method == "III" and col == "m":
        return ("eq. (36) contains m only in the product m Az, so our m and Az cells are "
                "equal; the report's m cell is not the eq. (36) sensitivity at this condition "
                "(its Az cell is, see the Az row)")
    if method == "III" and col == "q":
        return ("a 5 % qbar error scales the whole required C_z by 1/1.05, i.e. the m/Az "
                "cell times 1/1.05; the report's qbar cell tracks its m cell (x1.05) instead, "
                "so it inherits the same discrepancy")
    if method == "III" and col == "az":
        return ("equal to our m cell (m Az product); the report's Az and m cells differ here, "
                "so it cannot match both; the difference is the aircraft model's C_z at trim "
                "(reconstructed, Figure 30 illegible) relative to its slope")
    if method == "III" and col == "tz":
        am = model(None, fc)
        slope = abs(am.dcz_dalpha(s.alpha, s.mach, s.de, s.df))
        implied = ref / _DEG * s.qbar * am.ac.S * slope / 0.05
        zt = am.z_thrust(s.throttle, s.mach, s.rho)
        thrust = am.thrust(s.throttle, s.mach, s.rho)
        return (f"our thrust's Z force at trim is {zt:.0f} lb (assumed 1 deg thrust line, "
                "docs/aircraft.md); the report's cell needs a Z thrust term of about "
                f"{implied:.0f} lb (our whole trim thrust is {thrust:.0f} lb); the report "
                "prints no thrust data, and calls thrust 'not critical' (IV.2)")
    if method == "III" and col == "cz":
        return ("5 % on the alpha-dependent part of C_z; differs where our reconstructed C_z "
                "curve is not linear through alpha = 0")
    return "see text"


def _fmt_rel(rel: float) -> str:
    return "" if not np.isfinite(rel) else f"{rel * 100:+.1f} %"


def build_report(progress: bool = True, plots: str | Path | None = None,
                 seconds: float = 10.0, turbulence_seconds: float = 60.0, outputs=None) -> str:
    """Run everything and return the Markdown of docs/reproduction.md (the plots, if asked for,
    staged in ``outputs``). ``progress``: a bar on a terminal (alpha69.progress)."""
    lines: list[str] = []
    w = lines.append
    checks: list[tuple[str, bool]] = []
    with bar_of("reproduce: Table I", total=6, enabled=None if progress else False) as bar:

        def step(desc):
            bar.advance()
            bar.describe(f"reproduce: {desc}")

        # Table I
        ours = table_i()
        trims = {fc: trim_sensors(fc) for fc in FCS}
        step("Table I")
        e57 = eq57()
        step("eq. (57)")
        mans = maneuvers()
        rec_rows = method3_recovery(mans, seconds=seconds)
        step("Method III recovery")
        levels = _turbulence_levels()
        turb = turbulence_table(seconds=turbulence_seconds, levels=levels)
        step("turbulence")
        study_man = {fc: study_maneuver(fc) for fc in (1, 3)}
        studies = {fc: sensor_error_study(fc, study_man[fc], seconds=seconds) for fc in (1, 3)}
        step("sensor-error study")
        plot_paths = make_plots(plots, studies, outputs=outputs) if plots else []
        step("plots")

    w("# Reproduction of AFFDL-TR-69-93's results")
    w("")
    w("Generated by `alpha69 reproduce` (sim/world/reproduce/): every number in the \"ours\" columns "
      "comes from running the trim, the 6-DOF flight, the sensor models and the float methods "
      "(sim/world/methods.py); nothing is tuned to the report here. Relative difference = "
      "(ours - report) / report. The aircraft's C_z(alpha) slope was reconstructed by sim/world/trim.py "
      "from Table I's Method III delta_e column (Figure 30 is illegible), so that column and "
      "C_z_de match by construction and are not an independent check.")
    w("")
    # --- Table I
    w("## Table I: alpha error at trim from a 5 % sensor error (degrees)")
    w("")
    w("Each sensor (or model parameter) 5 % high, all others exact, at each flight condition's "
      "level trim (sim/world/trim.py). Method I: eq. (26); Method II: eq. (33); Method III: eq. (36) "
      "with the true mass. \"C_z(alpha)\" scales the alpha-dependent part of C_z (the stability "
      "derivative); \"T'z\" scales the thrust's body-z force.")
    w("")
    w("| FC | alpha trim | method | input | report | ours | difference | explanation |")
    w("|---|---|---|---|---|---|---|---|")
    worst = {}
    for fc in FCS:
        ref = REPORT_TABLE_I[fc]
        for method, col in TABLE_I_COLUMNS:
            r = ref[method][col]
            o = ours[(fc, method, col)]
            rel = _rel(o, r)
            worst[(method, col)] = max(worst.get((method, col), 0.0), abs(rel))
            note = _table_i_note(fc, method, col, o, r, trims[fc])
            w(f"| {fc} | {ref['alpha']} | {method} | {COLUMN_LABEL[col]} | {r:.3f} | {o:.3f} "
              f"| {_fmt_rel(rel)} | {note} |")
    w("")
    ok_theta = worst[("I", "theta")] <= 0.05
    ok_ax = worst[("II", "ax")] <= 0.05
    checks.append(("Table I Method I theta column within 5 % of the report", ok_theta))
    checks.append(("Table I Method II Ax column within 5 % of the report", ok_ax))
    n_in = sum(1 for fc in FCS for m, c in TABLE_I_COLUMNS
               if abs(_rel(ours[(fc, m, c)], REPORT_TABLE_I[fc][m][c])) <= 0.20)
    w(f"{n_in} of {len(FCS) * len(TABLE_I_COLUMNS)} cells are within 20 % of the report; "
      "the others are explained in the last column.")
    w("")
    w("Worst relative difference per column: " + ", ".join(
        f"{m} {COLUMN_LABEL[c]} {worst[(m, c)] * 100:.1f} %" for m, c in TABLE_I_COLUMNS) + ".")
    w("")
    w("### How the OCR'd cells were placed")
    w("")
    w(TABLE_I_PLACEMENT)
    w("Why Methods I and II agree so closely: at a level trim they reduce to eq. (47) and (48), "
      "pure geometry (alpha = theta, tan alpha = Ax/-Az) with no aircraft data, so the report's "
      "and our numbers must agree to rounding. Method III depends on the aircraft's C_z curve, "
      "thrust line and trim, which the report does not print in full (Figure 30 illegible).")
    w("")
    # --- eq 57
    w("## Eq. (57): Method III RMS error for 1 % errors in all seven inputs (degrees)")
    w("")
    w("| FC | report | ours (eq. 57 on our model) | report's Table I cells through eq. (57) "
      "| difference (ours vs report) |")
    w("|---|---|---|---|---|")
    for fc in (1, 3):
        cells = REPORT_TABLE_I[fc]["III"]
        w(f"| {fc} | {REPORT_EQ57[fc]:.3f} | {e57[fc]:.3f} | {eq57_from_cells(cells):.3f} | "
          f"{_fmt_rel(_rel(e57[fc], REPORT_EQ57[fc]))} |")
    w("")
    w("The third column checks the report against itself: its seven Method III cells of Table I, "
      "root-sum-squared and scaled from 5 % to 1 %, give its eq. (57) numbers (this is what "
      "places the FC-3 Az cell at 0.028). Ours follow from our Table I cells; where our m, qbar "
      "and T'z cells differ from the report's (FC-3 above: the report's m and qbar cells are "
      "three times its own Az cell) the RMS differs accordingly.")
    w("")
    w("Other flight conditions (ours): " + ", ".join(f"FC-{fc} {e57[fc]:.3f}" for fc in FCS)
      + " deg.")
    w("")
    # --- turbulence
    w("## Turbulence (III.3): inertial-alpha methods in turbulence")
    w("")
    w(f"Steady flight, {turbulence_seconds:.0f} s, perfect sensors, seed 1; turbulence levels "
      f"mapped to sim.turbulence's {levels or '(same names)'}. Errors = method alpha - true "
      "(air-mass) alpha. Method III (ours only) for comparison.")
    w("")
    w("| FC | turbulence | quantity | report | ours | difference |")
    w("|---|---|---|---|---|---|")
    for row in turb:
        ref = row["ref"]
        for key, label in (("az_rms", "Az_cg RMS (g)"), ("e1_rms", "Method I RMS (deg)"),
                           ("e1_peak", "Method I peak (deg)"), ("e2_rms", "Method II RMS (deg)"),
                           ("e2_peak", "Method II peak (deg)")):
            w(f"| {ref['fc']} | {ref['level']} | {label} | {ref[key]:.2f} | {row[key]:.3f} | "
              f"{_fmt_rel(_rel(row[key], ref[key]))} |")
        w(f"| {ref['fc']} | {ref['level']} | Method II RMS, Vdot pseudo-differentiated from "
          f"V_a (deg), ours | - | {row['e2p_rms']:.2f} | |")
        w(f"| {ref['fc']} | {ref['level']} | Method III RMS / peak (deg), ours | - | "
          f"{row['e3_rms']:.4f} / {row['e3_peak']:.4f} | |")
        w(f"| {ref['fc']} | {ref['level']} | alpha RMS implied by the report's Az RMS, "
          f"m dAz/(qbar S dCz/dalpha) (deg) | - | {row['implied_alpha_rms']:.2f} | |")
    w("")
    for row in turb:
        ok = row["e3_rms"] < 0.25 * min(row["e1_rms"], row["e2_rms"])
        checks.append((f"FC-{row['ref']['fc']} {row['ref']['level']} turbulence: Method III "
                       "stays on true alpha while Methods I/II show the gust error", ok))
    w("Method II uses the inertial speed's rate for Vdot in the rows above (eq. 33 is derived "
      "with it; the report's Method II errors equal its Method I errors, which only happens so). "
      "With Vdot pseudo-differentiated from the air-data V_a, the gust's own rate du_g/dt "
      "enters eq. (33) and Method II is useless in turbulence unless Vdot is low-passed, as "
      "IV.4.1 recommends (Figure 19).")
    w("")
    w("The last row of each block is the air-mass alpha swing that the report's Az RMS means "
      "for this aircraft (a change da of the true alpha changes Az by qbar S |dCz/dalpha| da / "
      "m): " + ", ".join(
          f"FC-{r['ref']['fc']} {r['implied_alpha_rms']:.2f} deg for {r['ref']['az_rms']} g"
          for r in turb) + ". Methods I and II, however, err by the gust angle alpha_i - alpha "
      "~ w_g / V_a, not by the alpha swing: how the two compare depends on how far the "
      "aircraft's heave and pitch follow the gust, i.e. on its short-period dynamics and on the "
      "gust spectrum (scale length), which the report does not give. So matching the report's "
      "Az RMS (sim.turbulence is calibrated on it) does not by itself reproduce its alpha "
      "errors; ours are larger for the same Az. Method II is held where |Az| < 0.2 g.")
    w("")
    w("Methods I and II compute the inertial alpha (eq. 19), so in turbulence their error is "
      "essentially the gust's w_g / V_a (RMS of w_g: " + ", ".join(
          f"FC-{r['ref']['fc']} {r['wg_rms']:.2f} fps" for r in turb) + "). Our numbers scale "
      "with the RMS gust velocity of sim.turbulence's model at that level and with the "
      "aircraft's response to it; the report names only \"slight\" and \"very heavy\" "
      "(Reference 2) without intensities or scale lengths, so the size of the differences "
      "reflects the intensity chosen for those words, not the methods.")
    w("")
    # --- side slip
    w("## Side-slip approximations (Figures 5-6)")
    w("")
    w("Method I at alpha = theta = 11.2 deg (FC-1), beta = 10 deg, hdot from the exact eq. (25); "
      "error of eq. (43) (sin b = b, cos b = 1) and eq. (45) (beta ignored):")
    w("")
    w("| bank phi (deg) | eq. (43) error (deg) | eq. (45) error (deg) | report (eq. 45) |")
    w("|---|---|---|---|")
    for r in sideslip_errors():
        rep = {5.0: "up to 1.5", 30.0: "8 to 10 (30-40 deg bank)", 40.0: "8 to 10"}.get(r["phi"], "")
        w(f"| {r['phi']:.0f} | {r['e43']:+.3f} | {r['e45']:+.3f} | {rep} |")
    w("")
    sm = sideslip_maneuver(seconds=seconds)
    w(f"On a flight (FC-{sm['fc']} `{sm['maneuver']}`, |beta| up to {sm['beta_max']:.1f} deg, "
      f"|phi| up to {sm['phi_max']:.1f} deg, |Ay| up to {sm['ay_max']:.2f} g), peak error "
      "against the exact equations:")
    w("")
    w("| approximation | peak error (deg) | at beta, phi (deg) |")
    w("|---|---|---|")
    for key, label in (("e43", "Method I, eq. (43) small beta"),
                       ("e45", "Method I, eq. (45) beta ignored"),
                       ("e44", "Method II, eq. (44) small beta"),
                       ("e46", "Method II, eq. (46) beta ignored")):
        b, ph = sm[key + "_at"]
        w(f"| {label} | {sm[key]:.3f} | {b:+.1f}, {ph:+.1f} |")
    w("")
    st = {r["phi"]: r for r in sideslip_errors()}
    b17 = sideslip_errors(beta_deg=17.0, phis=(5.0,))[0]["e45"]
    th30 = sideslip_errors(theta_deg=30.0, phis=(5.0,))[0]["e45"]
    w("The eq. (43) approximation is small (Figure 5: \"the error which occurs is small\"). "
      f"Ignoring beta entirely (eq. 45) gives {st[5.0]['e45']:.2f} deg at 5 deg of bank in this "
      f"steady geometry and {st[40.0]['e45']:.1f} deg at 40 deg, inside the report's 8-10 deg. "
      "The report's \"as much as 1.5 degrees ... if phi is only 5 degrees\" comes from the time "
      "history of its Figures 2-4 maneuver (Figure 6, illegible in our copy); a steady point "
      "with beta = 10 deg and phi = 5 deg gives about half of it: the neglected term is "
      "sin(beta) cos(theta) sin(phi) / (cos(theta) cos(phi)) plus the cos(beta) factor, which "
      f"reach {b17:.2f} deg at 5 deg of bank only with beta = 17 deg, or {th30:.2f} deg with "
      "beta = 10 deg in a 30 deg climb. Our own maneuver (table above) reaches much larger "
      "errors because it banks to 60 deg with beta near 10 deg.")
    w("")
    # --- Method III recovery
    w("## Check: float Method III recovers the true alpha in still air")
    w("")
    w(f"Every maneuver of sim.maneuvers ({', '.join(mans)}), {seconds:.0f} s, FC-1 and FC-3, "
      "still air. Eq. (36) with the true mass; \"perfect\" = no sensor error at all, \"16-bit\" "
      "= sensors_default.toml (quantization only, 50 Hz); \"Figure 23\" = mass estimated from "
      "Method II (series sin/cos, pseudo-differentiated V_a, 120 s mass filter starting from "
      "the take-off mass, mass update held when |Az| < 0.5 g and limited to +-10 %), "
      "perfect sensors at 50 Hz.")
    w("")
    w("| FC | maneuver | alpha range (deg) | Az range (g) | max error perfect (deg) | "
      "max error 16-bit (deg) | max error Figure 23 (deg) | Method II max error, |Az| > 0.2 g |")
    w("|---|---|---|---|---|---|---|---|")
    all_ok = True
    for r in rec_rows:
        all_ok &= r["err"] < 0.01
        w(f"| {r['fc']} | {r['maneuver']} | {r['alpha_range'][0]:.1f} .. {r['alpha_range'][1]:.1f} "
          f"| {r['az_range'][0]:.2f} .. {r['az_range'][1]:.2f} | {r['err']:.2e} | "
          f"{r['err_quantized']:.4f} | {r['err_fig23']:.4f} | {r['m2_err']:.3f} |")
    w("")
    checks.append(("float Method III with perfect sensors in still air within 0.01 deg of true "
                   "alpha through every maneuver", all_ok))
    # --- sensor error study
    w("## Dynamic 5 % sensor-error study (IV.3.1, Figures 12-14 and 16-18)")
    w("")
    w(f"FC-1 `{study_man[1]}` (large bank and side-slip), FC-3 `{study_man[3]}` (large normal "
      f"acceleration), {seconds:.0f} s, perfect sensors at 50 Hz except one input 5 % high at a "
      "time; peak |alpha error| over the run (deg). Method II uses the true Vdot and is held "
      "where |Az| < 0.2 g (V.1.2). The report shows these as time histories (Figures 12-14, "
      "16-18, illegible in our copy); `alpha69 reproduce --plots DIR` draws ours.")
    w("")
    w("| method | input | FC-1 peak | FC-3 peak |")
    w("|---|---|---|---|")
    for method, inputs in STUDY_INPUTS.items():
        for name in inputs:
            vals = []
            for fc in (1, 3):
                e = studies[fc]["errors"][(method, name)]
                vals.append(float(np.nanmax(np.abs(e))))
            w(f"| {method} | {COLUMN_LABEL.get(name, name)} | {vals[0]:.3f} | {vals[1]:.3f} |")
    w("")
    pk = {(m, n, fc): float(np.nanmax(np.abs(studies[fc]["errors"][(m, n)])))
          for m, ins in STUDY_INPUTS.items() for n in ins for fc in (1, 3)}
    w("Against the report's conclusions (IV.3.1): \"Bank angle is not critical at high speeds "
      f"but does require accuracy at low speeds\" (phi: FC-1 {pk[('I', 'phi', 1)]:.2f}, FC-3 "
      f"{pk[('I', 'phi', 3)]:.2f} deg); theta is the most critical Method I input in level "
      "flight (Table I); the large Method II errors for hdot, V_a and Vdot \"are correlated "
      "with normal acceleration passing through or close to zero\" (FC-3 pull-up, Az through "
      f"zero: hdot {pk[('II', 'hdot', 3)]:.2f} deg against {pk[('II', 'hdot', 1)]:.2f} at FC-1 "
      "where Az stays below -0.8 g); in Method III thrust, C_z_de and delta_e are not critical "
      f"(peaks {pk[('III', 'tz', 1)]:.3f}, {pk[('III', 'czde', 1)]:.3f}, "
      f"{pk[('III', 'de', 1)]:.3f} deg at FC-1) while Az, m, qbar and C_z(alpha) are.")
    w("")
    if plot_paths:
        w("Plots written: " + ", ".join(f"`{p.name}`" for p in plot_paths) + ".")
        w("")
    # --- summary at the top
    head = ["## Acceptance checks", ""]
    head += [f"- [{'x' if ok else ' '}] {name}" for name, ok in checks]
    head += [""]          # no run time here: the tracked page changes only when a result does
    i = lines.index("## Table I: alpha error at trim from a 5 % sensor error (degrees)")
    lines[i:i] = head
    return "\n".join(lines) + "\n"


def run(output: str | Path | None = "docs/reproduction.md", plots: str | Path | None = None,
        progress: bool = True) -> str:
    """Build the page and write it (and the plots) together, every path checked first."""
    outputs = OutputSet()
    page = outputs.add(output) if output else None
    if plots:
        check_folder(plots)
    with outputs:
        text = build_report(progress=progress, plots=plots, outputs=outputs)
        if page is not None:
            with open(page.stage(), "w", encoding="utf-8", newline="\n") as f:
                f.write(text)
    return text
