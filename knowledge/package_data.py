"""Where the files shipped with the project are, found through the import system (importlib.resources), never
relative to a source tree: the same call finds them in a checkout (an editable install) and in an installed wheel.

The shipped folders are packages of their own (pyproject.toml, [tool.setuptools.package-dir]): `objsearch_models`
is drake_models/ (the PR2 and the object textures; Drake's package://objsearch_models), `objsearch_scenarios` is
scenarios/ (the missions and their buildings/); knowledge/data/ and executive/web/static/ are package data of
the packages that read them. Drake, OpenCV and Starlette open files by name, so a path on disk is returned:
pip installs wheels unzipped.
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

MODELS_PACKAGE = "objsearch_models"
SCENARIOS_PACKAGE = "objsearch_scenarios"


def shipped_path(package: str, *parts: str) -> Path:
    """The file or folder `parts` inside the installed `package`, as a path on disk."""
    return Path(str(resources.files(package))).joinpath(*parts)


def shipped_scenarios() -> list[str]:
    """The names (file stems) of the mission scenarios shipped with the project, sorted."""
    return sorted(path.stem for path in shipped_path(SCENARIOS_PACKAGE).glob("*.yaml"))


def scenario_path(argument: str) -> Path:
    """A scenario as the command line names it: a file, else the name of one shipped with the project
    (`sandwich_mission` or `sandwich_mission.yaml`: the installed copy, its buildings beside it)."""
    given = Path(argument)
    if given.exists() or given.name != argument:
        return given
    shipped = shipped_path(SCENARIOS_PACKAGE, given.name if given.suffix == ".yaml" else f"{given.name}.yaml")
    return shipped if shipped.is_file() else given
