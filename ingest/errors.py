"""The one error type the ingest raises for bad input, so the CLI can report it cleanly."""
from __future__ import annotations


class IngestError(Exception):
    """Bad input: names the file and, where it applies, the 1-based line number."""

    def __init__(self, message: str, path: str | None = None, line: int | None = None) -> None:
        self.path = path
        self.line = line
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        super().__init__(where + message)
