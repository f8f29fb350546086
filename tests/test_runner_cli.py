"""The runner and the run/tree CLI on the project's scenarios, with the fake robot standing in for Drake."""
from __future__ import annotations

import json
import math
import os
import shutil
import signal
from pathlib import Path

import pytest

import executive.mission.runner
from executive.cli import main
from executive.contract.results import FailureReason
from executive.run_directory import RunDirectoryError
from executive.mission.runner import run_mission
from executive.mission.scenario import ScenarioError, load_scenario, open_knowledge, resolve
from executive.stop_signals import StopRequested
from fake_robot import fake_robot_factory
from knowledge.experience import ExperienceStore
from knowledge.maps import load_map
from tiny_world import clean_blackboard  # noqa: F401

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.fixture
def fake_drake(monkeypatch):
    """The CLI's default robot replaced by the fake, so `run` runs in a second."""
    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "scenario.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_tree_dumps_every_mission_tree_without_running(tmp_path, capsys):
    assert main(["tree", str(SCENARIOS / "cup_mission.yaml"), "--out", str(tmp_path)]) == 0
    dots = sorted(p.stem for p in tmp_path.glob("*.dot"))
    assert dots == ["go_to_with_elevator", "grasp_with_retry", "mission", "put_down_with_retry", "search"]
    assert "Known instances / visit in order" in (tmp_path / "mission.dot").read_text()
    if shutil.which("dot"):
        assert (tmp_path / "mission.png").stat().st_size > 0 and (tmp_path / "mission.svg").exists()
    assert "Search (try-in-order)" in (tmp_path / "mission.txt").read_text()


def test_run_cup_mission_writes_report_events_trees_and_camera(tmp_path, fake_drake, capsys):
    out = tmp_path / "run"
    assert main(["run", str(SCENARIOS / "cup_mission.yaml"), "--out", str(out), "--no-progress"]) == 0
    report = json.loads((out / "report.json").read_text())
    for key in ("success", "object", "found_in", "rooms_visited", "travel_distance", "elevator_rides", "sim_time",
                "wall_time", "ticks"):
        assert key in report
    assert report["success"] and report["object"] == "mug-f2-office" and report["found_in"] == "f2-office-michael"
    assert report["rooms_visited"] == ["f2-kitchen", "f2-office-michael"]
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    kinds = {e["kind"] for e in events}
    assert {"scenario", "status", "decision", "perception", "observation", "report"} <= kinds
    ranking = next(e for e in events if e.get("decision") == "ranking")
    assert ranking["candidates"][0]["name"] == "cup-f2-kitchen" and "expected_utility" in ranking["candidates"][0]
    assert (out / "trees" / "mission.dot").exists()
    assert (out / "trees" / "snapshots.txt").read_text().count("=== tick") > 5
    assert sorted(p.name for p in (out / "camera").glob("*.png")) == ["fake_001.png", "fake_002.png"]
    assert "delivered mug-f2-office" in capsys.readouterr().out
    belief = load_map(out / "semantic_map.owl")  # the robot's belief afterwards, saved as OWL
    assert len(belief.events_of("mug-f2-office")) > len(load_map().events_of("mug-f2-office"))


def test_missing_cup_fails_with_exit_1_and_a_report_of_what_was_tried(tmp_path, fake_drake, capsys):
    out = tmp_path / "run"
    assert main(["run", str(SCENARIOS / "cup_mission_missing.yaml"), "--out", str(out), "--no-progress"]) == 1
    report = json.loads((out / "report.json").read_text())
    assert not report["success"] and report["object"] is None
    assert [a["candidate"] for a in report["attempts"]] == ["cup-f2-kitchen", "mug-f2-office", "cup-f3-office"]
    assert report["failure"] == {
        "reason": "not found", "phase": "Search (known-instances)", "leaf": "", "candidate": "cup-f3-office",
        "detail": "searched 3 of 3 candidates (logo mismatch: cup-f2-kitchen, mug-f2-office; not detected: cup-f3-office)",
        "summary": "Search (known-instances): HasLogo(Cup, orbit) not found; searched 3 of 3 candidates "
                   "(logo mismatch: cup-f2-kitchen, mug-f2-office; not detected: cup-f3-office)"}
    assert [(a["outcome"], a["leaf"]) for a in report["attempts"]][-1] == ("not detected", "Known instances / perceive")


def test_no_known_instances_falls_back_to_commonsense(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "cup_mission_no_instances.yaml"), tmp_path,
                         robot_factory=fake_robot_factory, progress=False)
    assert report.success and report.found_in == "f2-kitchen"
    assert {a.strategy for a in report.attempts} == {"commonsense"}


