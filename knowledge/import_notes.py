"""An importer's warnings, each distinct one once: the things a warning is about are gathered under it, so that a
map with fifty handles the project does not know gives one line, not fifty."""
from __future__ import annotations

from dataclasses import dataclass, field

SHOWN_SUBJECTS = 6  # names listed in a warning before "and N more"


@dataclass
class ImportNotes:
    """Warnings by topic (a sentence), each with the names it concerns and, where it is about one, its line."""

    _subjects: dict[tuple[str, int | None], list[str]] = field(default_factory=dict)

    def warn(self, topic: str, subject: str | None = None, line: int | None = None) -> None:
        subjects = self._subjects.setdefault((topic, line), [])
        if subject is not None and subject not in subjects:
            subjects.append(subject)

    def lines(self, path: object) -> list[str]:
        """One line per warning: `path[:line]: topic (n): a, b, c and 4 more`."""
        lines = []
        for (topic, line), subjects in self._subjects.items():
            where = f"{path}:{line}" if line is not None else f"{path}"
            shown = ", ".join(subjects[:SHOWN_SUBJECTS])
            more = f" and {len(subjects) - SHOWN_SUBJECTS} more" if len(subjects) > SHOWN_SUBJECTS else ""
            lines.append(f"{where}: {topic} ({len(subjects)}): {shown}{more}" if subjects else f"{where}: {topic}")
        return lines
