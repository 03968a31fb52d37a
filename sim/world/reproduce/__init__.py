"""Reproduce the report's numerical results with our models, side by side (``alpha69 reproduce``).

What is reproduced (AFFDL-TR-69-93 section numbers):

* Table I (IV.2): the alpha error at trim from a 5-percent error in one sensor or parameter, six
  flight conditions, three methods; cells placed as explained in :data:`TABLE_I_PLACEMENT`.
* Eq. (57) (IV.3.2): the RMS sensitivity of Method III to 1-percent errors in all seven
  sensors/parameters (report: 0.20 deg at FC-1, 0.034 deg at FC-3).
* The turbulence table of III.3 (Methods I and II in turbulence at FC-1 and FC-3).
* The side-slip approximation errors of Figures 5-6 (III.4).
* Checks of our own: float Method III with perfect sensors in still air recovers the true alpha
  through every maneuver; in turbulence it stays on the true alpha while Methods I and II show
  the gust (inertial vs air-mass) error; the dynamic 5-percent sensor-error study of Figures 12-18.

Every number on our side comes from running the models (trim, 6-DOF flight, sensors, float
methods); nothing is fitted to the report here. ``data`` holds the report's numbers, ``studies``
runs ours, ``plots`` draws Figures 11-18-style PNGs (``make_plots(dir)``) and ``report`` writes
``docs/reproduction.md`` (``build_report()``, ``run()``).
"""

from alpha69.sim.world.reproduce.data import (FCS, REPORT_EQ57, REPORT_TABLE_I,
                                              REPORT_TURBULENCE, TABLE_I_COLUMNS,
                                              TABLE_I_PLACEMENT)
from alpha69.sim.world.reproduce.plots import make_plots, plot_response, plot_study
from alpha69.sim.world.reproduce.report import build_report, run
from alpha69.sim.world.reproduce.studies import (TrimSensors, eq57, eq57_from_cells,
                                                 method3_recovery, method_alphas,
                                                 sensor_error_study, sideslip_errors,
                                                 table_i, trim_sensors, turbulence_table)

__all__ = [
    "FCS", "REPORT_TABLE_I", "TABLE_I_COLUMNS", "TABLE_I_PLACEMENT", "REPORT_EQ57", "REPORT_TURBULENCE",
    "TrimSensors", "trim_sensors", "method_alphas", "table_i", "eq57", "eq57_from_cells",
    "sideslip_errors", "turbulence_table", "method3_recovery", "sensor_error_study",
    "build_report", "make_plots", "plot_response", "plot_study", "run",
]
