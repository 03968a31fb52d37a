"""Programs for the whole-number computer, shipped as package data (assembler sources).

``examples/`` holds small programs that show the instruction set (polynomial evaluation with the
index register, fractional multiply/divide, the idle loop that waits for the 20 ms interrupt).
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent
EXAMPLES = ROOT / "examples"


def source(name: str) -> Path:
    """Path of a packaged source, e.g. ``source("examples/poly.s")``."""
    path = ROOT / name
    if not path.is_file():
        raise FileNotFoundError(f"no firmware source {name!r} in {ROOT}")
    return path


def examples() -> list[Path]:
    return sorted(EXAMPLES.glob("*.s"))
