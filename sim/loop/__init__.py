"""The closed loop, written once for every machine (report Sections IV-V, Figure 23): the
flights (``flights.py``: the built-in ones, a flight through the sensors, the 20 ms samples), the
fit both machines' programs are built from (``fits.py``), one flight's result (``result.py``),
how it is judged (``metrics.py``: the report's target, errors, lag, saturation, the JSON
summary), the run's files (``outputs.py``: frames.csv, alpha.png) and the loop itself
(``run.py``). A machine enters as its descriptor (``sim.machines``).
"""
