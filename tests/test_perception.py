"""Perception: logo textures, object models, SIFT logo matching and detection on rendered RGB-D images.

The rendering tests build a small Drake scene (a table, cups with different logos, a sandwich, a
free-standing head camera); the test knows where it put everything, the detector does not.
"""
from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from executive.drake.object_classes import class_extent, object_model_sdf
from executive.drake.object_models import CUP, SANDWICH, TEXTURE_DIR, ObjectModelError
from executive.drake.perception import PerceptionError, Perceiver
from executive.contract.robot import ObjectQuery
from executive.contract.world_spec import WorldObject

LOGOS = ("orbit", "stripes", "chevron")


@pytest.fixture(scope="module")
def perceiver() -> Perceiver:
    return Perceiver()


def _warped_logo(name: str, mirrored: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """A 640x480 grey image with logo `name` about 100 px tall, seen in perspective; and its mask."""
    logo = cv2.cvtColor(cv2.imread(str(TEXTURE_DIR / f"logo_{name}.png")), cv2.COLOR_BGR2GRAY)
    if mirrored:
        logo = cv2.flip(logo, 1)
    s = logo.shape[0]
    corners = np.float32([[280, 180], [370, 190], [372, 290], [278, 285]])
    H = cv2.getPerspectiveTransform(np.float32([[0, 0], [s, 0], [s, s], [0, s]]), corners)
    canvas = np.full((480, 640), 90, np.uint8)
    warped = cv2.warpPerspective(logo, H, (640, 480), flags=cv2.INTER_AREA)
    mask = cv2.warpPerspective(np.full_like(logo, 255), H, (640, 480)) > 0
    canvas[mask] = warped[mask]
    return canvas, cv2.dilate(mask.astype(np.uint8), np.ones((15, 15), np.uint8)) > 0


@pytest.mark.parametrize("name", LOGOS)
def test_each_logo_matches_itself_and_no_other(perceiver: Perceiver, name: str) -> None:
    gray, mask = _warped_logo(name)
    matches = perceiver.match_logos(gray, mask, label_px=100.0)
    assert matches[0].logo == name
    assert matches[0].inliers >= 2 * perceiver.min_inliers
    assert all(m.inliers < perceiver.min_inliers for m in matches[1:])


def test_a_mirrored_logo_is_not_the_logo(perceiver: Perceiver) -> None:
    gray, mask = _warped_logo("orbit", mirrored=True)
    assert all(m.inliers < perceiver.min_inliers for m in perceiver.match_logos(gray, mask, label_px=100.0))


def test_committed_logos_are_what_the_drawing_script_draws() -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location("draw_logos", TEXTURE_DIR.parents[1] / "scripts" / "draw_logos.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for name in LOGOS:
        committed = cv2.imread(str(TEXTURE_DIR / f"logo_{name}.png"))
        assert committed is not None, name
        assert np.abs(committed.astype(int) - module.draw_logo(name).astype(int)).mean() < 1.0, name


def test_queries_for_unknown_classes_or_logos_are_refused(perceiver: Perceiver) -> None:
    rgb, depth = np.zeros((48, 64, 3), np.uint8), np.ones((48, 64), np.float32)
    with pytest.raises(PerceptionError, match="'Teapot'"):
        perceiver.detect(rgb, depth, np.eye(3), np.eye(4), ObjectQuery("Teapot"))
    with pytest.raises(PerceptionError, match="'pr2'.*orbit"):
        perceiver.detect(rgb, depth, np.eye(3), np.eye(4), ObjectQuery("Cup", "pr2"))


def test_object_models_are_free_bodies_with_mass_and_collision() -> None:
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder

    from executive.drake.models import make_parser

    plant, _ = AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.0)
    parser = make_parser(plant)
    for obj, mass in ((WorldObject("cup1", "Cup", (0, 0, 0), logo="orbit"), CUP.mass),
                      (WorldObject("lunch", "Sandwich", (0, 0, 0)), SANDWICH.mass)):
        (instance,) = parser.AddModelsFromString(object_model_sdf(obj), "sdf")
        body = plant.GetBodyByName("body", instance)
        assert plant.GetModelInstanceName(instance) == obj.name
        assert body.default_mass() == pytest.approx(mass)
        assert plant.GetCollisionGeometriesForBody(body)
    plant.Finalize()
    assert len(plant.GetFloatingBaseBodies()) == 2


def test_object_models_refuse_unknown_classes_and_logos() -> None:
    with pytest.raises(ObjectModelError, match="'Teapot'"):
        object_model_sdf(WorldObject("t", "Teapot", (0, 0, 0)))
    with pytest.raises(ObjectModelError, match="logo_pr2.png.*chevron, orbit, stripes"):
        object_model_sdf(WorldObject("c", "Cup", (0, 0, 0), logo="pr2"))


# -- rendered scenes ---------------------------------------------------------------------------------

TABLE_TOP = 0.75
ORBIT_CUP = WorldObject("cup_orbit", "Cup", (0.80, -0.08, TABLE_TOP), 0.4, "orbit")
STRIPES_CUP = WorldObject("cup_stripes", "Cup", (0.84, 0.07, TABLE_TOP), 2.1, "stripes")
SANDWICH_OBJ = WorldObject("lunch", "Sandwich", (0.70, 0.22, TABLE_TOP), 0.7)


def _centre(obj: WorldObject) -> np.ndarray:
    height = CUP.height if obj.object_class == "Cup" else SANDWICH.thickness
    return np.array(obj.position) + [0.0, 0.0, height / 2]


@pytest.fixture(scope="module")
def scene():
    from benchmarks import support as bench_support

    assert bench_support.TABLE_TOP == TABLE_TOP
    return bench_support.build_tabletop_scene([ORBIT_CUP, STRIPES_CUP, SANDWICH_OBJ])


def _look(scene, distance: float, target=(0.78, 0.05, TABLE_TOP + 0.06), azimuth: float = 0.0):
    from benchmarks.support import head_view

    scene.point_camera(head_view(target, distance, azimuth=azimuth))
    return scene.capture()


@pytest.mark.drake
def test_the_rendered_image_shows_the_cups_where_they_stand(scene) -> None:
    frame = _look(scene, 0.8)
    assert frame.rgb.shape == (480, 640, 3) and frame.depth.shape == (480, 640)
    X_CW = frame.X_WC.inverse()
    for cup in (ORBIT_CUP, STRIPES_CUP):
        p_C = X_CW @ _centre(cup)
        u, v, _ = frame.intrinsics.K @ (p_C / p_C[2])
        assert 0 <= u < 640 and 0 <= v < 480
        patch = frame.depth[int(v) - 3:int(v) + 4, int(u) - 3:int(u) + 4]
        # The cup's front surface is about one radius nearer than its centre.
        assert np.median(patch) == pytest.approx(p_C[2] - CUP.radius, abs=0.02)


@pytest.mark.drake
@pytest.mark.parametrize("distance, azimuth", [(0.65, 0.0), (0.8, 0.25), (0.9, -0.2)])
def test_finds_the_wanted_logo_and_rejects_the_other(perceiver: Perceiver, scene, distance: float,
                                                     azimuth: float) -> None:
    frame = _look(scene, distance, azimuth=azimuth)
    args = (frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC)
    for wanted, other in ((ORBIT_CUP, STRIPES_CUP), (STRIPES_CUP, ORBIT_CUP)):
        detections = perceiver.detect(*args, ObjectQuery("Cup", wanted.logo))
        assert len(detections) == 2, detections
        found, rejected = detections  # the wanted logo first
        assert found.logo == wanted.logo and found.logo_score >= perceiver.min_inliers
        assert np.linalg.norm(np.array(found.position) - _centre(wanted)) < 0.02
        assert rejected.logo != wanted.logo
        assert np.linalg.norm(np.array(rejected.position) - _centre(other)) < 0.02
    chevrons = perceiver.detect(*args, ObjectQuery("Cup", "chevron"))
    assert len(chevrons) == 2 and "chevron" not in {d.logo for d in chevrons}


@pytest.mark.drake
def test_cups_without_a_logo_query_come_with_their_logos(perceiver: Perceiver, scene) -> None:
    frame = _look(scene, 0.8)
    detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC, ObjectQuery("Cup"))
    assert sorted(d.logo for d in detections) == ["orbit", "stripes"]
    assert all(d.object_class == "Cup" and 0.5 < d.score <= 1.0 for d in detections)
    cup = class_extent("Cup")  # each as big as the detector takes a cup to be: its model's reach and height
    assert all(d.size == (2 * cup.radius, 2 * cup.radius, cup.height) for d in detections)


