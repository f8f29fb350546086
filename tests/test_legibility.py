"""A logo is judged only from a view where it is legible (executive/drake/legibility.py): the image height and the
obliquity from the narrow camera's intrinsics and the logo's printed size, against the reading limits the robot
profile keeps for that camera (measured by benchmarks/bench_sim.py --legibility)."""
from __future__ import annotations

import math

import pytest

from executive.drake.legibility import LogoView, legible_ranges, logo_view
from knowledge.robot_profile import PR2

LOGO = 0.066  # m: a cup's printed logo (executive/drake/object_models.CUP.label_height)


def test_a_logo_spans_fewer_pixels_the_farther_and_the_more_obliquely_it_is_seen():
    f = PR2.camera.focal_px
    level = logo_view((0.0, 0.0, 0.8), (1.0, 0.0, 0.8), LOGO, f)
    assert level.image_height == pytest.approx(f * LOGO) and level.obliquity == 0.0
    below = logo_view((0.0, 0.0, 1.8), (1.0, 0.0, 0.8), LOGO, f)  # 45 degrees down: range sqrt 2, cos 45
    assert below.image_height == pytest.approx(f * LOGO / 2) and below.obliquity == pytest.approx(math.pi / 4)


def test_the_narrow_camera_reads_a_cup_logo_between_the_obliquity_limit_and_the_pixel_limit():
    drop = 0.6
    nearest, farthest = legible_ranges(PR2.camera, LOGO, drop)
    assert nearest == pytest.approx(drop / math.tan(PR2.camera.logo_max_obliquity))
    for d in (nearest + 0.01, 1.0, farthest - 0.01):
        assert logo_view((0, 0, drop), (d, 0, 0), LOGO, PR2.camera.focal_px).legible(PR2.camera)
    for d in (nearest - 0.02, farthest + 0.02):
        assert not logo_view((0, 0, drop), (d, 0, 0), LOGO, PR2.camera.focal_px).legible(PR2.camera)
    assert 1.6 < legible_ranges(PR2.camera, LOGO, 0.0)[1] < 1.8, "a 6.6 cm logo spans 40 px up to about 1.7 m"


def test_the_search_camera_reads_no_logo_at_any_distance():
    assert legible_ranges(PR2.search_camera, LOGO, 0.5) is None
    assert not LogoView(500.0, 0.0).legible(PR2.search_camera)
