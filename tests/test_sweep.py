"""The placement sweep (`python -m executive sweep`): its options, its outputs, its independence from the number
of workers, crash isolation; the plumbing with the fake robot, and a small sweep in Drake."""
from __future__ import annotations

import json
import os
import signal
import shutil
from pathlib import Path

import pytest
import yaml

from executive.cli import main
from executive.commands.sweep import settings_from
from executive.cli import build_parser
from executive.batch.outcomes import CRASH, DELIVERED, OUTCOMES
from executive.batch.sweep import DRAWN_TREES, SweepSettings, run_sweep, sample_directory
from executive.contract.profile import summed
from fake_robot import fake_robot_factory
from knowledge.maps import load_map
from knowledge.placement import PlacementSampler
from tests.drake_helpers import run_executive

CUP_GRASP, APPROACH = 0.065, 0.10


@pytest.mark.parametrize("args, message", [
    (["--samples", "0"], "--samples must be at least 1, got 0"),
    (["--samples", "2", "--workers", "0"], "--workers must be at least 1, got 0"),
    (["--samples", "2", "--seed", "-1"], "--seed must be a non-negative integer, got -1"),
    (["--samples", "2", "--max-sim-time", "0"], "--max-sim-time must be a positive number of seconds, got 0"),
    (["--samples", "2", "--object", "flux capacitor"], "unknown object term 'flux capacitor'"),
    (["--samples", "2", "--object", "Knife"], "--object Knife: the simulation has no model of Knife"),
    (["--samples", "2", "--map", "no/such/building.yaml"], "no/such/building.yaml"),
    (["--samples", "2", "--commonsense", "no/such/table.csv"], "no/such/table.csv"),
    (["--samples", "2", "--logo", "zigzag"], "--logo zigzag: no such logo (known: chevron, orbit, stripes)"),
    (["--samples", "2", "--object", "Sandwich", "--logo", "orbit"], "--logo orbit: objects of Sandwich wear no logo"),
    (["--samples", "2", "--clutter", "-1"], "--clutter must be a non-negative number of objects, got -1"),
])
def test_bad_options_are_one_line_with_exit_code_2(tmp_path, capsys, args, message):
    options = {"--object": "Cup", "--out": str(tmp_path / "out")}
    for key, value in zip(args[::2], args[1::2]):
        options[key] = value
    assert main(["sweep", *[part for item in options.items() for part in item]]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and message in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("args, message", [
    (["--object", "Cup"], "the following arguments are required: --samples"),
    (["--object", "Cup", "--samples", "many"], "argument --samples: invalid int value: 'many'"),
    (["--object", "Cup", "--samples", "2", "--order", "fastest"], "argument --order: invalid choice: 'fastest'"),
    (["--object", "Cup", "--samples", "2", "--transit", "teleport"], "argument --transit: invalid choice: 'teleport'"),
])
def test_options_argparse_refuses_are_one_line_too(tmp_path, capsys, args, message):
    assert main(["sweep", *args, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err


def test_a_map_without_reachable_tops_is_bad_input(tmp_path, capsys):
    building = tmp_path / "bare.yaml"
    building.write_text(yaml.safe_dump({"name": "bare", "levels": [{"name": "g", "floor_number": 1, "rooms": [
        {"name": "hall", "types": ["Hallway"], "at": [5, 5], "size": [10, 4]}]}]}))
    assert main(["sweep", "--object", "Cup", "--samples", "1", "--map", str(building), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"--map {building}: bare: no support furniture" in err


def test_out_must_be_a_directory(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("")
    assert main(["sweep", "--object", "Cup", "--samples", "1", "--out", str(target)]) == 2
    assert "exists and is not a directory" in capsys.readouterr().err


def test_a_term_names_the_modelled_class(tmp_path):
    args = build_parser(["sweep"]).parse_args(["sweep", "--object", "cup", "--samples", "1", "--out", str(tmp_path)])
    settings, _, _ = settings_from(args)
    assert settings.object_class == "Cup"


def _sweep(tmp_path: Path, workers: int, samples: int = 3, robot_factory=fake_robot_factory):
    semantic_map = load_map()
    settings = SweepSettings("Cup", samples, 7, tmp_path / f"sweep-{workers}", workers=workers, order="oracle")
    return run_sweep(settings, semantic_map, PlacementSampler(semantic_map, CUP_GRASP, APPROACH),
                     robot_factory=robot_factory), settings


def test_a_sweep_writes_scenarios_runs_results_and_pictures_whatever_the_workers(tmp_path):
    """With the fake robot (the plumbing, not a claim about the robot): the same samples and outcomes with
    one worker and with two, a scenario and a run per sample, sweep.json and a picture per floor."""
    one, settings = _sweep(tmp_path, 1)
    two, _ = _sweep(tmp_path, 2)
    strip = ("wall_time", "wall_profile", "run_dir")
    assert [{k: v for k, v in vars(r).items() if k not in strip} for r in one.results] == \
        [{k: v for k, v in vars(r).items() if k not in strip} for r in two.results]
    summary = json.loads((settings.out_dir / "sweep.json").read_text())
    for key in ("samples", "delivered", "delivery_rate", "outcomes", "missions_per_hour", "wall_profile", "results"):
        assert key in summary
    assert summary["wall_profile"] == summed(r["wall_profile"] for r in summary["results"])  # each sample's, added
    assert "world building" in summary["wall_profile"]  # the fake robot's is under a millisecond: it may round to 0
    assert summary["samples"] == 3 and set(summary["outcomes"]) == set(OUTCOMES)
    assert sum(summary["outcomes"].values()) == 3
    assert summary["delivered"] == summary["outcomes"][DELIVERED] == 3  # the fake sees and reaches everything
    first = summary["results"][0]
    for key in ("sample", "object", "start", "delivery", "outcome", "failure", "travel_distance", "sim_time",
                "wall_time", "wall_profile", "run_dir"):
        assert key in first
    run = sample_directory(settings.out_dir, 0)
    assert first["run_dir"] == str(run) and (run / "report.json").is_file()
    if shutil.which("dot"):  # the trees drawn once, for every sample
        drawn = {p.read_bytes() for p in (settings.out_dir / DRAWN_TREES).iterdir()}
        assert {p.read_bytes() for p in (run / "trees").glob("*.png")} <= drawn
    assert (settings.out_dir / "logs" / f"{run.name}.log").is_file()
    scenario = yaml.safe_load((settings.out_dir / "scenarios" / f"{run.name}.yaml").read_text())
    assert scenario["remove_instances"] == "all" and scenario["order"] == "oracle"
    assert scenario["world_objects"][0]["on"] == first["object"]["furniture"]
    assert scenario["world_objects"][0]["at"] == first["object"]["at"]
    assert scenario["deliver"]["on"] == first["delivery"]["furniture"]
    for floor in (1, 2, 3):
        assert (settings.out_dir / f"floor-{floor}.png").stat().st_size > 0


def _dies(setup, out_dir, meshcat):
    os.kill(os.getpid(), signal.SIGKILL)


def test_a_mission_that_kills_its_process_is_a_crash_and_the_sweep_goes_on(tmp_path):
    summary, _ = _sweep(tmp_path, 2, samples=2, robot_factory=_dies)
    assert [r.outcome for r in summary.results] == [CRASH, CRASH]
    assert "killed by signal 9" in summary.results[0].cause
    assert summary.outcomes[CRASH] == 2 and summary.delivered == 0


@pytest.mark.drake
def test_a_small_sweep_in_drake(tmp_path):
    """Two samples on the default building, each mission cut at 90 s of simulated time (a whole search of
    the building takes half an hour): the sweep runs them in Drake, classifies and draws them."""
    out = tmp_path / "sweep"
    command = run_executive("sweep", "--object", "Cup", "--samples", "2", "--seed", "0", "--order", "oracle",
                            "--max-sim-time", "90", "--workers", "2", "--out", str(out))
    assert command.returncode == 0, command.stderr
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["samples"] == 2 and sum(summary["outcomes"].values()) == 2
    for result in summary["results"]:
        assert result["outcome"] in OUTCOMES and result["outcome"] != CRASH, result["cause"]
        assert 0 < result["sim_time"] <= 90 + 5  # the budget is checked between ticks
        report = json.loads((Path(result["run_dir"]) / "report.json").read_text())
        assert report["success"] == (result["outcome"] == DELIVERED)
        scenario = out / "scenarios" / f"{Path(result['run_dir']).name}.yaml"
        assert yaml.safe_load(scenario.read_text())["budgets"] == {"max_sim_time": 90.0}
    assert all((out / f"floor-{floor}.png").stat().st_size > 0 for floor in (1, 2, 3))
    assert "of 2 delivered" in command.stdout


def clutter_sweep(tmp_path: Path, logo: str | None, clutter: int = 3) -> SweepSettings:
    argv = ["sweep", "--object", "Cup", "--samples", "12", "--seed", "0", "--clutter", str(clutter),
            *(["--logo", logo] if logo else []), "--out", str(tmp_path)]
    return settings_from(build_parser(argv).parse_args(argv))


def test_clutter_stands_on_the_sought_objects_top_apart_from_it_reproducibly_and_the_draws_stay_those_without(tmp_path):
    """--clutter N: N other objects on the same top (fewer where it has no room), of classes a Cup query neither
    accepts nor is accepted by (no mug: a mug is a cup), clear of the sought cup; the first partly hides it from the
    stance that reaches it where the top has room; the same seed draws the same clutter; the sought object, the start
    and the delivery are those the sweep without clutter draws; with --logo the task and the cup wear it, and cups
    wearing the other logos are among the clutter."""
    import math

    from executive.batch.sweep import sample_tasks
    from executive.drake.object_classes import CLASSES

    settings, kb, sampler = clutter_sweep(tmp_path / "a", None)
    tasks = sample_tasks(settings, kb.map, sampler)
    plain_settings, _, _ = clutter_sweep(tmp_path / "b", None, clutter=0)
    plain = sample_tasks(plain_settings, kb.map, sampler)
    assert [t.inputs["object"] for t in tasks] == [t.inputs["object"] for t in plain]
    assert [t.inputs["clutter"] for t in plain] == [[]] * 12
    assert [t.inputs["clutter"] for t in tasks] == [t.inputs["clutter"] for t in sample_tasks(settings, kb.map, sampler)]
    hiding = 0
    for task in tasks:
        sought, clutter = task.inputs["object"], task.inputs["clutter"]
        assert 1 <= len(clutter) <= 3
        assert {c["class"] for c in clutter} <= set(CLASSES) - {"Cup", "DrinkingMug"}
        document = yaml.safe_load(task.scenario)
        assert document["world_objects"][1:] == clutter and "logo" not in document["task"]
        for item in clutter:
            assert item["on"] == sought["furniture"]
            gap = math.dist(item["at"], sought["at"]) - CLASSES["Cup"].extent.radius - CLASSES[item["class"]].extent.radius
            assert gap >= 0.02 - 1e-3
        hiding += gap_of_first(clutter[0], sought) < 0.03
    assert hiding >= 4, "the first clutter object stands right beside the sought one where the top has room"

    settings, kb, sampler = clutter_sweep(tmp_path / "c", "stripes")
    tasks = sample_tasks(settings, kb.map, sampler)
    document = yaml.safe_load(tasks[0].scenario)
    assert document["task"]["logo"] == "stripes" and document["world_objects"][0]["logo"] == "stripes"
    assert {c.get("logo") for t in tasks for c in t.inputs["clutter"] if c["class"] == "Cup"} == {"orbit", "chevron"}


def gap_of_first(item: dict, sought: dict) -> float:
    import math

    from executive.drake.object_classes import CLASSES

    return math.dist(item["at"], sought["at"]) - CLASSES["Cup"].extent.radius - CLASSES[item["class"]].extent.radius


def test_the_transit_mode_is_a_sweep_option_handed_to_every_samples_mission(tmp_path):
    """A resumed sweep must run as it was begun (the options), each sample's mission runs with the mode (kinematic
    unless asked), and a faithful sweep keeps the options campaigns stored before kinematic became the default."""
    from executive.batch.sweep import sample_tasks

    argv = ["sweep", "--object", "Cup", "--samples", "2", "--out", str(tmp_path / "sweep")]
    settings, kb, sampler = settings_from(build_parser(["sweep"]).parse_args(argv))
    assert settings.options()["--transit"] == "kinematic"
    assert [task.mission.keywords["transit"] for task in sample_tasks(settings, kb.map, sampler)] == ["kinematic"] * 2
    faithful, _, _ = settings_from(build_parser(["sweep"]).parse_args([*argv, "--transit", "faithful"]))
    assert faithful.transit == "faithful" and "--transit" not in faithful.options()


def test_with_search_insides_samples_inside_containers_are_scenarios_that_put_the_object_there(tmp_path):
    """`sweep --search-insides`: an object drawn on a shelf inside a container is `in:` that inside on that shelf in
    its scenario, which searches the insides and is classified by whether the robot visited the inside."""
    from executive.batch.sweep import sample_tasks
    from executive.mission.scenario import load_scenario, resolve

    building = Path(__file__).resolve().parent / "data" / "container_kitchen.yaml"
    args = build_parser(["sweep"]).parse_args(["sweep", "--object", "Cup", "--samples", "30", "--map", str(building),
                                               "--search-insides", "--out", str(tmp_path / "sweep")])
    settings, kb, sampler = settings_from(args)
    assert settings.search_insides and settings.options()["--search-insides"]
    tasks = sample_tasks(settings, kb.map, sampler)
    inside = [t for t in tasks if "inside" in t.inputs["object"]]
    assert inside and len(inside) < len(tasks)
    for task in inside[:3]:
        document = yaml.safe_load(task.scenario)
        node = document["world_objects"][0]
        assert document["search_insides"] is True and "on" not in node
        assert node["in"] == task.inputs["object"]["inside"] and node["shelf"] == task.inputs["object"]["shelf"]
        path = tmp_path / f"{task.key}.yaml"
        path.write_text(task.scenario, encoding="utf-8")
        resolved = resolve(load_scenario(path), kb)
        placed = next(o for o in resolved.world_objects if o.name == "sought-object")
        assert placed.position == pytest.approx(task.inputs["object"]["position"], abs=1e-3)
        assert task.mission.keywords["object_places"] == (node["in"],)
    plain = build_parser(["sweep"]).parse_args(["sweep", "--object", "Cup", "--samples", "30", "--map", str(building),
                                                "--out", str(tmp_path / "plain")])
    settings, kb, sampler = settings_from(plain)
    assert not any("inside" in t.inputs["object"] for t in sample_tasks(settings, kb.map, sampler))


def test_a_stopped_sweep_is_published_from_its_finished_samples(tmp_path):
    """scripts/publish_sweep.py on a sweep without sweep.json (stopped before its end): the summary rebuilt from the
    campaign's records, marked partial, with the samples' wall profiles added as a finished sweep's are."""
    import importlib.util

    _, settings = _sweep(tmp_path, 1, samples=1)
    out = settings.out_dir
    (out / "sweep.json").unlink()
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["command"] = f"python -m executive sweep --object Cup --samples 5 --seed 7 --workers 1 --out {out}"
    (out / "manifest.json").write_text(json.dumps(manifest))
    spec = importlib.util.spec_from_file_location("publish_sweep", Path(__file__).resolve().parents[1] / "scripts"
                                                  / "publish_sweep.py")
    publish = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(publish)
    assert publish.main([str(out), str(tmp_path / "published")]) == 0
    summary = json.loads((tmp_path / "published" / "sweep.json").read_text())
    assert summary["partial"] and summary["samples"] == 1 and summary["samples_planned"] == 5
    assert summary["wall_profile"] == summed(r["wall_profile"] for r in summary["results"])
    assert all("run_dir" not in r for r in summary["results"])
