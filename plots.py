"""Figures a person would rather see than read (matplotlib PNG), written through
``alpha69.files`` like every other output: all or nothing, symlinks followed, a staged member
of a command's output set committed with the others."""

from __future__ import annotations

from alpha69.files import Output, atomic_path

__all__ = ["pyplot", "save_figure"]


def pyplot():
    """``matplotlib.pyplot`` on the file-only Agg backend (no screen needed)."""
    # deferred: importing matplotlib costs half a second, which every command would pay
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save_figure(fig, path, dpi: int = 100) -> None:
    """A PNG: ``path`` is a file name or an :class:`~alpha69.files.Output` of an output set
    (staged now, committed with the command's other files)."""
    if isinstance(path, Output):
        fig.savefig(path.stage(), dpi=dpi, format="png")
        return
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
