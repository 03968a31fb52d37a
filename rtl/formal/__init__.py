"""Formal proofs of the bit-serial RTL of both machines (issue 21, docs/formal.md).

- ``wnc_spec``, ``dda_spec``: word-parallel specifications in Amaranth (one order of Table III as
  one combinational step; one DDA unit's word time), checked against the golden models by
  ``tests/test_formal.py``;
- ``wnc_props``, ``wnc_steps``, ``dda_props``, ``dda_align``: the harnesses
  (``Assert``/``Assume``/``Cover``) that tie a block of the RTL to its specification, one
  ``Property`` each (``wnc_steps``: the ones that start inside an order, and the sequencer;
  ``dda_align``: the DDA's shift memories against its counters, the increment generator);
- ``runner``: SymbiYosys (``yowasp-sby``) with a solver from PyPI, a time limit, the verdict and
  the counterexample's VCD.

``PROPERTIES``: machine name -> property name -> ``Property``.
"""

from alpha69.rtl.formal import dda_align, dda_props, wnc_props, wnc_steps

__all__ = ["PROPERTIES"]

PROPERTIES = {"wnc": {**wnc_props.PROPERTIES, **wnc_steps.PROPERTIES},
              "dda": {**dda_props.PROPERTIES, **dda_align.PROPERTIES}}
