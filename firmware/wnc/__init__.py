"""The whole-number computer's programs (report Section V.4), as assembler sources shipped as
package data: the alpha program of Figure 23 (``alpha.s``, with the C_z include that
``alpha69 fit`` writes into ``generated/``) and small programs that show the instruction set
(``examples/``: polynomial evaluation with the index register, fractional multiply/divide, the
idle loop that waits for the 20 ms interrupt).
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent
EXAMPLES = ROOT / "examples"
INCLUDE = ROOT / "generated" / "appendix.inc"     # the Appendix aircraft's C_z fit


def source(name: str) -> Path:
    """Path of a packaged source, e.g. ``source("examples/poly.s")``."""
    path = ROOT / name
    if not path.is_file():
        raise FileNotFoundError(f"no firmware source {name!r} in {ROOT}")
    return path


def examples() -> list[Path]:
    return sorted(EXAMPLES.glob("*.s"))
