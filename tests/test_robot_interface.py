"""The robot interface's plain data: surfaces to search and detections merged across images."""
from __future__ import annotations

import math

from executive.contract.robot import Detection, Surface, merge_detections


def test_an_object_seen_in_two_images_is_one_detection_with_the_better_logo_evidence():
    far = Detection("Cup", 0.9, (1.0, 2.0, 0.8))  # its logo unreadable from there
    close = Detection("Cup", 0.7, (1.03, 2.01, 0.8), logo="orbit", logo_score=24.0)
    other = Detection("Cup", 0.8, (1.2, 2.0, 0.8), logo="stripes", logo_score=30.0)  # a neighbour 0.2 m away
    assert merge_detections([far, other, close]) == (close, other)
    assert merge_detections([close, far]) == (close,)


def test_a_surface_knows_what_lies_over_it_in_its_own_frame():
    counter = Surface("counter", (3.5, 1.1, 0.9), (3.0, 0.7), yaw=math.pi / 2)  # its depth runs along y
    assert counter.contains((3.5, 2.5)) and counter.contains((3.8, 1.1)) and not counter.contains((4.0, 1.1))
    assert counter.contains((3.9, 1.1), inset=-0.1)
    u, v = counter.to_local((3.5, 2.1))
    assert math.isclose(u, 1.0) and abs(v) < 1e-12