def test_sandwich_mission_tries_the_own_kitchen_then_rides_to_the_restaurant(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "sandwich_mission.yaml"), tmp_path,
                         robot_factory=fake_robot_factory, progress=False)
    assert report.success and report.found_in == "f1-restaurant"
    assert report.rooms_visited == ["f3-lab-kitchen", "f1-restaurant"]
    assert report.attempts[-1].candidate == "f1-restaurant-counter-north"
    assert report.elevator_rides == 2


def test_strategy_option_overrides_the_scenario(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "cup_mission.yaml"), tmp_path, strategy="commonsense",
                         robot_factory=fake_robot_factory, progress=False)
    assert report.strategy == "commonsense" and {a.strategy for a in report.attempts} == {"commonsense"}


@pytest.mark.parametrize("text, where, what", [
    ("task: {object: Cup}\nstart: {place: f2-kitchen-counter-north}\nworld_objects:\n"
     "  - {name: c, class: Cup, on: tabel}\n", ":4:", "unknown furniture 'tabel'"),
    ("task: {object: Cup, owner: Zaphod}\nstart: {place: f2-kitchen-counter-north}\nworld_objects: []\n",
     ":1:", "unknown owner 'Zaphod'"),
    ("task: {object: Cup}\nstart: {floor: 9, x: 0, y: 0}\nworld_objects: []\n", ":2:", "unknown floor '9'"),
    ("task: {object: Cup}\nstart: {place: f2-kitchen-counter-north}\nworld_objects: []\nstrategy: random\n",
     ":4:", "unknown strategy 'random'"),
    ("task: {object: Cup}\nstart: [1, 2]\nworld_objects: []\n", ":2:", "'start' must be a mapping"),
    ("task: {object: Cup\n", ":2:", "not valid YAML"),
    ("task: {object: Unobtainium}\nstart: {place: f2-kitchen-counter-north}\nworld_objects: []\n",
     ":1:", "unknown object term 'Unobtainium'"),
])
def test_bad_scenario_is_one_line_naming_file_and_line_with_exit_2(tmp_path, capsys, text, where, what):
    path = write(tmp_path, text)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith(f"error: {path}{where}") and what in err
    assert not (tmp_path / "out" / "report.json").exists()


def test_removing_an_unknown_instance_names_it(tmp_path):
    path = write(tmp_path, "task: {object: Cup}\nstart: {place: f2-kitchen-counter-north}\nworld_objects: []\n"
                           "remove_instances:\n  - cup-nowhere\n")
    scenario = load_scenario(path)
    with pytest.raises(ScenarioError, match=r":5: unknown .*cup-nowhere"):
        resolve(scenario, open_knowledge(scenario))


def test_delivery_defaults_to_the_start_and_the_furniture_it_faces():
    scenario = load_scenario(SCENARIOS / "sandwich_mission.yaml")
    setup = resolve(scenario, open_knowledge(scenario))
    table = setup.kb.map.entity("f3-lab-kitchen-table")
    assert setup.delivery.stand == setup.start and setup.start.floor == 3
    assert setup.delivery.put_down == pytest.approx((table.pose.x, table.pose.y, table.pose.z + table.size.height / 2))
    sandwich = setup.world_objects[0]
    counter = setup.kb.map.entity("f1-restaurant-counter")
    assert sandwich.position == pytest.approx((counter.pose.x, counter.pose.y,
                                               counter.pose.z + counter.size.height / 2))


def test_exhausted_budget_stops_the_mission_cancels_the_action_and_reports_it(tmp_path):
    text = (SCENARIOS / "cup_mission.yaml").read_text(encoding="utf-8") + "budgets: {max_ticks: 3}\n"
    robots = []

    def slow_fake(setup, out_dir, meshcat):
        robot = fake_robot_factory(setup, out_dir, meshcat)
        robot.steps = 10
        robots.append(robot)
        return robot

    report = run_mission(load_scenario(write(tmp_path, text)), tmp_path / "out", robot_factory=slow_fake,
                         progress=False)
    assert not report.success and report.ticks == 3
    assert report.failure.reason is FailureReason.BUDGET_EXHAUSTED
    assert report.failure.summary.startswith("budget exhausted after 3 ticks")
    assert robots[0].cancelled == ["navigate_to"]
    assert json.loads((tmp_path / "out" / "report.json").read_text())["failure"] == report.failure.to_json()


