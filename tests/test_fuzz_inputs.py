"""Generated hostile inputs (hypothesis): the shipped buildings, scenarios and OWL maps, mutated in their numbers,
keys, types, encodings, nesting and length (tests/fuzzing.py). Each variant either loads (exit 0, its output
written) or is refused: exit 2, one line on stderr that names the file (and its line where the YAML reader or the
parser knows it), no output left behind; never a traceback.

The commands are the real ones, in this process: `map --map FILE --owl OUT` for buildings and OWL maps,
`tree SCENARIO --out DIR` for scenarios (with the tree pictures' rendering, which reads no input, left out:
Graphviz takes seconds a scenario). CI tries a few hundred variants; more:

    OBJSEARCH_FUZZ_EXAMPLES=2000 python -m pytest tests/test_fuzz_inputs.py -q -s

(examples per input kind; `-s` shows the counts, which are also written to $OBJSEARCH_FUZZ_REPORT if set).
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shutil
import tempfile
import traceback
from collections import Counter
from pathlib import Path
from unittest import mock

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import PROJECT_ROOT, SHARED_DATA
from executive.cli import main
from executive.errors import EXIT_BAD_INPUT, EXIT_OK
from fuzzing import text_variant, yaml_variant

SCENARIOS = PROJECT_ROOT / "scenarios"
BUILDINGS = [PROJECT_ROOT / "knowledge" / "data" / "default_building.yaml", *sorted((SCENARIOS / "buildings").glob("*.yaml"))]
OWL_MAPS = [SHARED_DATA / "knowrob" / "maps" / "iai_room_v1.2020.owl",
            SHARED_DATA / "knowrob" / "maps" / "ias_semantic_map.2014-09.knowrobIRI.owl"]
PROJECT_MAP = re.compile(r"^map: (?!\.\./\.\./shared)(\S+)$", re.MULTILINE)
EXAMPLES = int(os.environ.get("OBJSEARCH_FUZZ_EXAMPLES", "0"))
KINDS = ("building", "scenario", "owl")
CI_EXAMPLES = {"building": 150, "scenario": 100, "owl": 50}
TALLY: Counter = Counter()
WITHOUT_LINE: dict[str, Counter] = {}  # the refusals that name no line, by message (printed with the counts)


def _scenario_texts() -> dict[str, str]:
    """The shipped scenarios on the project's own buildings, their map paths made absolute (a variant is
    written elsewhere); those on ../shared's KnowRob maps take seconds each to load and are left to `owl`."""
    texts = {}
    for path in sorted(SCENARIOS.glob("*.yaml")):
        text = path.read_text(encoding="utf-8")
        if "../../shared" in text:
            continue
        texts[path.name] = PROJECT_MAP.sub(lambda m: f"map: {(path.parent / m.group(1)).resolve()}", text)
    return texts


SCENARIO_TEXTS = _scenario_texts()


def fuzz_settings(kind: str):
    return settings(max_examples=EXAMPLES or CI_EXAMPLES[kind], deadline=None, database=None,
                    derandomize=not EXAMPLES, suppress_health_check=list(HealthCheck), print_blob=True)


def no_pictures(spec, directory):
    """dump_trees without Graphviz: the tree files' rendering reads no input and takes seconds."""
    return []


def attempt(kind: str, argv: list[str], culprit: Path, output: Path) -> str:
    """Run the command on one variant; the outcome ('loaded', 'refused'), or AssertionError saying what broke
    (with OBJSEARCH_FUZZ_FINDINGS=DIR: the variant and the error kept there instead, and the search goes on)."""
    try:
        return _attempt(kind, argv, culprit, output)
    except AssertionError as finding:
        findings = os.environ.get("OBJSEARCH_FUZZ_FINDINGS")
        if not findings:
            raise
        kept = Path(tempfile.mkdtemp(dir=findings, prefix=f"{kind}-"))
        shutil.copy(culprit, kept / culprit.name)
        (kept / "finding.txt").write_text(str(finding))
        return "finding"


