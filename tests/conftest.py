"""Shared fixtures: paths to the project's own data and to ../shared (skipped where absent)."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("DRAKE_ALLOW_NETWORK", "none")

PROJECT_ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = PROJECT_ROOT.parent / "shared" / "data"


def shared_file(relative: str) -> Path:
    """A file under ../shared/data, or skip the test with the reason."""
    path = SHARED_DATA / relative
    if not path.exists():
        pytest.skip(f"{path} is absent (the read-only ../shared material is not beside this checkout)")
    return path


@pytest.fixture
def eng2_map_path() -> Path:
    return shared_file("knowrob/eng2.owl.in")


@pytest.fixture
def omics_2011_path() -> Path:
    return shared_file("knowrob/omics_locations_2011.rdf")


@pytest.fixture
def drake_models_path() -> Path:
    return shared_file("drake_models")
