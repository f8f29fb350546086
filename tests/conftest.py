"""Shared fixtures: paths to the project's own data and to ../shared (skipped where absent); the guard that no
test leaves SIGPIPE at its default action."""
from __future__ import annotations

import os
import signal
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


@pytest.fixture(autouse=True)
def sigpipe_stays_ignored():
    """After each test SIGPIPE is still ignored, as Python sets it: at its default action any later write to a pipe
    or socket whose other end has gone ends this process silently (a web test's server answering a browser that
    has left): a pytest-xdist worker is then "node down: Not properly terminated" in whatever test it runs."""
    yield
    if signal.getsignal(signal.SIGPIPE) != signal.SIG_IGN:
        signal.signal(signal.SIGPIPE, signal.SIG_IGN)
        pytest.fail("the test left SIGPIPE at its default action (ignored again now)")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Group the tests for pytest-xdist's `--dist loadgroup` (scripts/test.sh): a module's tests run in one
    worker, so the worlds its module-scoped fixtures build are built once; the tests that start Ray share one
    group, so two local Ray instances never start side by side."""
    for item in items:
        if item.get_closest_marker("xdist_group"):
            continue
        group = "ray" if item.get_closest_marker("ray") else item.module.__name__ if item.module else item.nodeid
        item.add_marker(pytest.mark.xdist_group(group))
