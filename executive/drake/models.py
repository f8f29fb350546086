"""Where robot models come from: the project's own PR2, or Drake's PR2 from a user's drake_models folder.

Both load offline: the project's package `objsearch_models` is registered from this checkout, and
Drake's `package://drake_models` is pointed at the folder the user names, so the Parser never
reaches for the network. Drake's PR2 welds its base to the world; to let it ride an elevator the
one fixed joint is rewritten in memory into a vertical prismatic joint `z`, the same root chain
(world -> z -> x -> y -> theta) as the project's own model.
"""
from __future__ import annotations

import contextlib
import logging
import os
import re
from pathlib import Path
from typing import Iterator

from pydrake.geometry import GeometryId, ProximityProperties, SceneGraphInspector
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

LOG = logging.getLogger(__name__)

PROJECT_MODELS = Path(__file__).resolve().parents[2] / "drake_models"
PACKAGE_NAME = "objsearch_models"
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
    if name != plant.GetModelInstanceName(instance):
        plant.RenameModelInstance(instance, name)
    return instance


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
