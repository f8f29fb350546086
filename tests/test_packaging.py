"""The project as a user installs it: the wheel holds every package and shipped folder, and a mission runs from it.

The wheel test builds the wheel, installs it into a virtual environment outside the checkout (kept in the user's
cache, keyed by constraints.txt and the Python version, so that only the first run installs the dependencies:
later runs reinstall the wheel alone, --no-index), and runs `objsearch` there from a folder outside the checkout.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tomllib
import venv
from pathlib import Path

import pytest

from executive import __version__

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SETUPTOOLS = PYPROJECT["tool"]["setuptools"]
CONSTRAINTS = ROOT / "constraints.txt"
CODE_PACKAGES = ("knowledge", "trees", "executive")
NOT_SOURCES = (".git", ".venv", "build", "runs", "*.egg-info", "__pycache__", ".pytest_cache")
WHEEL_MISSION = "cup_mission"  # a short one: Michael's cup on his floor


def _package_folder(package: str) -> Path:
    """The folder of a listed package, through [tool.setuptools.package-dir]."""
    top, *rest = package.split(".")
    return ROOT / SETUPTOOLS["package-dir"].get(top, top) / Path(*rest)


def _shipped_folders() -> set[Path]:
    """Every folder of the code packages and of the shipped ones that holds a file (caches aside)."""
    tops = [ROOT / name for name in CODE_PACKAGES] + [ROOT / folder for folder in SETUPTOOLS["package-dir"].values()]
    return {path.parent for top in tops for path in top.rglob("*")
            if path.is_file() and "__pycache__" not in path.parts}


def test_every_folder_the_code_loads_from_is_a_listed_package():
    listed = {_package_folder(package) for package in SETUPTOOLS["packages"]}
    assert not _shipped_folders() - listed, "folders the wheel would leave out: add them to pyproject's packages"
    assert all(folder.is_dir() for folder in listed)


def test_every_file_of_a_shipped_folder_is_package_data():
    patterns = SETUPTOOLS["package-data"]["*"]
    left_out = [path.relative_to(ROOT) for folder in _shipped_folders() for path in folder.iterdir()
                if path.is_file() and path.suffix not in (".py", ".pyc") and not any(path.match(p) for p in patterns)]
    assert not left_out, f"files the wheel would leave out: add their pattern to pyproject's package-data: {left_out}"


def test_version_is_the_packages_and_the_commands():
    result = subprocess.run([sys.executable, "-m", "executive", "--version"], capture_output=True, text=True,
                            cwd=ROOT, check=True)
    assert result.stdout.strip() == f"objsearch {__version__}"


def _run(*command: str | Path, **kwargs) -> subprocess.CompletedProcess:
    result = subprocess.run([str(part) for part in command], capture_output=True, text=True, **kwargs)
    assert result.returncode == 0, f"{' '.join(map(str, command))} failed:\n{result.stdout}\n{result.stderr}"
    return result


def _cached_venv() -> Path:
    key = hashlib.sha1(CONSTRAINTS.read_bytes() + sys.version.encode()).hexdigest()[:12]
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "objsearch" / f"wheel-test-{key}"


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """A virtual environment outside the checkout with the wheel built from it installed."""
    # built from a copy of the tree without setuptools' build/ folder, whose stale copies of deleted modules a build
    # in place would pack
    source = tmp_path_factory.mktemp("source") / "objsearch"
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*NOT_SOURCES))
    dist = tmp_path_factory.mktemp("dist")
    _run(sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", dist, source)
    (wheel,) = dist.glob("*.whl")
    environment = _cached_venv()
    python = environment / "bin" / "python"
    complete = environment / ".complete"
    if not complete.exists():  # first run (or one that stopped half-way): the dependencies from pip's mirror
        shutil.rmtree(environment, ignore_errors=True)
        venv.create(environment, with_pip=True)
        _run(python, "-m", "pip", "install", "-q", "-c", CONSTRAINTS, wheel)
        complete.touch()
    else:
        _run(python, "-m", "pip", "install", "-q", "--no-deps", "--no-index", "--force-reinstall", wheel)
    _run(python, "-m", "pip", "check")
    return environment


@pytest.mark.slow
def test_the_installed_wheel_runs_a_shipped_mission_outside_the_checkout(installed, tmp_path):
    environment = {key: value for key, value in os.environ.items() if key != "PYTHONPATH"}
    environment["DRAKE_ALLOW_NETWORK"] = "none"
    where = _run(installed / "bin" / "python", "-c",
                 "import executive, knowledge, trees, objsearch_models, objsearch_scenarios; "
                 "print(*(m.__file__ for m in (executive, knowledge, trees, objsearch_models, objsearch_scenarios)))",
                 cwd=tmp_path, env=environment).stdout.split()
    assert all(Path(file).is_relative_to(installed) for file in where), where
    objsearch = installed / "bin" / "objsearch"
    assert _run(objsearch, "--version", cwd=tmp_path, env=environment).stdout.strip() == f"objsearch {__version__}"
    _run(objsearch, "-q", "run", WHEEL_MISSION, "--out", "run", "--no-progress", cwd=tmp_path, env=environment,
         timeout=900)
    report = json.loads((tmp_path / "run" / "report.json").read_text())
    assert report["success"], report.get("failure")


def test_a_shipped_scenario_is_named_by_its_name_and_a_file_by_its_path(tmp_path, monkeypatch):
    from knowledge.package_data import scenario_path, shipped_scenarios

    shipped = scenario_path("sandwich_mission")
    assert shipped.is_file() and shipped == scenario_path("sandwich_mission.yaml")
    assert "sandwich_mission" in shipped_scenarios() and "cup_mission" in shipped_scenarios()
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sandwich_mission.yaml").write_text("task: {object: Cup}\n")
    assert scenario_path("sandwich_mission.yaml") == Path("sandwich_mission.yaml")  # a file here comes first
    assert scenario_path("no_such_mission") == Path("no_such_mission")  # load_scenario reports it, naming it
    assert scenario_path("elsewhere/sandwich_mission.yaml") == Path("elsewhere/sandwich_mission.yaml")
