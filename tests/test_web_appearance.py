"""Images of an object's appearance: detection boxes found in the annotated camera image alone, matched to the
detections left to right, and the crop of the right one; the modelled class of a concept."""
from __future__ import annotations

import json

import cv2
import numpy as np

from executive.web.appearance import ClassImages, InstanceImages, detection_boxes
from knowledge.maps import load_map
from knowledge.semantic_map import TypeHierarchy

BOXES = [(60, 90, 150, 230), (300, 80, 380, 250)]  # left cup, right cup (x0, y0, x1, y1)


def camera_pair(tmp_path):
    """A raw camera image with two coloured objects and its annotated copy, as executive/drake/perception.py
    draws it: green boxes two pixels wide with a label above each."""
    rng = np.random.default_rng(3)
    raw = rng.integers(0, 200, (480, 640, 3), dtype=np.uint8)
    for (x0, y0, x1, y1), colour in zip(BOXES, ((255, 0, 0), (0, 0, 255))):
        raw[y0 + 4:y1 - 4, x0 + 4:x1 - 4] = colour
    annotated = raw.copy()
    for x0, y0, x1, y1 in BOXES:
        cv2.rectangle(annotated, (x0, y0), (x1, y1), (0, 255, 0), 2)
        cv2.putText(annotated, "Cup 0.93 orbit:31", (x0, max(12, y0 - 6)), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                    (0, 255, 0), 1, cv2.LINE_AA)
    camera = tmp_path / "camera"
    camera.mkdir()
    cv2.imwrite(str(camera / "004_cup.png"), raw)
    cv2.imwrite(str(camera / "004_cup_detections.png"), annotated)
    return raw, annotated


def test_the_boxes_are_the_green_outlines_without_their_labels(tmp_path):
    raw, annotated = camera_pair(tmp_path)
    found = detection_boxes(raw, annotated)
    assert len(found) == 2
    for (x0, y0, x1, y1), box in zip(BOXES, found):
        assert max(abs(a - b) for a, b in zip((x0, y0, x1, y1), box)) <= 2


def test_a_known_instance_gets_the_crop_of_its_own_detection(tmp_path):
    camera_pair(tmp_path)
    # The robot at the origin looks along +x: the cup at y = +0.2 is left of the view (the left box).
    robot = {"floor": 2, "x": 0.0, "y": 0.0, "yaw": 0.0}
    detections = [{"object_class": "Cup", "position": [1.0, -0.2, 0.8], "image": "/elsewhere/camera/004_cup.png"},
                  {"object_class": "Cup", "position": [1.0, 0.2, 0.8], "image": "/elsewhere/camera/004_cup.png"}]
    events = [{"kind": "perception", "tick": 7, "robot": robot, "look_at": [1.0, 0.0, 0.8], "detections": detections},
              {"kind": "observation", "instance": "cup-left", "position": [1.0, 0.2, 0.8]},
              {"kind": "observation", "instance": "cup-right", "position": [1.0, -0.2, 0.8]}]
    (tmp_path / "events.jsonl").write_text("".join(json.dumps(e) + "\n" for e in events) + '{"kind": "repo')
    images = InstanceImages()
    images.add_run(tmp_path)  # the partial last line of a killed run is skipped
    for name, colour in (("cup-left", (255, 0, 0)), ("cup-right", (0, 0, 255))):
        crop = cv2.imdecode(np.frombuffer(images.png(name), np.uint8), cv2.IMREAD_COLOR)
        centre = crop[crop.shape[0] // 2, crop.shape[1] // 2]
        assert tuple(int(v) for v in centre) == colour, name
    assert images.version("cup-left") == f"{tmp_path.name}-7" and images.png("cup-unseen") is None


def test_a_concept_without_a_model_of_its_own_shows_its_nearest_modelled_ancestor(tmp_path):
    hierarchy = load_map(None).hierarchy
    espresso = {"EspressoCup": frozenset({"EspressoCup", *hierarchy.ancestors["Cup"]})}  # a Cup with no model
    images = ClassImages(TypeHierarchy({**hierarchy.ancestors, **espresso}), tmp_path)
    assert images.modelled_class("Cup") == "Cup" and images.modelled_class("Sandwich") == "Sandwich"
    assert images.modelled_class("DrinkingMug") == "DrinkingMug"  # the registry models mugs of their own
    assert images.modelled_class("EspressoCup") == "Cup"
    assert images.modelled_class("Pen") is None
