"""Inspection times measured in the simulation: the Drake robot opens, looks in and closes one container of each kind,
and the simulated seconds of its opening and its closing are written to knowledge/data/inspection_times.json, the
figures the utility and the planners count (knowledge.robot_profile.INSPECTION_MEASURED; a kind not measured keeps
the time knowledge.opening.derived_inspection works out from the joints' speed limits).

    DRAKE_ALLOW_NETWORK=none .venv/bin/python benchmarks/bench_inspection.py [--building FILE] [--out FILE]

The kinds are a hinged door (a cupboard's: it stands for every container's door), a drawer (a drawer unit's: every
drawer) and a refrigerator's door (the most specific class measured wins, knowledge.opening.inspection). Each is
opened from the place the map gives to open it from (knowledge.insides), in the project's container test building
(tests/data/container_kitchen.yaml) by default, the first of its kind there that the robot opens: Robot.open (the stance, the grasp of the handle, the arc or line as far
as the camera needs, letting go, the drive to the look stance), Robot.perceive on the inside (reported, not counted:
a look is counted as every other look), Robot.close (back to the stance that opened it, the motion back to closed).
Simulated seconds, so the figures do not depend on the machine's load; the wall seconds are printed alongside. Prints
JSON: per kind the part, the seconds of each action and how far it opened.
"""
from __future__ import annotations

import argparse
import os
import json
import logging
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from executive.contract.robot import ActionState, ContainerInside, ObjectQuery, PlanarPose  # noqa: E402
from knowledge.maps import load_map  # noqa: E402
from knowledge.robot_profile import INSPECTION_FILE  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BUILDING = ROOT / "tests" / "data" / "container_kitchen.yaml"
CCRL = ROOT.parent / "shared" / "data" / "knowrob" / "maps" / "ccrl2_semantic_map.2014-06.iasIRI.owl"
# (the class the figure is for, the kind of part, the class of the piece measured, where: None for --building). The
# drawer is a KnowRob map's, the CCRL kitchen's (where ../shared/data holds it; where it is absent the kind is not
# measured). The CCRL refrigerator has no place to open it from (its door meets Drawer1's top at once), so the
# refrigerator's door is the test building's.
KINDS = (("ContainerArtifact", "door", "Cupboard", None), ("ContainerArtifact", "drawer", "Drawer", CCRL),
         ("Refrigerator", "door", "Refrigerator", None))


def _run(robot, action) -> tuple[object, float, float]:
    """Advance an action to its end: (its last update, simulated seconds, wall seconds)."""
    sim_start, wall_start = robot.sim.time, time.perf_counter()
    while (update := action.advance()).state is ActionState.RUNNING:
        pass
    return update, robot.sim.time - sim_start, time.perf_counter() - wall_start


def measure(building: Path, cls: str, kind: str, piece_class: str) -> dict:
    """Open, look in and close a part of `kind` on a piece of `piece_class`: the first, in map order, of those with a
    place to open them from that the robot opens (the others' failures are reported with the figures)."""
    semantic_map = load_map(building)
    insides = [i for i in semantic_map.insides if i.kind == kind and i.places
               and semantic_map.hierarchy.any_is_a(semantic_map.entity(i.container).types, piece_class)]
    failed = []
    for inside in insides:
        try:
            return {"class": cls, "kind": kind, **_inspect(semantic_map, inside), "not_opened": failed}
        except RuntimeError as error:
            failed.append(str(error)[:300])
    raise RuntimeError(f"no {kind} of a {piece_class} in {building} opens: {'; '.join(failed)}")


def _inspect(semantic_map, inside) -> dict:
    from executive.drake.robot import DrakeRobot

    stand = inside.places[0].pose
    floor = semantic_map.level(inside.level).floor_number
    with tempfile.TemporaryDirectory() as directory:
        robot = DrakeRobot.create(semantic_map, [], PlanarPose(floor, stand.x, stand.y, stand.yaw),
                                  output_dir=Path(directory))
        try:
            opened, open_s, open_wall = _run(robot, robot.open(inside.part))
            if opened.state is not ActionState.SUCCEEDED:
                raise RuntimeError(f"{inside.part}: open failed: {opened.message}")
            _, look_s, _ = _run(robot, robot.perceive(ContainerInside(inside.part), ObjectQuery("Cup")))
            closed, close_s, close_wall = _run(robot, robot.close(inside.part))
            if closed.state is not ActionState.SUCCEEDED:
                raise RuntimeError(f"{inside.part}: close failed: {closed.message}")
        finally:
            robot.release()
    return {"piece": inside.container, "part": inside.part,
            "open_s": round(open_s, 2), "close_s": round(close_s, 2), "look_s": round(look_s, 2),
            "opened_to": round(opened.result.value, 4), "needed": round(opened.result.needed, 4),
            "closed_to": round(closed.result.value, 4), "wall_s": round(open_wall + close_wall, 1)}


def _shown(path: Path) -> str:
    for root in (ROOT, ROOT.parent):
        if path.is_relative_to(root):
            return str(path.relative_to(ROOT)) if root == ROOT else "../" + str(path.relative_to(root))
    return str(path)


def main() -> None:
    logging.basicConfig(level=logging.WARNING, format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--building", type=Path, default=BUILDING, help="a building with the kinds' containers")
    parser.add_argument("--out", type=Path, default=INSPECTION_FILE, help="the data file the utility reads")
    args = parser.parse_args()
    rows, skipped = [], []
    for cls, kind, piece_class, where in KINDS:
        building = Path(os.path.abspath(where or args.building))
        try:
            rows.append({**measure(building, cls, kind, piece_class), "building": _shown(building)})
        except (RuntimeError, FileNotFoundError, StopIteration) as error:  # not measured: that kind keeps the derived time
            skipped.append({"class": cls, "kind": kind, "building": _shown(building), "why": str(error)[:500]})
    document = {"provenance": f"benchmarks/bench_inspection.py: simulated seconds of Robot.open and Robot.close from "
                              f"the place to open each from, {time.strftime('%Y-%m-%d')}",
                "measured": rows, "not_measured": skipped}
    args.out.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(document, indent=2))


if __name__ == "__main__":
    main()
