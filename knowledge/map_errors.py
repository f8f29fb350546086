"""The error every map loader raises for a missing or malformed map file (the CLI shows it as one line)."""
from __future__ import annotations

from pathlib import Path


class MapError(ValueError):
    """A map file that cannot be used, with the file (and line, where known) in the message."""

    def __init__(self, path: Path | str | None, message: str, line: int | None = None):
        where = f"{path}:{line}" if path is not None and line is not None else (str(path) if path is not None else "")
        super().__init__(f"{where}: {message}" if where else message)
        self.path = Path(path) if path is not None else None
        self.line = line
