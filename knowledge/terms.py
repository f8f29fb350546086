"""Natural-language object terms -> ontology concepts ("mug" -> Cup), from an editable YAML table.

The paper maps OMICS's words to concepts before counting; users type words too. Lookup is
case-insensitive with whitespace collapsed; a concept name (in any case) is accepted as it is.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Collection, Mapping

import yaml

from knowledge.input_text import NotUtf8Error, UniqueKeyLoader, read_utf8
from knowledge.package_data import shipped_path
from knowledge.semantic_map import UnknownTermError

DEFAULT_TERMS = shipped_path("knowledge", "data", "terms.yaml")


class TermsFormatError(ValueError):
    """A terms file that is not a mapping of words to concept names; names the file."""


def _normalise(term: str) -> str:
    return " ".join(term.split()).lower()


@dataclass(frozen=True)
class TermTable:
    terms: Mapping[str, str]  # normalised word -> concept name

    @classmethod
    def load(cls, path: Path | str | None = None) -> "TermTable":
        """Read a YAML mapping `word: Concept`; None reads the project's table."""
        path = Path(path) if path is not None else DEFAULT_TERMS
        try:
            data = yaml.load(read_utf8(path), Loader=UniqueKeyLoader)
        except FileNotFoundError:
            raise FileNotFoundError(f"{path}: no such terms file") from None
        except OSError as error:
            raise TermsFormatError(f"{path}: cannot read the terms file ({error.strerror})") from None
        except NotUtf8Error as error:
            raise TermsFormatError(f"{path}:{error.line}: {error}") from None
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
            raise TermsFormatError(f"{where}: not valid YAML ({getattr(error, 'problem', None) or error})") from None
        if not isinstance(data, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in data.items()):
            raise TermsFormatError(f"{path}: expected a mapping of words to concept names")
        return cls({_normalise(word): concept for word, concept in data.items()})

    def resolve(self, term: str, known_concepts: Collection[str]) -> str:
        """The concept a user's word stands for; raises UnknownTermError naming the word."""
        key = _normalise(term)
        if key in self.terms:
            return self.terms[key]
        if term in known_concepts:
            return term
        by_lower = {concept.lower(): concept for concept in known_concepts}
        if key in by_lower:
            return by_lower[key]
        raise UnknownTermError("object term", term, [*self.terms, *known_concepts])
