"""Start-up: only the chosen subcommand's modules are imported, so `--help` is fast and `rank` never loads
Drake or matplotlib (checked in a fresh interpreter, where sys.modules shows what was imported)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from executive.cli import SUBCOMMANDS, build_parser, join_negative_values, main

PROJECT_ROOT = Path(__file__).resolve().parents[1]


def top_level_modules_after(code: str) -> set[str]:
    script = f"import json, sys\n{code}\nprint(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))"
    result = subprocess.run([sys.executable, "-c", script], cwd=PROJECT_ROOT, capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    return set(json.loads(result.stdout.splitlines()[-1]))


def test_building_the_parser_for_help_imports_none_of_the_heavy_modules():
    loaded = top_level_modules_after("from executive.cli import build_parser\nbuild_parser(['--help'])")
    assert not loaded & {"numpy", "matplotlib", "pydrake", "py_trees", "owlready2", "cv2", "tqdm"}


def test_campaigns_import_ray_only_when_asked_to():
    loaded = top_level_modules_after("import executive.commands.sweep, executive.commands.eval, executive.batch.sim_eval")
    assert "ray" not in loaded


def test_rank_imports_neither_drake_nor_matplotlib():
    loaded = top_level_modules_after(
        "from executive.cli import main\n"
        "assert main(['rank', '--object', 'cup', '--robot-floor', '3', '--robot-xy', '3.75,3.5', '--limit', '1']) == 0")
    assert "knowledge" in loaded and not loaded & {"pydrake", "matplotlib", "cv2", "py_trees"}


@pytest.mark.parametrize("subcommand", list(SUBCOMMANDS))
def test_every_subcommand_has_its_help(subcommand, capsys):
    assert main([subcommand, "--help"]) == 0
    assert capsys.readouterr().out.startswith(f"usage: objsearch {subcommand}")


def test_a_negative_value_list_is_taken_as_the_options_value():
    assert join_negative_values(["rank", "--robot-xy", "-5,-5.5", "--lambda", "-1e-3", "-v"]) == \
        ["rank", "--robot-xy=-5,-5.5", "--lambda=-1e-3", "-v"]


@pytest.mark.parametrize("flags, level", [([], "info"), (["-v"], "debug"), (["-q"], "warning"),
                                          (["--log-level", "error"], "error")])
def test_the_log_level_flags_set_one_level(flags, level):
    assert build_parser([*flags, "map"]).parse_args([*flags, "map"]).log_level == level


def test_quiet_and_verbose_together_are_refused(capsys):
    assert main(["-q", "-v", "map"]) == 2
    assert "not allowed with" in capsys.readouterr().err
