"""The report's own numbers that ``alpha69 reproduce`` sets ours beside (AFFDL-TR-69-93): Table I
(IV.2) as we place its OCR'd cells, eq. (57) (IV.3.2) and the turbulence table of III.3."""

from __future__ import annotations

import math

__all__ = ["REPORT_TABLE_I", "TABLE_I_COLUMNS", "COLUMN_LABEL", "TABLE_I_PLACEMENT",
           "REPORT_EQ57", "REPORT_TURBULENCE", "FCS", "DEG"]

DEG = 180.0 / math.pi
FCS = (1, 3, 7, 8, 10, 11)

# Table I as we place the OCR'd cells (degrees of alpha error for a 5 % error). Columns:
# Method I: theta; Method II: Ax, Az; Method III: T'z (thrust Z term), de, qbar, m, C_z_de, Az,
# C_z(alpha).
REPORT_TABLE_I: dict[int, dict] = {
    1: dict(alpha=11.2, I={"theta": 0.560}, II={"ax": 0.544, "az": 0.479},
            III={"tz": 0.046, "de": 0.054, "q": 0.506, "m": 0.482, "czde": 0.054, "az": 0.460,
                 "cz": 0.533}),
    3: dict(alpha=2.1, I={"theta": 0.105}, II={"ax": 0.105, "az": 0.100},
            III={"tz": 0.058, "de": 0.018, "q": 0.086, "m": 0.082, "czde": 0.018, "az": 0.028,
                 "cz": 0.100}),
    7: dict(alpha=2.9, I={"theta": 0.145}, II={"ax": 0.145, "az": 0.138},
            III={"tz": 0.099, "de": 0.016, "q": 0.128, "m": 0.123, "czde": 0.016, "az": 0.028,
                 "cz": 0.139}),
    8: dict(alpha=7.5, I={"theta": 0.375}, II={"ax": 0.375, "az": 0.354},
            III={"tz": 0.046, "de": 0.038, "q": 0.337, "m": 0.322, "czde": 0.038, "az": 0.290,
                 "cz": 0.358}),
    10: dict(alpha=7.5, I={"theta": 0.375}, II={"ax": 0.375, "az": 0.354},
             III={"tz": 0.206, "de": 0.019, "q": 0.355, "m": 0.339, "czde": 0.019, "az": 0.560,
                  "cz": 0.358}),
    11: dict(alpha=0.8, I={"theta": 0.040}, II={"ax": 0.040, "az": 0.039},
             III={"tz": 0.023, "de": 0.009, "q": 0.031, "m": 0.030, "czde": 0.009, "az": 0.053,
                  "cz": 0.038}),
}


TABLE_I_COLUMNS = (("I", "theta"), ("II", "ax"), ("II", "az"), ("III", "tz"), ("III", "de"),
                   ("III", "q"), ("III", "m"), ("III", "czde"), ("III", "az"), ("III", "cz"))


COLUMN_LABEL = {"theta": "theta", "ax": "Ax_cg", "az": "Az_cg", "tz": "T'z (Z thrust)",
                 "de": "delta_e", "q": "qbar", "m": "mass", "czde": "C_z_de",
                 "cz": "C_z(alpha)", "ay": "Ay_cg", "phi": "phi", "hdot": "hdot",
                 "vt": "V_a", "vt_dot": "V_a dot", "beta": "beta"}


TABLE_I_PLACEMENT = """\
Our copy of Table I is an OCR of a table whose Method II and III rows were merged: for each
flight condition the "II" line carries eight numbers under the nine column headings theta ... C_z(alpha),
and the "III" line one or two numbers under the last headings. We place them so:

* Method I has only the theta column: the first number (0.560 at FC-1). Eq. (47) says Method I's
  static alpha is theta itself, so a 5 % theta error must be 5 % of alpha: 0.05 x 11.2 = 0.560,
  0.05 x 2.1 = 0.105, ... which every flight condition's first number is.
* Method II uses Ax and Az only (eq. 48): the "II" line's first number is its Ax cell (eq. 48
  gives alpha - atan(1.05 tan alpha) = 0.545 deg at 11.2 deg, printed 0.544) and its seventh number, under the Az
  heading, its Az cell (0.100 at FC-3 = 2.1 x (1 - 1/1.05)).
* The "II" line's second to sixth numbers (T'z, delta_e, qbar, m, C_z_de) and its eighth number
  (under C_z(alpha)) are Method III's: Method II reads none of those inputs, and delta_e and C_z_de
  carry the same number in every flight condition, as they must (eq. 36 contains only their
  product).
* The "III" line holds Method III's Az cell and, except at FC-1, a repeat of the C_z(alpha) cell.
  At FC-3 the Method III Az cell is therefore 0.028, not 0.100, and the cross-check is eq. (57):
  the root sum square of the seven Method III cells divided by 5 (1 % instead of 5 %) is
  0.034 deg with 0.028 (the report's 0.034) and 0.039 with 0.100. At FC-1 the "III" line has a
  single number, 0.460; eq. (57) gives 0.199 with it and 0.201 with 0.479 (report: 0.20), so it
  cannot decide; we keep the positional reading (the seventh "II" number, 0.479, is Method II's
  Az, as at every other condition, and 0.460 is Method III's).
"""


REPORT_EQ57 = {1: 0.20, 3: 0.034}   # deg, 1 % errors in all seven Method III inputs (IV.3.2)


# III.3: flight condition, Mach, altitude, turbulence, Az RMS (g), Method I RMS/peak, II RMS/peak
REPORT_TURBULENCE = [
    dict(fc=1, mach=0.25, level="slight", az_rms=0.1, e1_rms=0.35, e1_peak=0.8, e2_rms=0.34,
         e2_peak=0.8),
    dict(fc=3, mach=0.9, level="very heavy", az_rms=0.35, e1_rms=0.24, e1_peak=0.56,
         e2_rms=0.24, e2_peak=0.60),
]