def _attempt(kind: str, argv: list[str], culprit: Path, output: Path) -> str:
    stdout, stderr = io.StringIO(), io.StringIO()
    TALLY[kind, "tried"] += 1
    try:
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr), \
                mock.patch("executive.commands.tree.dump_trees", no_pictures):
            code = main(argv)
    except Exception as error:  # noqa: BLE001 - the finding: counted, then reported with the input
        TALLY[kind, "traceback"] += 1
        raise AssertionError(f"traceback on {culprit.name}:\n{traceback.format_exc()}") from error
    lines = stderr.getvalue().strip().splitlines()
    if code == EXIT_OK:
        TALLY[kind, "loaded"] += 1
        assert output.exists(), f"exit 0 without its output {output}"
        return "loaded"
    TALLY[kind, "unclear"] += 1
    assert code == EXIT_BAD_INPUT, f"exit {code}: {lines}"
    assert len(lines) == 1 and lines[0].startswith("error: "), f"not one error line: {lines}"
    assert str(culprit) in lines[0], f"the error does not name {culprit}: {lines[0]}"
    assert not output.exists(), f"bad input left {output} behind"
    TALLY[kind, "unclear"] -= 1
    TALLY[kind, "refused"] += 1
    if re.search(re.escape(str(culprit)) + r":\d+:", lines[0]):
        TALLY[kind, "refused naming the line"] += 1
    else:
        WITHOUT_LINE.setdefault(kind, Counter())[lines[0].replace(str(culprit), "FILE")[:160]] += 1
    return "refused"


@pytest.fixture(scope="module")
def workdir():
    path = Path(tempfile.mkdtemp(prefix="objsearch-fuzz-"))
    yield path
    shutil.rmtree(path, ignore_errors=True)


def _fresh(workdir: Path, name: str, content: bytes) -> tuple[Path, Path]:
    """The variant written as `name` in an empty directory of its own, and where its output would go."""
    case = Path(tempfile.mkdtemp(dir=workdir))
    path = case / name
    path.write_bytes(content)
    return path, case / "out"


@fuzz_settings("building")
@given(data=st.data())
def test_a_mutated_building_loads_or_is_refused_in_one_line(workdir, data):
    original = data.draw(st.sampled_from(BUILDINGS), label="building")
    content = yaml_variant(original.read_text(encoding="utf-8"), data.draw)
    path, out = _fresh(workdir, original.name, content)
    attempt("building", ["map", "--map", str(path), "--owl", str(out)], path, out)


@fuzz_settings("scenario")
@given(data=st.data())
def test_a_mutated_scenario_loads_or_is_refused_in_one_line(workdir, data):
    name = data.draw(st.sampled_from(sorted(SCENARIO_TEXTS)), label="scenario")
    content = yaml_variant(SCENARIO_TEXTS[name], data.draw)
    path, out = _fresh(workdir, name, content)
    attempt("scenario", ["tree", str(path), "--out", str(out)], path, out)


@fuzz_settings("owl")
@given(data=st.data())
def test_a_mutated_owl_map_loads_or_is_refused_in_one_line(workdir, data):
    present = [path for path in OWL_MAPS if path.is_file()]
    if not present:
        pytest.skip(f"no KnowRob map under {SHARED_DATA} (the read-only ../shared material is absent)")
    original = data.draw(st.sampled_from(present), label="map")
    content = text_variant(original.read_bytes(), data.draw, xml=True)
    path, out = _fresh(workdir, original.name, content)
    attempt("owl", ["map", "--map", str(path), "--owl", str(out.with_suffix(".owl"))], path, out.with_suffix(".owl"))


def test_the_counts(capsys):
    """The tally of the tests above (run with them): printed, and written where OBJSEARCH_FUZZ_REPORT says."""
    counts = {kind: {outcome: TALLY[kind, outcome] for outcome in
                     ("tried", "loaded", "refused", "refused naming the line", "traceback", "unclear")}
              for kind in KINDS if TALLY[kind, "tried"]}
    if not counts:
        pytest.skip("run with the fuzz tests above to count their variants")
    with capsys.disabled():
        print("\nfuzzed inputs:", json.dumps(counts, indent=1))
        for kind, messages in WITHOUT_LINE.items():
            print(f"{kind}: refusals without a line:", *(f"  {n} x {m}" for m, n in messages.most_common(8)), sep="\n")
    if os.environ.get("OBJSEARCH_FUZZ_REPORT"):
        Path(os.environ["OBJSEARCH_FUZZ_REPORT"]).write_text(json.dumps(counts, indent=1) + "\n")
    assert all(row["tried"] == row["loaded"] + row["refused"] for row in counts.values()), counts