@pytest.mark.shared_data
def test_cup_search_on_the_papers_eng2_map_with_omics_commonsense(tmp_path, eng2_map_path, omics_2011_path):
    """The paper's cup experiment on its own map: the known cups carry no logo; both are looked at from the place
    generated in front of the sink unit they stand on (its top is where the map's objects in it rest), the
    first has another logo."""
    scenario_text = (
        f"map: {eng2_map_path}\ncommonsense: {omics_2011_path}\n"
        "task: {object: Cup, logo: orbit}\n"
        "start: {place: eng2-7f-room73B2-table-front}\n"
        "world_objects:\n"
        "  - {name: other-cup, class: Cup, logo: chevron, position: [0.6, 10.2, 20.832]}\n"
        "  - {name: wanted-cup, class: Cup, logo: orbit, position: [0.5, 8.6673, 20.832]}\n")
    scenario = load_scenario(write(tmp_path, scenario_text))
    report = run_mission(scenario, tmp_path / "out", robot_factory=fake_robot_factory, progress=False)
    assert report.success and report.found_in == "eng2-7f-73b2"
    assert [(a.candidate, a.outcome) for a in report.attempts] == [
        ("room73b2-cup", "logo mismatch"), ("room73b2-mug-cup", "found")]
    events = [json.loads(line) for line in (tmp_path / "out" / "events.jsonl").read_text().splitlines()]
    ranking = next(e for e in events if e.get("decision") == "ranking")
    assert [row["place"] for row in ranking["candidates"]] == ["room73b2-kitchen-east"] * 2


