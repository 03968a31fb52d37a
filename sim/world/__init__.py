"""The world the computers fly in (one half of ``alpha69.sim``): the report's Appendix aircraft
(Table IV), its 6-DOF flight, turbulence, the sensors with their errors (Section IV), the
sensor-trace format, the float reference Methods I-III (Sections II-III) and the reproduction of
the report's tables. Nothing here knows about the machines; ``alpha69.sim.engines`` runs those,
and ``alpha69.sim.loop.run`` closes the loop between the two.
"""