@pytest.mark.drake
@pytest.mark.parametrize("elevation_deg", [40, 80])
def test_finds_the_sandwich_and_only_the_sandwich(perceiver: Perceiver, scene, tmp_path: Path,
                                                  elevation_deg: int) -> None:
    from benchmarks.support import head_view

    scene.point_camera(head_view((0.72, 0.15, TABLE_TOP + 0.03), 0.8, elevation=math.radians(elevation_deg)))
    frame = scene.capture()
    picture = tmp_path / "sandwich.png"
    detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC,
                                  ObjectQuery("Sandwich"), debug_path=picture)
    assert len(detections) == 1
    (found,) = detections
    assert found.object_class == "Sandwich" and found.logo is None
    assert np.linalg.norm(np.array(found.position) - _centre(SANDWICH_OBJ)) < 0.03
    assert found.image_path == picture and cv2.imread(str(picture)).shape == (480, 640, 3)


BREAD_RGBA = tuple(c / 255 for c in SANDWICH.bread_rgb) + (1.0,)
DARK_TAN_RGBA = (90 / 255, 80 / 255, 60 / 255, 1.0)  # the bread's hue and saturation, but dark


@pytest.mark.drake
def test_finds_a_sandwich_far_along_a_counter_and_no_decoy(perceiver: Perceiver, tmp_path: Path) -> None:
    """The head's view of a sandwich 0.9 m along the restaurant counter from the place in front of it
    (the third look of sandwich_mission with the sandwich off-centre), turned to the test table: seen so
    obliquely that the camera-borne light leaves its top face darker than the bread band. Beside it:
    a box of the sandwich's footprint and thickness in a dark tan of the bread's hue (only unshading
    tells it from bread in shadow), a pale bread-coloured tray (too large) and block (too thick)."""
    from benchmarks.support import build_tabletop_scene, head_view
    from executive.drake.camera import look_at
    from knowledge.model import Pose, Size

    lunch = WorldObject("lunch", "Sandwich", (0.80, 0.30, TABLE_TOP), math.pi / 2)
    decoys = [(Pose(0.97, 0.14, TABLE_TOP + 0.025, 0.3), Size(0.085, 0.085, 0.05), DARK_TAN_RGBA),
              (Pose(0.70, 0.52, TABLE_TOP + 0.01, 0.2), Size(0.30, 0.16, 0.02), BREAD_RGBA),
              (Pose(1.15, 0.45, TABLE_TOP + 0.075, 0.0), Size(0.085, 0.085, 0.15), BREAD_RGBA)]
    scene = build_tabletop_scene([lunch], decoys)
    # Eye 0.45 m above the top and 0.8 m back from the sandwich's row, aimed 0.1 m past it along the row;
    # then the same objects from above, lit nearly head-on.
    views = [look_at(np.array([0.0, -0.6, TABLE_TOP + 0.45]), np.array([0.8, 0.4, TABLE_TOP])),
             head_view((0.92, 0.33, TABLE_TOP), 1.4, elevation=math.radians(60))]
    for k, X_WC in enumerate(views):
        scene.point_camera(X_WC)
        frame = scene.capture()
        X_CW = frame.X_WC.inverse()
        for pose, _, _ in decoys:  # every decoy is in the picture
            p_C = X_CW @ np.array([pose.x, pose.y, pose.z])
            u, v, _ = frame.intrinsics.K @ (p_C / p_C[2])
            assert 20 <= u < 620 and 20 <= v < 460, (k, pose)
        detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC,
                                      ObjectQuery("Sandwich"), debug_path=tmp_path / f"view{k}.png")
        assert len(detections) == 1, (k, detections)
        assert np.linalg.norm(np.array(detections[0].position) - _centre(lunch)) < 0.03, k


