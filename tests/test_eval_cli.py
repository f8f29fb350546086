"""`python -m executive eval` and `plot` as a user runs them: output, reproducibility, bad input."""
from __future__ import annotations

import json

import pytest
from fake_robot import fake_robot_factory

import executive.mission.runner
from executive.cli import main
from knowledge.search_strategies import STRATEGY_NAMES

DEFAULT_START = ["--robot-floor", "3", "--robot-xy", "3.75,3.5"]
JSON_KEYS = {"strategy", "success_rate", "mean_cost", "median_cost", "mean_visits", "ratio_to_oracle",
             "expected_cost"}


def run_json(capsys, *args: str) -> list[dict]:
    assert main(["eval", *args, "--format", "json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_lists_every_strategy_and_optimal_has_the_least_expected_cost(capsys):
    rows = run_json(capsys, "--object", "Cup", *DEFAULT_START, "--trials", "300")
    assert [row["strategy"] for row in rows] == list(STRATEGY_NAMES)
    assert all(set(row) == JSON_KEYS for row in rows)
    by_name = {row["strategy"]: row for row in rows}
    searchers = [name for name in STRATEGY_NAMES if name != "oracle"]
    assert all(by_name["optimal"]["expected_cost"] <= by_name[name]["expected_cost"] + 1e-9 for name in searchers)
    assert by_name["oracle"]["ratio_to_oracle"] == 1.0 and by_name["oracle"]["mean_visits"] == 1.0


def test_same_seed_same_figures_whatever_the_worker_count(capsys):
    args = ["--object", "Sandwich", *DEFAULT_START, "--trials", "400", "--strategies", "paper-eu,optimal"]
    first = run_json(capsys, *args, "--seed", "5", "--workers", "1")
    again = run_json(capsys, *args, "--seed", "5", "--workers", "2")
    other = run_json(capsys, *args, "--seed", "6")
    assert first == again
    assert [row["mean_cost"] for row in first] != [row["mean_cost"] for row in other]


def test_table_names_the_run_and_the_budget(capsys):
    assert main(["eval", "--object", "mug", *DEFAULT_START, "--trials", "50", "--truth", "belief",
                 "--strategies", "nearest,optimal", "--budget", "100"]) == 0
    out = capsys.readouterr().out
    assert "Kestrel Hall: Cup from floor 3" in out and "budget of 100.00" in out
    assert out.splitlines()[1].split()[:3] == ["strategy", "success", "mean"]
    assert [line.split()[0] for line in out.splitlines()[3:]] == ["nearest", "optimal"]


def test_learning_reports_regret_and_continues_from_the_persisted_experience(capsys, tmp_path):
    store = tmp_path / "exp.sqlite"
    args = ["eval", "--object", "Cup", *DEFAULT_START, "--experience", str(store), "--format", "json"]
    assert main([*args, "--learn", "12"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert [p["trial"] for p in first] == list(range(13))  # the plans after 0, 1, ..., 12 missions
    assert set(first[0]["costs"]) == {"optimal", "paper-eu", "nearest"}
    bound = first[0]["truth_optimal_cost"]
    assert all(p["truth_optimal_cost"] == bound for p in first)
    for point in first:
        assert point["regret"] == pytest.approx({name: cost / bound for name, cost in point["true_expected_costs"].items()})
    assert main([*args, "--learn", "3"]) == 0
    second = json.loads(capsys.readouterr().out)
    assert [p["trial"] for p in second] == [12, 13, 14, 15]
    assert second[0]["true_expected_costs"] == first[-1]["true_expected_costs"]  # the same store, the same plan
    assert second[0]["experience_weight"] > first[0]["experience_weight"]
    assert main([*args, "--learn", "2", "--format", "table"]) == 0
    table = capsys.readouterr().out
    assert f"optimal order on the truth: expected cost {bound:.2f}" in table and "optimal regret" in table


def test_learning_with_moving_objects_asks_for_one_each_mission_and_measures_each_moments_truth(capsys, tmp_path):
    store = tmp_path / "exp.sqlite"
    args = ["eval", "--object", "Cup", *DEFAULT_START, "--experience", str(store), "--moving", "--objects", "2",
            "--mission-interval", "3"]
    assert main([*args, "--learn", "3", "--format", "json"]) == 0
    points = json.loads(capsys.readouterr().out)
    assert set(points[0]["costs"]) == {"belief", "try-in-order", "optimal", "nearest"}
    assert {p["target"] for p in points} <= {"moving-cup-1", "moving-cup-2"}
    assert all(b["time"] > a["time"] for a, b in zip(points, points[1:]))
    assert points[0]["still_there"] is None and any(p["still_there"] is not None for p in points[1:])
    assert main([*args, "--learn", "1"]) == 0
    table = capsys.readouterr().out
    assert table.startswith("2 objects that move 0.125 times an hour each, a mission every 3 h")
    assert "belief regret" in table


@pytest.mark.parametrize("args, message", [
    (["--object", "Cup", *DEFAULT_START, "--moving"], "--moving is for --learn N"),
    (["--object", "Cup", *DEFAULT_START, "--learn", "2", "--objects", "2"], "--objects is for --learn --moving"),
    (["--object", "Cup", *DEFAULT_START, "--learn", "2", "--moving", "--objects", "0"], "--objects must be at least 1"),
    (["--object", "Cup", *DEFAULT_START, "--learn", "2", "--moving", "--mission-interval", "0"],
     "--mission-interval must be positive"),
    (["--object", "Cup", *DEFAULT_START, "--strategies", "belief"], "--strategies belief is for --learn"),
])
def test_moving_options_out_of_place_are_refused_before_anything_is_written(capsys, tmp_path, args, message):
    store = tmp_path / "exp.sqlite"
    assert main(["eval", *args, "--experience", str(store)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and not store.exists()


@pytest.mark.parametrize("args, message", [
    (["--object", "Cupp", *DEFAULT_START], "unknown object term 'Cupp'"),
    (["--object", "Cup", "--robot-floor", "9", "--robot-xy", "1,1"], "unknown floor '9'"),
    (["--object", "Cup", *DEFAULT_START, "--truth", "missing.yaml"], "missing.yaml: no such truth file"),
    (["--object", "Cup", *DEFAULT_START, "--trials", "0"], "--trials must be at least 1"),
    (["--object", "Cup", *DEFAULT_START, "--learn", "5"], "--learn needs --experience FILE"),
    (["--object", "Cup", "--robot-floor", "3", "--robot-xy", "1,2,3"], "--robot-xy needs two numbers"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, args, message):
    assert main(["eval", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_bad_truth_line_is_named(capsys, tmp_path):
    truth = tmp_path / "truth.yaml"
    truth.write_text("f3-lab-kitchen: 1\nf9-attic: 2\n")
    assert main(["eval", "--object", "Cup", *DEFAULT_START, "--truth", str(truth)]) == 2
    assert f"{truth}:2: 'f9-attic' is no reachable place or room" in capsys.readouterr().err


def test_unknown_strategy_is_refused_by_the_parser(capsys):
    assert main(["eval", "--object", "Cup", *DEFAULT_START, "--strategies", "nearest,fastest"]) == 2
    err = capsys.readouterr().err
    assert "unknown strategy 'fastest'" in err and len(err.strip().splitlines()) == 1


def test_plots_are_written_as_png(capsys, tmp_path):
    heatmap = tmp_path / "heat.png"
    assert main(["plot", "heatmap", "--from-room", "f3-lab-kitchen", "--out", str(heatmap)]) == 0
    strategies = tmp_path / "strategies.png"
    assert main(["plot", "strategies", "--object", "Cup", *DEFAULT_START, "--trials", "100",
                 "--out", str(strategies)]) == 0
    learning = tmp_path / "learning.png"
    assert main(["plot", "learning", "--object", "Cup", *DEFAULT_START, "--experience", str(tmp_path / "e.db"),
                 "--learn", "12", "--out", str(learning)]) == 0
    for path in (heatmap, strategies, learning):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
    assert main(["plot", "heatmap", "--from-room", "f3-nowhere", "--out", str(heatmap)]) == 2
    assert "unknown individual 'f3-nowhere'" in capsys.readouterr().err


def test_eng2_with_the_omics_table(capsys, eng2_map_path, omics_2011_path):
    rows = run_json(capsys, "--map", str(eng2_map_path), "--commonsense", str(omics_2011_path), "--object", "Cup",
                    "--robot-floor", "7", "--robot-xy", "0,0", "--trials", "300", "--truth", "belief")
    by_name = {row["strategy"]: row for row in rows}
    assert all(by_name["optimal"]["expected_cost"] <= row["expected_cost"] + 1e-9
               for name, row in by_name.items() if name != "oracle")
    assert by_name["optimal"]["expected_cost"] < by_name["paper-eu"]["expected_cost"]


def test_sim_runs_missions_and_reports_the_same_figures(capsys, tmp_path, monkeypatch):
    """--sim plumbing on the tests' fake robot (the Drake run is the same code with the real robot)."""
    monkeypatch.setattr(executive.mission.runner, "drake_robot", fake_robot_factory)
    rows = run_json(capsys, "--object", "Cup", *DEFAULT_START, "--trials", "50", "--sim", "2", "--workers", "1",
                    "--sim-out", str(tmp_path), "--strategies", "paper-eu,optimal,oracle")
    simulated = [row for row in rows if row.get("source") == "simulation"]
    model = {row["strategy"]: row for row in rows if "source" not in row}
    # every strategy the tree executes is simulated, with its own order (the oracle straight to the object)
    assert [row["strategy"] for row in simulated] == ["paper-eu", "optimal", "oracle"]
    assert all(row["trials"] == 2 for row in simulated)
    assert simulated[0]["success_rate"] >= 0 and simulated[0]["mean_cost"] > 0
    for row in simulated:
        assert row["expected_cost"] == model[row["strategy"]]["expected_cost"]
    sim = {row["strategy"]: row for row in simulated}
    assert sim["oracle"]["mean_visits"] == 1.0 and sim["oracle"]["mean_cost"] <= sim["paper-eu"]["mean_cost"]
    scenarios = sorted((tmp_path / "scenarios").glob("trial-*.yaml"))
    assert [p.stem for p in scenarios] == [f"trial-{t:04d}-{s}" for t in (0, 1) for s in ("optimal", "oracle", "paper-eu")]
    orders = [json.loads(line).get("order") for line in (tmp_path / "trial-0000-optimal" / "events.jsonl")
              .read_text().splitlines() if '"search order"' in line]
    assert orders and set(orders) == {"optimal"}
    assert all((tmp_path / p.stem / "report.json").is_file() for p in scenarios)
    assert main(["eval", "--object", "Cup", *DEFAULT_START, "--trials", "5", "--sim", "9"]) == 2
    assert "--sim must be between 1 and --trials (5)" in capsys.readouterr().err


def test_sim_runs_its_missions_with_the_transit_mode_asked_for(capsys, tmp_path, monkeypatch):
    def factory(setup, out_dir, meshcat):
        robot = fake_robot_factory(setup, out_dir, meshcat)
        robot.simulation = lambda: {"transit": setup.transit}  # what a Drake robot reports of its simulation
        return robot

    monkeypatch.setattr(executive.mission.runner, "drake_robot", factory)
    run_json(capsys, "--object", "Cup", *DEFAULT_START, "--trials", "20", "--sim", "1", "--workers", "1",
             "--sim-out", str(tmp_path), "--strategies", "paper-eu", "--transit", "kinematic")
    reports = list(tmp_path.glob("trial-*/report.json"))
    assert reports and all(json.loads(p.read_text())["simulation"] == {"transit": "kinematic"} for p in reports)
