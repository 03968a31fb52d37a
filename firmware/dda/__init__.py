"""The DDA's programs (report Section V.3), as patches shipped as package data: the classic
programs of the report's DDA discussion (``circle.dda``, ``multiply.dda``, ``exp.dda``,
``divide.dda``, ``ramp.dda``; measured by ``classic``) and the alpha patch of Figure 23
(``alpha.dda``, written by ``alpha`` and ``method2`` from the C_z fit).
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent
ALPHA_PATCH = ROOT / "alpha.dda"