@pytest.mark.drake
def test_an_empty_table_yields_no_detections(perceiver: Perceiver, scene) -> None:
    frame = _look(scene, 0.8, target=(0.9, -0.45, TABLE_TOP))
    for query in (ObjectQuery("Cup"), ObjectQuery("Sandwich")):
        assert perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC, query) == []


@pytest.mark.drake
def test_a_far_view_is_too_coarse_for_logos_but_still_sees_cups(perceiver: Perceiver, scene) -> None:
    frame = _look(scene, 2.2)
    detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC, ObjectQuery("Cup", "orbit"))
    assert len(detections) == 2 and all(d.logo is None and d.logo_score == 0.0 for d in detections)
    for cup in (ORBIT_CUP, STRIPES_CUP):
        assert min(np.linalg.norm(np.array(d.position) - _centre(cup)) for d in detections) < 0.03


@pytest.mark.drake
def test_blue_boxes_are_no_cups_and_a_plain_cup_has_no_logo(perceiver: Perceiver) -> None:
    """The PR2's arms are painted in a blue close to the cups' glaze; a cup must also be round."""
    from benchmarks.support import build_tabletop_scene, head_view
    from knowledge.model import Pose, Size

    arm_blue = (0.2, 0.35, 0.75, 1.0)
    decoys = [(Pose(0.80, -0.05, TABLE_TOP + 0.06, 0.3), Size(0.34, 0.12, 0.12), arm_blue),
              (Pose(0.80, 0.15, TABLE_TOP + 0.065, 0.0), Size(0.09, 0.09, 0.13), arm_blue)]  # a cup-sized box
    plain = WorldObject("plain", "Cup", (0.85, 0.35, TABLE_TOP), 0.0)  # a cup without a logo
    scene = build_tabletop_scene([plain], decoys)
    scene.point_camera(head_view((0.8, 0.12, TABLE_TOP + 0.06), 0.95))
    frame = scene.capture()
    detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC, ObjectQuery("Cup", "orbit"))
    assert len(detections) == 1 and detections[0].logo is None
    assert np.linalg.norm(np.array(detections[0].position) - _centre(plain)) < 0.02


@pytest.mark.drake
def test_three_cups_in_a_row_are_three_cups(perceiver: Perceiver) -> None:
    """Slivers of glaze between two labels must not glue neighbouring cups into one."""
    from benchmarks.support import build_tabletop_scene, head_view

    row = [WorldObject(f"cup_{logo}", "Cup", (0.8, y, TABLE_TOP), 2.36, logo)
           for logo, y in zip(LOGOS, (-0.12, 0.0, 0.12))]
    scene = build_tabletop_scene(row)
    for distance in (0.75, 1.4):
        scene.point_camera(head_view((0.8, 0.0, TABLE_TOP + 0.06), distance))
        frame = scene.capture()
        detections = perceiver.detect(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC, ObjectQuery("Cup"))
        assert len(detections) == 3, (distance, detections)
        for cup in row:
            assert min(np.linalg.norm(np.array(d.position) - _centre(cup)) for d in detections) < 0.02


def test_cups_and_sandwiches_rest_still_on_a_table() -> None:
    """Point contact with a flat bottom rocks and can blow up the simulation; the models' feet hold still."""
    from pydrake.geometry import AddContactMaterial, Box, ProximityProperties
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from executive.drake.models import make_parser

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.01, discrete_contact_approximation="sap",
                                                      contact_model="point"), builder)
    table = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(0.8, 0.6), properties=table)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform([0, 0, 0.45]), Box(1, 1, 0.9), "table", table)
    objects = [WorldObject("lunch", "Sandwich", (0.1, 0.0, 0.9), 0.3),
               WorldObject("cup", "Cup", (-0.2, 0.1, 0.9), 1.0, "orbit")]
    parser = make_parser(plant)
    bodies = [plant.GetBodyByName("body", parser.AddModelsFromString(object_model_sdf(o), "sdf")[0]) for o in objects]
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    for body, obj in zip(bodies, objects):
        plant.SetFreeBodyPose(plant_context, body, RigidTransform(RotationMatrix.MakeZRotation(obj.yaw), obj.position))
    Simulator(diagram, context).AdvanceTo(3.0)
    for body, obj in zip(bodies, objects):
        X = plant.EvalBodyPoseInWorld(plant_context, body)
        assert np.linalg.norm(X.translation() - obj.position) < 0.003, obj.name
        assert abs(X.rotation().matrix()[2, 2] - 1.0) < 1e-4, obj.name  # still upright
        assert np.linalg.norm(plant.EvalBodySpatialVelocityInWorld(plant_context, body).rotational()) < 0.01


@pytest.mark.drake
def test_a_cup_the_image_border_cuts_is_reported_cut_not_detected(perceiver: Perceiver, scene) -> None:
    """Its size measured on the part in view would be wrong: the detector reports where the cut region is
    (its 3-D centroid from depth) instead, for the robot to look again."""
    from benchmarks.support import head_view
    from executive.drake.camera import NARROW_CAMERA

    centre, K = _centre(ORBIT_CUP), NARROW_CAMERA.intrinsics().K

    def column(X_WC) -> float:  # where the cup's centre lands in the image
        p = X_WC.inverse() @ centre
        return float(K[0, 0] * p[0] / p[2] + K[0, 2])

    # The camera looks along +x, its image's left is +y: aim to the cup's -y side until it sits on u = 0.
    views = [head_view((0.8, -0.08 - d, TABLE_TOP + 0.06), 0.8) for d in np.linspace(0.0, 0.5, 101)]
    X_WC = min(views, key=lambda X: abs(column(X)))
    scene.point_camera(X_WC)
    frame = scene.capture()
    analysis = perceiver.analyse(frame.rgb, frame.depth, frame.intrinsics.K, frame.X_WC, ObjectQuery("Cup"))
    assert all(np.linalg.norm(np.array(d.position[:2]) - centre[:2]) > 0.05 for d in analysis.detections)
    assert any(np.linalg.norm(np.array(c.centroid[:2]) - centre[:2]) < CUP.radius + 0.02 and c.object_class == "Cup"
               for c in analysis.cut), analysis.cut
