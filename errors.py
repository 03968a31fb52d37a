"""Errors a user can cause (bad source, bad file, bad option), reported as one line by the CLI."""

from __future__ import annotations


class UserError(Exception):
    """An error in the user's input. ``str()`` is the whole message, location first when known.

    The CLI prints it as one line and exits with status 1; nothing else is caught, so a Python
    traceback from the CLI always means a bug in alpha69.
    """

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 column: int | None = None):
        self.file, self.line, self.column, self.message = file, line, column, message
        where = ""
        if file is not None:
            where = str(file)
            if line is not None:
                where += f":{line}"
                if column is not None:
                    where += f":{column}"
            where += ": "
        super().__init__(f"{where}error: {message}")
