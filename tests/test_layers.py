"""The architecture as the imports show it: every module's imports (read with ast, lazy and TYPE_CHECKING ones
included) point down the layers, never up or across, and no module imports one that imports it back.

The layers, lowest first (docs/architecture.md):

    knowledge         knowledge/                          ontology, maps, models, costs, search
    contract          executive/contract/, errors.py      the Robot contract, the world's truth, the results
    trees | body      trees/ | executive/drake/           the mission's behaviours | the simulated PR2
    runtime           executive/mission/, run_directory.py, stop_signals.py
    batch             executive/batch/                    campaigns, sweeps, simulated evaluation, plots
    front-ends        executive/commands/, executive/web/, cli.py, __main__.py

A module may import modules of its own group and of lower layers; trees and the body share a layer and
never import each other (the trees talk to the robot through the contract only).
"""
from __future__ import annotations

import ast
import itertools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("knowledge", "trees", "executive")

# (group, rank, module prefixes): a module belongs to the group of its longest matching prefix.
GROUPS: tuple[tuple[str, int, tuple[str, ...]], ...] = (
    ("knowledge", 0, ("knowledge",)),
    ("contract", 1, ("executive.contract", "executive.errors")),
    ("trees", 2, ("trees",)),
    ("body", 2, ("executive.drake",)),
    ("runtime", 3, ("executive.mission", "executive.run_directory", "executive.stop_signals")),
    ("batch", 4, ("executive.batch",)),
    ("front-ends", 5, ("executive.commands", "executive.web", "executive.cli", "executive.__main__", "executive")),
)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def project_modules() -> dict[str, Path]:
    return {module_name(p): p for package in PACKAGES for p in sorted((ROOT / package).rglob("*.py"))}


MODULES = project_modules()


def resolve(name: str) -> str | None:
    """The project module an import names: itself, or the package of a name imported from it."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def imports_of(module: str) -> set[str]:
    """The project modules `module` imports, anywhere in its text (at the top, in a function, for type checking)."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *([base] if base else [])])
            names = [f"{base}.{alias.name}" for alias in node.names] if base else []
        for name in names:
            target = resolve(name)
            if target is not None and target != module:
                found.add(target)
    return found


GRAPH = {module: imports_of(module) for module in MODULES}


def group_of(module: str) -> tuple[str, int]:
    matches = [(len(prefix), group, rank) for group, rank, prefixes in GROUPS for prefix in prefixes
               if module == prefix or module.startswith(prefix + ".")]
    assert matches, f"{module} belongs to no layer: add it to tests/test_layers.py GROUPS"
    _, group, rank = max(matches)
    return group, rank


def allowed(importer: str, imported: str) -> bool:
    (group, rank), (other, other_rank) = group_of(importer), group_of(imported)
    return group == other or rank > other_rank


def test_every_module_belongs_to_a_layer():
    for module in MODULES:
        group_of(module)


def test_imports_point_down_the_layers():
    wrong = sorted(f"{module} ({group_of(module)[0]}) imports {target} ({group_of(target)[0]})"
                   for module, targets in GRAPH.items() for target in targets if not allowed(module, target))
    assert not wrong, "imports against the layers:\n" + "\n".join(wrong)


def test_the_allowed_arrows_between_groups_are_the_ones_used():
    """The arrows between groups that the code uses, printed with -s: the picture docs/architecture.md draws."""
    arrows = sorted({(group_of(m)[0], group_of(t)[0]) for m, ts in GRAPH.items() for t in ts
                     if group_of(m)[0] != group_of(t)[0]})
    print("\n".join(f"{a} -> {b}" for a, b in arrows))
    assert ("trees", "body") not in arrows and ("body", "trees") not in arrows
    assert all(b in ("knowledge",) for a, b in arrows if a == "contract")
    assert all(b == "contract" or b == "knowledge" for a, b in arrows if a == "trees")


@pytest.mark.parametrize("importer, imported, expected", [
    ("trees.base", "executive.contract.robot", True),
    ("trees.base", "executive.mission.runner", False),
    ("trees.base", "executive.drake.robot", False),
    ("executive.drake.robot", "trees.base", False),
    ("knowledge.maps", "executive.contract.robot", False),
    ("executive.contract.robot", "executive.mission.runner", False),
    ("executive.mission.runner", "executive.batch.sweep", False),
    ("executive.batch.sweep", "executive.mission.runner", True),
    ("executive.commands.run", "executive.mission.runner", True),
])
def test_the_rule_itself(importer, imported, expected):
    """The rule refuses what would make the layers meaningless (so the test above can fail)."""
    assert allowed(importer, imported) is expected


def test_the_reader_sees_lazy_and_type_checking_imports():
    source = MODULES["executive.mission.runner"].read_text(encoding="utf-8")
    assert "from executive.drake.robot import DrakeRobot" in source  # imported inside drake_robot()
    assert "executive.drake.robot" in GRAPH["executive.mission.runner"]


def cycles() -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    counter = itertools.count()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = next(counter)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(GRAPH[node]):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for module in sorted(GRAPH):
        if module not in index:
            visit(module)
    return found


def test_no_module_imports_one_that_imports_it_back():
    assert cycles() == [], "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles())
