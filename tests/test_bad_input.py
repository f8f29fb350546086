"""The bad-input matrix: every subcommand refuses bad input with exit 2 and one line on stderr that names the
culprit (file and line, or the option), with no traceback, before the simulator is built and without
touching an earlier run's outputs."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest

import executive.mission.runner
from executive.cli import main
from executive.run_directory import LOCK, RunDirectory
from knowledge.maps import default_building_path
from knowrob_maps import owl_map, thing

BUILDING = default_building_path().read_text(encoding="utf-8")


def building_line(text: str) -> int:
    """The 1-based line of the default building that reads `text` (so the cases survive edits of its header)."""
    return BUILDING.splitlines().index(text) + 1


NAME_LINE = building_line("name: Kestrel Hall")
ELEVATOR_A = "  - {shaft: A, at: [15.0, 10.5], size: [2.0, 2.0], door: south}"
START_PLACE = "start: {place: f2-kitchen-counter-north}\n"
CUP_ON_TABLE = "world_objects:\n  - {name: c, class: Cup, on: f2-kitchen-table}\n"
SCENARIO = "task: {object: Cup}\n" + START_PLACE + CUP_ON_TABLE  # valid; the cases below break one thing
RANK = ["rank", "--object", "cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5"]
EVAL = ["eval", "--object", "Cup", "--robot-floor", "3", "--robot-xy", "3.75,3.5", "--trials", "20"]


@dataclass
class Files:
    """Makes the input files of one case in its own temporary directory."""

    root: Path

    def write(self, name: str, content: str | bytes) -> str:
        path = self.root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content.encode() if isinstance(content, str) else content)
        return str(path)

    def scenario(self, text: str | bytes) -> str:
        return self.write("scenario.yaml", text)

    def scenario_naming(self, key: str, path: str) -> str:
        """The valid scenario with one more key (line 5) naming a file."""
        return self.scenario(f"{SCENARIO}{key}: {path}\n")

    def building(self, old: str, new: str, name: str = "building.yaml") -> str:
        assert old in BUILDING
        return self.write(name, BUILDING.replace(old, new, 1))

    @property
    def out(self) -> str:
        """A run directory holding an earlier run's outputs (which bad input must leave alone)."""
        return str(self.root / "previous-run")

    def run(self, scenario: str, *options: str) -> list[str]:
        return ["run", scenario, "--out", self.out, "--no-progress", *options]


BAD_LITERAL_MAP = owl_map(thing("cupboard", "&knowrob;Cupboard", ("wide", 0.5, 0.8)))  # type: ignore[arg-type]


def _line_holding(text: str, word: str) -> int:
    return next(number for number, line in enumerate(text.splitlines(), 1) if word in line)


Case = Callable[[Files], tuple[list[str], str]]  # the arguments and the text the one error line must hold