def test_meshcat_refused_by_the_network_setting_is_bad_input(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("DRAKE_ALLOW_NETWORK", "none")
    args = ["run", str(SCENARIOS / "cup_mission.yaml"), "--out", str(tmp_path), "--meshcat", "--no-progress"]
    assert main(args) == 2
    assert "DRAKE_ALLOW_NETWORK=meshcat" in capsys.readouterr().err
    assert not (tmp_path / "report.json").exists()


def test_a_second_run_into_the_same_directory_leaves_nothing_stale_but_keeps_the_experience(tmp_path):
    scenario = load_scenario(SCENARIOS / "cup_mission.yaml")
    run_mission(scenario, tmp_path, robot_factory=fake_robot_factory, progress=False)
    stale = tmp_path / "camera" / "old.png"
    stale.write_bytes(b"")
    report = run_mission(scenario, tmp_path, robot_factory=fake_robot_factory, progress=False)
    assert report.success and not stale.exists()
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    assert [e["kind"] for e in events].count("scenario") == 1
    with ExperienceStore(tmp_path / "experience.sqlite") as store:
        # two known cups seen per run, and the second time where they were: they stayed, no new Pexp draws
        assert len(store.instance_sightings("Kestrel Hall")) == 4 and store.observation_count() == 2


def test_a_crashing_robot_still_leaves_a_report_naming_the_error(tmp_path):
    def crashing_fake(setup, out_dir, meshcat):
        robot = fake_robot_factory(setup, out_dir, meshcat)

        def broken_elevator(to_floor, goal=None):
            raise RuntimeError("the simulated car left its shaft")
        robot.use_elevator = broken_elevator
        return robot

    report = run_mission(load_scenario(SCENARIOS / "cup_mission_permuted.yaml"), tmp_path, robot_factory=crashing_fake,
                         progress=False)
    assert not report.success
    assert report.failure.reason is FailureReason.ERROR
    assert report.failure.detail == "RuntimeError: the simulated car left its shaft"
    assert json.loads((tmp_path / "report.json").read_text())["failure"] == report.failure.to_json()


def test_the_event_log_holds_the_robots_path(tmp_path):
    def slow_fake(setup, out_dir, meshcat):
        robot = fake_robot_factory(setup, out_dir, meshcat)
        robot.steps = 20  # drives take many ticks without a status change, as in the simulation
        return robot

    run_mission(load_scenario(SCENARIOS / "cup_mission.yaml"), tmp_path, robot_factory=slow_fake, progress=False)
    events = [json.loads(line) for line in (tmp_path / "events.jsonl").read_text().splitlines()]
    poses = [e["robot"] for e in events if e["kind"] == "pose"]
    assert len(poses) > 10
    steps = [math.hypot(b["x"] - a["x"], b["y"] - a["y"]) for a, b in zip(poses, poses[1:])]
    assert min(steps) >= 0.5 and max(steps) < 2.0  # one sample per half metre or so, none missing


def test_permuted_cups_send_the_robot_upstairs_for_the_last_known_cup(tmp_path):
    report = run_mission(load_scenario(SCENARIOS / "cup_mission_permuted.yaml"), tmp_path,
                         robot_factory=fake_robot_factory, progress=False)
    assert report.success and report.object == "cup-f3-office" and report.found_in == "f3-office-2"
    assert [a.outcome for a in report.attempts] == ["logo mismatch", "logo mismatch", "found"]
    assert report.elevator_rides == 2  # up to floor 3 and back down to the kitchen on floor 2


def test_a_directory_that_holds_no_earlier_run_is_refused_and_keeps_its_files(tmp_path):
    mine = tmp_path / "camera" / "holiday.png"
    mine.parent.mkdir()
    mine.write_bytes(b"")
    with pytest.raises(RunDirectoryError, match="not empty and not a run directory"):
        run_mission(load_scenario(SCENARIOS / "cup_mission.yaml"), tmp_path, robot_factory=fake_robot_factory,
                    progress=False)
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == [Path("camera"), Path("camera/holiday.png")]


def test_a_mission_reads_nothing_an_earlier_mission_in_the_process_left_on_the_blackboard(tmp_path):
    assert run_mission(load_scenario(SCENARIOS / "cup_mission.yaml"), tmp_path / "first",
                       robot_factory=fake_robot_factory, progress=False).success
    text = (SCENARIOS / "cup_mission.yaml").read_text(encoding="utf-8") + "budgets: {max_ticks: 0}\n"
    report = run_mission(load_scenario(write(tmp_path, text)), tmp_path / "second", robot_factory=fake_robot_factory,
                         progress=False)
    assert not report.success and report.ticks == 0
    assert report.description is None and report.attempts == [] and report.rooms_visited == []


def test_the_failure_summary_says_which_candidates_were_never_reached_and_why(tmp_path):
    def stuck_fake(setup, out_dir, meshcat):
        robot = fake_robot_factory(setup, out_dir, meshcat)
        robot.fail_next("navigate_to", FailureReason.NO_PATH, times=1000)
        return robot

    report = run_mission(load_scenario(SCENARIOS / "cup_mission_missing.yaml"), tmp_path, robot_factory=stuck_fake,
                         progress=False)
    assert report.failure.summary.startswith("Search (known-instances): HasLogo(Cup, orbit) not found; searched 0 of 3 "
                                     "candidates; not reached 3 (no path 3, e.g. cup-f2-kitchen")


def test_a_signal_during_a_tick_stops_the_mission_between_ticks_with_a_report(tmp_path):
    robots = []

    def signalling_fake(setup, out_dir, meshcat):
        robot = fake_robot_factory(setup, out_dir, meshcat)
        robot.steps = 10
        drive = robot.navigate_to

        def navigate_to(goal):
            os.kill(os.getpid(), signal.SIGTERM)  # arrives while a leaf is ticking
            return drive(goal)
        robot.navigate_to = navigate_to
        robots.append(robot)
        return robot

    with pytest.raises(StopRequested) as stopped:
        run_mission(load_scenario(SCENARIOS / "cup_mission.yaml"), tmp_path, robot_factory=signalling_fake,
                    progress=False)
    assert stopped.value.exit_code == 143 and str(tmp_path / "report.json") in str(stopped.value)
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["failure"]["reason"] == "terminated" and report["ticks"] >= 1
    assert robots[0].cancelled == ["navigate_to"]  # the running drive was cancelled, not left behind
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # the runner's handlers are gone again


def test_tree_dumps_replace_their_own_earlier_dumps_only(tmp_path, capsys):
    assert main(["tree", str(SCENARIOS / "cup_mission.yaml"), "--out", str(tmp_path)]) == 0
    (tmp_path / "mission.dot").write_text("stale")
    assert main(["tree", str(SCENARIOS / "cup_mission.yaml"), "--out", str(tmp_path)]) == 0
    assert (tmp_path / "mission.dot").read_text().startswith("digraph")


def test_run_hands_the_transit_mode_to_the_robot_and_the_report_says_how_it_was_simulated(tmp_path, monkeypatch):
    """`run --transit faithful`: the robot factory gets the mode with the mission's set-up, and report.json records
    what the robot says of its simulation; without the option, the default (kinematic)."""
    seen = []

    def factory(setup, out_dir, meshcat):
        seen.append(setup.transit)
        robot = fake_robot_factory(setup, out_dir, meshcat)
        monkeypatch.setattr(robot, "simulation", lambda: {"transit": setup.transit}, raising=False)
        return robot

    monkeypatch.setattr(executive.mission.runner, "drake_robot", factory)
    out = tmp_path / "run"
    assert main(["run", str(SCENARIOS / "cup_mission.yaml"), "--out", str(out), "--no-progress",
                 "--transit", "faithful"]) == 0
    assert seen == ["faithful"]
    assert json.loads((out / "report.json").read_text())["simulation"] == {"transit": "faithful"}
    assert main(["run", str(SCENARIOS / "cup_mission.yaml"), "--out", str(out), "--no-progress"]) == 0
    assert seen[-1] == "kinematic"
