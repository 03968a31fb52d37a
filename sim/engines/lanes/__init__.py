"""The lane-parallel gate-level engine of both machines (issue 17; the whole-number computer,
report Section V.4; the DDA, Section V.3): many copies of the TTL netlist that ``alpha69 gates``
writes simulated in one pass, one copy (a *lane*) per bit of a lane word (64 to 512 lanes).
Lane 0 is fault-free; every other lane may carry its own stuck-at faults (cell outputs, input
pins), bit flips at a chosen clock (flip-flops, memory bits, the DDA's shift-register bits) and
its own A/D words.

- ``netlist.py``: the flat netlist read into slots (one lane word per net bit), memories and the
  MOS shift-register parts;
- ``sites.py``: fault-site numbering, injection points, equivalence collapsing;
- ``faults.py``: per-lane fault specifications -> masks and the flip schedule;
- ``codegen.py``: the netlist as straight-line C++ over lane words (``model.h``);
- ``cpp/``: lane words, per-lane memories and shift-register rings (``lanes_rt.h``), the
  settle/tick discipline (``lanes_harness.h``), the machines' harness procedures;
- ``runtime.py``: what both engines share at run time (library per fault set, built by
  ``sim/engines/build.py``'s ``build_lanes`` into the build cache);
- ``wnc.py`` (:class:`WNCLaneEngine`), ``dda.py`` (:class:`DDALaneEngine`): results per lane
  in the shape of the machines' other engines;
- ``reference.py``: netlists rewritten with a fault built in (test references).

See docs/gates.md for the design, the figures and the approaches measured.
"""