CASES: dict[str, Case] = {
    # run: the scenario
    "run: unknown furniture": lambda f: (f.run(p := f.scenario(SCENARIO.replace("f2-kitchen-table", "tabel"))),
                                         f"{p}:4: unknown furniture 'tabel'"),
    "run: scenario not UTF-8": lambda f: (f.run(p := f.scenario(SCENARIO.encode().replace(b"Cup}", b"Cup} # caf\xe9"))),
                                          f"{p}:1: not UTF-8 text (byte 0xe9 on line 1)"),
    "run: key given twice": lambda f: (f.run(p := f.scenario("task: {object: Cup}\ntask: {object: Pen}\n" + START_PLACE
                                                             + CUP_ON_TABLE)), f"{p}:2: not valid YAML (duplicate key 'task'"),
    "run: NaN in the start pose": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        START_PLACE, "start: {floor: 2, x: .nan, y: 3}\n"))), f"{p}:2: 'x' must be a finite number"),
    "run: infinity in a position": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        "on: f2-kitchen-table", "position: [1, .inf, 3]"))), f"{p}:4: 'position' must be a list of 3 finite numbers"),
    "run: an integer beyond any float in the start pose": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        START_PLACE, "start: {floor: 2, x: 1%s, y: 3}\n" % ("0" * 400)))), f"{p}:2: 'x' must be a finite number"),
    "run: a control character in the scenario": lambda f: (f.run(p := f.scenario(SCENARIO.replace("Cup}", "Cup\x00}"))),
                                                           f"{p}:1: not valid YAML (character #x0000 on line 1: "
                                                           "control characters are not allowed)"),
    "run: start outside the building": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        START_PLACE, "start: {floor: 2, x: 500, y: 500}\n"))), f"{p}:2: start (500, 500) on floor 2 is in no room"),
    "run: start inside furniture": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        START_PLACE, "start: {floor: 2, x: 5.25, y: 3.5}\n"))), f"{p}:2: start (5.25, 3.5) on floor 2 stands inside "
                                                                 f"furniture f2-kitchen-table"),
    "run: start beside furniture, body on it": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        START_PLACE, "start: {floor: 2, x: 5.25, y: 4.1}\n"))), f"{p}:2: start (5.25, 4.1) on floor 2 puts the robot's "
                                                                 f"footprint on furniture f2-kitchen-table"),
    "run: start across a wall": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        START_PLACE, "start: {floor: 2, x: 0.2, y: 3.5}\n"))), f"{p}:2: start (0.2, 3.5) on floor 2 puts the robot's "
                                                                f"footprint across a wall"),
    "run: 'at' off the furniture": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        "on: f2-kitchen-table", "on: f2-kitchen-table, at: [2.0, 0]"))), f"{p}:4: 'at' [2, 0] is off the top of "
                                                                          f"f2-kitchen-table"),
    "run: a class the simulation has no model of": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        "class: Cup", "class: Knife"))), f"{p}:4: class 'Knife' has no model in the simulation (modelled: Cup, "
                                          f"Sandwich, DrinkingMug, Bowl-Eating, Kettle, Tray)"),
    "run: object in mid-air": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        "on: f2-kitchen-table", "position: [5.25, 3.5, 4.5]"))), f"{p}:4: world object 'c' at (5.25, 3.5, 4.5) rests "
                                                                  f"on no furniture top"),
    "run: object on the floor": lambda f: (f.run(p := f.scenario(SCENARIO.replace(
        "on: f2-kitchen-table", "position: [3.0, 2.0, 3.0]"))), f"{p}:4: world object 'c' at (3, 2, 3) rests on no "
                                                                 f"furniture top"),
    "run: delivery pose outside": lambda f: (f.run(p := f.scenario(
        SCENARIO + "deliver: {floor: 2, x: 500, y: 1, on: f2-kitchen-table}\n")),
        f"{p}:5: delivery pose (500, 1) on floor 2 is in no room"),
    "run: delivery 'at' off the top": lambda f: (f.run(p := f.scenario(SCENARIO + "deliver: {on: f2-kitchen-table, "
                                                                                 "at: [0, 3]}\n")),
                                                 f"{p}:5: 'at' [0, 3] is off the top of f2-kitchen-table"),
    "run: experience store that is not one": lambda f: (
        f.run(p := f.scenario_naming("experience_db", f.write("junk.sqlite", "not sqlite" * 100))),
        f"{p}:5: cannot use the experience store"),
    "run: map not UTF-8": lambda f: (
        f.run(f.scenario_naming("map", m := f.write("b.yaml", BUILDING.encode().replace(b"name: Kestrel",
                                                                                        b"name: K\xffstrel")))),
        f"cannot load the knowledge ({m}:{NAME_LINE}: not UTF-8 text (byte 0xff on line {NAME_LINE}))"),
    "run: commonsense not UTF-8": lambda f: (
        f.run(p := f.scenario_naming("commonsense", c := f.write("t.csv", b"object_class,room_type\nCup,K\xfc\n"))),
        f"{p}:5: cannot load the knowledge ({c}:2: not UTF-8"),
    "run: map key given twice": lambda f: (
        f.run(f.scenario_naming("map", m := f.building("storey_height: 3.0", "storey_height: 3.0\nstorey_height: 4.0"))),
        f"{m}:{building_line('storey_height: 3.0') + 1}: not valid YAML (duplicate key 'storey_height' "
        f"(first on line {building_line('storey_height: 3.0')})"),
    "run: --out is a file": lambda f: (["run", f.scenario(SCENARIO), "--out", o := f.write("file", "x")],
                                       f"--out {o}: is a file, not a directory"),
    "run: --out under a file": lambda f: (["run", f.scenario(SCENARIO), "--out", o := f.write("file", "x") + "/sub"],
                                          f"--out {o}: cannot be a directory (a part of the path is a file)"),
    "run: --out holds someone's files": lambda f: (
        ["run", f.scenario(SCENARIO), "--out", str(Path(f.write("mine/notes.txt", "x")).parent)],
        "not empty and not a run directory (holds notes.txt)"),
    "run: --out is a source checkout": lambda f: (
        ["run", f.scenario(SCENARIO), "--out", str(Path(f.write("repo/trees/__init__.py", "code")).parents[1])],
        "not empty and not a run directory (holds trees)"),
    "run: --out holds another command's outputs": lambda f: (
        ["run", f.scenario(SCENARIO), "--out", _claimed(f.root / "trees-run", "trees")],
        "holds the outputs of a 'trees' run, not of 'run'"),
    "run: unknown --strategy": lambda f: (f.run(f.scenario(SCENARIO), "--strategy", "random"),
                                          "argument --strategy: invalid choice: 'random'"),
    "run: missing scenario file": lambda f: (f.run(p := str(f.root / "nowhere.yaml")),
                                             f"{p}: cannot read the scenario (No such file or directory)"),
    # tree
    "tree: --out is a file": lambda f: (["tree", f.scenario(SCENARIO), "--out", o := f.write("file", "x")],
                                        f"--out {o}: is a file"),
    "tree: unknown start place": lambda f: (["tree", p := f.scenario(SCENARIO.replace("f2-kitchen-counter-north",
                                                                                        "f2-nowhere")),
                                             "--out", str(f.root / "t")], f"{p}:2: unknown place 'f2-nowhere'"),
    # rank
    "rank: --lambda inf": lambda f: ([*RANK, "--lambda", "inf"], "argument --lambda: 'inf' is not a finite number"),
    "rank: --lambda nan": lambda f: ([*RANK, "--lambda", "nan"], "argument --lambda: 'nan' is not a finite number"),
    "rank: robot outside the building": lambda f: ([*RANK[:5], "--robot-xy", "500,500"],
                                                   "--robot-xy 500,500: not inside any room of floor 3"),
    "rank: negative position without '='": lambda f: ([*RANK[:5], "--robot-xy", "-5,-5"],
                                                      "--robot-xy -5,-5: not inside any room of floor 3"),
    "rank: unknown floor": lambda f: ([*RANK[:3], "--robot-floor", "42", "--robot-xy", "1,1"],
                                      "--robot-floor 42: unknown floor '42'"),
    "rank: commonsense not UTF-8": lambda f: ([*RANK, "--commonsense", c := f.write("t.csv", b"object_class,room_type\n"
                                                                                              b"Cup,K\xfcche\n")],
                                              f"{c}:2: not UTF-8 text (byte 0xfc on line 2)"),
    "rank: terms key given twice": lambda f: ([*RANK, "--terms", t := f.write("terms.yaml", "mug: Cup\nmug: Pen\n")],
                                              f"{t}:2: not valid YAML (duplicate key 'mug' (first on line 1))"),
    "rank: terms not UTF-8": lambda f: ([*RANK, "--terms", t := f.write("terms.yaml", b"mug: Cup\nt\xe4sse: Cup\n")],
                                        f"{t}:2: not UTF-8 text"),
    "rank: room outside its level's footprint": lambda f: (
        [*RANK, "--map", m := f.building("    elevation: 0.0\n", "    elevation: 0.0\n    footprint: {at: [15, 8], size: [10, 10]}\n")],
        f"{m}:{building_line('      - name: f1-corridor') + 1}: room f1-corridor lies (partly) outside the footprint "
        "of level f1"),
    "rank: a building number beyond any float": lambda f: (
        [*RANK, "--map", m := f.building("storey_height: 3.0", "storey_height: 1" + "0" * 400)],
        f"{m}:{building_line('storey_height: 3.0')}: building: bad 'storey_height' 1000000000"),  # its own line
    "rank: two elevator shafts at one spot": lambda f: (
        [*RANK, "--map", m := f.building(ELEVATOR_A + "\n", ELEVATOR_A + "\n"
                                         "  - {shaft: B, at: [15.5, 10.5], size: [2.0, 2.0], door: south}\n")],
        f"{m}:{building_line(ELEVATOR_A) + 1}: elevator B: the shaft overlaps shaft A "
        f"(line {building_line(ELEVATOR_A)}) on floor 1"),
    "rank: a 100 KB object name": lambda f: ([*RANK[:1], "--object", "x" * 100_000, *RANK[3:]],
                                             "unknown object term 'xxxxxxxxxx"),
    "rank: unknown --format": lambda f: ([*RANK, "--format", "xml"], "argument --format: invalid choice: 'xml'"),
    "rank: missing --object": lambda f: (["rank", *RANK[3:]], "the following arguments are required: --object"),
    "rank: --robot-xy not numbers": lambda f: ([*RANK[:5], "--robot-xy", "a,b"], "'a,b' is not a comma-separated list"),
    # eval
    "eval: truth not UTF-8": lambda f: ([*EVAL, "--truth", t := f.write("truth.yaml", b"f3-lab-kitchen: 1\n\xff: 2\n")],
                                        f"{t}:2: not UTF-8 text"),
    "eval: truth key given twice": lambda f: ([*EVAL, "--truth", t := f.write("truth.yaml", "f3-lab-kitchen: 1\n"
                                                                                            "f3-lab-kitchen: 2\n")],
                                              f"{t}:2: not valid YAML (duplicate key 'f3-lab-kitchen'"),
    "eval: truth CSV name given twice": lambda f: ([*EVAL, "--truth", t := f.write("truth.csv", "f3-lab-kitchen,1\n"
                                                                                                "f3-lab-kitchen,2\n")],
                                                   f"{t}:2: 'f3-lab-kitchen' is given twice (first on line 1)"),
    "eval: --budget inf": lambda f: ([*EVAL, "--budget", "inf"], "argument --budget: 'inf' is not a finite number"),
    "eval: robot outside the building": lambda f: ([*EVAL[:5], "--robot-xy", "500,500"],
                                                   "--robot-xy 500,500: not inside any room of floor 3"),
    "eval: --sim-out is a file": lambda f: ([*EVAL, "--sim", "1", "--sim-out", o := f.write("file", "x")],
                                            f"--sim-out {o}: is a file"),
    "eval: --sim-out holds someone's files": lambda f: (
        [*EVAL, "--sim", "1", "--sim-out", o := str(Path(f.write("mine/notes.txt", "x")).parent)],
        f"--sim-out {o}: not empty and not a run directory (holds notes.txt)"),
    "eval: --sim from a pose on a table": lambda f: ([*EVAL[:3], "--robot-floor", "2", "--robot-xy", "5.25,3.5",
                                                      *EVAL[7:], "--sim", "1", "--sim-out", str(f.root / "sim")],
                                                     "--robot-xy 5.25,3.5 on floor 2 cannot start a simulated mission: "
                                                     "it stands inside furniture f2-kitchen-table"),
    # plot
    "plot: --out in a missing directory": lambda f: (["plot", "heatmap", "--from-room", "f3-lab-kitchen", "--out",
                                                      o := str(f.root / "no" / "h.png")],
                                                     f"--out {o}: the directory {f.root / 'no'} does not exist"),
    "plot: --out is a directory": lambda f: (["plot", "heatmap", "--from-room", "f3-lab-kitchen", "--out",
                                              o := str(Path(f.write("d.png/x", "x")).parent)],
                                             f"--out {o}: is a directory, not a file"),
    "plot: --out not a PNG": lambda f: (["plot", "heatmap", "--from-room", "f3-lab-kitchen", "--out",
                                         o := str(f.root / "h.jpg")], f"--out {o}: the figure is written as PNG"),
    # map
    "map: --owl into a missing directory": lambda f: (["map", "--owl", o := str(f.root / "no" / "m.owl")],
                                                      f"--owl {o}: the directory {f.root / 'no'} does not exist"),
    "map: map not UTF-8": lambda f: (["map", "--map", m := f.write("b.yaml", b"name: K\xffstrel\n")],
                                     f"{m}:1: not UTF-8 text"),
    "map: key given twice": lambda f: (["map", "--map", m := f.building("name: Kestrel Hall\n",
                                                                        "name: Kestrel Hall\nname: Other Hall\n")],
                                       f"{m}:{NAME_LINE + 1}: not valid YAML (duplicate key 'name' (first on line {NAME_LINE})"),
    "map: an OWL literal its datatype cannot hold": lambda f: (
        ["map", "--map", m := f.write("m.owl", BAD_LITERAL_MAP)],
        f"{m}:{_line_holding(BAD_LITERAL_MAP, 'wide')}: malformed OWL/RDF: could not convert string to float: 'wide'"),
    # the command line itself
    "unknown subcommand": lambda f: (["fly"], "argument SUBCOMMAND: invalid choice: 'fly'"),
    "no subcommand": lambda f: ([], "the following arguments are required: SUBCOMMAND"),
}


