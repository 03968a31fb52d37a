"""The studies, each written once against the machine interface (``sim.machines``): the accuracy
page (``accuracy.py``, with the sensor-error sweep of ``sensor_study.py``), upsets and their
campaigns (``upsets.py``), the gate-level stuck-at campaign (``stuck_at.py``, its page
``stuck_at_report.py``), the DDA against the whole-number computer (``compare/``) and the JSBSim
tables (``jsbsim_report.py``); ``sweep.py`` runs many independent runs on local processes or a
Dask cluster.
"""
