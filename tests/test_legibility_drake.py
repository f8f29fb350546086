"""Legible before same-or-different, on the Drake robot: the narrow camera reads a logo wherever its intrinsics and
the logo's printed size make it legible (not within a fixed distance), and where no view from here does, the
stance search aimed at reading finds where the base can stand to read it, or says that no stance shows it
legibly (NOT_LEGIBLE)."""
from __future__ import annotations

import math

import pytest

pytest.importorskip("pydrake")
from executive.contract.results import FailureReason  # noqa: E402
from executive.contract.robot import NARROW, ActionState, ObjectQuery, PlanarPose, Surface  # noqa: E402
from executive.contract.world_spec import WorldObject  # noqa: E402
from knowledge.model import Furniture, Level, MapContents, Place, Pose, Room, Size  # noqa: E402
from knowledge.robot_profile import PR2  # noqa: E402
from knowledge.semantic_map import SemanticMap, TypeHierarchy  # noqa: E402
from tests.drake_helpers import make_robot, run  # noqa: E402

pytestmark = pytest.mark.drake

TOP = 0.74
# A long bench (3 m along x, 1 m deep) with free floor all round, and a square table 4.4 m a side
BENCH = Furniture("bench", ("Table",), "hall", "L1", Pose(4.0, 4.0, TOP / 2), Size(3.0, 1.0, TOP))
SQUARE = Furniture("square", ("Table",), "hall", "L1", Pose(11.0, 4.5, TOP / 2), Size(4.4, 4.4, TOP))
BENCH_PLACE = Pose(4.0, 4.0 - 0.5 - PR2.place_standoff, 0.0, math.pi / 2)  # in front of its south side
NEAR_CUP = WorldObject("near-cup", "Cup", (4.0, 4.3, TOP), 0.3, "stripes")  # 1.25 m from the place
FAR_CUP = WorldObject("far-cup", "Cup", (5.35, 4.35, TOP), 0.9, "orbit")  # 1.9 m from it, 0.15 m from the east end
MIDDLE_CUP = WorldObject("middle-cup", "Cup", (11.0, 4.5, TOP), 0.0, "chevron")  # 2.2 m in from every side


def hall() -> SemanticMap:
    contents = MapContents(name="legibility-hall")
    contents.levels.append(Level("L1", 1, Pose(8.0, 4.5, 0.0), Size(16.0, 9.0, 3.0)))
    contents.rooms.append(Room("hall", ("Kitchen",), "1", "L1", Pose(8.0, 4.5, 0.0), Size(16.0, 9.0, 3.0)))
    contents.furniture += [BENCH, SQUARE]
    contents.places.append(Place("bench-south", "hall", "L1", BENCH_PLACE, in_front_of="bench"))
    return SemanticMap(contents, TypeHierarchy({}))


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    return make_robot(tmp_path_factory.mktemp("legibility"), PlanarPose(1, BENCH_PLACE.x, BENCH_PLACE.y, BENCH_PLACE.yaw),
                      [NEAR_CUP, FAR_CUP, MIDDLE_CUP], semantic_map=hall())


def centre(cup: WorldObject) -> tuple[float, float, float]:
    return (cup.position[0], cup.position[1], cup.position[2] + 0.065)


def test_a_logo_legible_beyond_the_old_fixed_reading_distance_is_read_with_the_narrow_camera(robot):
    """1.25 m from the base (the fixed 0.9 m took only the search camera's image, which reads no logo), the cup's
    logo spans more than the 40 px the narrow camera needs: one narrow image reads it."""
    result = run(robot.perceive(centre(NEAR_CUP), ObjectQuery("Cup", "stripes"))).result
    assert [view.camera for view in result.views] == [NARROW]
    (seen,) = [d for d in result.detections if math.dist(d.position[:2], NEAR_CUP.position[:2]) < 0.05]
    assert seen.logo == "stripes" and seen.legible


