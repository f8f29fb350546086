"""Detection thresholds from the camera (executive/drake/perception.min_pixels): the fewest pixels a region of a
class needs follows from the class's size and the camera's intrinsics at the farthest range it measures depth, so
no class is blind at a distance the view planner's looks reach. On main a fixed 150 px left a bowl 2.5 m away
(87 px of glaze) undetected in every image (DETECTION_MEASURED: Bowl-Eating 0.0 from 2.5 m)."""
from __future__ import annotations

import math

import pytest

from executive.drake.object_classes import CLASSES
from executive.drake.perception import VISIBLE_FRACTION, min_pixels, smallest_silhouette
from knowledge.robot_profile import PR2


def test_every_class_seen_whole_at_the_depth_cameras_range_is_judged():
    """Half the smallest silhouette of each class at the search camera's depth range clears its threshold, and the
    threshold grows with the class: a kettle needs more pixels than a bowl."""
    camera = PR2.search_camera
    for name, entry in CLASSES.items():
        whole = smallest_silhouette(entry.extent) * (camera.focal_px / camera.depth_max) ** 2
        assert min_pixels(entry.extent, camera.focal_px, camera.depth_max) <= max(VISIBLE_FRACTION * whole, 20) + 1, name
    assert min_pixels(CLASSES["Kettle"].extent, camera.focal_px, camera.depth_max) > \
        min_pixels(CLASSES["Bowl-Eating"].extent, camera.focal_px, camera.depth_max)


def test_a_bowl_two_and_a_half_metres_away_clears_its_threshold():
    camera = PR2.search_camera
    bowl = CLASSES["Bowl-Eating"].extent
    at_2_5 = smallest_silhouette(bowl) * (camera.focal_px / 2.5) ** 2
    assert min_pixels(bowl, camera.focal_px, camera.depth_max) < 87 < at_2_5


@pytest.mark.drake
def test_the_search_camera_detects_a_bowl_two_and_a_half_metres_away(tmp_path):
    """Rendered in Drake: the bowl on a table 2.5 m ahead of the base, the head aimed at it, the detector on the
    search camera's image alone reports it where it stands (on main: 0 of 20 such images)."""
    pytest.importorskip("pydrake")
    from benchmarks.bench_sim import DETECTION_TABLE_TOP, _aim, _detection_hall, _render
    from executive.contract.robot import SEARCH, ObjectQuery
    from executive.contract.world_spec import WorldObject
    from tests.drake_helpers import make_robot

    semantic_map, start = _detection_hall(depth=5.0, width=6.0)
    hits = 0
    for k, bearing in enumerate((-0.2, 0.0, 0.2)):
        x, y = start.x + 2.5 * math.cos(bearing), start.y + 2.5 * math.sin(bearing)
        bowl = WorldObject("bowl", "Bowl-Eating", (x, y, DETECTION_TABLE_TOP), 0.7 * k)
        robot = make_robot(tmp_path / f"bowl-{k}", start, [bowl], semantic_map=semantic_map)
        _aim(robot, SEARCH, (x, y, DETECTION_TABLE_TOP + 0.03))
        frame = _render(robot, SEARCH)
        found = robot.head.perceiver().detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC.GetAsMatrix4(),
                                              ObjectQuery("Bowl-Eating"), read_logos=False)
        hits += any(math.hypot(d.position[0] - x, d.position[1] - y) < 0.1 for d in found)
    assert hits == 3
