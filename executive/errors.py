"""Errors the CLI turns into a one-line message and an exit code."""
from __future__ import annotations


class InputError(Exception):
    """Bad input from the user (a file, a term, an option): one line that names the culprit; exit 2."""


EXIT_OK = 0
EXIT_MISSION_FAILED = 1
EXIT_BAD_INPUT = 2