def _claimed(path: Path, kind: str) -> str:
    """A run directory that a run of another kind wrote."""
    with RunDirectory.claim(path, kind, ["mission.dot"]) as directory:
        directory.begin()
        (path / "mission.dot").write_text("digraph {}")
    return str(path)


def _snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file() and p.name != LOCK}


@pytest.fixture
def no_simulator(monkeypatch):
    """Bad input must never reach the simulator."""
    def refuse(*args):
        raise AssertionError("the simulator was built for bad input")
    monkeypatch.setattr(executive.mission.runner, "drake_robot", refuse)


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input_is_one_line_naming_the_culprit_with_exit_2(name, tmp_path, capsys, no_simulator):
    files = Files(tmp_path)
    earlier = Path(files.out)
    with RunDirectory.claim(earlier, "run", ["report.json", "trees"], ["experience.sqlite"]) as directory:
        directory.begin()
        (earlier / "report.json").write_text('{"success": true}')
        (earlier / "trees").mkdir()
        (earlier / "trees" / "mission.dot").write_text("digraph {}")
    before = _snapshot(earlier)
    argv, culprit = CASES[name](files)
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("error: ") and culprit in lines[0], lines[0]
    assert "Traceback" not in captured.err and len(lines[0]) < 600
    assert _snapshot(earlier) == before  # the earlier run's outputs are untouched
