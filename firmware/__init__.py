"""The programs the machines run, shipped as package data, one folder per machine:

- ``firmware.wnc``: the whole-number computer's assembler sources (the alpha program of Figure 23,
  ``alpha.s``, its generated C_z include, ``examples/``), their interface to the world's words and
  their double-precision twin;
- ``firmware.dda``: the DDA's patches (the classic programs of Section V.3 and the alpha patch,
  written by ``firmware.dda.alpha`` from the fit);
- ``firmware.fit``: the C_z(alpha, Mach) and thrust fit both machines' programs are built from
  (Section V.1.3).
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent
