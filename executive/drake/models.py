"""Where robot models come from: the project's own PR2, or Drake's PR2 from a user's drake_models folder.

Both load offline: the project's package `objsearch_models` is registered from this checkout, and
Drake's `package://drake_models` is pointed at the folder the user names, so the Parser never
reaches for the network. Drake's PR2 welds its base to the world; to let it ride an elevator the
one fixed joint is rewritten in memory into a vertical prismatic joint `z`, the same root chain
(world -> z -> x -> y -> theta) as the project's own model. It has no Kinect: a head camera frame of the
robot profile that it lacks is mounted where the project's model has it, relative to the nearest link
the two models share (the head plate).
"""
from __future__ import annotations

import contextlib
import functools
import logging
import os
import re
from pathlib import Path
from typing import Callable, Iterator

from pydrake.geometry import GeometryId, ProximityProperties, SceneGraphInspector
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import FixedOffsetFrame, ModelInstanceIndex

from knowledge.package_data import MODELS_PACKAGE, shipped_path
from knowledge.robot_profile import PR2

LOG = logging.getLogger(__name__)

PROJECT_MODELS = shipped_path(MODELS_PACKAGE)
PACKAGE_NAME = MODELS_PACKAGE  # its package.xml names the Drake package as the Python package is named
# One PR2 arm's joints from shoulder to wrist, without the "r_"/"l_" prefix (Drake's pr2_simplified names).
ARM_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "upper_arm_roll_joint", "elbow_flex_joint",
              "forearm_roll_joint", "wrist_flex_joint", "wrist_roll_joint")
# One arm's links that reach beyond the torso (their collision shapes matter), without the prefix.
ARM_LINKS = ("upper_arm_link", "elbow_flex_link", "forearm_link", "wrist_flex_link", "gripper_palm_link",
             "gripper_l_finger_link", "gripper_r_finger_link")
PROJECT_PR2 = PROJECT_MODELS / "pr2" / "pr2.urdf"
DRAKE_PR2_RELATIVE = Path("pr2_description") / "urdf" / "pr2_simplified.urdf"

_WORLD_WELD = re.compile(
    r'<joint\s+name="world_joint_for_rbt_compat"\s+type="fixed">\s*'
    r'<parent\s+link="world"\s*/>\s*<child\s+link="base_link_for_rbt_compat"\s*/>\s*</joint>')
_Z_JOINT = ('<joint name="z" type="prismatic"><parent link="world"/><child link="base_link_for_rbt_compat"/>'
            '<axis xyz="0 0 1"/><limit lower="-10" upper="100" effort="100000" velocity="2"/></joint>'
            '<transmission name="z_trans" type="SimpleTransmission"><actuator name="z_motor"/>'
            '<joint name="z"/></transmission>')


class ModelError(RuntimeError):
    """A robot model cannot be found or read."""


@contextlib.contextmanager
def _registering_remote_packages() -> Iterator[None]:
    """Let Drake *register* its default remote `drake_models` package while a Parser is built.

    Drake 1.51's Parser constructor registers https-only `drake_models` and refuses when
    DRAKE_ALLOW_NETWORK forbids the package map. Registering downloads nothing (fetching is lazy),
    and make_parser() removes the entry at once, so no model can ever be fetched.
    """
    saved = os.environ.pop("DRAKE_ALLOW_NETWORK", None)
    try:
        yield
    finally:
        if saved is not None:
            os.environ["DRAKE_ALLOW_NETWORK"] = saved


def make_parser(plant: MultibodyPlant, drake_models: Path | None = None) -> Parser:
    """A Parser that resolves package://objsearch_models, and drake_models only from a local folder."""
    with _registering_remote_packages():
        parser = Parser(plant)
    packages = parser.package_map()
    if packages.Contains("drake_models"):
        packages.Remove("drake_models")
    packages.Add(PACKAGE_NAME, str(PROJECT_MODELS))
    if drake_models is not None:
        packages.Add("drake_models", str(Path(drake_models).resolve()))
    return parser


def drake_pr2_urdf_text(drake_models: Path) -> str:
    """Drake's pr2_simplified.urdf with its world weld replaced by the prismatic `z` joint."""
    path = Path(drake_models) / DRAKE_PR2_RELATIVE
    if not path.is_file():
        raise ModelError(f"{path}: no Drake PR2 here (expected <drake_models>/{DRAKE_PR2_RELATIVE})")
    text, count = _WORLD_WELD.subn(_Z_JOINT, path.read_text())
    if count != 1:
        raise ModelError(f"{path}: expected one 'world_joint_for_rbt_compat' weld to replace, found {count}")
    return text


def add_pr2(plant: MultibodyPlant, drake_models: Path | None = None, name: str = "pr2") -> ModelInstanceIndex:
    """Add a PR2 to `plant`: the project's model, or Drake's when `drake_models` names its folder."""
    parser = make_parser(plant, drake_models)
    parser.SetAutoRenaming(True)
    if drake_models is None:
        LOG.info("loading the project's PR2 from %s", PROJECT_PR2)
        (instance,) = parser.AddModels(file_name=str(PROJECT_PR2))
    else:
        LOG.info("loading Drake's PR2 from %s", drake_models)
        (instance,) = parser.AddModelsFromString(drake_pr2_urdf_text(drake_models), "urdf")
        _mount_missing_cameras(plant, instance)
    if name != plant.GetModelInstanceName(instance):
        plant.RenameModelInstance(instance, name)
    return instance


def _mount_missing_cameras(plant: MultibodyPlant, instance: ModelInstanceIndex) -> None:
    """Give the model a frame for each head camera of the robot profile it lacks, placed as in the project's model."""
    for camera in (PR2.search_camera, PR2.camera):
        if plant.HasFrameNamed(camera.frame, instance):
            continue
        parent, X_PC = project_mount(camera.frame, lambda body: plant.HasBodyNamed(body, instance))
        plant.AddFrame(FixedOffsetFrame(camera.frame, plant.GetFrameByName(parent, instance), X_PC))
        LOG.info("mounted %s on %s as in the project's PR2", camera.frame, parent)


def project_mount(frame_name: str, has_body: Callable[[str], bool]) -> tuple[str, RigidTransform]:
    """Where the project's PR2 has `frame_name`: the nearest link up its kinematic chain for which
    `has_body` holds, and the frame's pose in that link."""
    for body, X_BF in _project_chain(frame_name):
        if has_body(body):
            return body, X_BF
    raise ModelError(f"no link of the project's PR2 above {frame_name} is in the other model")


@functools.lru_cache(maxsize=None)
def _project_chain(frame_name: str) -> tuple[tuple[str, RigidTransform], ...]:
    """The links from `frame_name`'s own up to the root of the project's PR2, each with the frame's pose in it."""
    plant = MultibodyPlant(0.0)
    (instance,) = make_parser(plant).AddModels(file_name=str(PROJECT_PR2))
    plant.Finalize()
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName(frame_name, instance)
    chain, body = [], frame.body()
    while body.index() != plant.world_body().index():
        chain.append((body.name(), frame.CalcPose(context, body.body_frame())))
        body = plant.get_joint(next(j for j in plant.GetJointIndices(instance)
                                    if plant.get_joint(j).child_body().index() == body.index())).parent_body()
    return tuple(chain)


def add_arm_collision(plant: MultibodyPlant, inspector: SceneGraphInspector, robot: ModelInstanceIndex, arm: str,
                      properties: ProximityProperties) -> list[GeometryId]:
    """An arm's collision geometry: the links' own, or copies of their visuals where a link has none
    (the project's PR2 gives collision geometry to its base only). Call before Finalize()."""
    ids = []
    for suffix in ARM_LINKS:
        body = plant.GetBodyByName(f"{arm}_{suffix}", robot)
        existing = plant.GetCollisionGeometriesForBody(body)
        if existing:
            ids += existing
            continue
        for k, visual in enumerate(plant.GetVisualGeometriesForBody(body)):
            ids.append(plant.RegisterCollisionGeometry(body, inspector.GetPoseInFrame(visual), inspector.GetShape(visual),
                                                       f"{body.name()}_collision_{k}", properties))
    return ids