def test_a_logo_too_far_to_read_is_not_judged_and_a_stance_nearer_reads_it(robot):
    """From the place, the far cup's logo is not legible: it is seen (by the search camera) but not read, and not
    `legible`; the stance search aimed at reading finds a stance nearer, and from there the narrow camera reads it."""
    here = robot.pose()
    assert math.hypot(FAR_CUP.position[0] - here.x, FAR_CUP.position[1] - here.y) > 1.8
    far = run(robot.perceive(centre(FAR_CUP), ObjectQuery("Cup", "orbit"))).result
    (seen,) = [d for d in far.detections if math.dist(d.position[:2], FAR_CUP.position[:2]) < 0.05]
    assert seen.logo is None and not seen.legible
    update = run(robot.find_reading_stance(seen.position, "Cup"))
    assert update.state is ActionState.SUCCEEDED, update.message
    stance = update.result
    assert math.hypot(FAR_CUP.position[0] - stance.x, FAR_CUP.position[1] - stance.y) < 1.5
    assert run(robot.navigate_to(stance)).state is ActionState.SUCCEEDED
    near = run(robot.perceive(seen.position, ObjectQuery("Cup", "orbit"))).result
    (read,) = [d for d in near.detections if math.dist(d.position[:2], FAR_CUP.position[:2]) < 0.05]
    assert read.logo == "orbit" and read.legible


def test_a_logo_legible_from_no_stance_fails_not_legible(robot):
    """A cup in the middle of a table 4.4 m a side is farther from every side than its logo is legible."""
    update = run(robot.find_reading_stance(centre(MIDDLE_CUP), "Cup"))
    assert update.state is ActionState.FAILED and update.failure is FailureReason.NOT_LEGIBLE
    assert "no stance shows the logo" in update.message


def test_the_far_edge_cup_mission_reads_the_logo_where_it_is_legible_and_delivers_the_cup(tmp_path):
    """Issue 29's case (scenarios/far_edge_cup_mission.yaml): on main the cup 1.05 m from the place in front of
    Anna's desk was beyond the fixed 0.9 m reading distance, seen by the search camera only, judged "logo
    mismatch", and the search went on through all 51 candidates and failed."""
    from executive.mission.runner import run_mission
    from executive.mission.scenario import load_scenario
    from tests.drake_helpers import PROJECT_ROOT

    report = run_mission(load_scenario(PROJECT_ROOT / "scenarios" / "far_edge_cup_mission.yaml"), tmp_path,
                         progress=False)
    assert report.success and report.found_in == "f2-office-anna", report.failure
    assert report.attempts[-1].candidate == "f2-office-anna-desk-south"
    assert not any(a.outcome == "logo mismatch" for a in report.attempts)


def test_the_grasp_keeps_clear_of_the_other_objects_the_robot_saw_beside_the_one_it_reaches_for(tmp_path):
    """On a cluttered top the arm is planned around what the robot saw there: a kettle it recorded 25 cm beside the
    cup, between the cup and the stance, is among the grasp planner's obstacles, the cup itself not; the cup is
    grasped and the kettle stands where it stood. On main the planner knew only furniture and walls (the first
    assertion fails; this kettle, 25 cm off, the arm missed there too)."""
    from knowledge.model import ObjectInstance

    cup = WorldObject("cup", "Cup", (4.0, 3.85, TOP), 0.0, "stripes")
    kettle = WorldObject("kettle", "Kettle", (4.2, 3.62, TOP), 0.5)
    semantic_map = hall()
    robot = make_robot(tmp_path, PlanarPose(1, BENCH_PLACE.x, BENCH_PLACE.y, BENCH_PLACE.yaw), [cup, kettle],
                       semantic_map=semantic_map)
    seen = {d.object_class: d for name in ("Cup", "Kettle")
            for d in run(robot.perceive(Surface.from_furniture(BENCH), ObjectQuery(name))).result.detections}
    for name, detection in seen.items():
        semantic_map.add_object(ObjectInstance(f"{name.lower()}-seen", (name,), Size(*detection.size)))
        semantic_map.record_observation(f"{name.lower()}-seen", Pose(*detection.position), 0.0)
    boxes = robot.arm.obstacles_near(seen["Cup"].position)
    assert any(math.dist((p.x, p.y), seen["Kettle"].position[:2]) < 1e-6 for p, _ in boxes)
    assert not any(math.dist((p.x, p.y), seen["Cup"].position[:2]) < 0.05 for p, _ in boxes)
    stance = run(robot.find_stance(seen["Cup"].position, Surface.from_furniture(BENCH), "Cup"))
    assert stance.state is ActionState.SUCCEEDED, stance.message
    assert run(robot.navigate_to(stance.result)).state is ActionState.SUCCEEDED
    plan = run(robot.plan_grasp(seen["Cup"]))
    assert plan.state is ActionState.SUCCEEDED, plan.message
    assert run(robot.grasp(plan.result, "cup"), max_slices=2000).state is ActionState.SUCCEEDED
    moved = robot.sim.world.objects["kettle"].EvalPoseInWorld(robot.sim.plant_context).translation()
    assert math.dist(moved[:2], kettle.position[:2]) < 0.01 and robot.holding() == "cup"
